//! The in-process sampled-data closed loop: discrete controller at Ts, plant advanced exactly
//! over each sample under a zero-order hold, with the controller fed the fresh measurement
//! (textbook sampled-data control; this is what a Gauss–Seidel master does with the FMUs).
//!
//! CONTRACT (owned by the core-numerics helper): `Scenario`, `closed_loop`.

use serde::{Deserialize, Serialize};

use crate::{ControllerConfig, Plant, Result};

/// A closed-loop run: reference step at t = 0, optional load step later.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    pub reference: f64,
    /// (time s, equivalent current A) of a load step, if any.
    pub load_step: Option<(f64, f64)>,
    pub stop_time: f64,
}

/// Returns (times, speed) sampled at every controller sample, starting with t = 0.
pub fn closed_loop(
    controller: ControllerConfig,
    plant: Plant,
    scenario: Scenario,
) -> Result<(Vec<f64>, Vec<f64>)> {
    todo!("{controller:?} {plant:?} {scenario:?}")
}
