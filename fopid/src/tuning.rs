//! The paper's tuning (eqs. 2–16): from a plant, a crossover ωc, a phase margin φm and the
//! coefficient a, the simplified FOPID with Kd = 1/(a·Ki) and μ = λ; plus FOPI and integer PID
//! from the same three specifications, and [`margins`] of any loop.
//!
//! A root of the equations is not always a controller that meets the specification: the
//! loop may cross 0 dB again elsewhere, be unstable, or (for extreme a) have gains that are not
//! meaningful in floating point. [`check_meets_spec`] and [`tune_fopid_meeting_spec`] decide that
//! once, for every user of a single tuning (`fopid tune`, the controller FMU's design mode, the
//! demo and the report).
//!
//! # How the equations are solved
//!
//! Write φ = λπ/2, x = ωc^λ and v = Ki/x. The normalised controller at ωc is
//! C(jωc)/Kp = 1 + v e^{−jφ} + u e^{jφ} with u = x/(a·Ki) = 1/(a·v), so arg C does not depend on
//! Kp and depends on (Ki, λ) only through (v, λ). With θ = −π + φm − arg G(jωc) (continuous phase of
//! G, `−π/2 − atan2(τ1ω, τ2 − ω²)`), the phase equation (3), Im(C e^{−jθ}) = 0, becomes the
//! quadratic (our re-derivation of the damaged eqs. 13–15)
//!
//! ```text
//! a·sin(φ + θ)·v² + a·sin θ·v − sin(φ − θ) = 0,
//! ```
//!
//! and the flat-phase equation (4) (our re-derivation of eq. 16) becomes
//!
//! ```text
//! F(λ) = (λ sin φ / ωc)·(u + v + 4 cos φ / a) / |C/Kp|² + M = 0,   M = d arg G/dω at ωc.
//! ```
//!
//! For each of the two branches v±(λ) of the quadratic, F is scanned on a fine grid of λ in (0, 2)
//! ([`LAMBDA_SCAN_POINTS`] points); every sign change is refined by Brent's method and accepted
//! only if v > 0, the *continuous* phase of C at ωc equals θ (not θ ± π or θ ± 2π) and |F| is
//! negligible there. Ki = v·ωc^λ and Kp follows from the magnitude equation (2).
//!
//! **Selection rule**: when several roots exist, [`tune_fopid`] and [`tune_fopi`] return the root
//! whose λ is closest to 1 (the paper's controllers are the roots near λ ≈ 1; e.g. for C1's specs a
//! second root lies near λ ≈ 1.89, Ki ≈ 428) and list the others in [`TunedFopid::other_roots`].
//! Two roots closer than 1/[`LAMBDA_SCAN_POINTS`] in λ on the same branch can be missed.

use std::f64::consts::{FRAC_PI_2, PI};

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::error::{finite, in_open_range, positive};
use crate::{Error, FopidParams, Plant, Result};

/// Number of grid points of the λ scan in (0, 2) used to bracket the roots.
pub const LAMBDA_SCAN_POINTS: usize = 400;

/// Frequency-domain specifications: crossover (rad/s) and phase margin (degrees), flat phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    pub wc: f64,
    pub pm_deg: f64,
}

/// Result of a tuning: the chosen controller and every other admissible root.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunedFopid {
    pub params: FopidParams,
    /// The coefficient a of Kd = 1/(a·Ki) (NaN-free; for FOPI/PID it is not used and is 0).
    pub a: f64,
    /// The other roots with λ in (0, 2) and Ki > 0, in increasing λ.
    pub other_roots: Vec<FopidParams>,
}

/// Validates the plant fields (the struct's fields are public, so any value can arrive here).
pub(crate) fn check_plant(plant: &Plant) -> Result<()> {
    plant.validate()
}

/// Validates controller parameters: finite, Kp > 0, Ki ≥ 0, Kd ≥ 0, λ and μ in (0, 2).
pub(crate) fn check_params(p: &FopidParams) -> Result<()> {
    p.validate()
}

fn check_spec(spec: &Spec) -> Result<()> {
    positive("wc (rad/s)", spec.wc)?;
    in_open_range("pm (degrees)", spec.pm_deg, 0.0, 180.0, "in (0°, 180°)")?;
    Ok(())
}

