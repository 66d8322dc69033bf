//! `fopid sweep` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct SweepArgs {}

pub fn run(_args: SweepArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid sweep` is not implemented yet")
}
