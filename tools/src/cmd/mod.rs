//! One module per subcommand; each owns its clap `Args` and a `run`.

pub mod crosscheck;
pub mod demo;
pub mod fit;
pub mod pack;
pub mod report;
pub mod sim;
pub mod sweep;
pub mod tune;
