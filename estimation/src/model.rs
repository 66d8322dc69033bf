//! The estimation model of the optimal a (paper section 3.2) and its fit to a sweep:
//!
//! * eq. 21, per plant: a = A e^{B ωc};
//! * eq. 22: A(τ1, τ2) = M e^{P τ2/τ1} + N e^{Q τ2/τ1};
//! * eq. 23: B(τ1, τ2) = p00 + p10 τ2 + p01 τ1 + p20 τ2² + p11 τ2 τ1 + p02 τ1² + p30 τ2³
//!   + p21 τ2² τ1 + p12 τ2 τ1² (p10 multiplies τ2 and p01 τ1, as in the paper).
//!
//! What is fitted: the **branch optimum** a (best a with λ ≤ 1, see [`crate::search`]), not the
//! global one, whose jump to a second basin at high ωc no exponential in ωc can follow; per plant
//! and ωc its **median over φm** (the paper uses the mean; the median ignores the few design
//! points whose optimum lies at the search bound a = 500, where the ITAE is flat in a), and
//! every error in **log space** (a spans 0.5 … 500 over the grid, and a relative error is what
//! matters for a tuning coefficient).
//!
//! Stages: (1) per plant, ln a = ln A + B ωc by linear least squares; (2) eq. 22 on the A's by
//! relative least squares (M, N linear for given P, Q; P, Q by a grid then Nelder–Mead);
//! (3) eq. 23 on the B's by linear least squares (SVD, scaled columns; the raw monomials up to
//! τ2³ ≈ 1e12 are badly scaled); (4) all 13 coefficients together by Levenberg–Marquardt on
//! ln a over every (plant, ωc) with a Huber loss ([`HUBER_DELTA`]), started from stages 1–3. Stage 4 is needed because A is not a
//! function of τ2/τ1 alone (at ωc = 40 rad/s, τ2/τ1 ≈ 61 gives a ≈ 9.6 for τ1 = 180 but ≈ 6.6
//! for τ1 = 110 at τ2/τ1 ≈ 65): fitted separately, eq. 22's error passes unchanged into a,
//! while jointly B(τ1, τ2) can absorb part of it.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::io_error;
use crate::search::Status;
use crate::sweep::CsvRecord;
use crate::{EstimationError, Result};

/// The fitted model (what `data/estimation_model.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimationModel {
    /// Eq. 22 coefficients.
    pub m: f64,
    pub p: f64,
    pub n: f64,
    pub q: f64,
    /// Eq. 23 coefficients in the order p00, p10, p01, p20, p11, p02, p30, p21, p12.
    pub b_coefficients: [f64; 9],
    /// Ranges of the data the model was fitted on.
    pub ranges: FittedRanges,
    /// Quality of the fit.
    pub stats: FitStats,
}

/// Inclusive ranges of the fitted data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FittedRanges {
    pub tau1: [f64; 2],
    pub tau2: [f64; 2],
    pub wc: [f64; 2],
    pub pm: [f64; 2],
}

/// Goodness of fit of each stage and of the final model. R² values are of ln a (or of the
/// stage's own quantity), relative errors are |a_model/a − 1|.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitStats {
    /// Eq. 21: R² of ln(median a) against ln A + B ωc, pooled over all plants.
    pub r2_stage1_pooled: f64,
    /// Eq. 21: the worst per-plant R² (of ln a).
    pub r2_stage1_worst_plant: f64,
    /// Eq. 22: R² of A against τ2/τ1.
    pub r2_stage2: f64,
    /// Eq. 23: R² of B against (τ1, τ2).
    pub r2_stage3: f64,
    /// Stages 1–3 chained (before the joint refinement): R² of ln(median a).
    pub r2_staged: f64,
    /// Final model against ln(median a over φm) per (plant, ωc).
    pub r2_final: f64,
    /// Final model against the median a over φm: worst, median and 95th percentile relative
    /// error.
    pub worst_rel_error_median: f64,
    pub median_rel_error_median: f64,
    pub p95_rel_error_median: f64,
    /// Final model against every branch-optimal a of the sweep: worst, median and 95th
    /// percentile relative error.
    pub worst_rel_error_points: f64,
    pub median_rel_error_points: f64,
    pub p95_rel_error_points: f64,
    /// The floor of any model without φm (the paper's simplifying assumption): median and 95th
    /// percentile of |median over φm / a − 1| over the same points.
    pub median_rel_error_points_floor: f64,
    pub p95_rel_error_points_floor: f64,
    /// Design points used (status ok with a branch optimum) and skipped.
    pub points_used: usize,
    pub points_skipped: usize,
    /// Design points whose branch optimum lies at the search bound a_max (the ITAE still falls
    /// as a grows: the derivative term is not worth having, a → ∞).
    pub points_at_bound: usize,
    /// (plant, ωc) cells left out because at least half of their φm are at the bound (their
    /// median is unknown, only ≥ a_max); the relative errors above exclude their points.
    pub cells_at_bound: usize,
}

