//! The continuous-model layer (`fmi_export::ode`) through the model it hands the front ends:
//! time events, the bound on events per step, the tolerances and their checks. (The example
//! models in examples/ are checked against closed forms and independent integrations, and as
//! FMUs in FMPy and rust-fmi.)

use fmi_export::model::with_start_values;
use fmi_export::ode::{Ode, OdeModel, Tolerances, MAX_EVENTS_PER_STEP};
use fmi_export::{DefaultExperiment, Model, ModelError, ModelInfo, Status, Variables};
use serde::{Deserialize, Serialize};

fn info() -> ModelInfo {
    ModelInfo {
        description: "test model",
        semantics_html: "",
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
    }
}

/// x' = u, reset to 0 at every multiple of `period` (time events), counting the resets.
#[derive(Debug, Clone, Serialize, Deserialize, Variables)]
struct Sawtooth {
    #[variable(causality = output, initial = exact, start = 0.0, depends_on = [])]
    x: f64,
    #[variable(name = "der(x)", causality = local, derivative = "x")]
    der_x: f64,
    #[variable(causality = input, start = 1.0)]
    u: f64,
    #[variable(causality = parameter, start = 0.55)]
    period: f64,
    #[variable(causality = output, variability = discrete, depends_on = [])]
    resets: i32,
}

impl OdeModel for Sawtooth {
    const MODEL_IDENTIFIER: &'static str = "Sawtooth";
    fn info() -> ModelInfo {
        info()
    }
    fn new() -> Self {
        Sawtooth {
            x: 0.0,
            der_x: 0.0,
            u: 0.0,
            period: 0.0,
            resets: 0,
        }
    }
    fn initialize(&mut self, _start_time: f64) -> Result<(), ModelError> {
        if self.period > 0.0 {
            Ok(())
        } else {
            Err(ModelError::error("period must be > 0"))
        }
    }
    fn derivatives(&mut self, _t: f64) {
        self.der_x = self.u;
    }
    fn next_time_event(&self, _t: f64) -> Option<f64> {
        Some(f64::from(self.resets + 1) * self.period)
    }
    fn event(&mut self, _t: f64) -> Result<(), ModelError> {
        self.x = 0.0;
        self.resets += 1;
        Ok(())
    }
}

#[test]
fn time_events_inside_a_step_happen_at_their_time() {
    for step in [1.0, 0.1, 0.25] {
        let mut m: Ode<Sawtooth> = with_start_values().unwrap();
        m.exit_initialization(0.0).unwrap();
        let n = (1.0 / step as f64).round() as usize;
        let mut t = 0.0;
        for _ in 0..n {
            m.do_step(t, step).unwrap();
            t += step;
        }
        let (x, resets) = (m.model().x, m.model().resets);
        // One reset at 0.55 (the next one, 1.1, is after the end).
        let expected = t - 0.55;
        assert_eq!(resets, 1, "step {step}");
        assert!(
            (x - expected).abs() < 1e-12,
            "step {step}: x = {x}, expected {expected}"
        );
    }
    // An event at the end of a step happens in that step.
    let mut m: Ode<Sawtooth> = with_start_values().unwrap();
    m.exit_initialization(0.0).unwrap();
    m.do_step(0.0, 0.55).unwrap();
    assert_eq!((m.model().x, m.model().resets), (0.0, 1));
}

mod chatter {
    use super::*;

    /// x' = −1 while x ≥ 0 and +1 below: the solution slides along x = 0, crossing it at every
    /// solver step, an event each time.
    #[derive(Debug, Clone, Serialize, Deserialize, Variables)]
    struct Chatter {
        #[variable(causality = output, initial = exact, start = 0.5, depends_on = [])]
        x: f64,
        #[variable(name = "der(x)", causality = local, derivative = "x")]
        der_x: f64,
    }

    impl OdeModel for Chatter {
        const MODEL_IDENTIFIER: &'static str = "Chatter";
        const EVENT_INDICATORS: usize = 1;
        fn info() -> ModelInfo {
            info()
        }
        fn new() -> Self {
            Chatter { x: 0.0, der_x: 0.0 }
        }
        fn derivatives(&mut self, _t: f64) {
            self.der_x = if self.x >= 0.0 { -1.0 } else { 1.0 };
        }
        fn event_indicators(&self, _t: f64, z: &mut [f64]) {
            z[0] = self.x;
        }
    }