/// G(s) = K/(s³ + τ1 s² + τ2 s).
pub(crate) fn plant_at(plant: &Plant, s: Complex64) -> Complex64 {
    plant.eval(s)
}

/// C(s) = Kp (1 + Ki s^−λ + Kd s^μ), principal branch of s^α.
pub(crate) fn controller_at(p: &FopidParams, s: Complex64) -> Complex64 {
    p.eval(s)
}

/// Wraps an angle into (−π, π].
pub(crate) fn wrap_angle(x: f64) -> f64 {
    let y = x - 2.0 * PI * (x / (2.0 * PI)).round();
    if y <= -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

/// The data of one tuning problem that do not depend on λ.
struct Problem {
    wc: f64,
    /// Required phase of C at ωc (rad).
    theta: f64,
    /// Phase slope of G at ωc.
    m: f64,
    /// |G(jωc)|.
    g_mag: f64,
}

impl Problem {
    fn new(plant: &Plant, spec: &Spec) -> Self {
        let wc = spec.wc;
        let theta = -PI + spec.pm_deg.to_radians() - plant.phase(wc);
        Problem {
            wc,
            theta,
            m: plant.phase_slope(wc),
            g_mag: plant_at(plant, Complex64::new(0.0, wc)).norm(),
        }
    }
}

/// Brent's method on [a, b] with f(a)·f(b) ≤ 0; `None` if f leaves its domain.
fn brent(mut f: impl FnMut(f64) -> Option<f64>, a: f64, b: f64, tol: f64) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a)?, f(b)?);
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa * fb > 0.0 {
        return None;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Some(b)
}

/// Finds every root of `residual` on the λ grid (sign changes between consecutive points where
/// the residual is defined), refined by Brent, and accepted by `accept`.
fn scan_roots(
    residual: impl Fn(f64) -> Option<f64>,
    accept: impl Fn(f64) -> bool,
    roots: &mut Vec<f64>,
) {
    scan_roots_with(|_, lam| residual(lam), &residual, accept, roots)
}

/// [`scan_roots`] with a separate residual for the grid points (given the grid index too, so
/// that it can use [`scan_angles`]); only its sign and domain matter, every bracket is refined
/// with `residual` itself.
fn scan_roots_with(
    scan: impl Fn(usize, f64) -> Option<f64>,
    residual: impl Fn(f64) -> Option<f64>,
    accept: impl Fn(f64) -> bool,
    roots: &mut Vec<f64>,
) {
    let step = 2.0 / LAMBDA_SCAN_POINTS as f64;
    let mut prev: Option<(f64, f64)> = None;
    for i in 1..LAMBDA_SCAN_POINTS {
        let lam = i as f64 * step;
        let cur = scan(i, lam).map(|r| (lam, r));
        if let (Some((l0, r0)), Some((l1, r1))) = (prev, cur) {
            if r0 == 0.0 || r0 * r1 < 0.0 {
                if let Some(root) = brent(&residual, l0, l1, 1e-14) {
                    if accept(root) && !roots.iter().any(|r| (r - root).abs() < 1e-9) {
                        roots.push(root);
                    }
                }
            }
        }
        prev = cur;
    }
}

/// Root v of the phase quadratic a·sin(φ+θ)·v² + a·sin θ·v − sin(φ−θ) = 0 on branch `plus`
/// (the +√ or −√ root), computed without cancellation.
fn fopid_v(lambda: f64, theta: f64, a: f64, plus: bool) -> Option<f64> {
    fopid_v_with(lambda, theta, theta.sin(), a, plus)
}

/// [`fopid_v`] with sin θ given (the λ scan calls it 800 times per tuning with the same θ).
fn fopid_v_with(lambda: f64, theta: f64, sin_theta: f64, a: f64, plus: bool) -> Option<f64> {
    let phi = lambda * FRAC_PI_2;
    let qa = a * (phi + theta).sin();
    let qb = a * sin_theta;
    let qc = -(phi - theta).sin();
    quadratic_root(qa, qb, qc, plus)
}

/// (sin, cos) of λπ/2 at the λ scan's grid points i·2/[`LAMBDA_SCAN_POINTS`].
fn scan_angles() -> &'static [(f64, f64)] {
    static ANGLES: std::sync::LazyLock<Vec<(f64, f64)>> = std::sync::LazyLock::new(|| {
        let step = 2.0 / LAMBDA_SCAN_POINTS as f64;
        (0..LAMBDA_SCAN_POINTS)
            .map(|i| (i as f64 * step * FRAC_PI_2).sin_cos())
            .collect()
    });
    &ANGLES
}

