//! One FMU crate named by its manifest (`fopid pack --manifest-path PATH/Cargo.toml`), which may
//! live outside this workspace: its package, its `cdylib` target and its target directory, read
//! through `cargo metadata --no-deps`, and the library a `cargo build` of it reported.

use std::path::{Path, PathBuf};

/// The package of a manifest, with a `cdylib` library target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ManifestCrate {
    /// The package's name.
    pub package: String,
    /// Its package id as cargo reports it (`path+file:///...#0.1.0`), which names its build
    /// artifacts in cargo's JSON messages.
    pub id: String,
    /// The manifest as cargo reports it (absolute).
    pub manifest_path: PathBuf,
    /// The library target's name (`[lib] name`, the package name with `_` for `-` by default).
    pub lib_name: String,
    /// Where cargo puts what it builds for this package (`$CARGO_TARGET_DIR`, `build.target-dir`
    /// or the workspace's `target/`).
    pub target_directory: PathBuf,
}

impl ManifestCrate {
    /// Where `fopid pack --manifest-path` writes the archives without `--out`:
    /// `<target directory>/fmu` (FMI 3.0 in its subfolder `fmi3/`).
    pub fn default_out_dir(&self) -> PathBuf {
        self.target_directory.join("fmu")
    }
}

/// Why a manifest does not name one FMU crate.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("manifest {0} does not exist")]
    Missing(PathBuf),
    #[error("{0} is a folder: pass the Cargo.toml in it")]
    Folder(PathBuf),
    #[error("cannot run `cargo metadata --manifest-path {path}`: {message}")]
    Cargo { path: PathBuf, message: String },
    #[error("`cargo metadata` output for {path} is not usable: {message}")]
    Metadata { path: PathBuf, message: String },
    #[error(
        "{path} is a virtual manifest (a [workspace] without a [package]) with the members \
         {members}: pass the Cargo.toml of the one FMU crate to pack"
    )]
    Virtual { path: PathBuf, members: String },
    #[error("{path} selects several packages ({packages}): pass the Cargo.toml of one FMU crate")]
    Several { path: PathBuf, packages: String },
    #[error(
        "package `{package}` ({path}) has no cdylib library target, so there is no shared \
         library to pack: add `crate-type = [\"cdylib\"]` under [lib] in its Cargo.toml"
    )]
    NoCdylib { package: String, path: PathBuf },
}

/// The same file, whether or not both spellings resolve symbolic links or `..`.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Whether a target's `kind` array lists `cdylib`.
fn is_cdylib(kind: &serde_json::Value) -> bool {
    kind.as_array()
        .is_some_and(|kinds| kinds.iter().any(|k| k == "cdylib"))
}

/// The package whose manifest is `manifest`, from `metadata` (the JSON of `cargo metadata
/// --format-version 1 --no-deps --manifest-path <manifest>`).
pub fn manifest_crate_from_metadata(
    metadata: &serde_json::Value,
    manifest: &Path,
) -> Result<ManifestCrate, ManifestError> {
    let bad = |message: &str| ManifestError::Metadata {
        path: manifest.to_path_buf(),
        message: message.to_string(),
    };
    let packages = metadata["packages"]
        .as_array()
        .ok_or_else(|| bad("no array `packages`"))?;
    let string = |value: &serde_json::Value, key: &str| {
        value[key]
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| bad(&format!("a package or target lacks the string `{key}`")))
    };
    let mut own = Vec::new();
    for package in packages {
        if same_file(Path::new(&string(package, "manifest_path")?), manifest) {
            own.push(package);
        }
    }
    let names = |list: &[&serde_json::Value]| {
        list.iter()
            .map(|p| string(p, "name"))
            .collect::<Result<Vec<_>, _>>()
    };
    let package = match own.as_slice() {
        [one] => *one,
        [] => {
            // Not the manifest of any package: a workspace root without a [package].
            let mut members = names(&packages.iter().collect::<Vec<_>>())?;
            members.sort();
            return Err(ManifestError::Virtual {
                path: manifest.to_path_buf(),
                members: if members.is_empty() {
                    "(none)".to_string()
                } else {
                    members.join(", ")
                },
            });
        }
        several => {
            return Err(ManifestError::Several {
                path: manifest.to_path_buf(),
                packages: names(several)?.join(", "),
            })
        }
    };
    let name = string(package, "name")?;
    let targets = package["targets"]
        .as_array()
        .ok_or_else(|| bad("a package lacks the array `targets`"))?;
    let Some(library) = targets.iter().find(|t| is_cdylib(&t["kind"])) else {
        return Err(ManifestError::NoCdylib {
            package: name,
            path: manifest.to_path_buf(),
        });
    };
    Ok(ManifestCrate {
        id: string(package, "id")?,
        manifest_path: PathBuf::from(string(package, "manifest_path")?),
        lib_name: string(library, "name")?.replace('-', "_"),
        target_directory: PathBuf::from(string(metadata, "target_directory")?),
        package: name,
    })
}

