//! The [`Slave`] trait: what the master needs from one co-simulation component.
//!
//! [`crate::fmu::FmuSlave`] implements it over a loaded FMU binary; tests implement it with
//! in-process fakes so the master's algorithm can be checked without any FMU.

use model_description::ModelDescription;

use crate::{LogLevel, Result};

/// One FMI 2.0 co-simulation instance, already instantiated. Calls follow the FMI 2.0 state
/// machine; an implementation returns [`crate::Error::Status`] for fmi2Error/fmi2Fatal.
pub trait Slave {
    /// The instance name (the SSD component name).
    fn instance_name(&self) -> &str;
    /// The component's model description (variables by name, value references, types).
    fn description(&self) -> &ModelDescription;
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