/// The positive root of qa·v² + qb·v + qc = 0 on branch `plus`, without cancellation.
fn quadratic_root(qa: f64, qb: f64, qc: f64, plus: bool) -> Option<f64> {
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let v = match (plus, qb >= 0.0) {
        (true, true) => 2.0 * qc / (-qb - sq),
        (true, false) => (-qb + sq) / (2.0 * qa),
        (false, true) => (-qb - sq) / (2.0 * qa),
        (false, false) => 2.0 * qc / (-qb + sq),
    };
    (v.is_finite() && v > 0.0).then_some(v)
}

/// Normalised simplified controller C(jωc)/Kp = 1 + v e^{−jφ} + u e^{jφ}, u = 1/(a v).
fn fopid_normalised(lambda: f64, v: f64, a: f64) -> Complex64 {
    let (s, c) = (lambda * FRAC_PI_2).sin_cos();
    let u = 1.0 / (a * v);
    Complex64::new(1.0 + c * (u + v), s * (u - v))
}

/// Continuous phase (from ω = 0) of the simplified controller at the frequency where Ki/ω^λ = v.
///
/// C/Kp = s^−λ (z² + a Ki z + a Ki²)/(a Ki) with z = s^λ; with w = z/Ki = e^{jφ}/v the factors are
/// (w − w1)(w − w2), w1,2 the roots of w² + a w + a. As ω runs from 0 up, w runs along the ray
/// arg w = φ from 0, and each factor's phase changes by less than π in magnitude.
fn fopid_continuous_phase(lambda: f64, v: f64, a: f64) -> f64 {
    let phi = lambda * FRAC_PI_2;
    let w = Complex64::from_polar(1.0 / v, phi);
    let disc = Complex64::new(a * a - 4.0 * a, 0.0).sqrt();
    let mut phase = -phi;
    for root in [(-a + disc) / 2.0, (-a - disc) / 2.0] {
        let start = (-root).arg();
        phase += start + wrap_angle((w - root).arg() - start);
    }
    phase
}

fn fopid_flat_residual(p: &Problem, lambda: f64, v: f64, a: f64) -> f64 {
    let (s, c) = (lambda * FRAC_PI_2).sin_cos();
    let u = 1.0 / (a * v);
    let cn = fopid_normalised(lambda, v, a);
    lambda * s / p.wc * (u + v + 4.0 * c / a) / cn.norm_sqr() + p.m
}

fn infeasible(what: &str, spec: &Spec, theta: f64, extra: String) -> Error {
    Error::Infeasible(format!(
        "no {what} meets ωc = {} rad/s, φm = {}° with a flat phase: the equations (2)–(4) have no \
         root with λ in (0, 2) and Ki > 0 (required controller phase at ωc: {:.3}°){extra}",
        spec.wc,
        spec.pm_deg,
        theta.to_degrees()
    ))
}

/// Picks the root with λ closest to 1; the rest, in increasing λ, become `other_roots`.
fn choose(mut roots: Vec<FopidParams>, a: f64) -> TunedFopid {
    roots.sort_by(|x, y| x.lambda.total_cmp(&y.lambda));
    let best = roots
        .iter()
        .enumerate()
        .min_by(|x, y| {
            (x.1.lambda - 1.0)
                .abs()
                .total_cmp(&(y.1.lambda - 1.0).abs())
        })
        .map(|(i, _)| i)
        .unwrap_or(0);
    let params = roots.remove(best);
    TunedFopid {
        params,
        a,
        other_roots: roots,
    }
}

