//! Shared by the end-to-end tests of `cosim` and `tools`: makes sure `target/fmu/*.fmu` exist
//! and are newer than their sources, running `cargo build -p tools` and `fopid pack` at most
//! once per test process and under a file lock across processes.
//!
//! While the FMUs cannot be built (their crates still being written), the callers skip with a
//! message; with `FOPID_REQUIRE_ALL=1` they fail instead.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::SystemTime;

/// The workspace root (both `cosim` and `tools` sit one level below it).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crate inside the workspace")
        .to_path_buf()
}

/// The shipped system structure.
pub fn pmsm_ssd() -> PathBuf {
    workspace_root().join("systems/pmsm_speed_loop.ssd")
}

/// The workspace's FMUs (`[workspace.metadata.fopid]` in the workspace's Cargo.toml).
pub fn fmu_crates() -> Vec<fmu_package::FmuCrate> {
    fmu_package::workspace_fmus(&workspace_root()).expect("the workspace's FMU list")
}

/// Shared sources every FMU is built from (besides its own crate): a change in any of them
/// triggers a re-pack.
const SHARED_SOURCE_DIRS: [&str; 7] = [
    "fmi-export",
    "fmi-export-derive",
    "fmi2-export",
    "fmi-abi",
    "fmi3-export",
    "model-description/src",
    "fopid/src",
];

fn newest_mtime(dir: &Path, newest: &mut SystemTime) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            newest_mtime(&path, newest);
        } else if let Ok(modified) = entry.metadata().and_then(|m| m.modified()) {
            if modified > *newest {
                *newest = modified;
            }
        }
    }
}

fn up_to_date(root: &Path) -> bool {
    let mut newest_source = SystemTime::UNIX_EPOCH;
    for dir in SHARED_SOURCE_DIRS {
        newest_mtime(&root.join(dir), &mut newest_source);
    }
    let fmus = fmu_crates();
    for fmu in &fmus {
        newest_mtime(&fmu.dir, &mut newest_source);
    }
    newest_mtime(&root.join("tools/src/cmd/pack.rs"), &mut newest_source);
    newest_mtime(&root.join("fmu-package/src"), &mut newest_source);
    // `fopid pack` writes both versions: the FMI 3.0 archive must be as fresh as the FMI 2.0 one.
    fmus.iter().all(|fmu| {
        ["target/fmu", "target/fmu/fmi3"].iter().all(|dir| {
            std::fs::metadata(root.join(dir).join(fmu.fmu_file_name()))
                .and_then(|m| m.modified())
                .is_ok_and(|built| built >= newest_source)
        })
    })
}

fn pack() -> Result<(), String> {
    let root = workspace_root();
    let fmu_dir = root.join("target/fmu");
    std::fs::create_dir_all(&fmu_dir).map_err(|e| e.to_string())?;
    let lock = std::fs::File::create(fmu_dir.join(".pack.lock")).map_err(|e| e.to_string())?;
    lock.lock().map_err(|e| e.to_string())?;
    if up_to_date(&root) {
        return Ok(());
    }
    // `cargo build -p tools` (what `cargo run -p tools` builds: the FMU libraries too, with the
    // workspace's features), then the built `fopid pack`.
    let release = !cfg!(debug_assertions);
    let mut build = Command::new(env!("CARGO"));
    build
        .current_dir(&root)
        .args(["build", "--quiet", "-p", "tools"]);
    if release {
        build.arg("--release");
    }
    run_to_success(&mut build, "cargo build -p tools")?;
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    };
    let fopid = target
        .join(if release { "release" } else { "debug" })
        .join("fopid");
    run_to_success(
        Command::new(fopid).current_dir(&root).arg("pack"),
        "fopid pack",
    )?;
    if !up_to_date(&root) {
        return Err("`fopid pack` ran but target/fmu/*.fmu are still missing or stale".into());
    }
    Ok(())
}

fn run_to_success(command: &mut Command, what: &str) -> Result<(), String> {
    let output = command.output().map_err(|e| format!("{what}: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "`{what}` failed: {}",
            String::from_utf8_lossy(&output.stderr).trim()
        ));
    }
    Ok(())
}

/// `true` when the FMUs are ready; `false` (after printing why) when the test should skip.
/// Panics instead of skipping when `FOPID_REQUIRE_ALL=1`.
pub fn fmus_ready() -> bool {
    static PACKED: OnceLock<Result<(), String>> = OnceLock::new();
    match PACKED.get_or_init(pack) {
        Ok(()) => true,
        Err(why) => {
            if std::env::var("FOPID_REQUIRE_ALL").as_deref() == Ok("1") {
                panic!("FMUs unavailable: {why}");
            }
            eprintln!("skipping: FMUs unavailable ({why})");
            false
        }
    }
}

/// The paper's controllers (its eqs. 30–34): name, Kp, Ki, Kd, λ, μ.
pub const CONTROLLERS: [(&str, [f64; 5]); 5] = [
    ("C1", [8.032, 13.207, 0.0076, 0.983, 0.983]),
    ("C3", [8.896, 29.815, 0.0685, 1.299, 0.403]),
    ("C4", [10.451, 21.017, 0.0094, 0.991, 0.991]),
    ("C5", [7.532, 49.843, 0.0604, 1.27, 0.556]),
    ("C6", [8.362, 13.628, 0.008, 0.986, 0.986]),
];

/// `--set` assignments for a controller's gains.
pub fn gain_sets(gains: [f64; 5]) -> Vec<(String, String)> {
    ["Kp", "Ki", "Kd", "lambda", "mu"]
        .iter()
        .zip(gains)
        .map(|(name, v)| (format!("controller.{name}"), format!("{v:?}")))
        .collect()
}

/// The same gains as typed assignments for the library.
pub fn gain_assignments(gains: [f64; 5]) -> Vec<cosim::Assignment> {
    ["Kp", "Ki", "Kd", "lambda", "mu"]
        .iter()
        .zip(gains)
        .map(|(name, v)| cosim::Assignment::real("controller", name, v))
        .collect()
}

/// Options of a speed-loop run at h = 1e-4 s: the five gains, the controller's `reference`, then
/// `extra` assignments; `record` as `(component, variable)` pairs.
pub fn speed_loop_options(
    algorithm: cosim::Algorithm,
    gains: [f64; 5],
    reference: f64,
    extra: Vec<cosim::Assignment>,
    stop: f64,
    record: &[(&str, &str)],
) -> cosim::SimulationOptions {
    let mut parameters = gain_assignments(gains);
    parameters.push(cosim::Assignment::real(
        "controller",
        "reference",
        reference,
    ));
    parameters.extend(extra);
    cosim::SimulationOptions {
        stop: Some(stop),
        step: Some(1e-4),
        algorithm,
        parameters,
        record: Some(
            record
                .iter()
                .map(|&(component, variable)| cosim::VariableName::new(component, variable))
                .collect(),
        ),
        ..Default::default()
    }
}
