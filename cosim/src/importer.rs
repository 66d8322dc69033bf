//! Loading a `.fmu`: one safe extraction for every FMI version, then one importer for both
//! versions.
//!
//! [`load_fmu`] extracts the archive ([`ExtractedFmu`]: the private folder, kept alive by whoever
//! holds it, and the raw bytes of the description), reads the root's `fmiVersion` and hands the
//! folder to [`FmuSlave`] for that version: one load path, one slave and one `Drop` written once
//! over the version trait [`FmiApi`], which [`crate::fmi2::Fmi2`] and [`crate::fmi3::Fmi3`]
//! implement from `fmi_abi`. The result is a [`Slave`] whose [`Slave::model`] is the
//! version-neutral [`crate::model::ModelInfo`]; the master, the SSP reader and the CLI need
//! nothing else.

use std::path::{Path, PathBuf};

use crate::archive::extract_safely;
use crate::error::error;
use crate::fmi2::Fmi2;
use crate::fmi3::Fmi3;
use crate::temp::TempFolder;
use crate::{Error, LogLevel, Result, Slave};

pub(crate) mod api;
mod fmu;

pub use api::{DescriptionView, FmiApi, Op, StepFlags};
pub use fmu::FmuSlave;

/// Default bound on the bytes an archive may extract to (all entries together): far above any
/// real FMU or SSP of this project (a few MB), far below what fills a disk.
pub const DEFAULT_MAX_EXTRACTED_BYTES: u64 = 512 * 1024 * 1024;

/// Environment variable that overrides [`DEFAULT_MAX_EXTRACTED_BYTES`] (a byte count) when a
/// caller leaves [`LoadOptions::max_extracted_bytes`] at its default.
pub const MAX_EXTRACTED_BYTES_ENV: &str = "COSIM_MAX_EXTRACTED_BYTES";

/// Largest `modelDescription.xml` read (the project's are ~10 kB; large real ones ~10 MB).
pub const MAX_DESCRIPTION_BYTES: u64 = 64 * 1024 * 1024;

/// How FMUs and systems are loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// Which of the FMUs' log messages reach stderr.
    pub log_level: LogLevel,
    /// Bound on the total size an archive may extract to.
    pub max_extracted_bytes: u64,
}

impl Default for LoadOptions {
    /// Log level warning; the extraction bound from [`MAX_EXTRACTED_BYTES_ENV`] if set to a
    /// number, else [`DEFAULT_MAX_EXTRACTED_BYTES`].
    fn default() -> Self {
        let max_extracted_bytes = std::env::var(MAX_EXTRACTED_BYTES_ENV)
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(DEFAULT_MAX_EXTRACTED_BYTES);
        LoadOptions {
            log_level: LogLevel::default(),
            max_extracted_bytes,
        }
    }
}

impl LoadOptions {
    /// The default options with this log level.
    pub fn with_log_level(level: LogLevel) -> Self {
        LoadOptions {
            log_level: level,
            ..Default::default()
        }
    }
}

/// A `.fmu` extracted into a private temporary folder (removed when this value, or the slave
/// that took it over, is dropped).
pub struct ExtractedFmu {
    /// The `.fmu` file, for messages.
    pub path: PathBuf,
    /// The extraction folder.
    pub folder: TempFolder,
    /// The raw bytes of `modelDescription.xml`.
    pub description: Vec<u8>,
}

impl ExtractedFmu {
    /// Extracts the archive at `path` with the entry checks and the size bound.
    pub fn extract(path: &Path, options: &LoadOptions) -> Result<ExtractedFmu> {
        let fail = |message: String| Error::fmu(path, message);
        if !path.is_file() {
            return Err(fail("no such FMU file".to_string()));
        }
        let folder = TempFolder::new("cosim-fmu-")
            .map_err(|e| fail(format!("cannot create a temporary folder: {e}")))?;
        extract_safely(path, folder.path(), options.max_extracted_bytes)
            .map_err(|e| fail(e.to_string()))?;
        let xml = folder.path().join("modelDescription.xml");
        if !xml.is_file() {
            return Err(fail("the archive has no modelDescription.xml".to_string()));
        }
        let description = crate::fsutil::read_bounded(&xml, MAX_DESCRIPTION_BYTES)
            .map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
        Ok(ExtractedFmu {
            path: path.to_path_buf(),
            folder,
            description,
        })
    }
}

/// Loads the FMU at `path` and instantiates it as `instance_name` for co-simulation, with the
/// importer of its FMI version.
pub fn load_fmu(path: &Path, instance_name: &str, options: &LoadOptions) -> Result<Box<dyn Slave>> {
    let extracted = ExtractedFmu::extract(path, options)?;
    // The `fmiVersion` attribute of the description's root element.
    let version = model_description::xml::root_attribute(&extracted.description, "fmiVersion")
        .map_err(|e| error!(fmu(path), "modelDescription.xml: {e}"))?;
    let missing = "modelDescription.xml: the root element has no fmiVersion";
    let version = version.ok_or_else(|| Error::fmu(path, missing))?;
    fn boxed<V: FmiApi>(fmu: ExtractedFmu, name: &str, level: LogLevel) -> Result<Box<dyn Slave>> {
        Ok(Box::new(FmuSlave::<V>::from_extracted(fmu, name, level)?))
    }
    let level = options.log_level;
    match version.as_str() {
        v if v == "2.0" || v.starts_with("2.0.") => boxed::<Fmi2>(extracted, instance_name, level),
        v if v.starts_with("3.") => boxed::<Fmi3>(extracted, instance_name, level),
        other => Err(error!(fmu(path), "modelDescription.xml: fmiVersion \"{other}\" is not supported (this master imports FMI 2.0 and 3.0)")),
    }
}