    #[test]
    fn a_chattering_model_fails_the_step_after_the_bounded_number_of_events() {
        let mut m: Ode<Chatter> = with_start_values().unwrap();
        m.exit_initialization(0.0).unwrap();
        let started = std::time::Instant::now();
        let outcome = m.do_step(0.0, 1.0);
        let e = outcome.expect_err("the sliding mode needs more events than allowed");
        assert_eq!(e.status, Status::Error);
        assert!(
            e.message
                .contains(&format!("more than {MAX_EVENTS_PER_STEP} events")),
            "{e}"
        );
        assert!(
            started.elapsed().as_secs() < 10,
            "took {:?}",
            started.elapsed()
        );
    }
}

mod decay {
    use super::*;

    /// x' = −x with the solver tolerances as parameters.
    #[derive(Debug, Clone, Serialize, Deserialize, Variables)]
    struct Decay {
        #[variable(causality = output, initial = exact, start = 1.0, depends_on = [])]
        x: f64,
        #[variable(name = "der(x)", causality = local, derivative = "x")]
        der_x: f64,
        #[tolerances]
        tolerances: Tolerances,
    }

    impl OdeModel for Decay {
        const MODEL_IDENTIFIER: &'static str = "Decay";
        fn info() -> ModelInfo {
            info()
        }
        fn new() -> Self {
            Decay {
                x: 0.0,
                der_x: 0.0,
                tolerances: Tolerances::DEFAULT,
            }
        }
        fn derivatives(&mut self, _t: f64) {
            self.der_x = -self.x;
        }
    }

    const RTOL: u32 = 2;
    const ATOL: u32 = 3;

