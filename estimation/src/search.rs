//! The optimal a of one design point (plant, ωc, φm): the paper's refinement (section 3.1,
//! Figures 2–3). A coarse log-spaced grid over [a_min, a_max] finds the best a_k; the bracket
//! (a_{k−1}, a_{k+1}) is then re-gridded with 5 equally spaced points (3 of them already known
//! after the first refinement, so each level costs 2 evaluations and halves the bracket), until
//! the spacing is ≤ the resolution. No smoothness or unimodality is assumed beyond what the
//! paper's own procedure assumes: only comparisons of ITAE values are used.
//!
//! Two optima are reported per design point:
//!
//! * the **global** optimum over [a_min, a_max] (the paper's definition, `a_opt`);
//! * the **branch** optimum: the best a among the tunings with λ ≤ [`BRANCH_MAX_LAMBDA`] = 1.
//!   Why: the ITAE of the exact loop has a kink at λ = 1 (near s = 0, E(s) ≈ τ2 s^λ/(K Kp Ki),
//!   whose inverse has a slow tail ∝ t^{−λ−1}/Γ(−λ) that vanishes, and changes sign, exactly at
//!   λ = 1), so over most of the grid the optimum sits at λ ≈ 1 and a falls smoothly with ωc.
//!   For light damping and high ωc a second basin with λ ≈ 1.1–1.4 and a larger a becomes
//!   global, and a_opt jumps. The branch optimum follows the low-ωc basin through that jump (when
//!   that basin flattens into a shoulder it stays at the last a with λ ≤ 1), which is the smooth,
//!   decreasing a(ωc) of the paper's Figs. 4–6 that eqs. 21–23 can describe.
//!
//! Both share the coarse grid; the branch refinement costs extra evaluations only where the
//! global optimum has λ > 1.

use fopid::{FopidParams, Plant};
use serde::{Deserialize, Serialize};

use fopid::tuning::{tune_fopid, Spec};

use crate::response::{closed_loop_unstable, ItaeEngine};

/// Largest λ of the branch optimum (see the module docs).
pub const BRANCH_MAX_LAMBDA: f64 = 1.0;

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
    /// Number of ITAE evaluations spent (both searches).
    pub evaluations: usize,
    /// The best a among tunings with λ ≤ [`BRANCH_MAX_LAMBDA`] (NaN fields when there is none).
    pub branch: BranchOptimum,
}

/// The branch optimum of a design point (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BranchOptimum {
    pub a: f64,
    pub itae: f64,
    pub lambda: f64,
}

impl BranchOptimum {
    /// No tuning with λ ≤ 1 gave a stable loop.
    pub const NONE: Self = Self {
        a: f64::NAN,
        itae: f64::NAN,
        lambda: f64::NAN,
    };
}

/// What one evaluation of the loss at a given a returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loss {
    Value(f64, FopidParams),
    NoRoot,
    Unstable,
}

impl Loss {
    /// The ITAE, or ∞ for a failed tuning or an unstable loop.
    pub fn value(&self) -> f64 {
        match self {
            Loss::Value(v, _) => *v,
            _ => f64::INFINITY,
        }
    }
}