/// A reason to distrust a prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ModelWarning {
    /// An input lies outside the range the model was fitted on (extrapolation).
    OutsideFittedRange {
        name: &'static str,
        value: f64,
        range: [f64; 2],
    },
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelWarning::OutsideFittedRange { name, value, range } => write!(
                f,
                "{name} = {value} is outside the fitted range [{}, {}]: the estimate of a is an extrapolation",
                range[0], range[1]
            ),
        }
    }
}

/// The model shipped with the crate (fitted on the full paper grid).
const SHIPPED_JSON: &str = include_str!("../../data/estimation_model.json");

impl EstimationModel {
    /// Loads a model JSON written by [`EstimationModel::save`] (or `fopid fit`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        Self::from_json(&path.display().to_string(), &text)
    }

    fn from_json(origin: &str, text: &str) -> Result<Self> {
        let model: Self = serde_json::from_str(text).map_err(|e| EstimationError::BadModel {
            path: origin.to_string(),
            reason: e.to_string(),
        })?;
        let all = [model.m, model.p, model.n, model.q]
            .into_iter()
            .chain(model.b_coefficients);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err(EstimationError::BadModel {
                path: origin.to_string(),
                reason: "a coefficient is not a finite number".into(),
            });
        }
        Ok(model)
    }

    /// The model in `data/estimation_model.json`, compiled in.
    pub fn shipped() -> Self {
        Self::from_json("data/estimation_model.json (shipped)", SHIPPED_JSON)
            .expect("the shipped model is valid JSON (checked by a test)")
    }

    /// Writes the model as pretty JSON, atomically.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("model serialises");
        crate::sweep::write_atomic(path.as_ref(), &(text + "\n"))
    }

    /// A(τ1, τ2) of eq. 22.
    pub fn coefficient_a(&self, tau1: f64, tau2: f64) -> f64 {
        let x = tau2 / tau1;
        self.m * (self.p * x).exp() + self.n * (self.q * x).exp()
    }

    /// B(τ1, τ2) of eq. 23.
    pub fn coefficient_b(&self, tau1: f64, tau2: f64) -> f64 {
        monomials(tau1, tau2)
            .iter()
            .zip(&self.b_coefficients)
            .map(|(m, c)| m * c)
            .sum()
    }

    /// The estimated optimal a = A e^{B ωc} (eq. 21), with warnings when an input is outside
    /// the fitted ranges. Errors on non-finite or non-positive inputs.
    pub fn predict(&self, tau1: f64, tau2: f64, wc: f64) -> Result<(f64, Vec<ModelWarning>)> {
        crate::error::check_positive("tau1", tau1)?;
        crate::error::check_positive("tau2", tau2)?;
        crate::error::check_positive("wc", wc)?;
        let mut warnings = Vec::new();
        for (name, value, range) in [
            ("tau1", tau1, self.ranges.tau1),
            ("tau2", tau2, self.ranges.tau2),
            ("wc", wc, self.ranges.wc),
        ] {
            if value < range[0] || value > range[1] {
                warnings.push(ModelWarning::OutsideFittedRange { name, value, range });
            }
        }
        let a = self.coefficient_a(tau1, tau2) * (self.coefficient_b(tau1, tau2) * wc).exp();
        Ok((a, warnings))
    }
}

