//! `fopid pack` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct PackArgs {}

pub fn run(_args: PackArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid pack` is not implemented yet")
}
