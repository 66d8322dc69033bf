//! A fast solver of the paper's tuning equations (2)–(4) for the simplified FOPID
//! C(s) = Kp(1 + Ki s^−λ + s^λ/(a Ki)), used inside the sweep where it runs ~10⁶–10⁷ times.
//!
//! Why a private solver: the sweep needs one tuning per ITAE evaluation, so it must cost
//! microseconds. For a fixed λ the phase equation (3) is a quadratic in Ki (derived below,
//! it replaces the typeset-damaged eqs. 13–15), so only the flat-phase equation (4) is left
//! as a 1-D root search in λ ∈ (0, 2). `tests/tuning_agrees.rs` checks it against the paper's
//! printed controllers (and against `fopid::tuning::tune_fopid` once that lands).
//!
//! Derivation. With x = ωc^λ, φ = πλ/2, u = Ki and the target controller phase
//! θ = −π + φm − arg G(jωc): P = 1 + cos φ (u/x + x/(a u)), Q = sin φ (x/(a u) − u/x).
//! Q cos θ − P sin θ = 0, multiplied by a·u·x, gives
//! a sin(φ+θ) u² + a x sin θ u − x² sin(φ−θ) = 0.
//! A root u > 0 is admissible when P cos θ + Q sin θ > 0 (C points along θ, not θ + π).

use fopid::{FopidParams, Plant};

/// Why a tuning failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TuneFailure {
    /// No λ in (0, 2) with Ki > 0 satisfies eqs. (3) and (4).
    NoRoot,
}

/// Continuous phase of G(jω) = K/(s³ + τ1 s² + τ2 s): −π/2 − atan2(τ1 ω, τ2 − ω²).
pub fn plant_phase(plant: &Plant, w: f64) -> f64 {
    -std::f64::consts::FRAC_PI_2 - (plant.tau1 * w).atan2(plant.tau2 - w * w)
}

/// d arg G(jω)/dω = −τ1(τ2 + ω²)/((τ2 − ω²)² + τ1² ω²) (the M of eq. 17).
pub fn plant_phase_slope(plant: &Plant, w: f64) -> f64 {
    let x = plant.tau2 - w * w;
    -plant.tau1 * (plant.tau2 + w * w) / (x * x + plant.tau1 * plant.tau1 * w * w)
}

/// |G(jω)|.
pub fn plant_magnitude(plant: &Plant, w: f64) -> f64 {
    let x = plant.tau2 - w * w;
    plant.k / (w * (x * x + plant.tau1 * plant.tau1 * w * w).sqrt())
}

/// Everything about one (plant, ωc, φm, a) that the λ search needs.
struct PhaseProblem {
    wc: f64,
    a: f64,
    theta: f64,
    slope_g: f64,
    ln_wc: f64,
}

impl PhaseProblem {
    /// Ki on branch `sign` (±1) of the quadratic for this λ, if admissible.
    fn ki(&self, lambda: f64, sign: f64) -> Option<f64> {
        let phi = std::f64::consts::FRAC_PI_2 * lambda;
        let x = (lambda * self.ln_wc).exp();
        let (st, ct) = self.theta.sin_cos();
        let qa = self.a * (phi + self.theta).sin();
        let qb = self.a * x * st;
        let qc = -x * x * (phi - self.theta).sin();
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return None;
        }
        let u = if qa.abs() < 1e-14 * (qb.abs() + qc.abs()) {
            if sign < 0.0 {
                return None;
            }
            -qc / qb
        } else {
            (-qb + sign * disc.sqrt()) / (2.0 * qa)
        };
        if !(u.is_finite() && u > 0.0) {
            return None;
        }
        let (sp, cp) = phi.sin_cos();
        let p = 1.0 + cp * (u / x + x / (self.a * u));
        let q = sp * (x / (self.a * u) - u / x);
        (p * ct + q * st > 0.0).then_some(u)
    }

    /// Residual of the flat-phase equation (4): d arg C/dω + d arg G/dω at ωc.
    fn flatness(&self, lambda: f64, ki: f64) -> f64 {
        let phi = std::f64::consts::FRAC_PI_2 * lambda;
        let (sp, cp) = phi.sin_cos();
        let x = (lambda * self.ln_wc).exp();
        let kd = 1.0 / (self.a * ki);
        let p = 1.0 + cp * (ki / x + kd * x);
        let q = sp * (kd * x - ki / x);
        // d/dω of x is λx/ω; P and Q are linear in x and 1/x.
        let dx = lambda * x / self.wc;
        let dp = cp * (-ki / (x * x) + kd) * dx;
        let dq = sp * (kd + ki / (x * x)) * dx;
        (p * dq - q * dp) / (p * p + q * q) + self.slope_g
    }
}

