//! `fopid`: tune, pack, simulate and study fractional-order PID speed control of a PMSM.
//!
//! Each subcommand lives in its own module under `cmd/` with its own clap `Args` and `run`;
//! this file only dispatches.

#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};

mod cmd;
mod ssp_package;

#[derive(Parser)]
#[command(
    name = "fopid",
    version,
    about = "Fractional-order PID speed control for PMSMs, shipped as FMI 2.0 co-simulation FMUs",
    long_about = "Fractional-order PID speed control for PMSMs, shipped as FMI 2.0 co-simulation \
    FMUs. Implements Zheng, Luo, Chen & Wang, Entropy 2021, 23, 130: the simplified FOPID \
    C(s) = Kp(1 + Ki/s^λ + s^λ/(a·Ki)) tuned from a crossover ωc and a phase margin φm with a flat \
    phase, and the estimation model of a. Units: speed in rpm, current in A, torque in N·m, \
    frequencies in rad/s, phase margins in degrees. Start with `fopid demo`; each command's \
    --help lists its options and defaults."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    #[command(about = "Tune the simplified FOPID (Kd = 1/(a·Ki), λ = μ) from ωc, φm and a")]
    Tune(cmd::tune::TuneArgs),
    #[command(
        about = "Build the FMUs (FopidController, PmsmPlant, PmsmDrive) and write target/fmu/<model>.fmu (FMI 2.0), target/fmu/fmi3/<model>.fmu (FMI 3.0) and target/fmu/pmsm_speed_loop.ssp; or, with --manifest-path, build and pack one FMU crate from anywhere",
        long_about = cmd::pack::LONG_ABOUT
    )]
    Pack(cmd::pack::PackArgs),
    #[command(
        about = "Write the FMI Cross-Check trees (FMUs, inputs, reference results) of the controller, plant and drive FMUs, FMI 2.0 and 3.0"
    )]
    Crosscheck(cmd::crosscheck::CrosscheckArgs),
    #[command(about = "Co-simulate an SSP system (.ssd or .ssp) of FMUs with a fixed-step master")]
    Sim(cmd::sim::SimArgs),
    #[command(about = "Sweep the design grid for the optimal coefficient a (paper section 3.1)")]
    Sweep(cmd::sweep::SweepArgs),
    #[command(about = "Fit the estimation model of a (eqs. 21–23) to a sweep")]
    Fit(cmd::fit::FitArgs),
    #[command(about = "Tune, pack, co-simulate a speed step and a load step, and write out/")]
    Demo(cmd::demo::DemoArgs),
    #[command(
        about = "Regenerate the paper's simulation study as a report with figures and tables"
    )]
    Report(cmd::report::ReportArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Tune(args) => cmd::tune::run(args),
        Command::Pack(args) => cmd::pack::run(args),
        Command::Crosscheck(args) => cmd::crosscheck::run(args),
        Command::Sim(args) => cmd::sim::run(args),
        Command::Sweep(args) => cmd::sweep::run(args),
        Command::Fit(args) => cmd::fit::run(args),
        Command::Demo(args) => cmd::demo::run(args),
        Command::Report(args) => cmd::report::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