/// The simplified FOPID C(s) = Kp(1 + Ki s^−λ + s^λ/(a Ki)) meeting (2)–(4) for `spec`.
///
/// Returns the root with λ closest to 1 (see the module docs for the method and the rule), or
/// [`Error::Infeasible`] if no root exists; bad input gives [`Error::NotFinite`]/[`Error::OutOfRange`].
pub fn tune_fopid(plant: &Plant, spec: Spec, a: f64) -> Result<TunedFopid> {
    check_plant(plant)?;
    check_spec(&spec)?;
    positive("a", a)?;
    let p = Problem::new(plant, &spec);
    let mut lambdas: Vec<(f64, f64)> = Vec::new();
    // Hoisted out of the scan (same values, so the same roots to the bit): e^{−jθ}, sin θ, and
    // one sin_cos(λπ/2) per λ shared by fopid_normalised and fopid_flat_residual.
    let rotate = Complex64::from_polar(1.0, -p.theta);
    let (sin_theta, cos_theta) = p.theta.sin_cos();
    for plus in [true, false] {
        let mut roots = Vec::new();
        let residual = |lam: f64| {
            let v = fopid_v_with(lam, p.theta, sin_theta, a, plus)?;
            let (s, c) = (lam * FRAC_PI_2).sin_cos();
            let u = 1.0 / (a * v);
            let cn = Complex64::new(1.0 + c * (u + v), s * (u - v));
            // The quadratic also admits arg C = θ ± π: keep only the right half-line.
            let dir = cn * rotate;
            (dir.re > 0.0).then(|| lam * s / p.wc * (u + v + 4.0 * c / a) / cn.norm_sqr() + p.m)
        };
        // The grid points of the scan only need the residual's sign: sin(φ ± θ) from the
        // tabulated sin φ, cos φ by the addition formulas, no transcendental call per point.
        // The brackets are refined (and the roots accepted) with the exact residual above.
        let angles = scan_angles();
        let scan = |i: usize, lam: f64| {
            let (s, c) = angles[i];
            let qa = a * (s * cos_theta + c * sin_theta);
            let qc = -(s * cos_theta - c * sin_theta);
            let v = quadratic_root(qa, a * sin_theta, qc, plus)?;
            let u = 1.0 / (a * v);
            let cn = Complex64::new(1.0 + c * (u + v), s * (u - v));
            let dir = cn * rotate;
            (dir.re > 0.0).then(|| lam * s / p.wc * (u + v + 4.0 * c / a) / cn.norm_sqr() + p.m)
        };
        let accept = |lam: f64| {
            let Some(v) = fopid_v(lam, p.theta, a, plus) else {
                return false;
            };
            let phase_ok = (fopid_continuous_phase(lam, v, a) - p.theta).abs() < 1e-7;
            let flat_ok = fopid_flat_residual(&p, lam, v, a).abs() < 1e-8 * (1.0 + p.m.abs());
            phase_ok && flat_ok
        };
        scan_roots_with(scan, residual, accept, &mut roots);
        for lam in roots {
            if let Some(v) = fopid_v(lam, p.theta, a, plus) {
                if !lambdas.iter().any(|(l, _)| (l - lam).abs() < 1e-9) {
                    lambdas.push((lam, v));
                }
            }
        }
    }
    let roots: Vec<FopidParams> = lambdas
        .into_iter()
        .map(|(lam, v)| {
            let ki = v * p.wc.powf(lam);
            let kp = 1.0 / (fopid_normalised(lam, v, a).norm() * p.g_mag);
            FopidParams {
                kp,
                ki,
                kd: 1.0 / (a * ki),
                lambda: lam,
                mu: lam,
            }
        })
        .filter(|r| check_params(r).is_ok())
        .collect();
    if roots.is_empty() {
        return Err(infeasible(
            "simplified FOPID",
            &spec,
            p.theta,
            format!(" for a = {a}"),
        ));
    }
    Ok(choose(roots, a))
}

