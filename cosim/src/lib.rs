//! cosim (being written).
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
