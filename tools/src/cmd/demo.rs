//! `fopid demo` (placeholder: being written).

use clap::Args;

#[derive(Args)]
pub struct DemoArgs {}

pub fn run(_args: DemoArgs) -> anyhow::Result<()> {
    anyhow::bail!("`fopid demo` is not implemented yet")
}
