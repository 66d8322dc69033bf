//! `fopid pack`: builds the two FMU crates in release and writes `FopidController.fmu` and
//! `PmsmPlant.fmu`. The archive contents (modelDescription.xml, documentation) are read from the
//! built libraries themselves (`fmi2_export::package`), so they always match the binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};
use clap::Args;

#[derive(Args)]
pub struct PackArgs {
    /// Output directory (default: target/fmu under the workspace root).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The FMU crates and their library file names.
const FMU_CRATES: [(&str, &str); 2] = [
    ("fmu-controller", "libfmu_controller.so"),
    ("fmu-plant", "libfmu_plant.so"),
];

fn workspace_root() -> PathBuf {
    let tools = Path::new(env!("CARGO_MANIFEST_DIR"));
    tools.parent().unwrap_or(tools).to_path_buf()
}

/// `$CARGO_TARGET_DIR` (relative to the workspace root if relative) or `<root>/target`.
fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    }
}

pub fn run(args: PackArgs) -> anyhow::Result<()> {
    let root = workspace_root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(&cargo);
    build.current_dir(&root).args(["build", "--release"]);
    for (krate, _) in FMU_CRATES {
        build.args(["-p", krate]);
    }
    let status = build
        .status()
        .with_context(|| format!("cannot run {}", Path::new(&cargo).display()))?;
    if !status.success() {
        bail!("`cargo build --release` of the FMU crates failed ({status})");
    }
    let out = args.out.unwrap_or_else(|| root.join("target").join("fmu"));
    let release = target_dir(&root).join("release");
    for (krate, library) in FMU_CRATES {
        let library = release.join(library);
        let written = fmi2_export::package::pack_library(&library, &out)
            .with_context(|| format!("packing {krate}"))?;
        println!("wrote {}", written.display());
    }
    println!("wrote {}", crate::ssp_package::write_ssp(&out)?.display());
    Ok(())
}