/// The FMU crate of `manifest`, asking `cargo metadata`.
pub fn manifest_crate(manifest: &Path) -> Result<ManifestCrate, ManifestError> {
    if manifest.is_dir() {
        return Err(ManifestError::Folder(manifest.to_path_buf()));
    }
    if !manifest.is_file() {
        return Err(ManifestError::Missing(manifest.to_path_buf()));
    }
    let stdout = crate::fmus::cargo_metadata(|c| {
        c.arg("--manifest-path").arg(manifest);
    })
    .map_err(|message| ManifestError::Cargo {
        path: manifest.to_path_buf(),
        message,
    })?;
    let metadata: serde_json::Value =
        serde_json::from_slice(&stdout).map_err(|e| ManifestError::Metadata {
            path: manifest.to_path_buf(),
            message: e.to_string(),
        })?;
    manifest_crate_from_metadata(&metadata, manifest)
}

/// The shared library of `krate` among the JSON messages of `cargo build --message-format
/// json...` (one object per line): its `compiler-artifact` of the `cdylib` target, also when
/// the build found it fresh. Taken from cargo's report rather than composed from the target
/// directory, so that a `build.target` or another profile layout cannot make it a stale file.
pub fn built_library(messages: &str, krate: &ManifestCrate) -> Option<PathBuf> {
    let suffix = std::env::consts::DLL_SUFFIX;
    messages
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .filter(|m| {
            m["reason"] == "compiler-artifact"
                && m["package_id"] == krate.id.as_str()
                && is_cdylib(&m["target"]["kind"])
        })
        .flat_map(|m| m["filenames"].as_array().cloned().unwrap_or_default())
        .filter_map(|f| f.as_str().map(PathBuf::from))
        .rfind(|f| f.to_string_lossy().ends_with(suffix))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn package(name: &str, manifest: &str, kinds: &[&str]) -> serde_json::Value {
        json!({
            "name": name,
            "id": format!("path+file:///x/{name}#0.1.0"),
            "manifest_path": manifest,
            "targets": [{ "name": name.replace('-', "_"), "kind": kinds }],
        })
    }

    #[test]
    fn the_manifests_own_package_is_chosen_among_the_workspace_members() {
        let metadata = json!({
            "packages": [
                package("other", "/x/other/Cargo.toml", &["cdylib"]),
                package("my-fmu", "/x/my-fmu/Cargo.toml", &["cdylib", "rlib"]),
            ],
            "target_directory": "/x/target",
        });
        let krate =
            manifest_crate_from_metadata(&metadata, Path::new("/x/my-fmu/Cargo.toml")).unwrap();
        assert_eq!(krate.package, "my-fmu");
        assert_eq!(krate.lib_name, "my_fmu");
        assert_eq!(krate.id, "path+file:///x/my-fmu#0.1.0");
        assert_eq!(krate.default_out_dir(), Path::new("/x/target/fmu"));
    }

    #[test]
    fn a_virtual_manifest_or_a_crate_without_cdylib_is_refused_by_name() {
        let metadata = json!({
            "packages": [
                package("b", "/x/b/Cargo.toml", &["cdylib"]),
                package("a", "/x/a/Cargo.toml", &["lib"]),
            ],
            "target_directory": "/x/target",
        });
        let error = manifest_crate_from_metadata(&metadata, Path::new("/x/Cargo.toml"))
            .unwrap_err()
            .to_string();
        assert!(error.contains("virtual manifest"), "{error}");
        assert!(error.contains("a, b"), "{error}");
        let error = manifest_crate_from_metadata(&metadata, Path::new("/x/a/Cargo.toml"))
            .unwrap_err()
            .to_string();
        assert!(error.contains("`a`"), "{error}");
        assert!(error.contains("crate-type = [\"cdylib\"]"), "{error}");
        let twice = json!({
            "packages": [
                package("a", "/x/a/Cargo.toml", &["cdylib"]),
                package("a2", "/x/a/Cargo.toml", &["cdylib"]),
            ],
            "target_directory": "/x/target",
        });
        let error = manifest_crate_from_metadata(&twice, Path::new("/x/a/Cargo.toml"))
            .unwrap_err()
            .to_string();
        assert!(error.contains("several packages (a, a2)"), "{error}");
    }

    #[test]
    fn the_library_is_the_cdylib_artifact_of_the_package() {
        let krate = ManifestCrate {
            package: "my-fmu".into(),
            id: "path+file:///x/my-fmu#0.1.0".into(),
            manifest_path: "/x/my-fmu/Cargo.toml".into(),
            lib_name: "my_fmu".into(),
            target_directory: "/x/target".into(),
        };
        let messages = [
            json!({ "reason": "compiler-artifact", "package_id": "registry+x#serde@1.0.0",
                    "target": { "kind": ["lib"] }, "filenames": ["/x/target/release/deps/libserde.rlib"] }),
            json!({ "reason": "compiler-artifact", "package_id": "path+file:///x/my-fmu#0.1.0",
                    "target": { "kind": ["cdylib", "rlib"] },
                    "filenames": ["/x/target/release/libmy_fmu.so", "/x/target/release/libmy_fmu.rlib"] }),
            json!({ "reason": "build-finished", "success": true }),
        ]
        .iter()
        .map(|m| m.to_string())
        .collect::<Vec<_>>()
        .join("\n");
        assert_eq!(
            built_library(&messages, &krate),
            Some(PathBuf::from("/x/target/release/libmy_fmu.so"))
        );
        assert_eq!(built_library("not json\n", &krate), None);
    }
}
