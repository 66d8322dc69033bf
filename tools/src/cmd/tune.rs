//! `fopid tune` (owned by the tuning helper).

use clap::Args;

#[derive(Args)]
pub struct TuneArgs {}

pub fn run(_args: TuneArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid tune` is not implemented yet")
}