/// Number of λ samples in (0, 2) scanned for sign changes of the flat-phase residual.
const LAMBDA_SCAN: usize = 80;

/// All roots (λ, Ki) of eqs. (3)–(4) with λ in (0, 2) and Ki > 0, in increasing λ.
pub fn all_roots(plant: &Plant, wc: f64, pm_deg: f64, a: f64) -> Vec<(f64, f64)> {
    let problem = PhaseProblem {
        wc,
        a,
        theta: -std::f64::consts::PI + pm_deg.to_radians() - plant_phase(plant, wc),
        slope_g: plant_phase_slope(plant, wc),
        ln_wc: wc.ln(),
    };
    let lo = 1e-3;
    let hi = 2.0 - 1e-3;
    let step = (hi - lo) / (LAMBDA_SCAN - 1) as f64;
    let mut roots = Vec::new();
    for sign in [1.0, -1.0] {
        let residual = |l: f64| problem.ki(l, sign).map(|k| (k, problem.flatness(l, k)));
        let mut prev: Option<(f64, f64)> = None; // (λ, residual)
        for i in 0..LAMBDA_SCAN {
            let l = lo + step * i as f64;
            let cur = residual(l).map(|(_, r)| (l, r));
            if let (Some((l0, r0)), Some((l1, r1))) = (prev, cur) {
                if r0 == 0.0 || r0.signum() != r1.signum() {
                    if let Some(root) = bisect(&residual, l0, r0, l1) {
                        roots.push(root);
                    }
                }
            }
            prev = cur;
        }
    }
    roots.sort_by(|x, y| x.0.total_cmp(&y.0));
    roots
}

/// Bisection on [l0, l1] (residual r0 at l0, opposite sign at l1). Rejects sign changes that
/// are poles of the residual rather than roots (it grows instead of shrinking).
fn bisect(
    residual: &impl Fn(f64) -> Option<(f64, f64)>,
    mut l0: f64,
    mut r0: f64,
    mut l1: f64,
) -> Option<(f64, f64)> {
    let start = r0.abs();
    for _ in 0..60 {
        let mid = 0.5 * (l0 + l1);
        let (_, rm) = residual(mid)?;
        if rm == 0.0 {
            l0 = mid;
            l1 = mid;
            break;
        }
        if rm.signum() == r0.signum() {
            l0 = mid;
            r0 = rm;
        } else {
            l1 = mid;
        }
        if l1 - l0 < 1e-13 {
            break;
        }
    }
    let l = 0.5 * (l0 + l1);
    let (ki, r) = residual(l)?;
    (r.abs() <= 1e-6 * (1.0 + start)).then_some((l, ki))
}

/// Tunes the simplified FOPID (Kd = 1/(a Ki), μ = λ) for crossover `wc` (rad/s), phase margin
/// `pm_deg` (degrees) and coefficient `a`. Among several roots it takes the one whose λ is
/// closest to 1, the same rule as `fopid::tuning::tune_fopid` (the paper's controllers are the
/// roots near λ ≈ 1; the others, near λ ≈ 1.9, have a huge Ki).
pub fn tune_simplified(
    plant: &Plant,
    wc: f64,
    pm_deg: f64,
    a: f64,
) -> Result<FopidParams, TuneFailure> {
    let (lambda, ki) = all_roots(plant, wc, pm_deg, a)
        .into_iter()
        .min_by(|x, y| (x.0 - 1.0).abs().total_cmp(&(y.0 - 1.0).abs()))
        .ok_or(TuneFailure::NoRoot)?;
    Ok(params_from_root(plant, wc, a, lambda, ki))
}

/// Completes a root (λ, Ki) to the controller: Kd = 1/(a Ki), μ = λ, Kp from |C G| = 1 (eq. 2).
pub fn params_from_root(plant: &Plant, wc: f64, a: f64, lambda: f64, ki: f64) -> FopidParams {
    let phi = std::f64::consts::FRAC_PI_2 * lambda;
    let (sp, cp) = phi.sin_cos();
    let x = wc.powf(lambda);
    let kd = 1.0 / (a * ki);
    let p = 1.0 + cp * (ki / x + kd * x);
    let q = sp * (kd * x - ki / x);
    let kp = 1.0 / (plant_magnitude(plant, wc) * p.hypot(q));
    FopidParams {
        kp,
        ki,
        kd,
        lambda,
        mu: lambda,
    }
}