/// The FOPI C(s) = Kp(1 + Ki s^−λ) meeting (2)–(4) (unknowns Kp, Ki, λ); `Kd = 0`, `μ = λ`,
/// `a = 0` (unused). Root choice as in [`tune_fopid`] (λ closest to 1).
pub fn tune_fopi(plant: &Plant, spec: Spec) -> Result<TunedFopid> {
    check_plant(plant)?;
    check_spec(&spec)?;
    let p = Problem::new(plant, &spec);
    // Phase equation: v·sin(φ + θ) = −sin θ with v = Ki/ωc^λ > 0.
    let v_of = |lam: f64| {
        let v = -p.theta.sin() / (lam * FRAC_PI_2 + p.theta).sin();
        (v.is_finite() && v > 0.0).then_some(v)
    };
    let normalised =
        |lam: f64, v: f64| Complex64::new(1.0, 0.0) + v * Complex64::cis(-lam * FRAC_PI_2);
    let residual = |lam: f64| {
        let v = v_of(lam)?;
        let cn = normalised(lam, v);
        // arg(1 + v e^{−jφ}) lies in (−φ, 0) with no winding: principal arg is continuous.
        ((cn * Complex64::cis(-p.theta)).re > 0.0)
            .then(|| lam * (lam * FRAC_PI_2).sin() * v / p.wc / cn.norm_sqr() + p.m)
    };
    let accept = |lam: f64| {
        v_of(lam).is_some_and(|v| {
            (normalised(lam, v).arg() - p.theta).abs() < 1e-7
                && residual(lam).is_some_and(|r| r.abs() < 1e-8 * (1.0 + p.m.abs()))
        })
    };
    let mut lambdas = Vec::new();
    scan_roots(residual, accept, &mut lambdas);
    let roots: Vec<FopidParams> = lambdas
        .into_iter()
        .filter_map(|lam| {
            let v = v_of(lam)?;
            Some(FopidParams {
                kp: 1.0 / (normalised(lam, v).norm() * p.g_mag),
                ki: v * p.wc.powf(lam),
                kd: 0.0,
                lambda: lam,
                mu: lam,
            })
        })
        .filter(|r| check_params(r).is_ok())
        .collect();
    if roots.is_empty() {
        return Err(infeasible("FOPI", &spec, p.theta, String::new()));
    }
    Ok(choose(roots, 0.0))
}

/// The integer PID C(s) = Kp(1 + Ki/s + Kd s) meeting (2)–(4) (unique closed-form solution);
/// `λ = μ = 1`, `a = 0` (unused). Infeasible unless Ki > 0 and Kd ≥ 0.
pub fn tune_pid(plant: &Plant, spec: Spec) -> Result<TunedFopid> {
    check_plant(plant)?;
    check_spec(&spec)?;
    let p = Problem::new(plant, &spec);
    // arg(1 + j(Kd ω − Ki/ω)) = θ needs θ in (−π/2, π/2); the flat phase gives
    // Kd + Ki/ω² = −M/cos²θ.
    if p.theta.abs() >= FRAC_PI_2 {
        return Err(infeasible(
            "integer PID",
            &spec,
            p.theta,
            " (a PID's phase is within ±90°)".to_string(),
        ));
    }
    let (t, cos2) = (p.theta.tan(), p.theta.cos().powi(2));
    let w = p.wc;
    let slope_term = -p.m * w / cos2;
    let kd = (t + slope_term) / (2.0 * w);
    let ki = w * (slope_term - t) / 2.0;
    if !(ki > 0.0 && kd >= 0.0) {
        return Err(infeasible(
            "integer PID",
            &spec,
            p.theta,
            format!(" (the equations give Ki = {ki:.6}, Kd = {kd:.6})"),
        ));
    }
    let params = FopidParams {
        kp: p.theta.cos() / p.g_mag,
        ki,
        kd,
        lambda: 1.0,
        mu: 1.0,
    };
    Ok(TunedFopid {
        params,
        a: 0.0,
        other_roots: Vec::new(),
    })
}

/// Achieved crossover (rad/s), phase margin (degrees) and phase slope at crossover
/// (rad per rad/s) of an open loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    pub wc: f64,
    pub pm_deg: f64,
    pub phase_slope: f64,
}

/// Lowest and highest frequency (rad/s) searched by [`margins_of`].
pub const MARGIN_SEARCH_BAND: (f64, f64) = (1e-3, 1e6);

/// Grid density of the crossover search (points per decade, before adaptive refinement).
const POINTS_PER_DECADE: usize = 40;

/// Largest phase step (rad) accepted between neighbouring frequencies while unwrapping.
const MAX_PHASE_STEP: f64 = 0.3;

/// Continuous phase tracking along increasing frequency, subdividing (in log ω) where the phase
/// moves fast so that resonances are not unwrapped wrongly.
pub(crate) struct PhaseTracker<F: Fn(f64) -> Complex64> {
    pub(crate) eval: F,
    pub(crate) w: f64,
    pub(crate) value: Complex64,
    pub(crate) phase: f64,
}

impl<F: Fn(f64) -> Complex64> PhaseTracker<F> {
    /// Starts at `w` with the continuous phase equal to `anchor` modulo 2π (closest branch).
    pub(crate) fn new(eval: F, w: f64, anchor: f64) -> Self {
        let value = eval(w);
        let arg = value.arg();
        let phase = arg + 2.0 * PI * ((anchor - arg) / (2.0 * PI)).round();
        PhaseTracker {
            eval,
            w,
            value,
            phase,
        }
    }

