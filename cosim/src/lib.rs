//! `cosim`: a fixed-step FMI 2.0 and FMI 3.0 co-simulation master.
//!
//! * [`ssp`] reads SSP 1.0/2.0 system structures (`.ssd` files, `.ssp` archives): components,
//!   connectors, connections, parameter bindings, DefaultExperiment.
//! * [`importer`] extracts `.fmu` archives safely (private temp folder removed on drop and on
//!   SIGINT/SIGTERM via [`temp`], hostile entry names and symlinks rejected, size bounded) and
//!   loads them with one importer for both FMI versions ([`importer::FmuSlave`]), generic over
//!   the version trait [`importer::FmiApi`] that [`fmi2`] and [`fmi3`] implement from `fmi_abi`
//!   (every function of the version's header required at load, statuses and booleans read as
//!   checked integers, no call the version's state table forbids). Each instance is a [`Slave`]
//!   described by the version-neutral [`model::ModelInfo`]; one system may mix both versions.
//! * [`System`] checks the wiring once; [`simulate`] / [`simulate_with`] run the FMI
//!   initialization and fixed-step Gauss–Seidel (components in connection order, see
//!   [`System::step_order`]) or Jacobi stepping ([`master`] documents the exact algorithm),
//!   with external [`Signal`]s for undriven inputs.
//! * [`output::CsvWriter`] streams rows to CSV, never leaving a partial line; memory does not
//!   grow with the number of steps ([`master::Trajectories`] keeps them when asked).
//!
//! ```no_run
//! let mut system = cosim::System::load(std::path::Path::new("systems/pmsm_speed_loop.ssd"))?;
//! let options = cosim::SimulationOptions {
//!     stop: Some(1.0),
//!     step: Some(1e-4),
//!     parameters: vec![cosim::Assignment::real("controller", "reference", 1.0)],
//!     ..Default::default()
//! };
//! let result = cosim::simulate(&mut system, &options)?;
//! println!("{:?}", result.column("plant.speed").and_then(|c| c.last()));
//! # Ok::<(), cosim::Error>(())
//! ```
//!
//! Every fallible call returns [`Error`], whose message is one line naming the file, component
//! or variable at fault.

mod archive;
pub mod error;
pub mod fmi2;
pub mod fmi3;
mod fsutil;
pub mod importer;
pub mod log;
pub mod master;
pub mod model;
pub mod output;
pub mod signal;
pub mod slave;
pub mod ssp;
pub mod system;
pub mod temp;
mod units;

pub use error::{Error, Result};
pub use importer::{load_fmu, LoadOptions};
pub use log::LogLevel;
pub use master::{
    simulate, simulate_with, Algorithm, Assignment, Input, InputTarget, RowSink, RunSummary,
    SimResult, SimulationOptions, Trajectories, Value, VariableName,
};
pub use signal::Signal;
pub use slave::Slave;
pub use system::System;
