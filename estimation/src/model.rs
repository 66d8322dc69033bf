//! The estimation model of the optimal a (paper section 3.2) and its fit to a sweep:
//!
//! * eq. 21, per plant: a = A e^{B ωc}, fitted to the mean optimal a over φm at each ωc;
//! * eq. 22: A(τ1, τ2) = M e^{P τ2/τ1} + N e^{Q τ2/τ1};
//! * eq. 23: B(τ1, τ2) = p00 + p10 τ2 + p01 τ1 + p20 τ2² + p11 τ2 τ1 + p02 τ1² + p30 τ2³
//!   + p21 τ2² τ1 + p12 τ2 τ1² (p10 multiplies τ2 and p01 τ1, as in the paper).
//!
//! Stage 1 is a nonlinear least-squares fit in a (log-linear start, then Gauss–Newton), stage 2
//! a variable-projection fit (M, N linear for given P, Q; P, Q by a grid then Nelder–Mead),
//! stage 3 linear least squares by SVD with column scaling (the raw monomials up to τ2³ ≈ 1e12
//! are badly scaled).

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

/// Goodness of fit of each stage and of the final model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitStats {
    /// Eq. 21: R² pooled over all plants (mean a per ωc against A e^{B ωc}).
    pub r2_stage1_pooled: f64,
    /// Eq. 21: the worst per-plant R².
    pub r2_stage1_worst_plant: f64,
    /// Eq. 22: R² of A against τ2/τ1.
    pub r2_stage2: f64,
    /// Eq. 23: R² of B against (τ1, τ2).
    pub r2_stage3: f64,
    /// Final model against the φm-mean optimal a: R² and worst |relative error|.
    pub r2_final_mean: f64,
    pub worst_rel_error_mean: f64,
    /// Final model against every individual optimal a of the sweep: worst |relative error|.
    pub worst_rel_error_points: f64,
    /// Design points used (status ok) and skipped.
    pub points_used: usize,
    pub points_skipped: usize,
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

