//! The fit pipeline: stage 1 (eq. 21 per plant on φm-medians, censoring at the search bound),
//! stages 2 and 3 (eqs. 22 and 23 on the plants' A and B), stage 4 (all 13 coefficients
//! jointly, Huber loss), assembled by [`fit_with_bound`].

use std::collections::BTreeMap;

use crate::search::Status;
use crate::sweep::CsvRecord;
use crate::{EstimationError, Result};

use super::estimation_model::{EstimationModel, FitStats, FittedRanges};
use super::numerics::{fit_exponential, fit_two_exponentials, median, r_squared};
use super::stats::fill_error_stats;

/// The 9 monomials of eq. 23 in the order p00, p10, p01, p20, p11, p02, p30, p21, p12.
pub(crate) fn monomials(tau1: f64, tau2: f64) -> [f64; 9] {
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
pub(crate) fn ln_model(theta: &[f64; 13], o: &Observation) -> f64 {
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
pub(crate) fn refine_jointly(start: [f64; 13], data: &[Observation], weights: &[f64]) -> [f64; 13] {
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
pub(crate) fn refine_robustly(start: [f64; 13], data: &[Observation]) -> [f64; 13] {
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

/// Grid values as integer keys (µ-units), so that cells group exactly.
pub(crate) fn key(v: f64) -> i64 {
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
    fill_error_stats(&mut model, data, &used);
    Ok(model)
}
