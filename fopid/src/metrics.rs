//! Step and load-disturbance metrics of sampled responses (definitions in the docs of each field).
//!
//! CONTRACT (owned by the tuning helper): `StepMetrics`, `step_metrics`, `LoadMetrics`,
//! `load_metrics`, `itae`.

use serde::{Deserialize, Serialize};

use crate::Result;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepMetrics {
    /// (max y − r)/r · 100, 0 if never above r.
    pub overshoot_pct: f64,
    /// Last time |y − r| > 2 % of |r| (s).
    pub settling_time: f64,
    /// Time from 10 % to 90 % of r (s).
    pub rise_time: f64,
    /// ∫ t |r − y| dt over the samples given (s²·unit).
    pub itae: f64,
}

/// Metrics of a response `y` sampled at `t` to a step of size `reference` applied at `t[0]`.
pub fn step_metrics(t: &[f64], y: &[f64], reference: f64) -> Result<StepMetrics> {
    todo!("{} {} {reference}", t.len(), y.len())
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoadMetrics {
    /// Largest drop below the pre-load speed, in % of that speed.
    pub speed_drop_pct: f64,
    /// Time from the load step until the speed is back and stays within the band (s).
    pub recovery_time: f64,
}

/// Metrics of a load-disturbance response: load applied at `t_load`, `nominal` is the speed held
/// before it, `band_pct` the recovery band in % of `nominal`.
pub fn load_metrics(
    t: &[f64],
    y: &[f64],
    t_load: f64,
    nominal: f64,
    band_pct: f64,
) -> Result<LoadMetrics> {
    todo!("{} {} {t_load} {nominal} {band_pct}", t.len(), y.len())
}

/// ∫ t |e(t)| dt by the trapezoidal rule.
pub fn itae(t: &[f64], e: &[f64]) -> Result<f64> {
    todo!("{} {}", t.len(), e.len())
}