    /// Moves to `w_next` > current w, returning false if a non-finite value is met.
    pub(crate) fn advance(&mut self, w_next: f64) -> bool {
        self.advance_depth(w_next, 0)
    }

    fn advance_depth(&mut self, w_next: f64, depth: u32) -> bool {
        let next = (self.eval)(w_next);
        if !(next.re.is_finite() && next.im.is_finite()) {
            return false;
        }
        let step = wrap_angle(next.arg() - self.value.arg());
        if step.abs() > MAX_PHASE_STEP && depth < 40 {
            let mid = (self.w * w_next).sqrt();
            return self.advance_depth(mid, depth + 1) && self.advance_depth(w_next, depth + 1);
        }
        self.phase += step;
        self.w = w_next;
        self.value = next;
        true
    }
}

/// Margins of C·G (C may have λ ≠ μ); see [`margins_of`] for the definitions.
pub fn margins(params: &FopidParams, plant: &Plant) -> Result<Margins> {
    check_params(params)?;
    check_plant(plant)?;
    let p = *params;
    let g = *plant;
    margins_of(move |s| controller_at(&p, s) * plant_at(&g, s))
}

/// Margins of an arbitrary open loop L(jω) given as a function of s.
///
/// * Crossover: |L(jω)| = 1 is searched on a log grid over [`MARGIN_SEARCH_BAND`] and refined by
///   Brent's method in log ω. If |L| crosses 1 several times, the **highest** crossing is reported.
///   Use [`gain_crossovers_of`] to see all of them.
/// * Phase margin: 180° + arg L(jωc) in degrees, with arg L continuous in ω. The phase is anchored
///   at the low end of the band by assuming L ≈ k·s^n there with k > 0 (n estimated from the
///   slope of log|L|), and unwrapped upwards with adaptive refinement.
/// * Phase slope: d arg L(jω)/dω at ωc (rad per rad/s), by a central difference of L.
///
/// Errors: [`Error::InvalidArgument`] if L is not finite on the band or |L| never crosses 1.
pub fn margins_of(open_loop: impl Fn(Complex64) -> Complex64) -> Result<Margins> {
    let crossings = crossings_with_phase(&open_loop)?;
    let &(wc, phase) = crossings.last().ok_or_else(|| {
        Error::InvalidArgument(format!(
            "|L(jω)| never crosses 1 for ω in [{}, {}] rad/s",
            MARGIN_SEARCH_BAND.0, MARGIN_SEARCH_BAND.1
        ))
    })?;
    let delta = wc * 1e-5;
    let lp = open_loop(Complex64::new(0.0, wc + delta));
    let lm = open_loop(Complex64::new(0.0, wc - delta));
    let l0 = open_loop(Complex64::new(0.0, wc));
    let phase_slope = ((lp - lm) / (2.0 * delta) / l0).im;
    finite("phase slope of L at crossover", phase_slope)
        .map_err(|_| Error::InvalidArgument("L is not differentiable at crossover".into()))?;
    Ok(Margins {
        wc,
        pm_deg: 180.0 + phase.to_degrees(),
        phase_slope,
    })
}

/// Every gain crossover (|L(jω)| = 1) in [`MARGIN_SEARCH_BAND`], increasing, with the phase
/// margin (degrees) at each.
pub fn gain_crossovers_of(open_loop: impl Fn(Complex64) -> Complex64) -> Result<Vec<(f64, f64)>> {
    Ok(crossings_with_phase(&open_loop)?
        .into_iter()
        .map(|(w, ph)| (w, 180.0 + ph.to_degrees()))
        .collect())
}

