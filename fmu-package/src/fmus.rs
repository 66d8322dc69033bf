//! The workspace's list of FMUs, written once in the workspace's Cargo.toml:
//!
//! ```toml
//! [workspace.metadata.fopid]
//! fmus = [{ crate = "fmu-controller", model = "FopidController" }, ...]
//! ```
//!
//! `fopid pack`, the tests (cosim's test support, tests/python/conftest.py) and the report read
//! it; adding an FMU means adding its crate to `members` and one line here.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU of the workspace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuCrate {
    /// The cargo package (a `cdylib`).
    pub package: String,
    /// Its `modelIdentifier`: the archive is `<model>.fmu`.
    pub model: String,
    /// The package's folder (where its Cargo.toml is).
    pub dir: PathBuf,
}

impl FmuCrate {
    /// The library cargo builds for the package on this platform (`libfmu_plant.so`).
    pub fn library_file_name(&self) -> String {
        format!(
            "{}{}{}",
            std::env::consts::DLL_PREFIX,
            self.package.replace('-', "_"),
            std::env::consts::DLL_SUFFIX
        )
    }

    /// The archive's file name.
    pub fn fmu_file_name(&self) -> String {
        format!("{}.fmu", self.model)
    }
}

/// Why the list could not be read.
#[derive(Debug, thiserror::Error)]
pub enum FmuListError {
    #[error("cannot run `cargo metadata` in {dir}: {message}")]
    Cargo { dir: PathBuf, message: String },
    #[error("`cargo metadata` output is not usable: {0}")]
    Metadata(String),
}

/// The FMUs listed in `metadata` (the JSON of `cargo metadata --format-version 1`).
pub fn fmus_from_metadata(metadata: &serde_json::Value) -> Result<Vec<FmuCrate>, FmuListError> {
    let bad = |what: &str| FmuListError::Metadata(what.to_string());
    let list = metadata["metadata"]["fopid"]["fmus"]
        .as_array()
        .ok_or_else(|| bad("no array [workspace.metadata.fopid] fmus"))?;
    // (name, folder) of every workspace member.
    let packages: Vec<(&str, PathBuf)> = metadata["packages"]
        .as_array()
        .map(|p| {
            p.iter()
                .filter_map(|p| {
                    let manifest = Path::new(p["manifest_path"].as_str()?);
                    Some((p["name"].as_str()?, manifest.parent()?.to_path_buf()))
                })
                .collect()
        })
        .unwrap_or_default();
    let mut fmus = Vec::new();
    for entry in list {
        let field = |key: &str| {
            entry[key].as_str().map(str::to_string).ok_or_else(|| {
                bad(&format!(
                    "an entry of fmus lacks the string `{key}`: {entry}"
                ))
            })
        };
        let package = field("crate")?;
        let Some((_, dir)) = packages.iter().find(|(name, _)| *name == package) else {
            return Err(bad(&format!(
                "fmus names `{package}`, which is not a workspace member"
            )));
        };
        fmus.push(FmuCrate {
            package,
            model: field("model")?,
            dir: dir.clone(),
        });
    }
    Ok(fmus)
}

/// The FMUs of the workspace containing `dir`, asking `cargo` (`$CARGO`, else `cargo`).
pub fn workspace_fmus(dir: &Path) -> Result<Vec<FmuCrate>, FmuListError> {
    let stdout = cargo_metadata(|c| {
        c.current_dir(dir);
    })
    .map_err(|message| FmuListError::Cargo {
        dir: dir.to_path_buf(),
        message,
    })?;
    let metadata: serde_json::Value =
        serde_json::from_slice(&stdout).map_err(|e| FmuListError::Metadata(e.to_string()))?;
    fmus_from_metadata(&metadata)
}

/// The output of `cargo metadata --format-version 1 --no-deps --offline` (`$CARGO`, else
/// `cargo`; `where_` says where: a folder or a `--manifest-path`), or what went wrong.
/// `--offline`: listing the packages without their dependencies needs no network.
pub(crate) fn cargo_metadata(where_: impl FnOnce(&mut Command)) -> Result<Vec<u8>, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command.args([
        "metadata",
        "--format-version",
        "1",
        "--no-deps",
        "--offline",
    ]);
    where_(&mut command);
    let output = command.output().map_err(|e| e.to_string())?;
    if output.status.success() {
        Ok(output.stdout)
    } else {
        Err(String::from_utf8_lossy(&output.stderr).trim().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_must_name_members() {
        let metadata = serde_json::json!({
            "packages": [{ "name": "fmu-a", "manifest_path": "/w/fmu-a/Cargo.toml" }],
            "metadata": { "fopid": { "fmus": [{ "crate": "fmu-a", "model": "A" }] } }
        });
        let fmus = fmus_from_metadata(&metadata).unwrap();
        assert_eq!(fmus[0].library_file_name(), "libfmu_a.so");
        assert_eq!(fmus[0].fmu_file_name(), "A.fmu");
        assert_eq!(fmus[0].dir, Path::new("/w/fmu-a"));
        let stray = serde_json::json!({
            "packages": [],
            "metadata": { "fopid": { "fmus": [{ "crate": "fmu-a", "model": "A" }] } }
        });
        assert!(fmus_from_metadata(&stray).is_err());
        assert!(fmus_from_metadata(&serde_json::json!({})).is_err());
    }
}
