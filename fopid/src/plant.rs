//! The servo plant G(s) = K / (s³ + τ1 s² + τ2 s) (paper eq. 18), from q-axis current reference
//! (A) to speed (rpm). The PMSM values of eq. 29 are [`Plant::PMSM`].
//!
//! CONTRACT (owned by the core-numerics helper; signatures are relied on by other crates):
//! `Plant::{new, PMSM, eval, freq_response, phase, phase_slope}` and `PlantSim`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::Result;

/// Parameters of G(s) = K / (s³ + τ1 s² + τ2 s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    /// Gain K (rpm/(A·s²)).
    pub k: f64,
    /// τ1 = 1/T_l (1/s).
    pub tau1: f64,
    /// τ2 = K_s/(R T_s T_l) (1/s²).
    pub tau2: f64,
}

impl Plant {
    /// The PMSM speed servo of eq. 29.
    pub const PMSM: Plant = Plant {
        k: 47979.257,
        tau1: 127.38,
        tau2: 9995.678,
    };

    /// Validated constructor: all finite, K > 0, τ1 > 0, τ2 > 0.
    pub fn new(k: f64, tau1: f64, tau2: f64) -> Result<Self> {
        todo!("core-numerics helper: {k} {tau1} {tau2}")
    }

    /// G(s) at a complex s.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        todo!("{s}")
    }

    /// G(jω).
    pub fn freq_response(&self, w: f64) -> Complex64 {
        todo!("{w}")
    }

    /// Continuous phase arg G(jω) = −π/2 − atan2(τ1 ω, τ2 − ω²) (rad).
    pub fn phase(&self, w: f64) -> f64 {
        todo!("{w}")
    }

    /// d arg G(jω)/dω (rad per rad/s), the M of eq. 17.
    pub fn phase_slope(&self, w: f64) -> f64 {
        todo!("{w}")
    }
}

/// Exact simulator of the plant under a zero-order hold: the input is held constant over each
/// call to [`PlantSim::advance`], and the state is propagated by the exact matrix exponential,
/// for any step size. Load enters as in eq. 25, i.e. as an equivalent current subtracted from i_q.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantSim {
    // owned by the core-numerics helper
}

impl PlantSim {
    /// A plant at rest with the given initial speed (rpm).
    pub fn new(plant: Plant, initial_speed: f64) -> Result<Self> {
        todo!("{plant:?} {initial_speed}")
    }
    /// Advances by `h` seconds with `iq` (A) and `load_current` (A, = T_L/C_m) held constant.
    pub fn advance(&mut self, iq: f64, load_current: f64, h: f64) -> Result<()> {
        todo!("{iq} {load_current} {h}")
    }
    /// Present speed (rpm).
    pub fn speed(&self) -> f64 {
        todo!()
    }
}
