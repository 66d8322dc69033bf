//! `cosim`: a fixed-step FMI 2.0 co-simulation master.
//!
//! * [`ssp`] reads SSP 1.0/2.0 system structures (`.ssd` files, `.ssp` archives): components,
//!   connectors, connections, parameter bindings, DefaultExperiment.
//! * [`fmu`] imports `.fmu` archives safely (private temp folder, hostile entry names rejected,
//!   all 34 functions resolved at load) and wraps an instance as a [`Slave`].
//! * [`System`] checks the wiring once; [`simulate`] / [`simulate_with`] run the FMI 2.0
//!   initialization and fixed-step Gauss–Seidel (components in connection order, see
//!   [`System::step_order`]) or Jacobi stepping ([`master`] documents the exact algorithm),
//!   with external [`Signal`]s for undriven inputs.
//! * [`output::CsvWriter`] streams rows to CSV, never leaving a partial line.
//!
//! ```no_run
//! let mut system = cosim::System::load(std::path::Path::new("systems/pmsm_speed_loop.ssd"))?;
//! let options = cosim::SimulationOptions {
//!     stop: Some(1.0),
//!     step: Some(1e-4),
//!     sets: vec![("controller.reference".into(), "1".into())],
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
pub mod fmu;
pub mod log;
pub mod master;
pub mod output;
pub mod signal;
pub mod slave;
pub mod ssp;
pub mod system;

pub use error::{Error, Result};
pub use log::LogLevel;
pub use master::{
    simulate, simulate_with, Algorithm, NoSink, RowSink, SimResult, SimulationOptions,
};
pub use signal::Signal;
pub use slave::Slave;
pub use system::System;
