//! Exact responses of the continuous closed loop (no approximation of s^α), by numerical inverse
//! Laplace transform of Y(s) = C G/(1 + C G)/s (unit reference step) and
//! Y(s) = −G/(1 + C G)/s (unit load step, as an equivalent current subtracted from i_q, eq. 25).
//!
//! # Methods and accuracy
//!
//! * The default, [`Method::DeHoog`], is the method of de Hoog, Knight & Stokes (1982): the
//!   Fourier series of the Bromwich integral on the line Re s = γ, accelerated by a continued
//!   fraction built with the quotient–difference algorithm. The line lies to the right of every
//!   singularity, so lightly damped closed-loop poles and the branch cut of s^α on the negative
//!   real axis need no special care. Times are grouped by octave below the largest time; each group
//!   gets its own period (T = largest time of the group) and one table of 2·M+1 = 81 samples of
//!   Y(s), so 1000 time points cost a few hundred evaluations of Y. The discretisation error is set
//!   to ~1e-12 (γ = 12·ln 10/(2T)), and round-off is amplified by at most e^{γT} ≈ 1e6, i.e. the
//!   result carries ~1e-10 absolute error on a unit step. Measured (`tests/reference_inverse.rs`,
//!   0–1 s, 1 ms grid): 40 vs 80 terms differ by 5e-10 on C1 and C3; against the fixed Talbot
//!   method with 48 nodes the difference is 1.8e-8 on C1 and 4.4e-6 on C3 (Talbot's own error);
//!   closed forms (first order, lightly damped second order, 1/(s(√s+1))) are met to < 1e-10.
//!   1000 time points on 0–1 s take ~0.5 ms (release).
//! * [`Method::Talbot`] is the fixed Talbot contour of Abate & Valkó (2004), r = 2M/(5t). Its
//!   contour only reaches |Im s| < rπ, so poles with a large imaginary part relative to their
//!   damping fall outside it at large t: ~3e-6 on C1 with 32 nodes, ~6e-4 on C3 with 32 and ~4e-6
//!   with 48; more than ~60 nodes loses digits to round-off in f64. It is kept as the independent
//!   second method for tests.
//!
//! Before inverting, the closed loop is checked for stability on the principal sheet by the
//! argument principle (see [`unstable_pole_count`]); an unstable loop gives [`Error::Unstable`].
//! At t = 0 the response is exactly 0 (both transforms are strictly proper).

use std::f64::consts::{FRAC_PI_2, PI};

use num_complex::Complex64;

use crate::error::{finite, positive};
use crate::tuning::{check_params, check_plant, controller_at, plant_at, PhaseTracker};
use crate::{Error, FopidParams, Plant, Result};

/// Which numerical inverse Laplace transform to use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// de Hoog–Knight–Stokes with `terms` = M (2M + 1 samples of F per octave of times).
    DeHoog { terms: usize },
    /// Fixed Talbot contour with `nodes` = M nodes per time point.
    Talbot { nodes: usize },
}

impl Default for Method {
    /// de Hoog with M = 40.
    fn default() -> Self {
        Method::DeHoog { terms: 40 }
    }
}

/// Speed (rpm) at each time in `times` (s, ≥ 0) for a unit reference step at t = 0.
pub fn step_response(params: &FopidParams, plant: &Plant, times: &[f64]) -> Result<Vec<f64>> {
    step_response_with(params, plant, times, Method::default())
}

/// Speed (rpm) at each time for a unit equivalent-current load step at t = 0 (zero reference).
pub fn load_response(params: &FopidParams, plant: &Plant, times: &[f64]) -> Result<Vec<f64>> {
    load_response_with(params, plant, times, Method::default())
}

