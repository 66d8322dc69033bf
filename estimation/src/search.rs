//! The optimal a of one design point (plant, ωc, φm): the paper's refinement (section 3.1,
//! Figures 2–3). A coarse log-spaced grid over [a_min, a_max] finds the best a_k; the bracket
//! (a_{k−1}, a_{k+1}) is then re-gridded with 5 equally spaced points (3 of them already known
//! after the first refinement, so each level costs 2 evaluations and halves the bracket), until
//! the spacing is ≤ the resolution. No smoothness or unimodality is assumed beyond what the
//! paper's own procedure assumes: only comparisons of ITAE values are used.

use fopid::{FopidParams, Plant};
use serde::{Deserialize, Serialize};

use crate::response::{closed_loop_unstable_poles, ItaeEngine};
use crate::tune::{tune_simplified, TuneFailure};

/// Settings of the search for the optimal a.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// Lower end of the range of a (paper: 0.001).
    pub a_min: f64,
    /// Upper end of the range of a (paper: 500).
    pub a_max: f64,
    /// Stop when the grid spacing is ≤ this (paper's σ: 0.001).
    pub resolution: f64,
    /// Points of the first, log-spaced grid (endpoints included).
    pub coarse_points: usize,
}

impl Default for SearchConfig {
    /// The paper's range [0.001, 500] and σ = 0.001, with 41 log-spaced coarse points (ratio 1.39
    /// between neighbours).
    fn default() -> Self {
        Self {
            a_min: 0.001,
            a_max: 500.0,
            resolution: 0.001,
            coarse_points: 41,
        }
    }
}

impl SearchConfig {
    /// Checks 0 < a_min < a_max, resolution > 0, coarse_points ≥ 3.
    pub fn validate(&self) -> crate::Result<()> {
        crate::error::check_positive("a_min", self.a_min)?;
        crate::error::check_positive("a_max", self.a_max)?;
        crate::error::check_positive("resolution", self.resolution)?;
        if self.a_max <= self.a_min {
            return Err(crate::EstimationError::InvalidValue {
                name: "a_max",
                value: self.a_max,
                expected: "greater than a_min",
            });
        }
        if self.coarse_points < 3 {
            return Err(crate::EstimationError::InvalidValue {
                name: "coarse_points",
                value: self.coarse_points as f64,
                expected: "at least 3",
            });
        }
        Ok(())
    }
}

/// Outcome class of a design point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Status {
    /// An optimal a was found.
    Ok,
    /// The tuning equations had no admissible root for any a of the coarse grid.
    NoRoot,
    /// Tuning succeeded for some a, but every tuned loop was unstable.
    Unstable,
}

impl Status {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NoRoot => "no_root",
            Status::Unstable => "unstable",
        }
    }
    /// Inverse of [`Status::as_str`].
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "ok" => Some(Status::Ok),
            "no_root" => Some(Status::NoRoot),
            "unstable" => Some(Status::Unstable),
            _ => None,
        }
    }
}

/// Result of the search at one design point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    pub status: Status,
    /// Optimal a (NaN unless `status` is Ok).
    pub a_opt: f64,
    /// ITAE at a_opt (NaN unless Ok).
    pub itae: f64,
    /// Controller at a_opt (NaN fields unless Ok).
    pub params: FopidParams,
    /// Number of ITAE evaluations spent.
    pub evaluations: usize,
}

/// What one evaluation of the loss at a given a returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loss {
    Value(f64, FopidParams),
    NoRoot,
    Unstable,
}

impl Loss {
    fn value(&self) -> f64 {
        match self {
            Loss::Value(v, _) => *v,
            _ => f64::INFINITY,
        }
    }
}