/// Fits y = A e^{B x} by least squares in y: log-linear start, then Gauss–Newton.
pub fn fit_exponential(x: &[f64], y: &[f64]) -> Result<(f64, f64)> {
    if x.len() < 2 || y.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return Err(EstimationError::Fit(
            "eq. 21 needs at least 2 crossover frequencies with a positive mean a".into(),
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
    let mut b = sxy / sxx;
    let mut ln_a = my - b * mx;
    let sse = |ln_a: f64, b: f64| -> f64 {
        x.iter()
            .zip(y)
            .map(|(xi, yi)| (yi - (ln_a + b * xi).exp()).powi(2))
            .sum()
    };
    // Gauss–Newton in (ln A, B) with step halving.
    for _ in 0..50 {
        let (mut j11, mut j12, mut j22, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (xi, yi) in x.iter().zip(y) {
            let f = (ln_a + b * xi).exp();
            let r = yi - f;
            let (d1, d2) = (f, f * xi);
            j11 += d1 * d1;
            j12 += d1 * d2;
            j22 += d2 * d2;
            g1 += d1 * r;
            g2 += d2 * r;
        }
        let det = j11 * j22 - j12 * j12;
        if det.abs() < 1e-300 {
            break;
        }
        let (s1, s2) = ((j22 * g1 - j12 * g2) / det, (j11 * g2 - j12 * g1) / det);
        let base = sse(ln_a, b);
        let mut t = 1.0;
        while t > 1e-6 && sse(ln_a + t * s1, b + t * s2) > base {
            t *= 0.5;
        }
        if t <= 1e-6 {
            break;
        }
        ln_a += t * s1;
        b += t * s2;
        if (t * s1).abs() < 1e-14 && (t * s2).abs() < 1e-14 {
            break;
        }
    }
    Ok((ln_a.exp(), b))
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

/// (ωc, sum of optimal a over φm, count) for one plant and crossover.
type WcSum = (f64, f64, usize);

/// Fits eqs. 21–23 to sweep records (only `ok` rows are used).
pub fn fit(records: &[CsvRecord]) -> Result<EstimationModel> {
    let used: Vec<&CsvRecord> = records
        .iter()
        .filter(|r| r.status == Status::Ok && r.a_opt.is_finite() && r.a_opt > 0.0)
        .collect();
    let skipped = records.len() - used.len();
    if used.is_empty() {
        return Err(EstimationError::Fit("the sweep has no ok rows".into()));
    }
    let key = |v: f64| (v * 1e6).round() as i64;
    // plant → ωc → (sum of a, count)
    let mut per_plant: BTreeMap<(i64, i64), BTreeMap<i64, WcSum>> = BTreeMap::new();
    for r in &used {
        let e = per_plant
            .entry((key(r.tau1), key(r.tau2)))
            .or_default()
            .entry(key(r.wc))
            .or_insert((r.wc, 0.0, 0));
        e.1 += r.a_opt;
        e.2 += 1;
    }
    let (mut t1s, mut t2s, mut a_coef, mut b_coef) = (vec![], vec![], vec![], vec![]);
    let (mut all_obs, mut all_pred, mut worst_plant_r2) = (vec![], vec![], f64::INFINITY);
    for (&(k1, k2), by_wc) in &per_plant {
        let (tau1, tau2) = (k1 as f64 / 1e6, k2 as f64 / 1e6);
        let wcs: Vec<f64> = by_wc.values().map(|v| v.0).collect();
        let means: Vec<f64> = by_wc.values().map(|v| v.1 / v.2 as f64).collect();
        let (a, b) = fit_exponential(&wcs, &means)
            .map_err(|e| EstimationError::Fit(format!("plant tau1={tau1}, tau2={tau2}: {e}")))?;
        let pred: Vec<f64> = wcs.iter().map(|w| a * (b * w).exp()).collect();
        worst_plant_r2 = worst_plant_r2.min(r_squared(&means, &pred));
        all_obs.extend(&means);
        all_pred.extend(pred);
        t1s.push(tau1);
        t2s.push(tau2);
        a_coef.push(a);
        b_coef.push(b);
    }
    let ratio: Vec<f64> = t1s.iter().zip(&t2s).map(|(t1, t2)| t2 / t1).collect();
    let (m, p, n, q) = fit_two_exponentials(&ratio, &a_coef)?;
    let a_pred: Vec<f64> = ratio
        .iter()
        .map(|x| m * (p * x).exp() + n * (q * x).exp())
        .collect();
    let b_coefficients = fit_cubic_b(&t1s, &t2s, &b_coef)?;
    let b_pred: Vec<f64> = t1s
        .iter()
        .zip(&t2s)
        .map(|(t1, t2)| {
            monomials(*t1, *t2)
                .iter()
                .zip(&b_coefficients)
                .map(|(x, c)| x * c)
                .sum()
        })
        .collect();
    let span = |f: &dyn Fn(&CsvRecord) -> f64| {
        used.iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| {
                [r[0].min(f(x)), r[1].max(f(x))]
            })
    };
    let mut model = EstimationModel {
        m,
        p,
        n,
        q,
        b_coefficients,
        ranges: FittedRanges {
            tau1: span(&|r| r.tau1),
            tau2: span(&|r| r.tau2),
            wc: span(&|r| r.wc),
            pm: span(&|r| r.pm),
        },
        stats: FitStats {
            r2_stage1_pooled: r_squared(&all_obs, &all_pred),
            r2_stage1_worst_plant: worst_plant_r2,
            r2_stage2: r_squared(&a_coef, &a_pred),
            r2_stage3: r_squared(&b_coef, &b_pred),
            r2_final_mean: f64::NAN,
            worst_rel_error_mean: f64::NAN,
            worst_rel_error_points: f64::NAN,
            points_used: used.len(),
            points_skipped: skipped,
        },
    };
    let predict = |t1: f64, t2: f64, w: f64| {
        model.coefficient_a(t1, t2) * (model.coefficient_b(t1, t2) * w).exp()
    };
    let (mut obs, mut pred, mut worst_mean) = (vec![], vec![], 0.0_f64);
    for (&(k1, k2), by_wc) in &per_plant {
        for v in by_wc.values() {
            let mean = v.1 / v.2 as f64;
            let est = predict(k1 as f64 / 1e6, k2 as f64 / 1e6, v.0);
            worst_mean = worst_mean.max(((est - mean) / mean).abs());
            obs.push(mean);
            pred.push(est);
        }
    }
    let worst_points = used
        .iter()
        .map(|r| ((predict(r.tau1, r.tau2, r.wc) - r.a_opt) / r.a_opt).abs())
        .fold(0.0, f64::max);
    model.stats.r2_final_mean = r_squared(&obs, &pred);
    model.stats.worst_rel_error_mean = worst_mean;
    model.stats.worst_rel_error_points = worst_points;
    Ok(model)
}