/// [`step_response`] with an explicit method.
pub fn step_response_with(
    params: &FopidParams,
    plant: &Plant,
    times: &[f64],
    method: Method,
) -> Result<Vec<f64>> {
    check_loop(params, plant)?;
    let (p, g) = (*params, *plant);
    inverse_laplace(
        move |s| {
            let l = controller_at(&p, s) * plant_at(&g, s);
            l / (1.0 + l) / s
        },
        times,
        method,
    )
}

/// [`load_response`] with an explicit method.
pub fn load_response_with(
    params: &FopidParams,
    plant: &Plant,
    times: &[f64],
    method: Method,
) -> Result<Vec<f64>> {
    check_loop(params, plant)?;
    let (p, g) = (*params, *plant);
    inverse_laplace(
        move |s| {
            let gs = plant_at(&g, s);
            -gs / (1.0 + controller_at(&p, s) * gs) / s
        },
        times,
        method,
    )
}

fn check_loop(params: &FopidParams, plant: &Plant) -> Result<()> {
    check_params(params)?;
    check_plant(plant)?;
    match unstable_pole_count(params, plant)? {
        0 => Ok(()),
        n => Err(Error::Unstable(format!(
            "{n} closed-loop pole(s) with Re s ≥ 0 on the principal sheet for {params:?} with \
             {plant:?}"
        ))),
    }
}

/// Number of zeros of the characteristic function with Re s ≥ 0 (principal sheet).
///
/// With λ' = λ if Ki > 0 (else 0), the closed-loop poles are the zeros of
/// D(s) = s^λ'·s(s² + τ1 s + τ2) + K Kp (s^λ' + Ki + Kd s^{λ'+μ}), analytic in Re s > 0 with
/// D(0) > 0 and D(s) ~ s^{λ'+3} at infinity. By the argument principle on the right half-plane,
/// the count is ((λ'+3)·π/2 − Φ(∞))/π where Φ is the continuous phase of D(jω) from Φ(0) = 0.
/// Φ is tracked on a log grid with adaptive refinement. A result that is not close to an even
/// integer means a pole on (or extremely near) the imaginary axis and gives [`Error::Unstable`].
pub fn unstable_pole_count(params: &FopidParams, plant: &Plant) -> Result<usize> {
    check_params(params)?;
    check_plant(plant)?;
    let lam = if params.ki > 0.0 { params.lambda } else { 0.0 };
    let (k, kp, ki, kd, mu) = (plant.k, params.kp, params.ki, params.kd, params.mu);
    let (t1, t2) = (plant.tau1, plant.tau2);
    let d = move |w: f64| {
        let s = Complex64::new(0.0, w);
        let pw = |a: f64| Complex64::from_polar(w.powf(a), a * FRAC_PI_2);
        let sl = pw(lam);
        sl * s * (s * s + t1 * s + t2) + k * kp * (sl + ki + kd * pw(lam + mu))
    };
    // Frequencies beyond which D(jω) ≈ (jω)^{λ'+3}: well above every term's balance point.
    let scales = [
        t1,
        t2.sqrt(),
        (k * kp).cbrt(),
        (k * kp * ki.max(1e-300)).powf(1.0 / (3.0 + lam)),
        (k * kp * kd.max(1e-300)).powf(1.0 / (3.0 - mu)),
    ];
    let top = scales.iter().cloned().fold(0.0, f64::max);
    let low = scales.iter().cloned().fold(f64::INFINITY, f64::min);
    let (w_lo, mut w_hi) = (low * 1e-9, top * 1e3);
    let mut tracker = PhaseTracker::new(d, w_lo, 0.0);
    let steps = ((w_hi / w_lo).log10() * 40.0).ceil() as usize;
    let ratio = (w_hi / w_lo).powf(1.0 / steps as f64);
    for i in 1..=steps {
        let w = if i == steps {
            w_hi
        } else {
            w_lo * ratio.powi(i as i32)
        };
        if !tracker.advance(w) {
            return Err(Error::Unstable(format!(
                "the characteristic function is not finite at ω = {w} rad/s"
            )));
        }
    }
    // Continue until D/(jω)^{λ'+3} is close to 1, so that the remaining phase change is small.
    let asymptote = (lam + 3.0) * FRAC_PI_2;
    for _ in 0..60 {
        let ratio = tracker.value / Complex64::from_polar(w_hi.powf(lam + 3.0), asymptote);
        if (ratio - 1.0).norm() < 0.1 {
            break;
        }
        w_hi *= 2.0;
        if !tracker.advance(w_hi) {
            return Err(Error::Unstable("characteristic function overflow".into()));
        }
    }
    let rest = (tracker.value / Complex64::from_polar(1.0, asymptote)).arg();
    let phi_inf = tracker.phase - rest;
    let count = (asymptote - phi_inf) / PI;
    let rounded = count.round();
    if (count - rounded).abs() > 0.25 || rounded < 0.0 {
        return Err(Error::Unstable(format!(
            "closed-loop pole on or near the imaginary axis (argument-principle count {count:.3})"
        )));
    }
    Ok(rounded as usize)
}

