//! The paper's tuning (eqs. 2–16): from a plant, a crossover ωc, a phase margin φm and the
//! coefficient a, the simplified FOPID with Kd = 1/(a·Ki) and μ = λ; plus FOPI and integer PID
//! from the same three specifications, and [`margins`] of any loop.
//!
//! CONTRACT (owned by the tuning helper): `Spec`, `TunedFopid`, `tune_fopid`, `tune_fopi`,
//! `tune_pid`, `Margins`, `margins`, `margins_of`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::{FopidParams, Plant, Result};

/// Frequency-domain specifications: crossover (rad/s) and phase margin (degrees), flat phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    pub wc: f64,
    pub pm_deg: f64,
}

/// Result of a tuning: the chosen controller and every other admissible root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunedFopid {
    pub params: FopidParams,
    /// The coefficient a of Kd = 1/(a·Ki) (NaN-free; for FOPI/PID it is not used).
    pub a: f64,
    /// The other roots with λ in (0, 2) and Ki > 0, in increasing λ.
    pub other_roots: Vec<FopidParams>,
}

pub fn tune_fopid(plant: &Plant, spec: Spec, a: f64) -> Result<TunedFopid> {
    todo!("{plant:?} {spec:?} {a}")
}

pub fn tune_fopi(plant: &Plant, spec: Spec) -> Result<TunedFopid> {
    todo!("{plant:?} {spec:?}")
}

pub fn tune_pid(plant: &Plant, spec: Spec) -> Result<TunedFopid> {
    todo!("{plant:?} {spec:?}")
}

/// Achieved crossover (rad/s), phase margin (degrees) and phase slope at crossover
/// (rad per rad/s) of an open loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    pub wc: f64,
    pub pm_deg: f64,
    pub phase_slope: f64,
}

/// Margins of C·G.
pub fn margins(params: &FopidParams, plant: &Plant) -> Result<Margins> {
    todo!("{params:?} {plant:?}")
}

/// Margins of an arbitrary open loop L(jω) given as a function of s.
pub fn margins_of(open_loop: impl Fn(Complex64) -> Complex64) -> Result<Margins> {
    let _ = open_loop;
    todo!()
}