/// The loss of a design point: tune with a, reject unstable loops, ITAE of the rest.
pub fn loss(engine: &ItaeEngine, plant: &Plant, wc: f64, pm_deg: f64, a: f64) -> Loss {
    match tune_fopid(plant, Spec { wc, pm_deg }, a) {
        Err(_) => Loss::NoRoot,
        Ok(tuned) => {
            let params = tuned.params;
            if closed_loop_unstable(&params, plant) {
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

/// The coarse, log-spaced grid of a over [a_min, a_max] (endpoints exact).
fn coarse_grid(config: &SearchConfig) -> Vec<f64> {
    let n = config.coarse_points;
    let ln_lo = config.a_min.ln();
    let ln_step = (config.a_max.ln() - ln_lo) / (n - 1) as f64;
    (0..n)
        .map(|i| match i {
            0 => config.a_min,
            _ if i == n - 1 => config.a_max,
            _ => (ln_lo + ln_step * i as f64).exp(),
        })
        .collect()
}

/// The coarse grid of a, evaluated lazily: every other point first (ratio ≈ 1.93 between
/// neighbours for the default 41 points), then both neighbours of every local minimum of what
/// has been evaluated, until every local minimum has its neighbours evaluated. The best of the
/// evaluated points is then a local minimum with both neighbours known, which brackets the
/// refinement exactly as the full coarse grid would whenever the full grid's best point lies
/// next to a local minimum of the half grid (always within one basin; each basin of the loss
/// is several coarse points wide, so both basins of the module docs are seen). On the paper's
/// full grid this finds the full coarse grid's bracket at every design point (estimation
/// README) for ≈ 23 instead of 41 evaluations.
pub struct CoarseScan {
    a: Vec<f64>,
    loss: Vec<Option<Loss>>,
    /// Evaluations spent on the coarse grid.
    pub evaluations: usize,
}

impl CoarseScan {
    /// Evaluates every other point of the coarse grid of `config` (and the last one).
    pub fn new(config: &SearchConfig, mut objective: impl FnMut(f64) -> Loss) -> Self {
        let a = coarse_grid(config);
        let n = a.len();
        let mut scan = CoarseScan {
            loss: vec![None; n],
            a,
            evaluations: 0,
        };
        for i in (0..n).filter(|&i| i % 2 == 0 || i == n - 1) {
            scan.evaluate(i, &mut objective);
        }
        scan
    }

    fn evaluate(&mut self, i: usize, objective: &mut impl FnMut(f64) -> Loss) {
        if self.loss[i].is_none() {
            self.loss[i] = Some(objective(self.a[i]));
            self.evaluations += 1;
        }
    }

    /// The coarse values of a.
    pub fn grid(&self) -> &[f64] {
        &self.a
    }

    /// The losses evaluated so far (None: not evaluated).
    pub fn losses(&self) -> &[Option<Loss>] {
        &self.loss
    }

    /// Index of the best coarse point by `value` (∞ excludes a point; first of equal values),
    /// after evaluating the neighbours of every local minimum; None when nothing is finite.
    pub fn best(
        &mut self,
        value: impl Fn(&Loss) -> f64,
        mut objective: impl FnMut(f64) -> Loss,
    ) -> Option<usize> {
        let n = self.a.len();
        loop {
            let known: Vec<(usize, f64)> = (0..n)
                .filter_map(|i| self.loss[i].as_ref().map(|l| (i, value(l))))
                .collect();
            let mut missing = Vec::new();
            for (pos, &(i, v)) in known.iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let left_ok = pos == 0 || v <= known[pos - 1].1;
                let right_ok = pos + 1 == known.len() || v <= known[pos + 1].1;
                if left_ok && right_ok {
                    for j in [i.wrapping_sub(1), i + 1] {
                        if j < n && self.loss[j].is_none() {
                            missing.push(j);
                        }
                    }
                }
            }
            if missing.is_empty() {
                break;
            }
            for j in missing {
                self.evaluate(j, &mut objective);
            }
        }
        let best = |scan: &Self| {
            (0..n)
                .filter_map(|i| scan.loss[i].as_ref().map(|l| (i, value(l))))
                .filter(|(_, v)| v.is_finite())
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .map(|(i, _)| i)
        };
        if let Some(k) = best(self) {
            return Some(k);
        }
        // Nothing finite on the half grid: look at every coarse point before giving up (and so
        // that the status of the design point is decided on the full grid).
        for i in 0..n {
            self.evaluate(i, &mut objective);
        }
        best(self)
    }

    /// (a, loss) of coarse point `i`, which must have been evaluated.
    fn point(&self, i: usize) -> (f64, Loss) {
        (self.a[i], self.loss[i].expect("evaluated coarse point"))
    }
}

/// Minimises `objective` over a in [a_min, a_max]: the lazy coarse scan ([`CoarseScan`]), then
/// the paper's refinement. Generic so that another loss can reuse it. Returns the best
/// (a, loss), or None when no coarse point had a finite loss, and the evaluations spent.
pub fn minimise(
    config: &SearchConfig,
    mut objective: impl FnMut(f64) -> Loss,
) -> (Option<(f64, Loss)>, usize) {
    let mut scan = CoarseScan::new(config, &mut objective);
    let found = scan.best(Loss::value, &mut objective);
    let mut evaluations = scan.evaluations;
    let best = found.map(|k| {
        let (best, extra) = refine_from(config, &scan, k, Loss::value, &mut objective);
        evaluations += extra;
        best
    });
    (best, evaluations)
}

/// The paper's refinement around coarse point `k` of `scan`, minimising `value(loss)`: 5-point
/// grids over the bracket (a_{k−1}, a_{k+1}) (clipped at the range ends), halved with 2 new
/// evaluations per level until the spacing is ≤ the resolution. Returns the best (a, loss) and
/// the number of new evaluations.
fn refine_from(
    config: &SearchConfig,
    scan: &CoarseScan,
    k: usize,
    value: impl Fn(&Loss) -> f64,
    mut objective: impl FnMut(f64) -> Loss,
) -> ((f64, Loss), usize) {
    let n = scan.a.len();
    let mut evaluations = 0;
    let mut left = scan.point(k.saturating_sub(1));
    let mut right = scan.point((k + 1).min(n - 1));
    let mut best = scan.point(k);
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
            if value(&pts[i].1) < value(&pts[kb].1) {
                kb = i;
            }
        }
        best = pts[kb];
        left = pts[kb.saturating_sub(1)];
        right = pts[(kb + 1).min(4)];
    }
    (best, evaluations)
}

/// The loss restricted to the branch λ ≤ [`BRANCH_MAX_LAMBDA`] (∞ elsewhere).
fn branch_value(loss: &Loss) -> f64 {
    match loss {
        Loss::Value(v, p) if p.lambda <= BRANCH_MAX_LAMBDA => *v,
        _ => f64::INFINITY,
    }
}

/// The optimal a of one design point with the fast engine.
pub fn optimal_a(
    engine: &ItaeEngine,
    config: &SearchConfig,
    plant: &Plant,
    wc: f64,
    pm_deg: f64,
) -> Optimum {
    let mut objective = |a: f64| loss(engine, plant, wc, pm_deg, a);
    let mut scan = CoarseScan::new(config, &mut objective);
    let found = scan.best(Loss::value, &mut objective);
    let best = found.map(|k| refine_from(config, &scan, k, Loss::value, &mut objective));
    let mut evaluations = scan.evaluations + best.map_or(0, |(_, extra)| extra);
    let best = best.map(|(b, _)| b);
    let branch_of = |a: f64, loss: &Loss| match loss {
        Loss::Value(j, p) if p.lambda <= BRANCH_MAX_LAMBDA => BranchOptimum {
            a,
            itae: *j,
            lambda: p.lambda,
        },
        _ => BranchOptimum::NONE,
    };
    let nan_params = FopidParams {
        kp: f64::NAN,
        ki: f64::NAN,
        kd: f64::NAN,
        lambda: f64::NAN,
        mu: f64::NAN,
    };
    match best {
        Some((a, Loss::Value(j, params))) => {
            let branch = if params.lambda <= BRANCH_MAX_LAMBDA {
                branch_of(a, &Loss::Value(j, params))
            } else {
                let before = scan.evaluations;
                match scan.best(branch_value, &mut objective) {
                    Some(k) => {
                        let ((a, l), extra) =
                            refine_from(config, &scan, k, branch_value, &mut objective);
                        evaluations += scan.evaluations - before + extra;
                        branch_of(a, &l)
                    }
                    None => {
                        evaluations += scan.evaluations - before;
                        BranchOptimum::NONE
                    }
                }
            };
            Optimum {
                status: Status::Ok,
                a_opt: a,
                itae: j,
                params,
                evaluations,
                branch,
            }
        }
        _ => {
            let status = if scan
                .losses()
                .iter()
                .flatten()
                .all(|l| matches!(l, Loss::NoRoot))
            {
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
                branch: BranchOptimum::NONE,
            }
        }
    }
}