fn crossings_with_phase(open_loop: &impl Fn(Complex64) -> Complex64) -> Result<Vec<(f64, f64)>> {
    let eval = |w: f64| open_loop(Complex64::new(0.0, w));
    let (lo, hi) = MARGIN_SEARCH_BAND;
    let not_finite = |w: f64| {
        Error::InvalidArgument(format!(
            "the open loop L(jω) is not finite at ω = {w} rad/s"
        ))
    };
    let l_lo = eval(lo);
    let l_lo2 = eval(lo * 1.01);
    let slope = (l_lo2.norm() / l_lo.norm()).ln() / 1.01f64.ln();
    if !slope.is_finite() || l_lo.norm() == 0.0 {
        return Err(not_finite(lo));
    }
    let mut tracker = PhaseTracker::new(eval, lo, slope * FRAC_PI_2);
    let decades = (hi / lo).log10();
    let n = (decades * POINTS_PER_DECADE as f64).ceil() as usize;
    let mut out = Vec::new();
    for i in 1..=n {
        let w_next = lo * 10f64.powf(decades * i as f64 / n as f64);
        let (w0, l0, ph0) = (tracker.w, tracker.value, tracker.phase);
        if !tracker.advance(w_next) {
            return Err(not_finite(w_next));
        }
        let (g0, g1) = (l0.norm().ln(), tracker.value.norm().ln());
        if g0 == 0.0 || g0 * g1 < 0.0 {
            let f = |lw: f64| {
                let g = eval(lw.exp()).norm().ln();
                g.is_finite().then_some(g)
            };
            let Some(lw) = brent(f, w0.ln(), tracker.w.ln(), 1e-15) else {
                continue;
            };
            let wc = lw.exp();
            // Continuous phase at wc, from the grid point below it.
            let mut local = PhaseTracker {
                eval,
                w: w0,
                value: l0,
                phase: ph0,
            };
            if wc > w0 && !local.advance(wc) {
                return Err(not_finite(wc));
            }
            out.push((wc, local.phase));
        }
    }
    Ok(out)
}

/// Largest magnitude the integral or derivative term of C(jωc)/Kp = 1 + Ki(jωc)^−λ +
/// Kd(jωc)^μ may have next to the proportional term 1: 1/√ε ≈ 6.7·10⁷. Beyond it fewer than
/// half of the digits of the proportional action survive the sum in double precision, and Kp
/// itself is reported as 0 to any printed precision (e.g. a = 1e-300 gives Kp ≈ 6·10⁻¹⁵⁰ with
/// Ki ≈ 8·10¹⁵⁰): a degenerate limit, not a PID-type controller.
pub const MAX_TERM_RATIO: f64 = 67_108_864.0;

/// What a tuned loop does beyond the equations it was solved from: every other gain crossover
/// (rad/s, phase margin in degrees) and the closed loop's right-half-plane pole count.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    pub other_crossovers: Vec<(f64, f64)>,
    pub unstable_poles: usize,
}

/// The gain crossovers of C·G other than `spec.wc` (relative distance > 1e-6) and the number of
/// unstable closed-loop poles ([`crate::reference::unstable_pole_count`]).
pub fn assess(params: &FopidParams, plant: &Plant, spec: &Spec) -> Result<Assessment> {
    let crossings = gain_crossovers_of(|s| params.eval(s) * plant.eval(s))?;
    let other_crossovers = crossings
        .into_iter()
        .filter(|(w, _)| ((w - spec.wc) / spec.wc).abs() > 1e-6)
        .collect();
    let unstable_poles = crate::reference::unstable_pole_count(params, plant)?;
    Ok(Assessment {
        other_crossovers,
        unstable_poles,
    })
}