fn check_times(times: &[f64]) -> Result<f64> {
    let mut t_max: f64 = 0.0;
    for &t in times {
        finite("time", t)?;
        if t < 0.0 {
            return Err(Error::OutOfRange {
                name: "time",
                value: t,
                expected: ">= 0 s",
            });
        }
        t_max = t_max.max(t);
    }
    Ok(t_max)
}

/// Numerical inverse Laplace transform f(t) of `transform` at each time (s, ≥ 0).
///
/// `transform` must be analytic for Re s > 0 with its singularities in Re s ≤ 0 (branch cuts only
/// on the negative real axis for [`Method::Talbot`]), and f must be bounded (no growth). At t = 0
/// the value returned is 0 (valid for strictly proper transforms, the only kind used here).
pub fn inverse_laplace(
    transform: impl Fn(Complex64) -> Complex64,
    times: &[f64],
    method: Method,
) -> Result<Vec<f64>> {
    let t_max = check_times(times)?;
    let mut out = vec![0.0; times.len()];
    match method {
        Method::Talbot { nodes } => {
            let (index, positive_times): (Vec<usize>, Vec<f64>) = times
                .iter()
                .enumerate()
                .filter(|(_, &t)| t > 0.0)
                .map(|(i, &t)| (i, t))
                .unzip();
            let contour = FixedTalbot::new(nodes, &positive_times)?;
            let mut values = vec![0.0; positive_times.len()];
            contour.invert(&transform, &mut values);
            for (i, v) in index.into_iter().zip(values) {
                out[i] = v;
            }
        }
        Method::DeHoog { terms } => {
            if !(2..=200).contains(&terms) {
                return Err(Error::InvalidArgument(format!(
                    "de Hoog terms must be in 2..=200, got {terms}"
                )));
            }
            if t_max == 0.0 {
                return Ok(out);
            }
            // Group positive times by octave below t_max (at most 60 groups).
            let mut groups: Vec<Vec<usize>> = vec![Vec::new(); 61];
            for (i, &t) in times.iter().enumerate() {
                if t > 0.0 {
                    let g = ((t_max / t).log2().floor() as usize).min(60);
                    groups[g].push(i);
                }
            }
            for idx in groups.iter().filter(|g| !g.is_empty()) {
                let period = idx.iter().map(|&i| times[i]).fold(0.0, f64::max);
                let table = DeHoogTable::new(&transform, period, terms);
                for &i in idx {
                    out[i] = table.eval(times[i]);
                }
            }
        }
    }
    for (&t, &v) in times.iter().zip(&out) {
        if !v.is_finite() {
            return Err(Error::Unstable(format!(
                "the inverse Laplace transform is not finite at t = {t} s"
            )));
        }
    }
    Ok(out)
}

