//! Dahlquist's x against its exact solution x(0)·e^(−k·t), through the model the FMUs serve.

use example_dahlquist::{vr, Dahlquist};
use fmi_export::model::with_start_values;
use fmi_export::ode::Ode;
use fmi_export::{Model, Variables};

/// The largest relative error of x over 0..10 s with communication step `step`, k = `k`.
fn worst_relative_error(step: f64, k: f64, tolerances: Option<(f64, f64)>) -> f64 {
    let mut m: Ode<Dahlquist> = with_start_values().unwrap();
    assert!(m.set_real(vr::K, k));
    if let Some((rtol, atol)) = tolerances {
        assert!(m.set_real(vr::RTOL, rtol) && m.set_real(vr::ATOL, atol));
    }
    m.exit_initialization(0.0).unwrap();
    let n = (10.0 / step).round() as usize;
    let mut worst = 0.0_f64;
    for i in 0..n {
        m.do_step(i as f64 * step, step).unwrap();
        let t = (i + 1) as f64 * step;
        let exact = (-k * t).exp();
        worst = worst.max((m.get_real(vr::X).unwrap() - exact).abs() / exact);
    }
    worst
}

#[test]
fn x_follows_the_exponential_to_1e_8_relative_with_any_communication_step() {
    for step in [0.1, 0.01, 1e-3] {
        let worst = worst_relative_error(step, 1.0, None);
        assert!(worst < 1e-8, "step {step}: relative error {worst:e}");
    }
}

#[test]
fn the_tolerance_parameters_set_the_accuracy() {
    // Communication steps of 2.5 s, so that the solver's own steps are what the tolerances
    // choose.
    let loose = worst_relative_error(2.5, 1.0, Some((1e-3, 1e-12)));
    let tight = worst_relative_error(2.5, 1.0, Some((1e-11, 1e-12)));
    assert!(loose > 1e-7, "rtol 1e-3 gives {loose:e}");
    assert!(tight < 1e-9, "rtol 1e-11 gives {tight:e}");
}