/// The 9 monomials of eq. 23 in the order p00, p10, p01, p20, p11, p02, p30, p21, p12.
fn monomials(tau1: f64, tau2: f64) -> [f64; 9] {
    let (x, y) = (tau2, tau1);
    [
        1.0,
        x,
        y,
        x * x,
        x * y,
        y * y,
        x * x * x,
        x * x * y,
        x * y * y,
    ]
}

fn r_squared(observed: &[f64], predicted: &[f64]) -> f64 {
    let mean = observed.iter().sum::<f64>() / observed.len() as f64;
    let ss_tot: f64 = observed.iter().map(|o| (o - mean).powi(2)).sum();
    let ss_res: f64 = observed
        .iter()
        .zip(predicted)
        .map(|(o, p)| (o - p).powi(2))
        .sum();
    if ss_tot == 0.0 {
        if ss_res == 0.0 {
            1.0
        } else {
            f64::NEG_INFINITY
        }
    } else {
        1.0 - ss_res / ss_tot
    }
}

/// Fits y = A e^{B x} (y > 0) by linear least squares on ln y = ln A + B x.
pub fn fit_exponential(x: &[f64], y: &[f64]) -> Result<(f64, f64)> {
    if x.len() < 2 || y.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return Err(EstimationError::Fit(
            "eq. 21 needs at least 2 crossover frequencies with a positive a".into(),
        ));
    }
    let n = x.len() as f64;
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let (mx, my) = (x.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx == 0.0 {
        return Err(EstimationError::Fit(
            "eq. 21 needs at least 2 distinct crossover frequencies".into(),
        ));
    }
    let sxy: f64 = x.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    Ok(((my - b * mx).exp(), b))
}

/// Fits y = M e^{P x} + N e^{Q x} (P < Q), y > 0, by relative least squares: (M, N) linear for
/// given (P, Q),
/// (P, Q) by a grid search then Nelder–Mead, with Q − P ≥ 0.8/max|x| so that the two terms stay
/// distinct. Returns (M, P, N, Q).
pub fn fit_two_exponentials(x: &[f64], y: &[f64]) -> Result<(f64, f64, f64, f64)> {
    if x.len() < 4 {
        return Err(EstimationError::Fit(
            "eq. 22 needs at least 4 plants".into(),
        ));
    }
    if y.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(EstimationError::Fit(
            "eq. 22 needs A > 0 for every plant".into(),
        ));
    }
    let x_max = x.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    // Linear part: returns (sse, M, N) for exponents (P, Q).
    // Relative least squares, Σ((y − f)/y)²: A spans orders of magnitude across the plants
    // (a ≈ 370 at τ1 = 90, τ2 = 11000, ωc = 34), and plain least squares would fit only the
    // largest values.
    let solve = |p: f64, q: f64| -> (f64, f64, f64) {
        let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (xi, yi) in x.iter().zip(y) {
            let (u, v) = ((p * xi).exp() / yi, (q * xi).exp() / yi);
            s11 += u * u;
            s12 += u * v;
            s22 += v * v;
            r1 += u;
            r2 += v;
        }
        let det = s11 * s22 - s12 * s12;
        if det.abs() <= 1e-12 * (s11 * s22).abs() || !det.is_finite() {
            return (f64::INFINITY, 0.0, 0.0);
        }
        let m = (s22 * r1 - s12 * r2) / det;
        let n = (s11 * r2 - s12 * r1) / det;
        let sse = x
            .iter()
            .zip(y)
            .map(|(xi, yi)| ((yi - m * (p * xi).exp() - n * (q * xi).exp()) / yi).powi(2))
            .sum::<f64>();
        (if sse.is_finite() { sse } else { f64::INFINITY }, m, n)
    };
    // Exponents scaled so that |P x| ≤ 8 over the data.
    let limit = 8.0 / x_max;
    let steps = 80;
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..=steps {
        for j in (i + 1)..=steps {
            let p = -limit + 2.0 * limit * i as f64 / steps as f64;
            let q = -limit + 2.0 * limit * j as f64 / steps as f64;
            if q - p < limit / 10.0 {
                continue;
            }
            let (sse, _, _) = solve(p, q);
            if sse < best.0 {
                best = (sse, p, q);
            }
        }
    }
    if !best.0.is_finite() {
        return Err(EstimationError::Fit("eq. 22: no finite fit found".into()));
    }
    // Nearly equal exponents make M and N huge and of opposite sign (the fit then degenerates
    // into x·e^{Px} with catastrophic cancellation), so the exponents are kept apart.
    let min_gap = limit / 10.0;
    let objective = |v: [f64; 2]| {
        if v[1] - v[0] < min_gap {
            f64::INFINITY
        } else {
            solve(v[0], v[1]).0
        }
    };
    let [p, q] = nelder_mead(
        objective,
        [best.1, best.2],
        0.5 * limit / steps as f64 * 2.0,
    );
    let (_, m, n) = solve(p, q);
    Ok(if p < q { (m, p, n, q) } else { (n, q, m, p) })
}

