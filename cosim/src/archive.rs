//! Safe extraction of zip archives (FMUs and SSPs) into a private directory.
//!
//! Every entry name is checked on its raw bytes before anything is written: absolute paths
//! (`/x`, `C:x`), backslashes, NUL bytes and any `..` component are rejected outright rather
//! than "sanitised", because an archive that contains them is broken or hostile and silently
//! rewriting names could load the wrong file.

use std::fs;
use std::io;
use std::path::{Component, Path, PathBuf};

/// Why an archive could not be extracted (the caller adds the archive's path).
#[derive(Debug, thiserror::Error)]
pub(crate) enum ExtractError {
    /// The file is not a readable zip archive.
    #[error("not a valid zip archive: {0}")]
    NotAnArchive(#[from] zip::result::ZipError),
    /// An entry whose name would escape the extraction folder or is otherwise unsafe.
    #[error("rejected archive entry '{name}': {reason}")]
    UnsafeEntry { name: String, reason: &'static str },
    /// The entries together would extract to more than the limit.
    #[error(
        "the archive extracts to more than the limit of {limit} bytes (raise it with {}=BYTES)",
        crate::importer::MAX_EXTRACTED_BYTES_ENV
    )]
    TooLarge { limit: u64 },
    /// Reading an entry or writing it to disk failed (the message names the entry).
    #[error("cannot extract: {0}")]
    Io(String),
}

/// Checks one raw entry name; returns the relative path to write it to.
pub(crate) fn checked_entry_path(raw: &[u8]) -> Result<PathBuf, (String, &'static str)> {
    let name = String::from_utf8_lossy(raw).into_owned();
    let reject = |reason| Err((name.clone(), reason));
    if raw.contains(&0) {
        return reject("contains a NUL byte");
    }
    if raw.contains(&b'\\') {
        return reject("contains a backslash");
    }
    if raw.first() == Some(&b'/') {
        return reject("is an absolute path");
    }
    if raw.len() >= 2 && raw[1] == b':' && raw[0].is_ascii_alphabetic() {
        return reject("starts with a drive letter");
    }
    let path = PathBuf::from(&name);
    for component in path.components() {
        match component {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return reject("contains '..' (escapes the folder)"),
            Component::RootDir | Component::Prefix(_) => return reject("is an absolute path"),
        }
    }
    Ok(path)
}

/// Extracts every entry of the archive at `archive` into `dest` (which must exist), writing at
/// most `max_bytes` in total. Symbolic links are rejected (nothing written may point outside
/// `dest`); every I/O error names the entry.
pub(crate) fn extract_safely(
    archive: &Path,
    dest: &Path,
    max_bytes: u64,
) -> Result<(), ExtractError> {
    let file = fs::File::open(archive).map_err(|e| ExtractError::Io(e.to_string()))?;
    let mut zip = zip::ZipArchive::new(io::BufReader::new(file))?;
    // Check all names and the declared sizes first so that a hostile archive leaves nothing
    // behind; the sizes are checked again while writing (a header may lie).
    let mut paths = Vec::with_capacity(zip.len());
    let mut declared: u64 = 0;
    for i in 0..zip.len() {
        let entry = zip.by_index(i)?;
        let path = checked_entry_path(entry.name_raw())
            .map_err(|(name, reason)| ExtractError::UnsafeEntry { name, reason })?;
        if entry.is_symlink() {
            return Err(ExtractError::UnsafeEntry {
                name: String::from_utf8_lossy(entry.name_raw()).into_owned(),
                reason: "is a symbolic link",
            });
        }
        declared = declared.saturating_add(entry.size());
        if declared > max_bytes {
            return Err(ExtractError::TooLarge { limit: max_bytes });
        }
        paths.push((path, entry.is_dir()));
    }
    let mut written: u64 = 0;
    for (i, (relative, is_dir)) in paths.into_iter().enumerate() {
        let io_error =
            |e: io::Error| ExtractError::Io(format!("entry '{}': {e}", relative.display()));
        let target = dest.join(&relative);
        if is_dir {
            fs::create_dir_all(&target).map_err(io_error)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(io_error)?;
        }
        let entry = zip.by_index(i)?;
        let mut out = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
            .map_err(|e| match e.kind() {
                io::ErrorKind::AlreadyExists => ExtractError::UnsafeEntry {
                    name: relative.display().to_string(),
                    reason: "is present twice in the archive",
                },
                _ => io_error(e),
            })?;
        let remaining = max_bytes - written;
        let copied =
            io::copy(&mut io::Read::take(entry, remaining + 1), &mut out).map_err(io_error)?;
        written += copied;
        if written > max_bytes {
            return Err(ExtractError::TooLarge { limit: max_bytes });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_that_escape_are_rejected() {
        assert!(checked_entry_path(b"modelDescription.xml").is_ok());
        assert!(checked_entry_path(b"binaries/linux64/x.so").is_ok());
        assert!(checked_entry_path(b"./resources/a").is_ok());
        for (name, reason) in [
            (&b"../evil"[..], "contains '..' (escapes the folder)"),
            (b"a/../../evil", "contains '..' (escapes the folder)"),
            (b"/abs", "is an absolute path"),
            (b"bin\\x.so", "contains a backslash"),
            (b"C:x", "starts with a drive letter"),
            (b"a\0b", "contains a NUL byte"),
        ] {
            assert_eq!(checked_entry_path(name).unwrap_err().1, reason);
        }
    }
}
