//! Prints, as JSON, the IRID that `FractionalOperator` runs for s^r, for the orders given on the
//! command line (sample period 1e-4 s, order 5): the fitted order (r, or r − 1 above the split),
//! its section coefficients, frequency response at 1…π/Ts rad/s, and the operator's first
//! impulse-response samples. `tests/python/test_irid.py` compares them with an independent
//! NumPy/SciPy implementation of the same method.
//!
//! Usage: irid_dump R [R ...]

use fopid::fractional::{Approximation, FractionalOperator};

fn main() {
    let ts = 1e-4;
    let mut out = Vec::new();
    for arg in std::env::args().skip(1) {
        let r: f64 = match arg.parse() {
            Ok(r) => r,
            Err(e) => {
                eprintln!("irid_dump: {arg:?} is not a number: {e}");
                std::process::exit(2);
            }
        };
        // The fit the operator runs: s^(r−1) for r above the split (see fopid::irid).
        let fitted = if r > fopid::irid::SPLIT_ABOVE {
            r - 1.0
        } else {
            r
        };
        let design = match fopid::irid::design(fitted, ts, 5) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("irid_dump: r = {r}: {e}");
                std::process::exit(1);
            }
        };
        let mut op =
            FractionalOperator::new(r, ts, Approximation::default_irid()).expect("designed above");
        let impulse: Vec<f64> = (0..200)
            .map(|k| op.step(if k == 0 { 1.0 } else { 0.0 }))
            .collect();
        let freqs: Vec<f64> = (0..=60)
            .map(|i| 10f64.powf(i as f64 / 60.0 * (std::f64::consts::PI / ts).log10() * 0.999))
            .collect();
        let response: Vec<[f64; 2]> = freqs
            .iter()
            .map(|&w| {
                let h = design.freq_response(w);
                [h.re, h.im]
            })
            .collect();
        out.push(format!(
            "{{\"r\": {r}, \"fitted_r\": {fitted}, \"ts\": {ts}, \"window\": {}, \"fit_rms\": {}, \"gain\": {}, \"sections\": {:?}, \"freqs\": {freqs:?}, \"response\": {response:?}, \"impulse\": {impulse:?}}}",
            design.window,
            design.fit_rms,
            design.gain,
            design.section_coefficients(),
        ));
    }
    println!("[{}]", out.join(",\n"));
}
