//! The refined (modified) Oustaloup filter of Xue and Chen for s^q, q in (0, 1), as FOMCON
//! offers it (`new_fod`, weights b = 10, d = 9 by default):
//!
//! s^q ≈ K · (d s² + b ωh s)/(d (1 − q) s² + b ωh s + d q) · Π_{k=−N}^{N} (s + ω'_k)/(s + ω_k),
//!
//! with the classic Oustaloup zeros ω'_k and poles ω_k on [ωb, ωh] (see [`crate::fractional`])
//! and, as commonly coded, K = (d ωh / b)^q.
//!
//! # The gain trap, and the renormalisation
//! Inside the band the second-order factor is ≈ 1 and the product is ≈ (ω/ωh)^q, so the commonly
//! coded K gives (d/b)^q ω^q: a mid-band gain too low by (d/b)^q (−0.82 dB at q = 0.9 for the
//! default weights). Here K is instead chosen so that the continuous filter is exact in magnitude
//! at the geometric centre of the band, ωc = √(ωb ωh): K = ωc^q / |F(jωc) Π(jωc + ω'_k)/(jωc + ω_k)|.
//! (With the defaults that differs from ωh^q (b/d)^q by less than 0.001 dB.)
//!
//! # Factoring
//! The second-order factor is run as two first-order sections: its numerator s (s + b ωh/d) and
//! its denominator d (1 − q)(s + p1)(s + p2) with real p1 ≈ d q/(b ωh) (far below the band) and
//! p2 ≈ b ωh/(d (1 − q)) (far above it); p1 and p2 are computed without cancellation. The zero at
//! s = 0 means the filter has no DC gain: at frequencies below p1 (≈ 1e-6 rad/s for the default
//! band) it differentiates. Negative orders are realised as s^(q−1)·s with the integer part exact
//! (see [`crate::fractional`]): FOMCON splits the order the same way (fractional part in (0, 1)).
//! The price is the trapezoidal integrator's zero at the Nyquist frequency: for negative orders the
//! magnitude falls off near π/Ts (−50 dB at 0.999 π/Ts), far above the servo band.
//!
//! # Accuracy
//! Discretised like the classic filter (bilinear sections, deadbeat above Nyquist), on the
//! default band [1e-2, 1e5] rad/s with N = 5 at Ts = 1e-4 s: within 0.026 dB and 0.57° of (jω)^α
//! over [1, 1000] rad/s for α on a 0.01 grid over (−2, 1) (test `numerics_irid`), and the
//! closed loops C1, C3, C5 within 0.17 %, 0.23 %, 0.21 % of the exact step (test `closed_loop`).

use num_complex::Complex64;

use crate::error::positive;
use crate::{Error, Result};

/// FOMCON's default weight b.
pub const DEFAULT_B: f64 = 10.0;
/// FOMCON's default weight d.
pub const DEFAULT_D: f64 = 9.0;

/// A continuous filter gain · Π (s + zeros_i)/(s + poles_i) (zeros and poles given as the
/// positive corner frequencies; a zero of 0 is s itself).
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousFilter {
    pub gain: f64,
    /// (zero corner, pole corner) of each first-order section.
    pub sections: Vec<(f64, f64)>,
}

impl ContinuousFilter {
    /// The filter's value at s.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.sections
            .iter()
            .fold(Complex64::new(self.gain, 0.0), |acc, &(z, p)| {
                acc * (s + z) / (s + p)
            })
    }
}

/// Checks the weights: b > 0 and d > 0, finite.
pub fn check_weights(b: f64, d: f64) -> Result<()> {
    positive("refined Oustaloup weight b", b)?;
    positive("refined Oustaloup weight d", d)?;
    Ok(())
}

/// The renormalised refined Oustaloup filter of s^q, q in (0, 1), on [wb, wh] with 2N+1
/// classic sections (`order` = N) and the weights b, d. Sections in the order: classic ones from
/// the lowest, then the two of the second-order factor.
pub fn design(q: f64, wb: f64, wh: f64, order: usize, b: f64, d: f64) -> Result<ContinuousFilter> {
    if !(q > 0.0 && q < 1.0) {
        return Err(Error::OutOfRange {
            name: "refined Oustaloup order q",
            value: q,
            expected: "in (0, 1)",
        });
    }
    check_weights(b, d)?;
    let n = order as f64;
    let count = 2.0 * n + 1.0;
    let ratio = wh / wb;
    let mut sections = Vec::with_capacity(2 * order + 3);
    for i in 0..(2 * order + 1) {
        let k = i as f64 - n;
        let zero = wb * ratio.powf((k + n + 0.5 * (1.0 - q)) / count);
        let pole = wb * ratio.powf((k + n + 0.5 * (1.0 + q)) / count);
        sections.push((zero, pole));
    }
    // d(1 − q) s² + b ωh s + d q = d(1 − q)(s + p1)(s + p2).
    let qa = d * (1.0 - q);
    let qb = b * wh;
    let qc = d * q;
    let disc = qb * qb - 4.0 * qa * qc;
    // NaN fails the finiteness check.
    if !disc.is_finite() || disc <= 0.0 {
        return Err(Error::InvalidArgument(format!(
            "refined Oustaloup: the denominator d(1-q)s^2 + b wh s + d q has no real roots for \
             b = {b}, d = {d}, wh = {wh}, q = {q}"
        )));
    }
    let root = qb + disc.sqrt();
    let p1 = 2.0 * qc / root;
    let p2 = root / (2.0 * qa);
    // Numerator d s (s + b ωh/d); together with the denominator's d(1 − q): factor 1/(1 − q).
    sections.push((0.0, p1));
    sections.push((qb / d, p2));
    let mut filter = ContinuousFilter {
        gain: 1.0 / (1.0 - q),
        sections,
    };
    let wc = (wb * wh).sqrt();
    let at_centre = filter.eval(Complex64::new(0.0, wc)).norm();
    filter.gain *= wc.powf(q) / at_centre;
    if !filter.gain.is_finite()
        || filter
            .sections
            .iter()
            .any(|(z, p)| !z.is_finite() || !p.is_finite())
    {
        return Err(Error::InvalidArgument(format!(
            "refined Oustaloup on [{wb}, {wh}] with N = {order}, q = {q}: coefficients not finite"
        )));
    }
    Ok(filter)
}

/// The gain as commonly coded (FOMCON's `new_fod`): (d ωh / b)^q (times the factor 1/(1 − q)
/// that the sections above leave out), for comparison in tests and the report.
pub fn common_gain(q: f64, wh: f64, b: f64, d: f64) -> f64 {
    (d * wh / b).powf(q) / (1.0 - q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_gain_is_low_by_d_over_b_to_the_q_mid_band() {
        let q = 0.9;
        let f = design(q, 1e-2, 1e5, 5, DEFAULT_B, DEFAULT_D).unwrap();
        let common = ContinuousFilter {
            gain: common_gain(q, 1e5, DEFAULT_B, DEFAULT_D),
            ..f.clone()
        };
        let w: f64 = 31.6;
        let exact = w.powf(q);
        let low_db = 20.0 * (common.eval(Complex64::new(0.0, w)).norm() / exact).log10();
        // (d/b)^q = 0.9^0.9: −0.823 dB.
        assert!(
            (low_db - 20.0 * 0.9f64.powf(0.9).log10()).abs() < 0.01,
            "{low_db}"
        );
        let fixed_db = 20.0 * (f.eval(Complex64::new(0.0, w)).norm() / exact).log10();
        assert!(fixed_db.abs() < 0.01, "{fixed_db}");
    }
}
