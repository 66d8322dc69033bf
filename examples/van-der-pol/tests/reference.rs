//! VanDerPol against an independent integration: classical fixed-step Runge-Kutta 4 with a
//! step of 1e-4 s (global error of order 1e-13 here), through the model the FMUs serve.

use example_van_der_pol::{vr, VanDerPol};
use fmi_export::model::with_start_values;
use fmi_export::ode::Ode;
use fmi_export::{Model, Variables};

fn rk4_reference(mu: f64, times: &[f64]) -> Vec<[f64; 2]> {
    let f = |x: [f64; 2]| [x[1], mu * (1.0 - x[0] * x[0]) * x[1] - x[0]];
    let h = 1e-4;
    let mut x = [2.0, 0.0];
    // Steps counted, not times summed: 2e5 sums of 1e-4 drift by more than a step's rounding.
    let mut steps = 0_u64;
    let mut out = Vec::new();
    for &target in times {
        let until = (target / h).round() as u64;
        while steps < until {
            let k1 = f(x);
            let k2 = f([x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]]);
            let k3 = f([x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]]);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            steps += 1;
        }
        out.push(x);
    }
    out
}

/// The largest deviation of (x0, x1) from the reference over 20 s with communication step
/// `step`.
fn worst_deviation(step: f64, mu: f64) -> f64 {
    let mut m: Ode<VanDerPol> = with_start_values().unwrap();
    assert!(m.set_real(vr::MU, mu));
    m.exit_initialization(0.0).unwrap();
    let n = (20.0 / step).round() as usize;
    let times: Vec<f64> = (1..=n).map(|i| i as f64 * step).collect();
    let reference = rk4_reference(mu, &times);
    let mut worst = 0.0_f64;
    for (i, want) in reference.iter().enumerate() {
        m.do_step(i as f64 * step, step).unwrap();
        let got = [m.get_real(vr::X0).unwrap(), m.get_real(vr::X1).unwrap()];
        worst = worst
            .max((got[0] - want[0]).abs())
            .max((got[1] - want[1]).abs());
    }
    worst
}

#[test]
fn the_oscillator_follows_an_independent_integration_to_1e_6() {
    for step in [0.1, 0.01] {
        let worst = worst_deviation(step, 1.0);
        assert!(worst < 1e-6, "step {step}: deviation {worst:e}");
    }
}
