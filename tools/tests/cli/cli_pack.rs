//! `fopid pack` end to end: it builds the FMU crates and writes two archives whose contents are
//! checked here with the independent modelDescription reader/validator. And `--manifest-path`'s
//! refusals, each before anything is written (a crate that packs is built and run in FMPy by
//! tests/python/test_pack_manifest.py).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use fmu_package::read_fmu;

use crate::support::scratch;

#[test]
fn pack_writes_both_fmus_with_valid_contents() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_pack_fmu");
    let _ = std::fs::remove_dir_all(&out);
    let output = Command::new(env!("CARGO_BIN_EXE_fopid"))
        .args(["pack", "--out"])
        .arg(&out)
        .output()
        .expect("fopid runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "fopid pack failed: {}\n{stderr}",
        output.status
    );
    // Pack builds in release what `cargo run --release -p tools` builds; a release test build has
    // compiled all of it with the same features (the FMU libraries and this very binary), so
    // pack's `cargo build` finds everything fresh. A debug test build has no release artefacts.
    if !cfg!(debug_assertions) {
        assert!(
            !stderr.contains("Compiling "),
            "pack's cargo build compiled crates the release test build had compiled:\n{stderr}"
        );
    }
    for id in ["FopidController", "PmsmPlant"] {
        let path = out.join(format!("{id}.fmu"));
        let fmu = read_fmu(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut names = fmu.entry_names.clone();
        names.sort();
        assert_eq!(
            names,
            [
                format!("binaries/linux64/{id}.so"),
                "documentation/index.html".to_string(),
                "modelDescription.xml".to_string()
            ]
        );
        assert_eq!(fmu.contents.model_identifier, id);
        assert_eq!(&fmu.contents.binary[..4], b"\x7fELF", "a shared object");
        let md = model_description::ModelDescription::from_xml(&fmu.contents.model_description)
            .expect("modelDescription.xml parses");
        assert_eq!(md.validate(), Ok(()));
        assert_eq!(md.co_simulation_model_identifier(), Some(id));
        for v in &md.model_variables {
            assert!(
                fmu.contents
                    .documentation_html
                    .contains(&format!("<td>{}</td>", v.name)),
                "documentation lists {}",
                v.name
            );
        }
        // The binary exports all 34 FMI functions (FMPy resolves every one at load time).
        for name in fmi_abi::fmi2::COMMON_FUNCTIONS
            .iter()
            .chain(fmi_abi::fmi2::COSIMULATION_FUNCTIONS.iter())
        {
            let needle = format!("{name}\0");
            assert!(
                fmu.contents
                    .binary
                    .windows(needle.len())
                    .any(|w| w == needle.as_bytes()),
                "{id}.so lacks {name}"
            );
        }
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

fn workspace_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// `fopid pack --manifest-path MANIFEST --out OUT`, building into `target` without the network.
fn pack_manifest(manifest: &Path, out: &Path, target: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .args(["pack", "--manifest-path"])
        .arg(manifest)
        .arg("--out")
        .arg(out)
        .env("CARGO_TARGET_DIR", target)
        .env("CARGO_NET_OFFLINE", "true")
        .output()
        .expect("fopid runs")
}

/// Fails unless the run failed with every one of `needles` in its error, and `out` is absent.
fn assert_refused(output: &Output, out: &Path, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "accepted:\n{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "no {needle:?} in:\n{stderr}");
    }
    assert!(!out.exists(), "{} was written", out.display());
}

/// A crate of its own (`[workspace]`) with no dependencies, so that it builds in a second.
fn write_crate(dir: &Path, lib_section: &str, lib_rs: &str) -> PathBuf {
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let manifest = dir.join("Cargo.toml");
    std::fs::write(
        &manifest,
        format!(
            "[package]\nname = \"not-an-fmu\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n\
             {lib_section}\n[workspace]\n"
        ),
    )
    .unwrap();
    std::fs::write(dir.join("src/lib.rs"), lib_rs).unwrap();
    manifest
}

#[test]
fn manifest_path_refuses_what_names_no_single_fmu_crate() {
    let dir = scratch("pack-manifest-refusals");
    let out = dir.join("out");
    let target = dir.join("target");
    let root = workspace_root();
    // The workspace's own root: a [workspace] without a [package].
    let output = pack_manifest(&root.join("Cargo.toml"), &out, &target);
    assert_refused(
        &output,
        &out,
        &["virtual manifest", "fmu-plant", "fmi-export"],
    );
    // A library crate of the workspace that is no cdylib.
    let output = pack_manifest(&root.join("fopid").join("Cargo.toml"), &out, &target);
    assert_refused(&output, &out, &["`fopid`", "crate-type = [\"cdylib\"]"]);
    // A folder, and a manifest that does not exist.
    let output = pack_manifest(&root.join("fmu-plant"), &out, &target);
    assert_refused(&output, &out, &["is a folder", "fmu-plant"]);
    let missing = dir.join("nowhere").join("Cargo.toml");
    let output = pack_manifest(&missing, &out, &target);
    assert_refused(
        &output,
        &out,
        &["does not exist", &missing.display().to_string()],
    );
    // Not a manifest cargo can read.
    let broken = dir.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("Cargo.toml"), "[package\n").unwrap();
    let output = pack_manifest(&broken.join("Cargo.toml"), &out, &target);
    assert_refused(&output, &out, &["cargo metadata", "broken"]);
    assert!(!target.exists(), "a refused manifest was built");
}

#[test]
fn manifest_path_leaves_nothing_when_the_build_or_the_library_fails() {
    let dir = scratch("pack-manifest-failures");
    let out = dir.join("out");
    let target = dir.join("target");
    let cdylib = "[lib]\ncrate-type = [\"cdylib\"]\n";
    // A crate that does not compile: cargo's error, then ours naming the manifest.
    let manifest = write_crate(&dir.join("broken"), cdylib, "pub fn f( {}\n");
    let output = pack_manifest(&manifest, &out, &target);
    assert_refused(
        &output,
        &out,
        &["cargo build --release --lib --manifest-path", "failed"],
    );
    // A cdylib built without fmi_export::export_fmu!: no description to pack.
    let manifest = write_crate(&dir.join("plain"), cdylib, "pub fn f() {}\n");
    let output = pack_manifest(&manifest, &out, &target);
    assert_refused(
        &output,
        &out,
        &["not-an-fmu", "fopid_fmu_model_identifier", "export_fmu!"],
    );
}
