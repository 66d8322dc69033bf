//! General numerics of the fit, nothing specific to the model: R², exponential fits by linear
//! and relative least squares, a two-dimensional Nelder–Mead, percentiles and the median.

use crate::{EstimationError, Result};

pub(crate) fn r_squared(observed: &[f64], predicted: &[f64]) -> f64 {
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
pub(crate) fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], scale: f64) -> [f64; 2] {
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

pub(crate) fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

pub(crate) fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}
