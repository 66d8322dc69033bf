//! `atomic-write`: replace a file's contents so that a reader (or a crash) sees either the old
//! file or the complete new one, never a half-written one.
//!
//! The bytes go to a temporary file in the target's own directory (so the final rename stays on
//! one file system and is atomic), are flushed to disk with `fsync`, and the temporary file is
//! renamed over the target; the directory is then synced so that the rename itself is durable.
//! On any error, and on a panic inside the writer callback, the temporary file is removed. The
//! workspace's CSV, model and `.fmu` outputs all go through here.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to `path` atomically (see the crate docs).
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, |out| out.write_all(bytes))
}

/// Writes to `path` atomically what `fill` writes into the (buffered) temporary file.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let dir = parent_dir(path);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        )
    })?;
    let temporary = Temporary::create(dir, &name.to_string_lossy())?;
    let mut out = BufWriter::new(temporary.file()?);
    fill(&mut out)?;
    let file = out.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()?;
    drop(file);
    std::fs::rename(&temporary.path, path)?;
    temporary.disarm();
    // Make the rename durable; some file systems cannot sync a directory, which loses nothing
    // written so far.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Checks, before any long computation, that `path` could be written: its directory exists
/// and a file can be created in it (a temporary one, removed again).
pub fn check_writable(path: &Path) -> io::Result<()> {
    let dir = parent_dir(path);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        )
    })?;
    if path.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            format!("{} is a directory", path.display()),
        ));
    }
    let temporary = Temporary::create(dir, &name.to_string_lossy())?;
    drop(temporary);
    Ok(())
}

fn parent_dir(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary file that removes itself when dropped, unless disarmed.
struct Temporary {
    path: PathBuf,
    file: Option<File>,
    armed: bool,
}

impl Temporary {
    fn create(dir: &Path, name: &str) -> io::Result<Self> {
        // Unique per process and call; create_new never reuses (or follows) an existing entry.
        loop {
            let path = dir.join(format!(
                ".{name}.tmp-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            match File::options().write(true).create_new(true).open(&path) {
                Ok(file) => {
                    return Ok(Temporary {
                        path,
                        file: Some(file),
                        armed: true,
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    fn file(&self) -> io::Result<File> {
        self.file
            .as_ref()
            .expect("temporary file is open until written")
            .try_clone()
    }

    fn disarm(mut self) {
        self.armed = false;
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        self.file.take();
        if self.armed {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn replaces_the_file_and_leaves_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        std::fs::write(&path, "old").unwrap();
        write(&path, b"new contents").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        assert_eq!(entries(dir.path()), vec!["out.csv"]);
    }

    #[test]
    fn a_failing_writer_keeps_the_old_file_and_removes_the_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        std::fs::write(&path, "old").unwrap();
        let err = write_with(&path, |out| {
            out.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("disk full"));
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(dir.path()), vec!["out.csv"]);
    }

    #[test]
    fn a_panicking_writer_removes_the_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        let result = std::panic::catch_unwind(|| {
            let _ = write_with(&path, |_| panic!("writer bug"));
        });
        assert!(result.is_err());
        assert!(entries(dir.path()).is_empty());
    }

    #[test]
    fn a_failing_rename_removes_the_temporary() {
        let dir = tempfile::tempdir().unwrap();
        // The target is a non-empty directory: the rename fails.
        let path = dir.path().join("taken");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("x"), "x").unwrap();
        assert!(write(&path, b"data").is_err());
        assert_eq!(entries(dir.path()), vec!["taken"]);
    }

    #[test]
    fn unwritable_places_are_found_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        assert!(check_writable(&dir.path().join("ok.csv")).is_ok());
        assert!(entries(dir.path()).is_empty());
        let missing = dir.path().join("no/such/dir/x.csv");
        assert_eq!(
            check_writable(&missing).unwrap_err().kind(),
            io::ErrorKind::NotFound
        );
        assert!(check_writable(dir.path()).is_err());
        assert!(write(&missing, b"x").is_err());
    }
}