/// Largest number of nodes of a [`FixedTalbot`] (beyond ~60, f64 round-off dominates anyway).
pub const MAX_TALBOT_NODES: usize = 200;

/// The fixed Talbot contour of Abate & Valkó (2004) precomputed for a set of times, so that one
/// inversion costs only evaluations of the transform:
/// f(t) ≈ (r/M)[½F(r)e^{rt} + Σ_{k=1}^{M−1} Re(e^{t s_k} F(s_k)(1 + jσ_k))], s_k = r z_k,
/// z_k = θ_k(cot θ_k + j), σ_k = θ_k + (θ_k cot θ_k − 1) cot θ_k, θ_k = kπ/M, r = 2M/(5t).
///
/// Because r·t = 2M/5 for every t, e^{t s_k} = e^{2M z_k/5} does not depend on t and is folded
/// into the weights. [`FixedTalbot::step_error`] goes further for the FOPID loop: s^α = r^α z^α,
/// so a whole response costs one complex power per node and one real power per time (this is
/// what makes the estimation sweep's ~5·10⁶ ITAE evaluations affordable).
#[derive(Debug, Clone)]
pub struct FixedTalbot {
    times: Vec<f64>,
    /// r(t) = 2M/(5t) and ln r(t) per time.
    scale: Vec<f64>,
    ln_scale: Vec<f64>,
    /// z_k, ln z_k and the weights (with e^{2M z_k/5} and the half weight of k = 0 folded in).
    z: Vec<Complex64>,
    ln_z: Vec<Complex64>,
    weight: Vec<Complex64>,
}

impl FixedTalbot {
    /// The contour with `nodes` = M nodes (2..=[`MAX_TALBOT_NODES`]) for `times` (each > 0).
    pub fn new(nodes: usize, times: &[f64]) -> Result<Self> {
        if !(2..=MAX_TALBOT_NODES).contains(&nodes) {
            return Err(Error::InvalidArgument(format!(
                "Talbot nodes must be in 2..={MAX_TALBOT_NODES}, got {nodes}"
            )));
        }
        for &t in times {
            positive("time (Talbot needs t > 0)", t)?;
        }
        let m = nodes as f64;
        let mut z = Vec::with_capacity(nodes);
        let mut weight = Vec::with_capacity(nodes);
        z.push(Complex64::new(1.0, 0.0));
        weight.push(Complex64::new(0.5 * (0.4 * m).exp(), 0.0));
        for k in 1..nodes {
            let theta = k as f64 * PI / m;
            let cot = theta.cos() / theta.sin();
            let zk = Complex64::new(theta * cot, theta);
            let sigma = theta + (theta * cot - 1.0) * cot;
            weight.push((zk * (0.4 * m)).exp() * Complex64::new(1.0, sigma));
            z.push(zk);
        }
        let scale: Vec<f64> = times.iter().map(|t| 0.4 * m / t).collect();
        Ok(Self {
            times: times.to_vec(),
            ln_scale: scale.iter().map(|r| r.ln()).collect(),
            scale,
            ln_z: z.iter().map(|v| v.ln()).collect(),
            z,
            weight,
        })
    }

    /// The times (s) the contour was built for.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Number of nodes M.
    pub fn nodes(&self) -> usize {
        self.z.len()
    }

    /// f(t) at every time for an arbitrary transform F.
    pub fn invert(&self, transform: impl Fn(Complex64) -> Complex64, out: &mut [f64]) {
        let m = self.z.len() as f64;
        for (o, &r) in out.iter_mut().zip(&self.scale) {
            let sum: f64 = self
                .z
                .iter()
                .zip(&self.weight)
                .map(|(z, w)| (w * transform(z * r)).re)
                .sum();
            *o = r / m * sum;
        }
    }