/// A small Nelder–Mead minimiser in two dimensions.
fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], scale: f64) -> [f64; 2] {
    let mut s = [
        start,
        [start[0] + scale, start[1]],
        [start[0], start[1] + scale],
    ];
    let mut v = s.map(&f);
    for _ in 0..2000 {
        let mut idx = [0, 1, 2];
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        s = idx.map(|i| s[i]);
        v = idx.map(|i| v[i]);
        if (v[2] - v[0]).abs() <= 1e-15 * v[0].abs().max(1e-300) {
            break;
        }
        let c = [(s[0][0] + s[1][0]) / 2.0, (s[0][1] + s[1][1]) / 2.0];
        let at = |t: f64| [c[0] + t * (s[2][0] - c[0]), c[1] + t * (s[2][1] - c[1])];
        let r = at(-1.0);
        let fr = f(r);
        if fr < v[0] {
            let e = at(-2.0);
            let fe = f(e);
            (s[2], v[2]) = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < v[1] {
            (s[2], v[2]) = (r, fr);
        } else {
            let k = at(0.5);
            let fk = f(k);
            if fk < v[2] {
                (s[2], v[2]) = (k, fk);
            } else {
                for i in 1..3 {
                    s[i] = [(s[0][0] + s[i][0]) / 2.0, (s[0][1] + s[i][1]) / 2.0];
                    v[i] = f(s[i]);
                }
            }
        }
    }
    s[0]
}

/// Linear least squares for the 9 coefficients of eq. 23 (SVD, columns scaled to unit norm).
pub fn fit_cubic_b(tau1: &[f64], tau2: &[f64], b: &[f64]) -> Result<[f64; 9]> {
    let rows = b.len();
    if rows < 9 {
        return Err(EstimationError::Fit(format!(
            "eq. 23 has 9 coefficients but only {rows} plants"
        )));
    }
    let mut design = nalgebra::DMatrix::<f64>::zeros(rows, 9);
    for r in 0..rows {
        for (c, m) in monomials(tau1[r], tau2[r]).iter().enumerate() {
            design[(r, c)] = *m;
        }
    }
    let norms: Vec<f64> = (0..9)
        .map(|c| design.column(c).norm().max(1e-300))
        .collect();
    for (c, norm) in norms.iter().enumerate() {
        design.column_mut(c).scale_mut(1.0 / norm);
    }
    let rhs = nalgebra::DVector::from_column_slice(b);
    let svd = design.svd(true, true);
    let sol = svd
        .solve(&rhs, 1e-14)
        .map_err(|e| EstimationError::Fit(format!("eq. 23 least squares: {e}")))?;
    let mut out = [0.0; 9];
    for c in 0..9 {
        out[c] = sol[c] / norms[c];
    }
    Ok(out)
}

/// One observation of the fit: a plant, a crossover and the median optimal a over φm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    pub tau1: f64,
    pub tau2: f64,
    pub wc: f64,
    pub a: f64,
}

