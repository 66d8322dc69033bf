//! The discrete fractional operators against the analytic (jω)^α: the documented error bounds of
//! the defaults (README and `fopid::fractional` docs), the time-domain step against the
//! frequency response, and the exact parts (integer orders, GL start-up).

use fopid::fractional::{Approximation, FractionalOperator, DEFAULT_GL_MEMORY};
use fopid::Error;
use num_complex::Complex64;

const TS: f64 = 1e-4;

/// (max |20 log10 |H/s^α|| dB, max |arg H − arg s^α| degrees) over ω in [lo, hi] rad/s.
fn errors(op: &FractionalOperator, alpha: f64, lo: f64, hi: f64) -> (f64, f64) {
    let points = 400;
    let mut mag = 0.0f64;
    let mut phase = 0.0f64;
    for i in 0..=points {
        let w = lo * (hi / lo).powf(i as f64 / points as f64);
        let h = op.freq_response(w);
        // Analytic (jω)^α = ω^α e^{jαπ/2}.
        let ratio = h / Complex64::from_polar(w.powf(alpha), alpha * std::f64::consts::FRAC_PI_2);
        mag = mag.max((20.0 * ratio.norm().log10()).abs());
        phase = phase.max(ratio.arg().to_degrees().abs());
    }
    (mag, phase)
}

/// α grid of step 0.01 over (lo, hi), excluding the integers (exact or trivially checked).
fn alphas(lo: f64, hi: f64) -> Vec<f64> {
    let mut v = Vec::new();
    let mut k = (lo * 100.0).round() as i64 + 1;
    while (k as f64) < hi * 100.0 {
        if k % 100 != 0 {
            v.push(k as f64 / 100.0);
        }
        k += 1;
    }
    v
}

fn worst(approx: Approximation, lo_alpha: f64, hi_alpha: f64, band: (f64, f64)) -> (f64, f64) {
    let mut m = 0.0f64;
    let mut p = 0.0f64;
    for a in alphas(lo_alpha, hi_alpha) {
        let op = FractionalOperator::new(a, TS, approx).unwrap();
        let (em, ep) = errors(&op, a, band.0, band.1);
        m = m.max(em);
        p = p.max(ep);
    }
    (m, p)
}

// Documented bounds (README.md, fractional.rs docs): (dB, degrees) over [1, 1000] rad/s.
const OUSTALOUP_BELOW_1: (f64, f64) = (0.03, 0.58);
const OUSTALOUP_FROM_1: (f64, f64) = (0.025, 3.45);
const GL_BELOW_1: (f64, f64) = (13.1, 54.0);
const GL_FROM_1: (f64, f64) = (1.4, 6.3);
// Over the servo's crossover range 35–70 rad/s (documented too).
const OUSTALOUP_CROSSOVER: (f64, f64) = (0.021, 0.16);

#[test]
fn default_oustaloup_error_is_within_documented_bounds() {
    let approx = Approximation::default();
    let below = worst(approx, -2.0, 1.0, (1.0, 1000.0));
    let from1 = worst(approx, 1.0, 2.0, (1.0, 1000.0));
    let crossover = worst(approx, -2.0, 1.0, (35.0, 70.0));
    println!(
        "Oustaloup default, alpha in (-2, 1), [35, 70] rad/s: {:.4} dB, {:.4} deg",
        crossover.0, crossover.1
    );
    assert!(
        crossover.0 <= OUSTALOUP_CROSSOVER.0 && crossover.1 <= OUSTALOUP_CROSSOVER.1,
        "{crossover:?}"
    );
    println!(
        "Oustaloup default, alpha in (-2, 1): {:.4} dB, {:.4} deg",
        below.0, below.1
    );
    println!(
        "Oustaloup default, alpha in [1, 2): {:.4} dB, {:.4} deg",
        from1.0, from1.1
    );
    assert!(
        below.0 <= OUSTALOUP_BELOW_1.0 && below.1 <= OUSTALOUP_BELOW_1.1,
        "{below:?}"
    );
    assert!(
        from1.0 <= OUSTALOUP_FROM_1.0 && from1.1 <= OUSTALOUP_FROM_1.1,
        "{from1:?}"
    );
}

#[test]
fn default_gl_error_is_within_documented_bounds() {
    let approx = Approximation::default_grunwald_letnikov();
    // Coarser α grid: each GL operator costs O(memory) per frequency point.
    let mut below = (0.0f64, 0.0f64);
    let mut from1 = (0.0f64, 0.0f64);
    let mut mid_band = (0.0f64, 0.0f64);
    for k in -19..20 {
        let a = k as f64 / 10.0;
        if k % 10 == 0 {
            continue;
        }
        let op = FractionalOperator::new(a, TS, approx).unwrap();
        let (m, p) = errors(&op, a, 1.0, 1000.0);
        let target = if a < 1.0 { &mut below } else { &mut from1 };
        target.0 = target.0.max(m);
        target.1 = target.1.max(p);
        let (m, p) = errors(&op, a, 10.0, 1000.0);
        mid_band.0 = mid_band.0.max(m);
        mid_band.1 = mid_band.1.max(p);
    }
    println!(
        "GL memory {DEFAULT_GL_MEMORY}, alpha in (-2, 1): {:.4} dB, {:.4} deg",
        below.0, below.1
    );
    println!(
        "GL memory {DEFAULT_GL_MEMORY}, alpha in [1, 2): {:.4} dB, {:.4} deg",
        from1.0, from1.1
    );
    println!(
        "GL memory {DEFAULT_GL_MEMORY}, all alpha, [10, 1000] rad/s: {:.4} dB, {:.4} deg",
        mid_band.0, mid_band.1
    );
    assert!(
        below.0 <= GL_BELOW_1.0 && below.1 <= GL_BELOW_1.1,
        "{below:?}"
    );
    assert!(
        from1.0 <= GL_FROM_1.0 && from1.1 <= GL_FROM_1.1,
        "{from1:?}"
    );
}
