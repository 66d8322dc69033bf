//! `fopid fit` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct FitArgs {}

pub fn run(_args: FitArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid fit` is not implemented yet")
}