/// ln of the model's a for coefficients θ = [M, P, N, Q, p00 … p12] (NaN when A ≤ 0).
fn ln_model(theta: &[f64; 13], o: &Observation) -> f64 {
    let x = o.tau2 / o.tau1;
    let a = theta[0] * (theta[1] * x).exp() + theta[2] * (theta[3] * x).exp();
    let b: f64 = monomials(o.tau1, o.tau2)
        .iter()
        .zip(&theta[4..])
        .map(|(m, c)| m * c)
        .sum();
    if a > 0.0 {
        a.ln() + b * o.wc
    } else {
        f64::NAN
    }
}

/// Stage 4: Levenberg–Marquardt on Σ (ln a_model − ln a)² over all 13 coefficients, with the
/// Jacobian's columns scaled to unit norm (Marquardt's scaling; the monomials span 12 decades).
fn refine_jointly(start: [f64; 13], data: &[Observation], weights: &[f64]) -> [f64; 13] {
    let cost = |t: &[f64; 13]| -> f64 {
        let c: f64 = data
            .iter()
            .zip(weights)
            .map(|(o, w)| w * (ln_model(t, o) - o.a.ln()).powi(2))
            .sum();
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    };
    let mut theta = start;
    let mut current = cost(&theta);
    let mut damping: f64 = 1e-3;
    for _ in 0..200 {
        let rows = data.len();
        let mut jac = nalgebra::DMatrix::<f64>::zeros(rows + 13, 13);
        let mut rhs = nalgebra::DVector::<f64>::zeros(rows + 13);
        for (r, (o, w)) in data.iter().zip(weights).enumerate() {
            let x = o.tau2 / o.tau1;
            let (ep, eq) = ((theta[1] * x).exp(), (theta[3] * x).exp());
            let a = theta[0] * ep + theta[2] * eq;
            let sw = w.sqrt();
            jac[(r, 0)] = sw * ep / a;
            jac[(r, 1)] = sw * theta[0] * x * ep / a;
            jac[(r, 2)] = sw * eq / a;
            jac[(r, 3)] = sw * theta[2] * x * eq / a;
            for (c, m) in monomials(o.tau1, o.tau2).iter().enumerate() {
                jac[(r, 4 + c)] = sw * m * o.wc;
            }
            rhs[r] = sw * (o.a.ln() - ln_model(&theta, o));
        }
        let norms: Vec<f64> = (0..13)
            .map(|c| jac.rows(0, rows).column(c).norm().max(1e-300))
            .collect();
        let mut improved = false;
        for _ in 0..30 {
            let mut scaled = jac.clone();
            for (c, norm) in norms.iter().enumerate() {
                scaled.column_mut(c).scale_mut(1.0 / norm);
                for k in 0..13 {
                    scaled[(rows + k, c)] = if k == c { damping.sqrt() } else { 0.0 };
                }
            }
            let Ok(step) = scaled.svd(true, true).solve(&rhs, 1e-15) else {
                break;
            };
            let mut trial = theta;
            for c in 0..13 {
                trial[c] += step[c] / norms[c];
            }
            let value = cost(&trial);
            if value < current {
                let gain = (current - value) / current.max(1e-300);
                theta = trial;
                current = value;
                damping = (damping / 3.0).max(1e-12);
                improved = gain > 1e-13;
                break;
            }
            damping *= 4.0;
            if damping > 1e12 {
                break;
            }
        }
        if !improved {
            break;
        }
    }
    theta
}

/// Residual (in ln a) beyond which the joint fit's Huber loss turns linear: 0.1, i.e. ~10 %.
pub const HUBER_DELTA: f64 = 0.1;

