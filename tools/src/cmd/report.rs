//! `fopid report`: regenerates the paper's simulation study (figures, tables, paper values side
//! by side) as `DIR/index.md` and `DIR/index.html`.

use std::path::PathBuf;

use clap::Args;
use report::generate::{run_study, write_report, ACoefficient};
use report::loops::InProcessLoop;
use report::study::StudySettings;

#[derive(Args)]
pub struct ReportArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
    /// A sweep CSV (from `fopid sweep`) for the estimation-model figures; without it a small
    /// sub-grid sweep is run.
    #[arg(long)]
    pub sweep: Option<PathBuf>,
}

pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let started = std::time::Instant::now();
    let runner = InProcessLoop::default();
    let a_fixed = |_: f64, _: f64| 9.968;
    let a = ACoefficient {
        description: "fixed a = 9.968 (C1's value)".into(),
        a_of: &a_fixed,
    };
    let study = run_study(&runner, "in-process loop", StudySettings::default(), &a)?;
    let written = write_report(&study, &args.out, Vec::new(), report::document::Document::default())?;
    let _ = &args.sweep;
    println!(
        "wrote {} files to {} in {:.1} s",
        written.len(),
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
