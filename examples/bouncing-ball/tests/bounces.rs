//! The ball's bounces against the closed form, through the model the FMUs serve.

use example_bouncing_ball::{vr, BouncingBall};
use fmi_export::model::with_start_values;
use fmi_export::ode::Ode;
use fmi_export::{Model, Variables};

/// The times of the first `n` floor contacts from h0 at rest: t1 = √(2·h0/|g|), then each
/// flight lasts 2·e^k·t1 (the speed after the k-th bounce is e^k·|g|·t1).
fn bounce_times(h0: f64, g: f64, e: f64, n: usize) -> Vec<f64> {
    let t1 = (2.0 * h0 / g.abs()).sqrt();
    let mut times = vec![t1];
    for k in 1..n {
        times.push(times[k - 1] + 2.0 * e.powi(k as i32) * t1);
    }
    times
}

/// Steps the ball with communication step `step` until `stop`; returns (t, h, v) after each
/// step.
fn run(step: f64, stop: f64) -> Vec<(f64, f64, f64)> {
    let mut ball: Ode<BouncingBall> = with_start_values().unwrap();
    ball.exit_initialization(0.0).unwrap();
    let n = (stop / step).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * step;
        ball.do_step(t, step).unwrap();
        out.push((
            (i + 1) as f64 * step,
            ball.get_real(vr::H).unwrap(),
            ball.get_real(vr::V).unwrap(),
        ));
    }
    out
}

#[test]
fn first_five_bounces_match_the_closed_form_for_any_communication_step() {
    let expected = bounce_times(1.0, -9.81, 0.7, 5);
    for step in [0.1, 0.01, 1e-3] {
        let trace = run(step, 3.0);
        // A bounce shows as v rising over a step. After a bounce at t_b with upward speed
        // v_b the flight is h = v_b·τ − (|g|/2)·τ², v = v_b − |g|·τ (τ = t − t_b), so the
        // state after the step gives τ = (−v + √(v² + 2·|g|·h))/|g|: the bounce time follows
        // from kinematics, independently of the solver.
        let g = 9.81;
        let mut found = Vec::new();
        let mut previous_v = 0.0;
        for &(t, h, v) in &trace {
            assert!(h >= 0.0, "h = {h} < 0 at t = {t} (step {step})");
            if v > previous_v {
                let tau = (-v + (v * v + 2.0 * g * h).sqrt()) / g;
                found.push(t - tau);
            }
            previous_v = v;
        }
        assert!(
            found.len() >= 5,
            "step {step}: only {} bounces",
            found.len()
        );
        for (k, (got, want)) in found.iter().zip(&expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-6,
                "step {step}: bounce {} at {got}, closed form {want}",
                k + 1
            );
        }
    }
}

#[test]
fn the_ball_comes_to_rest_on_the_floor() {
    // e = 0.7, v_min = 0.1: the speed after bounce k is 0.7^k·4.43 m/s, below 0.1 after the
    // 11th, some 2.4 s after the drop (the flights sum to t1·(1 + 2·Σ e^k)).
    let trace = run(0.01, 6.0);
    let &(_, h, v) = trace.last().unwrap();
    assert_eq!((h, v), (0.0, 0.0), "the ball still moves at the end");
    let t1 = (2.0_f64 / 9.81).sqrt();
    let rest_by = t1 * (1.0 + 2.0 * (1..=11).map(|k| 0.7_f64.powi(k)).sum::<f64>());
    let first_still = trace
        .iter()
        .find(|(_, h, v)| *h == 0.0 && *v == 0.0)
        .unwrap()
        .0;
    assert!(
        first_still <= rest_by + 0.01,
        "at rest only at {first_still} (expected by {rest_by})"
    );
    assert!(trace.iter().all(|(_, h, _)| *h >= 0.0));
}