/// Stage 4 with a Huber loss on the ln a residuals, by iteratively reweighted least squares:
/// the few cells near the FOPI limit (τ1 = 90, large τ2, ωc = 34, where a rises towards the
/// search bound much faster than any exponential in ωc) would otherwise dictate the fit.
fn refine_robustly(start: [f64; 13], data: &[Observation]) -> [f64; 13] {
    let mut weights = vec![1.0; data.len()];
    let mut theta = refine_jointly(start, data, &weights);
    for _ in 0..10 {
        for (w, o) in weights.iter_mut().zip(data) {
            let r = (ln_model(&theta, o) - o.a.ln()).abs();
            *w = if r <= HUBER_DELTA {
                1.0
            } else {
                HUBER_DELTA / r
            };
        }
        theta = refine_jointly(theta, data, &weights);
    }
    theta
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// Grid values as integer keys (µ-units), so that cells group exactly.
fn key(v: f64) -> i64 {
    (v * 1e6).round() as i64
}

/// Eq. 21 fitted to one plant: a = A e^{B ωc} on the φm-median a of its cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantFit {
    pub tau1: f64,
    pub tau2: f64,
    /// A of eq. 21.
    pub a_coef: f64,
    /// B of eq. 21 (s/rad).
    pub b_coef: f64,
}

/// Stage 1 of the fit (eq. 21 per plant), shared by `fit` and the report's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantFits {
    pub plants: Vec<PlantFit>,
    /// Every (plant, ωc) cell used, with its φm-median a.
    pub observations: Vec<Observation>,
    /// Cells left out because at least half of their φm sit at the search bound.
    pub cells_left_out: usize,
    /// Points whose a is at the search bound (within 0.1 % of `a_max`).
    pub points_at_bound: usize,
    /// R² of ln(median a) against ln A + B ωc, pooled over plants, and for the worst plant.
    pub r2_pooled: f64,
    pub r2_worst_plant: f64,
}

/// Stage 1: groups `(τ1, τ2, ωc, a)` points (a > 0 finite) into (plant, ωc) cells, takes the
/// median a over φm of each cell, censors cells where at least half of the points are at the
/// search bound `a_max` (their median is only known to be ≥ a_max), and fits eq. 21 to every
/// plant with at least `min_cells` cells (plants with fewer are skipped). A plant that cannot be
/// fitted is an error naming it.
pub fn fit_plants(
    points: impl IntoIterator<Item = (f64, f64, f64, f64)>,
    a_max: f64,
    min_cells: usize,
) -> Result<PlantFits> {
    let at_bound = |a: f64| a >= 0.999 * a_max;
    // plant → ωc → optima over φm
    let mut per_plant: BTreeMap<(i64, i64), BTreeMap<i64, Vec<f64>>> = BTreeMap::new();
    let mut points_at_bound = 0;
    for (tau1, tau2, wc, a) in points {
        points_at_bound += usize::from(at_bound(a));
        per_plant
            .entry((key(tau1), key(tau2)))
            .or_default()
            .entry(key(wc))
            .or_default()
            .push(a);
    }
    let mut fits = PlantFits {
        plants: Vec::new(),
        observations: Vec::new(),
        cells_left_out: 0,
        points_at_bound,
        r2_pooled: f64::NAN,
        r2_worst_plant: f64::INFINITY,
    };
    let (mut all_obs, mut all_pred) = (vec![], vec![]);
    for (&(k1, k2), by_wc) in &mut per_plant {
        let (tau1, tau2) = (k1 as f64 / 1e6, k2 as f64 / 1e6);
        let (mut wcs, mut medians) = (vec![], vec![]);
        for (&kw, values) in by_wc.iter_mut() {
            if 2 * values.iter().filter(|&&a| at_bound(a)).count() >= values.len() {
                fits.cells_left_out += 1;
                continue;
            }
            wcs.push(kw as f64 / 1e6);
            medians.push(median(values));
        }
        if wcs.len() < min_cells {
            continue;
        }
        let (a, b) = fit_exponential(&wcs, &medians)
            .map_err(|e| EstimationError::Fit(format!("plant tau1={tau1}, tau2={tau2}: {e}")))?;
        let ln_obs: Vec<f64> = medians.iter().map(|v| v.ln()).collect();
        let ln_pred: Vec<f64> = wcs.iter().map(|w| a.ln() + b * w).collect();
        fits.r2_worst_plant = fits.r2_worst_plant.min(r_squared(&ln_obs, &ln_pred));
        all_obs.extend(&ln_obs);
        all_pred.extend(ln_pred);
        for (&wc, &a) in wcs.iter().zip(&medians) {
            fits.observations.push(Observation { tau1, tau2, wc, a });
        }
        fits.plants.push(PlantFit {
            tau1,
            tau2,
            a_coef: a,
            b_coef: b,
        });
    }
    if all_obs.len() >= 2 {
        fits.r2_pooled = r_squared(&all_obs, &all_pred);
    }
    Ok(fits)
}