    /// The error e(t) = 1 − y(t) of the unit-step response of the FOPID loop at every time, from
    /// E(s) = q(s)/(s q(s) + K C(s)), q = s² + τ1 s + τ2 (exact: no approximation of s^α).
    /// The loop must be stable (Talbot's contour must enclose the closed-loop poles); check it
    /// with [`unstable_pole_count`]. Inputs are not validated here (hot loop).
    pub fn step_error(&self, params: &FopidParams, plant: &Plant, out: &mut [f64]) {
        let nodes = self.z.len();
        let m = nodes as f64;
        let (gk, t1, t2) = (plant.k, plant.tau1, plant.tau2);
        // Per node: K·Kp·Ki z^−λ and K·Kp·Kd z^μ (the only complex powers), as separate real
        // arrays so that the (t, node) loop below vectorises.
        let mut zr = [0.0; MAX_TALBOT_NODES];
        let mut zi = [0.0; MAX_TALBOT_NODES];
        let mut wr = [0.0; MAX_TALBOT_NODES];
        let mut wi = [0.0; MAX_TALBOT_NODES];
        let mut ir = [0.0; MAX_TALBOT_NODES];
        let mut ii = [0.0; MAX_TALBOT_NODES];
        let mut dr = [0.0; MAX_TALBOT_NODES];
        let mut di = [0.0; MAX_TALBOT_NODES];
        let ki_gain = gk * params.kp * params.ki;
        let kd_gain = gk * params.kp * params.kd;
        for k in 0..nodes {
            let integral = (self.ln_z[k] * -params.lambda).exp() * ki_gain;
            let derivative = (self.ln_z[k] * params.mu).exp() * kd_gain;
            (zr[k], zi[k]) = (self.z[k].re, self.z[k].im);
            (wr[k], wi[k]) = (self.weight[k].re, self.weight[k].im);
            (ir[k], ii[k]) = (integral.re, integral.im);
            (dr[k], di[k]) = (derivative.re, derivative.im);
        }
        let kp_gain = gk * params.kp;
        for (j, e) in out.iter_mut().enumerate().take(self.times.len()) {
            let r = self.scale[j];
            let r_int = (-params.lambda * self.ln_scale[j]).exp();
            let r_der = (params.mu * self.ln_scale[j]).exp();
            let mut acc = 0.0;
            for k in 0..nodes {
                let (sr, si) = (zr[k] * r, zi[k] * r);
                // K·C(s) = K Kp + K Kp Ki s^−λ + K Kp Kd s^μ.
                let cr = kp_gain + ir[k] * r_int + dr[k] * r_der;
                let ci = ii[k] * r_int + di[k] * r_der;
                // q = s (s + τ1) + τ2, den = s q + K C, E = q/den.
                let (ar, ai) = (sr + t1, si);
                let qr = sr * ar - si * ai + t2;
                let qi = sr * ai + si * ar;
                let der = sr * qr - si * qi + cr;
                let dei = sr * qi + si * qr + ci;
                // Re(w q / den) without a complex division.
                let nr = wr[k] * qr - wi[k] * qi;
                let ni = wr[k] * qi + wi[k] * qr;
                acc += (nr * der + ni * dei) / (der * der + dei * dei);
            }
            *e = acc * r / m;
        }
    }
}

/// The continued-fraction coefficients of de Hoog's method for one period T.
struct DeHoogTable {
    period: f64,
    gamma: f64,
    d: Vec<Complex64>,
}

