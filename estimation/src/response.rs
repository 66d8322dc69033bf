//! The fast ITAE engine: the error e(t) = 1 − y(t) of the unit-step response of the continuous
//! loop C·G (no approximation of s^λ) at all time points at once, by the core's batched fixed
//! Talbot inverse Laplace transform of E(s) = 1/(s (1 + C(s) G(s)))
//! ([`fopid::reference::FixedTalbot::step_error`]), and its ITAE ∫₀ᵀ t |e(t)| dt.
//!
//! The ITAE uses the trapezoidal rule on t|e(t)|, split at the (linearly interpolated) zero
//! crossings of e so that the kinks of |e| cost no accuracy.
//!
//! Talbot's contour must enclose the closed-loop poles; an unstable loop gives meaningless
//! numbers, so [`closed_loop_unstable`] checks stability first (the core's count).

use fopid::reference::FixedTalbot;
use fopid::{FopidParams, Plant};

/// Default number of Talbot nodes (48: the field guide measured ~4e-6 on the lightly damped C3
/// with 48 nodes against 6e-4 with 32).
pub const DEFAULT_NODES: usize = 48;
/// Default number of time points on (0, T].
pub const DEFAULT_TIME_POINTS: usize = 400;
/// Default ITAE horizon T (s): every loop of the paper's grid has settled by then.
pub const DEFAULT_HORIZON: f64 = 2.0;
/// Largest number of Talbot nodes accepted (beyond ~60 f64 round-off dominates).
pub const MAX_NODES: usize = 80;

/// The ITAE of unit-step responses on a fixed time grid, over the core's batched fixed-Talbot
/// evaluator [`fopid::reference::FixedTalbot`].
#[derive(Debug, Clone)]
pub struct ItaeEngine {
    horizon: f64,
    contour: FixedTalbot,
}

impl ItaeEngine {
    /// An engine with `nodes` Talbot nodes and `time_points` uniform times on (0, `horizon`].
    pub fn new(horizon: f64, time_points: usize, nodes: usize) -> crate::Result<Self> {
        crate::error::check_positive("ITAE horizon", horizon)?;
        if time_points < 2 {
            return Err(crate::EstimationError::InvalidValue {
                name: "time points",
                value: time_points as f64,
                expected: "at least 2",
            });
        }
        if !(8..=MAX_NODES).contains(&nodes) {
            return Err(crate::EstimationError::InvalidValue {
                name: "Talbot nodes",
                value: nodes as f64,
                expected: "between 8 and 80 (more loses digits to round-off)",
            });
        }
        let times: Vec<f64> = (1..=time_points)
            .map(|j| horizon * j as f64 / time_points as f64)
            .collect();
        let contour = FixedTalbot::new(nodes, &times).expect("nodes and times checked above");
        Ok(Self { horizon, contour })
    }

    /// The default engine: T = 2 s, 400 points, 48 nodes.
    pub fn paper_default() -> Self {
        Self::new(DEFAULT_HORIZON, DEFAULT_TIME_POINTS, DEFAULT_NODES).expect("valid defaults")
    }

    /// ITAE horizon T (s).
    pub fn horizon(&self) -> f64 {
        self.horizon
    }

    /// The time points (s) on (0, T] (t = 0, where e = 1 and t|e| = 0, is implicit).
    pub fn times(&self) -> &[f64] {
        self.contour.times()
    }

    /// e(t) = 1 − y(t) at [`Self::times`] for a unit reference step.
    pub fn error_response(&self, params: &FopidParams, plant: &Plant) -> Vec<f64> {
        let mut out = vec![0.0; self.times().len()];
        self.contour.step_error(params, plant, &mut out);
        out
    }

    /// ITAE ∫₀ᵀ t |e(t)| dt of the unit-step response (see the module docs for the method).
    pub fn itae(&self, params: &FopidParams, plant: &Plant) -> f64 {
        let e = self.error_response(params, plant);
        itae_of(self.times(), &e)
    }
}

/// ∫ t |e| dt over samples (t_j, e_j), starting from (0, 1) implicitly when `t[0] > 0`.
///
/// Trapezoidal rule on g = t|e| split at the linearly interpolated zero crossings of e, plus the
/// Euler–Maclaurin end correction h²/12 (g'(0) − g'(T) + Σ jumps of g' at the crossings), which
/// is what makes 400 uniform points accurate to ~1e-5 relative: without it the start alone
/// (g'(0) = |e(0)| = 1) costs ~h²/12. The correction assumes a uniform grid; on a non-uniform one
/// it uses the mean spacing and is merely approximate.
pub fn itae_of(times: &[f64], e: &[f64]) -> f64 {
    let n = times.len().min(e.len());
    if n == 0 {
        return 0.0;
    }
    let mut total = 0.0;
    let mut kink_jumps = 0.0;
    let (mut t0, mut e0) = (0.0, 1.0);
    for (&t1, &e1) in times.iter().zip(e) {
        if t1 <= t0 {
            (t0, e0) = (t1, e1);
            continue;
        }
        let (g0, g1) = (t0 * e0.abs(), t1 * e1.abs());
        if e0 * e1 < 0.0 {
            let tc = t0 + (t1 - t0) * e0 / (e0 - e1);
            total += 0.5 * (g0 * (tc - t0) + g1 * (t1 - tc));
            kink_jumps += 2.0 * tc * ((e1 - e0) / (t1 - t0)).abs();
        } else {
            total += 0.5 * (g0 + g1) * (t1 - t0);
        }
        (t0, e0) = (t1, e1);
    }
    let h = times[n - 1] / n as f64;
    let slope_end = if n >= 2 {
        (times[n - 1] * e[n - 1].abs() - times[n - 2] * e[n - 2].abs())
            / (times[n - 1] - times[n - 2])
    } else {
        0.0
    };
    total + h * h / 12.0 * (1.0 - slope_end + kink_jumps)
}

/// True when the closed loop has a pole with Re s ≥ 0 (or on the axis) by the core's
/// argument-principle count [`fopid::reference::unstable_pole_count`]; Talbot's contour would
/// give meaningless numbers for such a loop.
pub fn closed_loop_unstable(params: &FopidParams, plant: &Plant) -> bool {
    !matches!(fopid::reference::unstable_pole_count(params, plant), Ok(0))
}