/// Eq. 22, A = M e^{P τ2/τ1} + N e^{Q τ2/τ1}, with `c` = [M, P, N, Q].
pub fn eq22(c: &[f64; 4], ratio: f64) -> f64 {
    c[0] * (c[1] * ratio).exp() + c[2] * (c[3] * ratio).exp()
}

/// Eq. 23, B(τ1, τ2), with `c` = [p00, p10, p01, p20, p11, p02, p30, p21, p12].
pub fn eq23(c: &[f64; 9], tau1: f64, tau2: f64) -> f64 {
    monomials(tau1, tau2)
        .iter()
        .zip(c)
        .map(|(x, c)| x * c)
        .sum()
}

/// Stage 2: eq. 22 fitted to the plants' A, with its R².
pub fn fit_eq22(plants: &[PlantFit]) -> Result<([f64; 4], f64)> {
    let ratio: Vec<f64> = plants.iter().map(|f| f.tau2 / f.tau1).collect();
    let a_of: Vec<f64> = plants.iter().map(|f| f.a_coef).collect();
    let (m, p, n, q) = fit_two_exponentials(&ratio, &a_of)?;
    let c = [m, p, n, q];
    let pred: Vec<f64> = ratio.iter().map(|&x| eq22(&c, x)).collect();
    Ok((c, r_squared(&a_of, &pred)))
}

/// Stage 3: eq. 23 fitted to the plants' B, with its R².
pub fn fit_eq23(plants: &[PlantFit]) -> Result<([f64; 9], f64)> {
    let t1: Vec<f64> = plants.iter().map(|f| f.tau1).collect();
    let t2: Vec<f64> = plants.iter().map(|f| f.tau2).collect();
    let b_of: Vec<f64> = plants.iter().map(|f| f.b_coef).collect();
    let c = fit_cubic_b(&t1, &t2, &b_of)?;
    let pred: Vec<f64> = plants.iter().map(|f| eq23(&c, f.tau1, f.tau2)).collect();
    Ok((c, r_squared(&b_of, &pred)))
}

/// [`fit_with_bound`] for sweeps searched over the paper's range (a_max = 500).
pub fn fit(records: &[CsvRecord]) -> Result<EstimationModel> {
    fit_with_bound(records, crate::search::SearchConfig::default().a_max)
}

