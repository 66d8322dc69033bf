//! The fast ITAE engine: the error e(t) = 1 − y(t) of the unit-step response of the continuous
//! loop C·G (no approximation of s^λ) at all time points at once, by the fixed Talbot inverse
//! Laplace transform of E(s) = 1/(s (1 + C(s) G(s))), and its ITAE ∫₀ᵀ t |e(t)| dt.
//!
//! Why it is fast. Talbot's nodes for time t are s_k = (2M/(5t)) z_k with z_k fixed
//! (Abate–Valkó), so e^{t s_k} and the weights do not depend on t, and
//! s_k^λ = (2M/(5t))^λ z_k^λ: one complex power per node and one real power per time point per
//! evaluation; everything else is a few multiplications and one complex division per
//! (t, node). With E(s) = q(s)/(s q(s) + K C(s)), q = s² + τ1 s + τ2, G never needs a division.
//!
//! The ITAE uses the trapezoidal rule on t|e(t)|, split at the (linearly interpolated) zero
//! crossings of e so that the kinks of |e| cost no accuracy.
//!
//! Talbot's contour must enclose the closed-loop poles; an unstable loop gives meaningless
//! numbers, so [`closed_loop_unstable_poles`] counts right-half-plane roots of 1 + C G by the
//! argument principle first.

use fopid::{FopidParams, Plant};
use num_complex::Complex64;

/// Default number of Talbot nodes (48: the field guide measured ~4e-6 on the lightly damped C3
/// with 48 nodes against 6e-4 with 32).
pub const DEFAULT_NODES: usize = 48;
/// Default number of time points on (0, T].
pub const DEFAULT_TIME_POINTS: usize = 400;
/// Default ITAE horizon T (s): every loop of the paper's grid has settled by then.
pub const DEFAULT_HORIZON: f64 = 2.0;
/// Largest number of Talbot nodes accepted (beyond ~60 f64 round-off dominates).
pub const MAX_NODES: usize = 80;

