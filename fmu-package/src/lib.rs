//! `fmu-package`: the `.fmu` archives of `fopid pack`, kept out of the runtime that FMUs link.
//!
//! * [`pack_library_as`] with [`FmiVersion::V2`] writes `modelDescription.xml`,
//!   `binaries/linux64/<id>.so` and `documentation/index.html`, taken from a built FMU library
//!   through its non-FMI symbols (emitted by `fmi_export::export_fmi2!`; with
//!   [`FmiVersion::V3`] the FMI 3.0 archive with `binaries/x86_64-linux/<id>.so`, from
//!   `fmi_export::export_fmi3!`), with the binary's debug sections stripped;
//!   [`read_fmu`] reads such an archive back.
//! * [`workspace_fmus`] is the one list of the workspace's FMUs: `[workspace.metadata.fopid]`
//!   `fmus` in the workspace's Cargo.toml, read through `cargo metadata`.
//! * [`manifest_crate`] finds one FMU crate by its manifest, anywhere (`fopid pack
//!   --manifest-path`): its package, `cdylib` target and target directory; [`built_library`]
//!   picks its shared library out of `cargo build`'s JSON messages.

pub mod fmus;
pub mod manifest;

pub use fmus::{workspace_fmus, FmuCrate};
pub use manifest::{built_library, manifest_crate, ManifestCrate, ManifestError};

use std::ffi::c_char;
use std::io::Write;
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

/// Why an FMU could not be packed.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    #[error("cannot load FMU library {path}: {message}")]
    Load { path: PathBuf, message: String },
    #[error(
        "FMU library {path} lacks the symbol {symbol} (not built with fmi_export::export_fmu!?)"
    )]
    MissingSymbol { path: PathBuf, symbol: &'static str },
    #[error("archive entry name `{0}` is not allowed (absolute, `..`, backslash or empty)")]
    BadEntryName(String),
    #[error("model identifier `{0}` is not a valid file name")]
    BadIdentifier(String),
    #[error("I/O error on {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("zip error: {0}")]
    Zip(#[from] zip::result::ZipError),
    #[error("cannot strip debug information from {path}: {message}")]
    Strip { path: PathBuf, message: String },
}

/// The FMI version of an archive: which description and documentation symbols are read from
/// the library and which platform folder the binary goes into (each a table indexed by the
/// version). One library carries both
/// front ends (`export_fmi2!` and `export_fmi3!`), so both archives ship the same code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl FmiVersion {
    /// The symbols with the modelDescription.xml and documentation/index.html texts.
    fn symbols(self) -> (&'static str, &'static str) {
        [
            ("fopid_fmu_model_description", "fopid_fmu_documentation"),
            ("fopid_fmu3_model_description", "fopid_fmu3_documentation"),
        ][self as usize]
    }

    /// The binary's folder: FMI 2.0's `linux64`, FMI 3.0's platform tuple `x86_64-linux`.
    pub fn platform_folder(self) -> &'static str {
        ["linux64", "x86_64-linux"][self as usize]
    }

    /// The `fmiVersion` attribute of the archive's description.
    pub fn fmi_version(self) -> &'static str {
        ["2.0", "3.0"][self as usize]
    }

    /// Where `fopid pack` puts this version's archives, relative to its output folder: FMI 2.0
    /// at the top (the layout every earlier tool and script reads), FMI 3.0 in `fmi3/`.
    pub fn packed_subfolder(self) -> &'static str {
        ["", "fmi3"][self as usize]
    }
}

/// The contents of one `.fmu`.
#[derive(Debug, Clone)]
pub struct FmuContents {
    pub model_identifier: String,
    pub model_description: String,
    pub documentation_html: String,
    pub binary: Vec<u8>,
}

/// Rejects entry names a careless unzip would write outside its target directory.
pub fn check_entry_name(name: &str) -> Result<(), PackageError> {
    let bad = name.is_empty()
        || name.starts_with('/')
        || name.contains('\\')
        || name.split('/').any(|part| part == ".." || part.is_empty());
    if bad {
        Err(PackageError::BadEntryName(name.to_string()))
    } else {
        Ok(())
    }
}