/// Fits eqs. 21–23 to the branch optima of sweep records (rows with status ok and a finite
/// branch a; see the module docs for the method). `a_max` is the upper end of the sweep's
/// search: an optimum within 0.1 % of it is censored (the true optimum is ≥ a_max), which the
/// median over φm tolerates as long as fewer than half of a cell's points are censored; cells
/// with more are left out and counted in [`FitStats::cells_at_bound`].
pub fn fit_with_bound(records: &[CsvRecord], a_max: f64) -> Result<EstimationModel> {
    if records.iter().any(|r| !r.has_branch) {
        return Err(EstimationError::Fit(
            "the sweep CSV has no a_branch column (written before the branch optimum existed); \
             re-run `fopid sweep`"
                .into(),
        ));
    }
    let used: Vec<&CsvRecord> = records
        .iter()
        .filter(|r| r.status == Status::Ok && r.a_branch.is_finite() && r.a_branch > 0.0)
        .collect();
    let skipped = records.len() - used.len();
    if used.is_empty() {
        return Err(EstimationError::Fit(
            "the sweep has no ok rows with a branch optimum".into(),
        ));
    }
    let stage1 = fit_plants(
        used.iter().map(|r| (r.tau1, r.tau2, r.wc, r.a_branch)),
        a_max,
        0,
    )?;
    let (eq22_coefficients, r2_stage2) = fit_eq22(&stage1.plants)?;
    let (b_coefficients, r2_stage3) = fit_eq23(&stage1.plants)?;
    let data = &stage1.observations;
    let [m, p, n, q] = eq22_coefficients;
    let mut staged = [0.0; 13];
    staged[..4].copy_from_slice(&[m, p, n, q]);
    staged[4..].copy_from_slice(&b_coefficients);
    let ln_data: Vec<f64> = data.iter().map(|o| o.a.ln()).collect();
    let r2_of = |theta: &[f64; 13]| {
        let pred: Vec<f64> = data.iter().map(|o| ln_model(theta, o)).collect();
        r_squared(&ln_data, &pred)
    };
    let r2_staged = r2_of(&staged);
    let joint = refine_robustly(staged, data);
    let span = |f: &dyn Fn(&CsvRecord) -> f64| {
        used.iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| {
                [r[0].min(f(x)), r[1].max(f(x))]
            })
    };
    let mut b_final = [0.0; 9];
    b_final.copy_from_slice(&joint[4..]);
    let mut model = EstimationModel {
        m: joint[0],
        p: joint[1],
        n: joint[2],
        q: joint[3],
        b_coefficients: b_final,
        ranges: FittedRanges {
            tau1: span(&|r| r.tau1),
            tau2: span(&|r| r.tau2),
            wc: span(&|r| r.wc),
            pm: span(&|r| r.pm),
        },
        stats: FitStats {
            r2_stage1_pooled: stage1.r2_pooled,
            r2_stage1_worst_plant: stage1.r2_worst_plant,
            r2_stage2,
            r2_stage3,
            r2_staged,
            r2_final: r2_of(&joint),
            worst_rel_error_median: f64::NAN,
            median_rel_error_median: f64::NAN,
            p95_rel_error_median: f64::NAN,
            worst_rel_error_points: f64::NAN,
            median_rel_error_points_floor: f64::NAN,
            p95_rel_error_points_floor: f64::NAN,
            median_rel_error_points: f64::NAN,
            p95_rel_error_points: f64::NAN,
            points_used: used.len(),
            points_skipped: skipped,
            points_at_bound: stage1.points_at_bound,
            cells_at_bound: stage1.cells_left_out,
        },
    };
    let predict = |t1: f64, t2: f64, w: f64| {
        model.coefficient_a(t1, t2) * (model.coefficient_b(t1, t2) * w).exp()
    };
    let mut median_errors: Vec<f64> = data
        .iter()
        .map(|o| (predict(o.tau1, o.tau2, o.wc) / o.a - 1.0).abs())
        .collect();
    median_errors.sort_by(f64::total_cmp);
    // Cells left out (at the bound) are absent here, so their points are not counted.
    let cells: std::collections::HashMap<(i64, i64, i64), f64> = data
        .iter()
        .map(|o| ((key(o.tau1), key(o.tau2), key(o.wc)), o.a))
        .collect();
    let cell_median = |r: &CsvRecord| cells.get(&(key(r.tau1), key(r.tau2), key(r.wc))).copied();
    let mut point_errors = Vec::new();
    let mut floor_errors = Vec::new();
    for r in &used {
        if let Some(median) = cell_median(r) {
            point_errors.push((predict(r.tau1, r.tau2, r.wc) / r.a_branch - 1.0).abs());
            floor_errors.push((median / r.a_branch - 1.0).abs());
        }
    }
    point_errors.sort_by(f64::total_cmp);
    floor_errors.sort_by(f64::total_cmp);
    let st = &mut model.stats;
    st.worst_rel_error_median = *median_errors.last().expect("non-empty");
    st.median_rel_error_median = percentile(&median_errors, 0.5);
    st.p95_rel_error_median = percentile(&median_errors, 0.95);
    st.worst_rel_error_points = *point_errors.last().expect("non-empty");
    st.median_rel_error_points = percentile(&point_errors, 0.5);
    st.p95_rel_error_points = percentile(&point_errors, 0.95);
    st.median_rel_error_points_floor = percentile(&floor_errors, 0.5);
    st.p95_rel_error_points_floor = percentile(&floor_errors, 0.95);
    Ok(model)
}
