//! Discrete-time approximations of the fractional operator s^α, α in (−2, 2): integer part exact,
//! fractional part in (−1, 1) by Oustaloup's recursive filter or Grünwald–Letnikov with a finite
//! memory, always realised as cascaded low-order sections.
//!
//! CONTRACT (owned by the core-numerics helper): `Approximation` (with documented `Default`) and
//! `FractionalOperator::{new, step, reset}`.

use serde::{Deserialize, Serialize};

use crate::Result;

/// Which approximation of s^α to use, and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Approximation {
    /// Oustaloup's recursive filter with 2N+1 zero/pole pairs on [wb, wh] rad/s, discretised.
    Oustaloup { wb: f64, wh: f64, order: usize },
    /// Grünwald–Letnikov with a memory of `memory` samples.
    GrunwaldLetnikov { memory: usize },
}

/// A discrete-time s^α operating at sample period `ts`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FractionalOperator {
    // owned by the core-numerics helper
}

impl FractionalOperator {
    pub fn new(alpha: f64, ts: f64, approx: Approximation) -> Result<Self> {
        todo!("{alpha} {ts} {approx:?}")
    }
    /// One sample: input x_k, returns y_k.
    pub fn step(&mut self, x: f64) -> f64 {
        todo!("{x}")
    }
    pub fn reset(&mut self) {
        todo!()
    }
}