/// Maps an I/O error on `path` to [`PackageError::Io`].
fn io_error(path: &Path) -> impl Fn(std::io::Error) -> PackageError + '_ {
    move |source| PackageError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn valid_identifier(id: &str) -> bool {
    !id.is_empty()
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !id.starts_with(|c: char| c.is_ascii_digit())
}

/// Reads identifier, modelDescription and documentation of the given FMI version.
pub fn read_library_as(
    library: &Path,
    binary: Vec<u8>,
    version: FmiVersion,
) -> Result<FmuContents, PackageError> {
    // SAFETY: loading runs the library's initialisers; our FMU libraries have none beyond Rust's.
    let lib = unsafe { libloading::Library::new(library) }.map_err(|e| PackageError::Load {
        path: library.to_path_buf(),
        message: e.to_string(),
    })?;
    let text = |symbol: &'static str| -> Result<String, PackageError> {
        let missing = || PackageError::MissingSymbol {
            path: library.to_path_buf(),
            symbol,
        };
        // SAFETY: the symbols are `unsafe extern "C" fn(*mut c_char, usize) -> usize` emitted
        // by export_fmi2! and export_fmi3!: they return the size the text needs (with its NUL) and copy it only
        // into a buffer that large.
        unsafe {
            let f: libloading::Symbol<unsafe extern "C" fn(*mut c_char, usize) -> usize> =
                lib.get(symbol.as_bytes()).map_err(|_| missing())?;
            let needed = f(std::ptr::null_mut(), 0);
            if needed == 0 {
                return Err(missing());
            }
            let mut buffer = vec![0u8; needed];
            if f(buffer.as_mut_ptr() as *mut c_char, buffer.len()) != needed {
                return Err(missing());
            }
            buffer.pop();
            Ok(String::from_utf8_lossy(&buffer).into_owned())
        }
    };
    let (description, documentation) = version.symbols();
    Ok(FmuContents {
        model_identifier: text("fopid_fmu_model_identifier")?,
        model_description: text(description)?,
        documentation_html: text(documentation)?,
        binary,
    })
}

/// The ELF shared object `binary` without its DWARF sections (`.debug_*`), for the archive:
/// they are only for debuggers and make up most of the file with the workspace's `debug = 1`
/// release profile. Code, the dynamic symbols (the FMI functions) and the symbol table stay.
pub fn strip_debug_info(binary: &[u8]) -> Result<Vec<u8>, String> {
    let mut builder = object::build::elf::Builder::read(binary).map_err(|e| e.to_string())?;
    for section in builder.sections.iter_mut() {
        section.delete = section.name.starts_with(b".debug");
    }
    builder.delete_orphans();
    let mut stripped = Vec::with_capacity(binary.len() / 4);
    builder.write(&mut stripped).map_err(|e| e.to_string())?;
    Ok(stripped)
}

/// The archive's bytes, the binary in the platform folder of `version`.
pub fn fmu_bytes_as(contents: &FmuContents, version: FmiVersion) -> Result<Vec<u8>, PackageError> {
    if !valid_identifier(&contents.model_identifier) {
        return Err(PackageError::BadIdentifier(
            contents.model_identifier.clone(),
        ));
    }
    let binary_name = format!(
        "binaries/{}/{}.so",
        version.platform_folder(),
        contents.model_identifier
    );
    let entries: [(&str, &[u8]); 3] = [
        (
            "modelDescription.xml",
            contents.model_description.as_bytes(),
        ),
        (&binary_name, &contents.binary),
        (
            "documentation/index.html",
            contents.documentation_html.as_bytes(),
        ),
    ];
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, data) in entries {
        check_entry_name(name)?;
        zip.start_file(name, options)?;
        zip.write_all(data).map_err(io_error(Path::new(name)))?;
    }
    Ok(zip.finish()?.into_inner())
}