impl DeHoogTable {
    fn new(f: &impl Fn(Complex64) -> Complex64, period: f64, m: usize) -> Self {
        // Discretisation (aliasing) error ~ e^{−2γT} = 1e-12 for a bounded f.
        let gamma = 12.0 * std::f64::consts::LN_10 / (2.0 * period);
        let n = 2 * m;
        let a: Vec<Complex64> = (0..=n)
            .map(|k| {
                let v = f(Complex64::new(gamma, k as f64 * PI / period));
                if k == 0 {
                    v / 2.0
                } else {
                    v
                }
            })
            .collect();
        // Quotient–difference table: q[r][i], e[r][i].
        let zero = Complex64::new(0.0, 0.0);
        let mut e_prev = vec![zero; n + 1];
        let mut q: Vec<Complex64> = (0..n).map(|i| a[i + 1] / a[i]).collect();
        let mut d = vec![zero; n + 1];
        d[0] = a[0];
        for r in 1..=m {
            let e: Vec<Complex64> = (0..=n - 2 * r)
                .map(|i| q[i + 1] - q[i] + e_prev[i + 1])
                .collect();
            d[2 * r - 1] = -q[0];
            d[2 * r] = -e[0];
            if r < m {
                q = (0..n - 2 * r).map(|i| q[i + 1] * e[i + 1] / e[i]).collect();
            }
            e_prev = e;
        }
        DeHoogTable { period, gamma, d }
    }

    fn eval(&self, t: f64) -> f64 {
        let d = &self.d;
        let n = d.len() - 1;
        let z = Complex64::cis(PI * t / self.period);
        let one = Complex64::new(1.0, 0.0);
        let (mut a_prev, mut a_cur) = (Complex64::new(0.0, 0.0), d[0]);
        let (mut b_prev, mut b_cur) = (one, one);
        for dn in &d[1..n] {
            let a_next = a_cur + dn * z * a_prev;
            let b_next = b_cur + dn * z * b_prev;
            (a_prev, a_cur, b_prev, b_cur) = (a_cur, a_next, b_cur, b_next);
        }
        // Remainder estimate for the tail of the continued fraction.
        let h = 0.5 * (one + (d[n - 1] - d[n]) * z);
        let rem = -h * (one - (one + d[n] * z / (h * h)).sqrt());
        let a_n = a_cur + rem * a_prev;
        let b_n = b_cur + rem * b_prev;
        (self.gamma * t).exp() / self.period * (a_n / b_n).re
    }
}

#[cfg(test)]
mod fixed_talbot_tests {
    use super::*;

    #[test]
    fn invert_matches_a_closed_form() {
        // F(s) = 1/(s (s + 1)) ↔ f(t) = 1 − e^{−t}.
        let times: Vec<f64> = (1..=50).map(|i| i as f64 * 0.1).collect();
        let contour = FixedTalbot::new(32, &times).unwrap();
        let mut out = vec![0.0; times.len()];
        contour.invert(|s| 1.0 / (s * (s + 1.0)), &mut out);
        for (t, f) in times.iter().zip(&out) {
            assert!((f - (1.0 - (-t).exp())).abs() < 1e-9, "t = {t}: {f}");
        }
    }

    #[test]
    fn step_error_matches_de_hoog_on_the_papers_c1() {
        let c1 = FopidParams {
            kp: 8.032,
            ki: 13.207,
            kd: 0.0076,
            lambda: 0.983,
            mu: 0.983,
        };
        let times: Vec<f64> = (1..=200).map(|i| i as f64 * 0.005).collect();
        let y = step_response(&c1, &Plant::PMSM, &times).unwrap();
        let contour = FixedTalbot::new(48, &times).unwrap();
        let mut e = vec![0.0; times.len()];
        contour.step_error(&c1, &Plant::PMSM, &mut e);
        let worst = y
            .iter()
            .zip(&e)
            .map(|(y, e)| (1.0 - y - e).abs())
            .fold(0.0, f64::max);
        // Documented accuracy of 48 nodes on C1: ~1e-8.
        assert!(worst < 1e-6, "max |e − (1 − y)| = {worst:e}");
    }

    #[test]
    fn bad_contours_are_refused() {
        assert!(FixedTalbot::new(1, &[1.0]).is_err());
        assert!(FixedTalbot::new(201, &[1.0]).is_err());
        assert!(FixedTalbot::new(32, &[0.0]).is_err());
        assert!(FixedTalbot::new(32, &[f64::NAN]).is_err());
    }
}
