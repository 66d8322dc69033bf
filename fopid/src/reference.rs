//! Exact responses of the continuous closed loop (no approximation of s^α), by numerical inverse
//! Laplace transform of Y(s) = C G/(1 + C G)/s (unit reference step) and
//! Y(s) = −G/(1 + C G)/s (unit load step, as an equivalent current subtracted from i_q, eq. 25).
//!
//! CONTRACT (owned by the tuning helper): `step_response`, `load_response`.

use crate::{FopidParams, Plant, Result};

/// Speed (rpm) at each time in `times` (s, ≥ 0) for a unit reference step at t = 0.
pub fn step_response(params: &FopidParams, plant: &Plant, times: &[f64]) -> Result<Vec<f64>> {
    todo!("{params:?} {plant:?} {}", times.len())
}

/// Speed (rpm) at each time for a unit equivalent-current load step at t = 0 (zero reference).
pub fn load_response(params: &FopidParams, plant: &Plant, times: &[f64]) -> Result<Vec<f64>> {
    todo!("{params:?} {plant:?} {}", times.len())
}