    /// The relative error of x(4) after one communication step of 4 s.
    fn decay_error(rtol: f64, experiment: Option<f64>) -> f64 {
        let mut m: Ode<Decay> = with_start_values().unwrap();
        assert_eq!(Decay::VARIABLES[RTOL as usize].name, "rtol");
        assert!(m.set_real(RTOL, rtol) && m.set_real(ATOL, 1e-14));
        if let Some(tolerance) = experiment {
            m.set_experiment_tolerance(tolerance).unwrap();
        }
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 4.0).unwrap();
        let exact = (-4.0_f64).exp();
        (m.model().x - exact).abs() / exact
    }

    #[test]
    fn an_experiment_tolerance_tightens_rtol_and_never_loosens_it() {
        let loose = decay_error(1e-3, None);
        let tightened = decay_error(1e-3, Some(1e-11));
        let not_loosened = decay_error(1e-11, Some(1e-3));
        assert!(loose > 1e-8, "rtol 1e-3: {loose:e}");
        assert!(
            tightened < 1e-9,
            "rtol 1e-3, experiment 1e-11: {tightened:e}"
        );
        assert!(
            not_loosened < 1e-9,
            "rtol 1e-11, experiment 1e-3: {not_loosened:e}"
        );
    }

    #[test]
    fn tolerances_outside_their_range_are_refused_when_set() {
        let m: Ode<Decay> = with_start_values().unwrap();
        let rtol = &Decay::VARIABLES[RTOL as usize];
        let atol = &Decay::VARIABLES[ATOL as usize];
        for (var, value) in [
            (rtol, 0.0),
            (rtol, 1e-20),
            (rtol, 0.5),
            (atol, 0.0),
            (atol, -1e-9),
        ] {
            let e = m
                .check_set(var, fmi_export::Value::Real(value))
                .expect_err(&format!("{} = {value} accepted", var.name));
            assert!(e.message.contains(var.name), "{e}");
        }
        for value in [1e-13, 1e-6, 0.1] {
            m.check_set(rtol, fmi_export::Value::Real(value)).unwrap();
        }
        let mut m = m;
        for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
            assert!(
                m.set_experiment_tolerance(bad).is_err(),
                "experiment tolerance {bad}"
            );
        }
    }

    #[test]
    fn a_restored_state_with_a_forged_experiment_tolerance_is_refused() {
        let mut m: Ode<Decay> = with_start_values().unwrap();
        m.set_experiment_tolerance(1e-8).unwrap();
        m.exit_initialization(0.0).unwrap();
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains("1e-8"), "{json}");
        let forged: Ode<Decay> = serde_json::from_str(&json.replace("1e-8", "-1.0")).unwrap();
        assert!(forged.check_restored(&m).is_err());
        let honest: Ode<Decay> = serde_json::from_str(&json).unwrap();
        honest.check_restored(&m).unwrap();
        m.do_step(0.0, 0.3).unwrap();
        let json = serde_json::to_string(&m).unwrap();
        for bad in ["-0.5", "1e400", "null"] {
            let hint =
                serde_json::to_string(&serde_json::to_value(&m).unwrap()["step_hint"]).unwrap();
            let forged = json.replace(
                &format!("\"step_hint\":{hint}"),
                &format!("\"step_hint\":{bad}"),
            );
            assert_ne!(forged, json);
            if let Ok(forged) = serde_json::from_str::<Ode<Decay>>(&forged) {
                assert!(
                    forged.check_restored(&m).is_err(),
                    "step_hint {bad} accepted"
                );
            }
        }
    }

    #[test]
    fn a_restored_state_continues_bit_for_bit() {
        let mut m: Ode<Decay> = with_start_values().unwrap();
        assert!(m.set_real(RTOL, 1e-4));
        m.exit_initialization(0.0).unwrap();
        for k in 0..3 {
            m.do_step(k as f64 * 0.7, 0.7).unwrap();
        }
        let saved = serde_json::to_vec(&m).unwrap();
        let run = |m: &mut Ode<Decay>| -> Vec<u64> {
            (3..8)
                .map(|k| {
                    m.do_step(k as f64 * 0.7, 0.7).unwrap();
                    m.model().x.to_bits()
                })
                .collect()
        };
        let straight = run(&mut m);
        let mut restored: Ode<Decay> = serde_json::from_slice(&saved).unwrap();
        restored.check_restored(&m).unwrap();
        assert_eq!(run(&mut restored), straight);
    }

    #[test]
    fn the_description_lists_states_and_derivatives_in_both_versions() {
        let fmi2 =
            fmi_export::description::model_description_xml::<Ode<Decay>, fmi_export::fmi2::Fmi2>();
        assert!(fmi2.contains(r#"<Real derivative="1"/>"#), "{fmi2}");
        assert!(fmi2.contains("<Derivatives>"), "{fmi2}");
        let fmi3 =
            fmi_export::description::model_description_xml::<Ode<Decay>, fmi_export::fmi3::Fmi3>();
        assert!(fmi3.contains(r#"derivative="0""#), "{fmi3}");
        assert!(fmi3.contains("<ContinuousStateDerivative"), "{fmi3}");
        fmi_export::description::check::<Ode<Decay>, fmi_export::fmi2::Fmi2>().unwrap();
        fmi_export::description::check::<Ode<Decay>, fmi_export::fmi3::Fmi3>().unwrap();
    }
}

#[test]
fn a_step_too_long_for_the_solver_fails_within_the_step_budget() {
    // The sawtooth's time events every 0.55 s: a step of 1e9 s holds ~1.8e9 of them.
    let mut m: Ode<Sawtooth> = with_start_values().unwrap();
    m.exit_initialization(0.0).unwrap();
    let started = std::time::Instant::now();
    let e = m.do_step(0.0, 1e9).expect_err("too many events");
    assert!(e.message.contains("events"), "{e}");
    assert!(
        started.elapsed().as_secs() < 10,
        "took {:?}",
        started.elapsed()
    );
}

mod oscillator {
    use super::*;

    /// x'' = −x as two states.
    #[derive(Debug, Clone, Serialize, Deserialize, Variables)]
    struct Oscillator {
        #[variable(causality = output, initial = exact, start = 1.0, depends_on = [])]
        x: f64,
        #[variable(name = "der(x)", causality = local, derivative = "x")]
        der_x: f64,
        #[variable(causality = output, initial = exact, start = 0.0, depends_on = [])]
        v: f64,
        #[variable(name = "der(v)", causality = local, derivative = "v")]
        der_v: f64,
    }

    impl OdeModel for Oscillator {
        const MODEL_IDENTIFIER: &'static str = "Oscillator";
        fn info() -> ModelInfo {
            info()
        }
        fn new() -> Self {
            Oscillator {
                x: 0.0,
                der_x: 0.0,
                v: 0.0,
                der_v: 0.0,
            }
        }
        fn derivatives(&mut self, _t: f64) {
            self.der_x = self.v;
            self.der_v = -self.x;
        }
    }

    #[test]
    fn a_step_needing_too_many_solver_steps_fails_within_the_budget() {
        // 1e7 s are 1.6 million periods, some ten solver steps each.
        let mut m: Ode<Oscillator> = with_start_values().unwrap();
        m.exit_initialization(0.0).unwrap();
        let started = std::time::Instant::now();
        let e = m.do_step(0.0, 1e7).expect_err("too many steps");
        assert!(
            e.message.contains(&format!(
                "more than {} steps",
                fmi_export::ode::MAX_SOLVER_STEPS
            )),
            "{e}"
        );
        assert!(
            started.elapsed().as_secs() < 20,
            "took {:?}",
            started.elapsed()
        );
        // A step the budget allows is taken, and the oscillator keeps its energy.
        let mut m: Ode<Oscillator> = with_start_values().unwrap();
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 100.0).unwrap();
        let (x, v) = (m.model().x, m.model().v);
        assert!(
            (x - 100.0_f64.cos()).abs() < 1e-4 && (v + 100.0_f64.sin()).abs() < 1e-4,
            "{x} {v}"
        );
    }
}