/// The loss of a design point: tune with a, reject unstable loops, ITAE of the rest.
pub fn loss(engine: &ItaeEngine, plant: &Plant, wc: f64, pm_deg: f64, a: f64) -> Loss {
    match tune_simplified(plant, wc, pm_deg, a) {
        Err(TuneFailure::NoRoot) => Loss::NoRoot,
        Ok(params) => {
            if closed_loop_unstable_poles(&params, plant) != 0 {
                return Loss::Unstable;
            }
            let j = engine.itae(&params, plant);
            if j.is_finite() {
                Loss::Value(j, params)
            } else {
                Loss::Unstable
            }
        }
    }
}

/// Minimises `objective` over a in [a_min, a_max] by the paper's refinement. Generic so that a
/// brute-force check can reuse it with another loss. Returns (a, loss at a, evaluations), or
/// the losses of the coarse grid when none was finite.
pub fn refine_minimum(
    config: &SearchConfig,
    mut objective: impl FnMut(f64) -> Loss,
) -> (Option<(f64, Loss)>, Vec<Loss>, usize) {
    let n = config.coarse_points;
    let ln_lo = config.a_min.ln();
    let ln_step = (config.a_max.ln() - ln_lo) / (n - 1) as f64;
    let coarse_a: Vec<f64> = (0..n)
        .map(|i| match i {
            0 => config.a_min,
            _ if i == n - 1 => config.a_max,
            _ => (ln_lo + ln_step * i as f64).exp(),
        })
        .collect();
    let coarse: Vec<Loss> = coarse_a.iter().map(|&a| objective(a)).collect();
    let mut evaluations = n;
    let best = (0..n)
        .filter(|&i| coarse[i].value().is_finite())
        .min_by(|&i, &j| coarse[i].value().total_cmp(&coarse[j].value()));
    let Some(k) = best else {
        return (None, coarse, evaluations);
    };
    // Bracket around the best point: (a_{k−1}, a_{k+1}), clipped at the range ends.
    let mut left = (coarse_a[k.saturating_sub(1)], coarse[k.saturating_sub(1)]);
    let mut right = (coarse_a[(k + 1).min(n - 1)], coarse[(k + 1).min(n - 1)]);
    let mut best = (coarse_a[k], coarse[k]);
    loop {
        let h = (right.0 - left.0) / 4.0;
        if h <= config.resolution {
            break;
        }
        let mut pts = [left, left, left, left, right];
        for (i, slot) in pts.iter_mut().enumerate().take(4).skip(1) {
            let a = left.0 + h * i as f64;
            // Reuse the current best when it sits on the grid (always, after the first level).
            *slot = if (a - best.0).abs() <= 1e-12 * best.0.abs() {
                (best.0, best.1)
            } else {
                evaluations += 1;
                (a, objective(a))
            };
        }
        let mut kb = 0;
        for i in 1..5 {
            if pts[i].1.value() < pts[kb].1.value() {
                kb = i;
            }
        }
        best = pts[kb];
        left = pts[kb.saturating_sub(1)];
        right = pts[(kb + 1).min(4)];
    }
    (Some(best), coarse, evaluations)
}

/// The optimal a of one design point with the fast engine.
pub fn optimal_a(
    engine: &ItaeEngine,
    config: &SearchConfig,
    plant: &Plant,
    wc: f64,
    pm_deg: f64,
) -> Optimum {
    let (best, coarse, evaluations) =
        refine_minimum(config, |a| loss(engine, plant, wc, pm_deg, a));
    let nan_params = FopidParams {
        kp: f64::NAN,
        ki: f64::NAN,
        kd: f64::NAN,
        lambda: f64::NAN,
        mu: f64::NAN,
    };
    match best {
        Some((a, Loss::Value(j, params))) => Optimum {
            status: Status::Ok,
            a_opt: a,
            itae: j,
            params,
            evaluations,
        },
        _ => {
            let status = if coarse.iter().all(|l| matches!(l, Loss::NoRoot)) {
                Status::NoRoot
            } else {
                Status::Unstable
            };
            Optimum {
                status,
                a_opt: f64::NAN,
                itae: f64::NAN,
                params: nan_params,
                evaluations,
            }
        }
    }
}