/// Whether a root of eqs. 2–4 is a controller that meets the specification as a user means it:
/// finite gains whose proportional term is not lost next to the others ([`MAX_TERM_RATIO`]),
/// `spec.wc` the loop's only gain crossover, and a stable closed loop. The root solves the
/// equations *at* ωc; a loop that crosses 0 dB again elsewhere, or is unstable, does not meet
/// the specification, and [`Error::Infeasible`] says why.
pub fn check_meets_spec(params: &FopidParams, plant: &Plant, spec: &Spec) -> Result<()> {
    check_params(params)?;
    for (name, gain) in [
        ("Kp", params.kp),
        ("Ki", params.ki),
        ("Kd", params.kd),
        ("Kp·Ki", params.kp * params.ki),
        ("Kp·Kd", params.kp * params.kd),
    ] {
        if !gain.is_finite() {
            return Err(Error::Infeasible(format!(
                "the tuned gain {name} = {gain} is not a finite number"
            )));
        }
    }
    let integral = params.ki * spec.wc.powf(-params.lambda);
    let derivative = params.kd * spec.wc.powf(params.mu);
    let largest = integral.max(derivative);
    if !(largest <= MAX_TERM_RATIO) {
        return Err(Error::Infeasible(format!(
            "the root with lambda = {:.6} has Kp = {:e}, Ki = {:e}, Kd = {:e}: at wc = {} rad/s \
             its integral and derivative terms are {integral:.3e} and {derivative:.3e} times the \
             proportional one (more than {MAX_TERM_RATIO:e}), so the proportional action is lost \
             to rounding and the gains are not meaningful",
            params.lambda, params.kp, params.ki, params.kd, spec.wc
        )));
    }
    let found = assess(params, plant, spec)?;
    if !found.other_crossovers.is_empty() {
        let others: Vec<String> = found
            .other_crossovers
            .iter()
            .map(|(w, pm)| format!("{w:.4} rad/s (phase margin {pm:.2} deg)"))
            .collect();
        return Err(Error::Infeasible(format!(
            "the root with lambda = {:.6} meets |C G| = 1 and the phase margin at wc = {} rad/s, \
             but its open loop also crosses 0 dB at {}, so wc is not the loop's only gain \
             crossover",
            params.lambda,
            spec.wc,
            others.join(", ")
        )));
    }
    if found.unstable_poles > 0 {
        return Err(Error::Infeasible(format!(
            "the tuned closed loop has {} pole(s) in the right half plane",
            found.unstable_poles
        )));
    }
    Ok(())
}

/// [`tune_fopid`] followed by [`check_meets_spec`] on the chosen root: what `fopid tune`, the
/// controller FMU's design mode and the demo use.
pub fn tune_fopid_meeting_spec(plant: &Plant, spec: Spec, a: f64) -> Result<TunedFopid> {
    let tuned = tune_fopid(plant, spec, a)?;
    check_meets_spec(&tuned.params, plant, &spec)?;
    Ok(tuned)
}

#[cfg(test)]
mod spec_tests {
    use super::*;

    /// Sign changes of ln|L(jω)| on a fine log grid, counted independently of the crossover
    /// search.
    fn crossings_on_grid(params: &FopidParams, plant: &Plant) -> usize {
        let n = 200_000;
        let (lo, hi) = (1e-2f64, 1e5f64);
        let gain = |i: usize| {
            let w = lo * (hi / lo).powf(i as f64 / n as f64);
            let s = Complex64::new(0.0, w);
            (params.eval(s) * plant.eval(s)).norm().ln()
        };
        (1..=n).filter(|&i| gain(i - 1) * gain(i) < 0.0).count()
    }

    #[test]
    fn a_second_gain_crossover_is_refused_and_the_papers_spec_accepted() {
        let plant = Plant::PMSM;
        let bad = Spec {
            wc: 90.0,
            pm_deg: 80.0,
        };
        let tuned = tune_fopid(&plant, bad, 1.0).unwrap();
        assert!(crossings_on_grid(&tuned.params, &plant) >= 2);
        let err = tune_fopid_meeting_spec(&plant, bad, 1.0).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("infeasible specification: the root with lambda")
                && err
                    .to_string()
                    .contains("not the loop's only gain crossover"),
            "{err}"
        );
        // C1's specification (eq. 30): one crossover, stable.
        let c1 = Spec {
            wc: 40.0,
            pm_deg: 55.0,
        };
        let tuned = tune_fopid_meeting_spec(&plant, c1, 9.968).unwrap();
        assert_eq!(crossings_on_grid(&tuned.params, &plant), 1);
    }

    #[test]
    fn degenerate_gains_of_extreme_a_are_refused() {
        let plant = Plant::PMSM;
        let spec = Spec {
            wc: 40.0,
            pm_deg: 55.0,
        };
        // The root exists, but Kp is below any printed precision.
        let root = tune_fopid(&plant, spec, 1e-300).unwrap();
        assert!(root.params.kp < 1e-100 && root.params.ki > 1e100);
        let err = tune_fopid_meeting_spec(&plant, spec, 1e-300).unwrap_err();
        assert!(
            err.to_string()
                .contains("the proportional action is lost to rounding"),
            "{err}"
        );
        // Small but sane a is kept: the proportional term is within 1/sqrt(eps) of the others.
        let kept = tune_fopid_meeting_spec(&plant, spec, 1e-3).unwrap();
        assert!(kept.params.kp > 0.1);
    }
}
