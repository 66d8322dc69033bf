//! `fopid sim` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct SimArgs {}

pub fn run(_args: SimArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid sim` is not implemented yet")
}
