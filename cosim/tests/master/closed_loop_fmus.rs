//! End-to-end: the Rust master on the two FMUs of `systems/pmsm_speed_loop.ssd`, against the
//! exact continuous closed loop of the core crate (numerical inverse Laplace transform, no
//! approximation of s^α), for the paper's controllers C1, C3–C6.
//!
//! Tolerances are the issue's: |speed − exact| ≤ 0.5 % of the unit step (Gauss–Seidel, plant
//! first: textbook sampled-data control) and ≤ 1 % (Jacobi: one extra sample of delay).

use crate::fmus;

use cosim::{simulate, Algorithm, SimulationOptions, System};
use fopid::{FopidParams, Plant};

fn max_error(algorithm: Algorithm, gains: [f64; 5]) -> f64 {
    let mut system = System::load(&fmus::pmsm_ssd()).unwrap();
    assert_eq!(system.step_order(), vec!["plant", "controller"]);
    let options =
        fmus::speed_loop_options(algorithm, gains, 1.0, vec![], 1.0, &[("plant", "speed")]);
    let result = simulate(&mut system, &options).unwrap();
    assert_eq!(result.steps, 10_000);
    let speed = result.column("plant.speed").unwrap();
    let params = FopidParams {
        kp: gains[0],
        ki: gains[1],
        kd: gains[2],
        lambda: gains[3],
        mu: gains[4],
    };
    let exact = fopid::reference::step_response(&params, &Plant::PMSM, &result.times).unwrap();
    speed
        .iter()
        .zip(&exact)
        .map(|(y, e)| (y - e).abs())
        .fold(0.0, f64::max)
}

fn check_all(algorithm: Algorithm, tolerance: f64) {
    if !fmus::fmus_ready() {
        return;
    }
    let mut report = Vec::new();
    for (name, gains) in fmus::CONTROLLERS {
        let err = max_error(algorithm, gains);
        eprintln!("{algorithm:?} {name}: max |speed - exact| = {err:.3e} (tolerance {tolerance})");
        report.push((name, err));
    }
    for (name, err) in report {
        assert!(err <= tolerance, "{name}: {err} > {tolerance}");
    }
}

#[test]
fn gauss_seidel_matches_the_exact_loop_within_half_a_percent() {
    check_all(Algorithm::GaussSeidel, 0.005);
}

#[test]
fn jacobi_matches_the_exact_loop_within_one_percent() {
    check_all(Algorithm::Jacobi, 0.01);
}

#[test]
fn an_fmu_error_stops_the_run_with_the_fmus_message() {
    if !fmus::fmus_ready() {
        return;
    }
    let mut system = System::load(&fmus::pmsm_ssd()).unwrap();
    let options = SimulationOptions {
        stop: Some(1001.0),
        step: Some(1001.0),
        // One step of 1.001e7 samples: beyond the controller's bound of 1e7 samples per doStep,
        // which it refuses with fmi2Discard before computing anything.
        ..Default::default()
    };
    let err = simulate(&mut system, &options).unwrap_err().to_string();
    assert!(
        err.starts_with("controller: fmi2DoStep returned fmi2Discard"),
        "{err}"
    );
    assert!(err.contains("FMU log: "), "{err}");
    assert!(!err.contains('\n'));
}
