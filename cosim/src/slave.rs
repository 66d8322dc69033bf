//! The [`Slave`] trait: what the master needs from one co-simulation component.
//!
//! [`crate::importer::FmuSlave`] implements it over a loaded FMI 2.0 or FMI 3.0 binary (see
//! [`crate::importer`]); tests implement it with in-process fakes so the master's algorithm can
//! be checked without any FMU.

use crate::error::error;
use crate::model::ModelInfo;
use crate::{Error, LogLevel, Result};

/// One co-simulation instance, already instantiated. Calls follow the FMI co-simulation state
/// machine (instantiated → initialization → stepping → terminated); an implementation returns
/// [`crate::Error::Status`] for an error status, [`crate::Error::InvalidStatus`] for a value
/// that is no status at all and [`crate::Error::NotAllowed`] for a call that the state machine
/// forbids in the current state. Value references and kinds are those of [`Slave::model`].
pub trait Slave {
    /// The instance name (the SSD component name).
    fn instance_name(&self) -> &str;
    /// The component's variables (by name, with value references, kinds and roles).
    fn model(&self) -> &ModelInfo;
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()>;
    fn enter_initialization_mode(&mut self) -> Result<()>;
    fn exit_initialization_mode(&mut self) -> Result<()>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()>;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()>;
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()>;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()>;
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()>;
    /// Advances from `t` by `h` (> 0).
    fn do_step(&mut self, t: f64, h: f64) -> Result<()>;
    fn terminate(&mut self) -> Result<()>;
    /// Back to the instantiated state, so the system can be simulated again.
    fn reset(&mut self) -> Result<()>;
    /// Which of the component's log messages reach the user from now on.
    fn set_log_level(&mut self, _level: LogLevel) -> Result<()> {
        Ok(())
    }
}

/// The importers' check of a get/set call: one value per value reference.
#[inline]
pub(crate) fn check_lengths(vrs: usize, values: usize) -> Result<()> {
    if vrs != values {
        return Err(length_mismatch(vrs, values));
    }
    Ok(())
}

#[cold]
fn length_mismatch(vrs: usize, values: usize) -> Error {
    error!(
        option("value buffer"),
        "{vrs} value references but {values} values"
    )
}