/// Writes `<out_dir>/<modelIdentifier>.fmu` of the given FMI version from a built library (its
/// binary stripped of debug information, see [`strip_debug_info`]), atomically through
/// `atomic-write` (temporary file in the same directory, fsync, rename; removed on error).
/// Returns the path written.
pub fn pack_library_as(
    library: &Path,
    out_dir: &Path,
    version: FmiVersion,
) -> Result<PathBuf, PackageError> {
    let binary = std::fs::read(library).map_err(io_error(library))?;
    let binary = strip_debug_info(&binary).map_err(|message| PackageError::Strip {
        path: library.to_path_buf(),
        message,
    })?;
    let contents = read_library_as(library, binary, version)?;
    let bytes = fmu_bytes_as(&contents, version)?;
    std::fs::create_dir_all(out_dir).map_err(io_error(out_dir))?;
    let target = out_dir.join(format!("{}.fmu", contents.model_identifier));
    atomic_write::write(&target, &bytes).map_err(io_error(&target))?;
    Ok(target)
}

/// A `.fmu` read back: every entry name in archive order, and the three known entries.
#[derive(Debug, Clone)]
pub struct ReadFmu {
    pub entry_names: Vec<String>,
    pub contents: FmuContents,
}

/// Reads an `.fmu` written by [`pack_library_as`] (or any FMU with the same three entries),
/// rejecting unsafe entry names.
pub fn read_fmu(path: &Path) -> Result<ReadFmu, PackageError> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(io_error(path))?;
    let mut archive = zip::ZipArchive::new(file)?;
    let mut entries = Vec::new();
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i)?;
        let name = entry.name()?.to_string();
        check_entry_name(&name)?;
        let mut data = Vec::new();
        entry.read_to_end(&mut data).map_err(io_error(path))?;
        entries.push((name, data));
    }
    let missing = |what: &str| PackageError::BadEntryName(format!("(missing {what})"));
    // A name's last entry counts.
    let text = |wanted: &str| {
        let (_, data) = entries
            .iter()
            .rfind(|(name, _)| name == wanted)
            .ok_or_else(|| missing(wanted))?;
        Ok::<_, PackageError>(String::from_utf8_lossy(data).into_owned())
    };
    let (model_identifier, binary) = entries
        .iter()
        .rev()
        .find_map(|(name, data)| {
            let id = name
                .strip_prefix("binaries/linux64/")?
                .strip_suffix(".so")?;
            Some((id.to_string(), data.clone()))
        })
        .ok_or_else(|| missing("binaries/linux64/*.so"))?;
    Ok(ReadFmu {
        contents: FmuContents {
            model_identifier,
            model_description: text("modelDescription.xml")?,
            documentation_html: text("documentation/index.html")?,
            binary,
        },
        entry_names: entries.into_iter().map(|(name, _)| name).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_that_escape_are_rejected() {
        for bad in ["/etc/passwd", "../x", "a/../b", "a\\b", "", "a//b"] {
            assert!(check_entry_name(bad).is_err(), "{bad:?} accepted");
        }
        for good in ["modelDescription.xml", "binaries/linux64/X.so"] {
            assert!(check_entry_name(good).is_ok(), "{good:?} rejected");
        }
    }

    #[test]
    fn archive_holds_the_three_entries_and_rejects_bad_identifiers() {
        let contents = FmuContents {
            model_identifier: "Toy".into(),
            model_description: "<xml/>".into(),
            documentation_html: "<html/>".into(),
            binary: vec![1, 2, 3, 0, 255],
        };
        let bytes = fmu_bytes_as(&contents, FmiVersion::V2).unwrap();
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let mut names: Vec<String> = (0..archive.len())
            .map(|i| archive.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "binaries/linux64/Toy.so",
                "documentation/index.html",
                "modelDescription.xml"
            ]
        );
        let mut so = Vec::new();
        std::io::Read::read_to_end(
            &mut archive.by_name("binaries/linux64/Toy.so").unwrap(),
            &mut so,
        )
        .unwrap();
        assert_eq!(so, [1, 2, 3, 0, 255]);
        let bad = FmuContents {
            model_identifier: "../evil".into(),
            ..contents
        };
        assert!(matches!(
            fmu_bytes_as(&bad, FmiVersion::V2),
            Err(PackageError::BadIdentifier(_))
        ));
    }
}
