//! The FOPID law C(s) = Kp (1 + Ki s^−λ + Kd s^μ) (paper eq. 1), continuous and discrete.
//!
//! CONTRACT (owned by the core-numerics helper): `FopidParams` (+ `validate`, `eval`),
//! `OutputLimits`, `ControllerConfig`, `DiscreteFopid::{new, step, reset, output}`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::{Approximation, Result};

/// Gains and orders of C(s) = Kp (1 + Ki s^−λ + Kd s^μ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FopidParams {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    pub lambda: f64,
    pub mu: f64,
}

impl FopidParams {
    /// Finite gains, Kp > 0, Ki ≥ 0, Kd ≥ 0, λ and μ in (0, 2).
    pub fn validate(&self) -> Result<()> {
        todo!()
    }
    /// C(s) at a complex s (principal branch of s^α).
    pub fn eval(&self, s: Complex64) -> Complex64 {
        todo!("{s}")
    }
}

/// Output saturation with anti-windup.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OutputLimits {
    pub min: f64,
    pub max: f64,
}

/// Everything the discrete controller needs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControllerConfig {
    pub params: FopidParams,
    /// Sample period (s).
    pub ts: f64,
    pub approximation: Approximation,
    pub limits: Option<OutputLimits>,
}

/// The discrete FOPID: error in, control out, one call per sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscreteFopid {
    // owned by the core-numerics helper
}

impl DiscreteFopid {
    pub fn new(config: ControllerConfig) -> Result<Self> {
        todo!("{config:?}")
    }
    /// One sample: error e_k = r_k − y_k in, control u_k out.
    pub fn step(&mut self, error: f64) -> f64 {
        todo!("{error}")
    }
    /// Last output.
    pub fn output(&self) -> f64 {
        todo!()
    }
    pub fn reset(&mut self) {
        todo!()
    }
}