/// Precomputed Talbot nodes and time grid; evaluates e(t) and ITAE for any controller/plant.
#[derive(Debug, Clone)]
pub struct ItaeEngine {
    horizon: f64,
    times: Vec<f64>,
    /// r(t) = 2M/(5t) and ln r(t) per time point.
    scale: Vec<f64>,
    ln_scale: Vec<f64>,
    /// Fixed contour shape z_k, ln z_k and weights w_k (with e^{2M z_k /5} folded in).
    z: Vec<Complex64>,
    ln_z: Vec<Complex64>,
    weight: Vec<Complex64>,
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
        Ok(Self::with_times_unchecked(horizon, times, nodes))
    }

    /// The default engine: T = 2 s, 400 points, 48 nodes.
    pub fn paper_default() -> Self {
        Self::new(DEFAULT_HORIZON, DEFAULT_TIME_POINTS, DEFAULT_NODES).expect("valid defaults")
    }

    fn with_times_unchecked(horizon: f64, times: Vec<f64>, nodes: usize) -> Self {
        let m = nodes as f64;
        let mut z = Vec::with_capacity(nodes);
        let mut weight = Vec::with_capacity(nodes);
        // k = 0: the real node z = 1 with half weight.
        z.push(Complex64::new(1.0, 0.0));
        weight.push(Complex64::new(0.5 * (0.4 * m).exp(), 0.0));
        for k in 1..nodes {
            let th = k as f64 * std::f64::consts::PI / m;
            let cot = th.cos() / th.sin();
            let zk = Complex64::new(th * cot, th);
            let sigma = th + (th * cot - 1.0) * cot;
            weight.push((zk * (0.4 * m)).exp() * Complex64::new(1.0, sigma));
            z.push(zk);
        }
        let ln_z = z.iter().map(|v| v.ln()).collect();
        let scale: Vec<f64> = times.iter().map(|t| 0.4 * m / t).collect();
        let ln_scale = scale.iter().map(|r| r.ln()).collect();
        Self {
            horizon,
            times,
            scale,
            ln_scale,
            z,
            ln_z,
            weight,
        }
    }

    /// ITAE horizon T (s).
    pub fn horizon(&self) -> f64 {
        self.horizon
    }

    /// The time points (s) on (0, T] (t = 0, where e = 1 and t|e| = 0, is implicit).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// e(t) = 1 − y(t) at [`Self::times`] for a unit reference step.
    pub fn error_response(&self, params: &FopidParams, plant: &Plant) -> Vec<f64> {
        let mut out = vec![0.0; self.times.len()];
        self.error_into(params, plant, &mut out);
        out
    }

    fn error_into(&self, params: &FopidParams, plant: &Plant, out: &mut [f64]) {
        let nodes = self.z.len();
        let m = nodes as f64;
        let (gk, t1, t2) = (plant.k, plant.tau1, plant.tau2);
        // Per evaluation, per node: K·Kp·Ki z^−λ and K·Kp·Kd z^μ (the only complex powers), laid
        // out as separate real arrays so that the (t, node) loop below vectorises.
        let mut zr = [0.0; MAX_NODES];
        let mut zi = [0.0; MAX_NODES];
        let mut wr = [0.0; MAX_NODES];
        let mut wi = [0.0; MAX_NODES];
        let mut ir = [0.0; MAX_NODES];
        let mut ii = [0.0; MAX_NODES];
        let mut dr = [0.0; MAX_NODES];
        let mut di = [0.0; MAX_NODES];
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
        for (j, e) in out.iter_mut().enumerate() {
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

    /// ITAE ∫₀ᵀ t |e(t)| dt of the unit-step response (see the module docs for the method).
    pub fn itae(&self, params: &FopidParams, plant: &Plant) -> f64 {
        let e = self.error_response(params, plant);
        itae_of(&self.times, &e)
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

/// C(jω) G(jω) of the loop (principal branch of (jω)^α).
pub fn open_loop_jw(params: &FopidParams, plant: &Plant, w: f64) -> Complex64 {
    let jw = Complex64::new(0.0, w);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let wl = w.powf(params.lambda);
    let wm = if params.mu == params.lambda {
        wl
    } else {
        w.powf(params.mu)
    };
    let c = params.kp
        * (1.0
            + Complex64::from_polar(params.ki / wl, -half_pi * params.lambda)
            + Complex64::from_polar(params.kd * wm, half_pi * params.mu));
    let g = plant.k / (jw * (jw * (jw + plant.tau1) + plant.tau2));
    c * g
}

/// Number of zeros of 1 + C(s)G(s) with Re s ≥ 0 on the principal sheet (0 means stable), by
/// the argument principle along the imaginary axis. L has no right-half-plane poles, and near
/// s = 0 it behaves like s^−(1+λ), so the small indentation around the origin contributes
/// (1+λ)π; hence Z = ((1+λ)π − 2 Δ)/(2π) with Δ the phase change of 1 + L(jω) from ω = 0⁺ to ∞.
pub fn closed_loop_unstable_poles(params: &FopidParams, plant: &Plant) -> i64 {
    let f = |w: f64| 1.0 + open_loop_jw(params, plant, w);
    let (w_lo, w_hi) = (1e-6_f64, 1e7_f64);
    let samples = 240;
    let ratio = (w_hi / w_lo).ln() / (samples - 1) as f64;
    let mut w0 = w_lo;
    let mut f0 = f(w0);
    let mut delta = 0.0;
    for i in 1..samples {
        let w1 = w_lo * (ratio * i as f64).exp();
        delta += phase_change(&f, w0, f0, w1, 0);
        w0 = w1;
        f0 = f(w1);
    }
    let lead = 1.0 + params.lambda.min(params.mu.max(params.lambda));
    ((lead * std::f64::consts::PI - 2.0 * delta) / std::f64::consts::TAU).round() as i64
}

/// Continuous phase change of f from w0 to w1, subdividing where it moves too fast to unwrap.
fn phase_change(f: &impl Fn(f64) -> Complex64, w0: f64, f0: Complex64, w1: f64, depth: u32) -> f64 {
    let f1 = f(w1);
    let d = (f1 / f0).arg();
    if d.abs() < 0.5 || depth > 30 {
        return d;
    }
    let wm = (w0 * w1).sqrt();
    let fm = f(wm);
    phase_change(f, w0, f0, wm, depth + 1) + phase_change(f, wm, fm, w1, depth + 1)
}
