//! One module per subcommand; each owns its clap `Args` and a `run`.

pub mod crosscheck;
pub mod demo;
pub mod fit;
pub mod pack;
pub mod report;
pub mod sim;
pub mod sweep;
pub mod tune;

use clap::ValueEnum;
use fmu_package::FmiVersion;

/// Which FMI versions a command writes (`--fmi`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FmiChoice {
    /// FMI 2.0 only
    #[value(name = "2")]
    Two,
    /// FMI 3.0 only
    #[value(name = "3")]
    Three,
    /// Both
    All,
}

impl FmiChoice {
    pub fn versions(self) -> &'static [FmiVersion] {
        match self {
            FmiChoice::Two => &[FmiVersion::V2],
            FmiChoice::Three => &[FmiVersion::V3],
            FmiChoice::All => &[FmiVersion::V2, FmiVersion::V3],
        }
    }
}
