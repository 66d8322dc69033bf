//! `fopid pack`, in one of two modes.
//!
//! * Without `--manifest-path`: builds the workspace's FMU crates (the list in
//!   `[workspace.metadata.fopid]`) in release and writes one `<model>.fmu` per crate, then the
//!   speed loop's `.ssp`.
//! * With `--manifest-path PATH/Cargo.toml`: builds that one crate, which may live anywhere and
//!   depends on `fmi-export`, and writes its archives; no `.ssp`.
//!
//! The archive contents (modelDescription.xml, documentation) are read from the built libraries
//! themselves (`fmu_package`), so they always match the binary. Each library carries both FMI
//! front ends, so `--fmi all` (the default) writes the FMI 2.0 archive to `<out>/<model>.fmu`
//! and the FMI 3.0 one to `<out>/fmi3/<model>.fmu` from the same binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::{bail, Context};
use clap::Args;

use super::FmiChoice;

#[derive(Args)]
pub struct PackArgs {
    /// Output directory; FMI 3.0 archives go into its subfolder fmi3/ [default: target/fmu
    /// under the workspace root; with --manifest-path, fmu/ in that crate's target directory
    /// as `cargo metadata` reports it, e.g. PATH/target/fmu]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// FMI version(s) to pack: 2 (<out>/<model>.fmu), 3 (<out>/fmi3/<model>.fmu) or all. The
    /// same binary serves both.
    #[arg(long, value_enum, default_value = "all")]
    pub fmi: FmiChoice,
    /// Build and pack this one FMU crate instead of the workspace's FMUs: its Cargo.toml, in
    /// this workspace or anywhere else. The crate depends on fmi-export, calls
    /// `fmi_export::export_fmu!(Model)` and has `crate-type = ["cdylib"]` under [lib]; it is
    /// built with `cargo build --release --lib --manifest-path PATH` (CARGO_TARGET_DIR and
    /// CARGO_NET_OFFLINE apply as to any cargo build). No .ssp is written.
    #[arg(long, value_name = "PATH/Cargo.toml")]
    pub manifest_path: Option<PathBuf>,
}

/// The `--help` text above the options.
pub const LONG_ABOUT: &str = "Build FMU crates in release and pack them into .fmu archives \
(FMI 2.0 and/or 3.0, from the same binary; each archive written atomically).

Without --manifest-path: the workspace's FMUs (the list [workspace.metadata.fopid] fmus in its \
Cargo.toml: FopidController, PmsmPlant, PmsmDrive) go to target/fmu/<model>.fmu (FMI 2.0) and \
target/fmu/fmi3/<model>.fmu (FMI 3.0), and the speed loop to target/fmu/pmsm_speed_loop.ssp.

With --manifest-path PATH/Cargo.toml: that one crate, which may live outside this workspace (it \
depends on fmi-export, e.g. by path), goes to <out>/<modelIdentifier>.fmu (FMI 2.0) and \
<out>/fmi3/<modelIdentifier>.fmu (FMI 3.0), <out> being fmu/ in that crate's target directory \
unless --out says otherwise; no .ssp is written.";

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

/// Where `fopid pack` (without `--out`) writes the workspace's FMUs.
pub fn packed_fmus() -> anyhow::Result<Vec<PathBuf>> {
    let root = workspace_root();
    let fmus = fmu_package::workspace_fmus(&root).context("reading the list of FMUs")?;
    Ok(fmus
        .iter()
        .map(|fmu| root.join("target").join("fmu").join(fmu.fmu_file_name()))
        .collect())
}

pub fn run(args: PackArgs) -> anyhow::Result<()> {
    if let Some(manifest) = &args.manifest_path {
        return pack_manifest(manifest, args.out.as_deref(), args.fmi);
    }
    let root = workspace_root();
    let fmus = fmu_package::workspace_fmus(&root).context("reading the list of FMUs")?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    // What `cargo run --release -p tools` builds: tools depends on every FMU crate, so that build
    // already compiled their libraries with the features the workspace's builds and tests resolve
    // (cargo unifies features over the packages one command selects; another selection would
    // compile shared dependencies again). Naming the FMU crates too changes no feature and only
    // makes cargo copy their libraries into target/release.
    let mut build = Command::new(&cargo);
    build
        .current_dir(&root)
        .args(["build", "--release", "-p", "tools"]);
    for fmu in &fmus {
        build.args(["-p", &fmu.package]);
    }
    let status = build
        .status()
        .with_context(|| format!("cannot run {}", Path::new(&cargo).display()))?;
    if !status.success() {
        bail!("`cargo build --release` of the FMU crates failed ({status})");
    }
    let out = args.out.unwrap_or_else(|| root.join("target").join("fmu"));
    let release = target_dir(&root).join("release");
    for (fmu, &version) in fmus
        .iter()
        .flat_map(|fmu| args.fmi.versions().iter().map(move |v| (fmu, v)))
    {
        let library = release.join(fmu.library_file_name());
        let dir = out.join(version.packed_subfolder());
        let written = fmu_package::pack_library_as(&library, &dir, version)
            .with_context(|| format!("packing {} ({version:?})", fmu.package))?;
        if written.file_name() != Some(fmu.fmu_file_name().as_ref()) {
            bail!(
                "{} declares modelIdentifier {:?}, but the workspace's FMU list says {}",
                fmu.package,
                written.file_name().unwrap_or_default(),
                fmu.model
            );
        }
        println!("wrote {}", written.display());
    }
    println!("wrote {}", crate::ssp_package::write_ssp(&out)?.display());
    Ok(())
}

/// `--manifest-path`: builds the manifest's one package and packs its cdylib.
fn pack_manifest(manifest: &Path, out: Option<&Path>, fmi: FmiChoice) -> anyhow::Result<()> {
    let krate = fmu_package::manifest_crate(manifest)?;
    let out = out.map_or_else(|| krate.default_out_dir(), Path::to_path_buf);
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    // The JSON messages name the library cargo built (also when it was fresh); the diagnostics
    // and progress still reach the user on stderr.
    let output = Command::new(&cargo)
        .args(["build", "--release", "--lib", "--manifest-path"])
        .arg(&krate.manifest_path)
        .args(["--message-format", "json-render-diagnostics"])
        .stdin(Stdio::null())
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("cannot run {}", Path::new(&cargo).display()))?;
    if !output.status.success() {
        bail!(
            "`cargo build --release --lib --manifest-path {}` failed ({}); its errors are above",
            krate.manifest_path.display(),
            output.status
        );
    }
    let messages = String::from_utf8_lossy(&output.stdout);
    let Some(library) = fmu_package::built_library(&messages, &krate) else {
        bail!(
            "`cargo build` of {} reported no shared library of its cdylib target `{}`",
            krate.manifest_path.display(),
            krate.lib_name
        );
    };
    for &version in fmi.versions() {
        let dir = out.join(version.packed_subfolder());
        let written = fmu_package::pack_library_as(&library, &dir, version).with_context(|| {
            format!(
                "packing {} ({}) as FMI {}",
                krate.package,
                library.display(),
                version.fmi_version()
            )
        })?;
        println!("wrote {}", written.display());
    }
    Ok(())
}
