//! `fopid`: tune, pack, simulate and study fractional-order PID speed control of a PMSM.
//!
//! Each subcommand lives in its own module under `cmd/` with its own clap `Args` and `run`.

use clap::{Parser, Subcommand};

mod cmd;

#[derive(Parser)]
#[command(name = "fopid", version, about, long_about = None)]
/// Fractional-order PID speed control for PMSMs, shipped as FMI 2.0 co-simulation FMUs.
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Tune the simplified FOPID (Kd = 1/(a·Ki), λ = μ) from ωc, φm and a.
    Tune(cmd::tune::TuneArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Tune(args) => cmd::tune::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
