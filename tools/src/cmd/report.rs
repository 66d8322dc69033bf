//! `fopid report` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct ReportArgs {}

pub fn run(_args: ReportArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid report` is not implemented yet")
}
