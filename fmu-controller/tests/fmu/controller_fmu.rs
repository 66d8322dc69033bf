//! FopidController through its exported C functions: the interface as its crate docs and the
//! README describe it, exact agreement with `fopid::DiscreteFopid`, design mode against
//! `fopid::tuning`, misuse, FMU states and threads.

use std::ptr;
use std::sync::OnceLock;

use fmi_abi::fmi2::{fmi2FMUstate, fmi2Status};
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};
use fmu_controller::*;
use fopid::plant::Plant;
use fopid::tuning::{tune_fopid, Spec};
use fopid::{Approximation, ControllerConfig, DiscreteFopid, FopidParams, OutputLimits};

#[allow(non_upper_case_globals)]
mod statuses {
    use super::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
    pub const fmi2Error: fmi2Status = fmi2Status::fmi2Error;
}
use statuses::*;

type Inst = Host<'static, Fmi2>;

fn inst() -> Inst {
    static FMU: OnceLock<Fmu<Fmi2>> = OnceLock::new();
    Host::new(FMU.get_or_init(|| fmu2!(fmu_controller)))
}

/// C1 of eq. 30 and the interface's defaults, written out independently of the FMU's table.
fn c1_config() -> ControllerConfig {
    ControllerConfig {
        params: FopidParams {
            kp: 8.032,
            ki: 13.207,
            kd: 0.0076,
            lambda: 0.983,
            mu: 0.983,
        },
        ts: 1e-4,
        approximation: Approximation::default(),
        limits: None,
    }
}

#[test]
fn model_description_matches_the_interface_and_validates() {
    let xml =
        fmi_export::description::model_description_xml::<FopidController, fmi_export::fmi2::Fmi2>();
    let md = model_description::ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.validate(), Ok(()));
    assert_eq!(md.model_name, "FopidController");
    let names: Vec<&str> = md.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names[..24],
        [
            "reference",
            "measurement",
            "u",
            "Kp",
            "Ki",
            "Kd",
            "lambda",
            "mu",
            "sample_period",
            "u_min",
            "u_max",
            "oustaloup_wb",
            "oustaloup_wh",
            "wc",
            "pm",
            "a",
            "plant_K",
            "plant_tau1",
            "plant_tau2",
            "active_Kp",
            "active_Ki",
            "active_Kd",
            "active_lambda",
            "active_mu"
        ]
    );
    for (i, v) in md.model_variables.iter().take(24).enumerate() {
        assert_eq!(
            v.value_reference as usize, i,
            "Reals start at vr 0 in order"
        );
    }
    let u = md.variable("u").unwrap();
    assert_eq!(
        format!("{:?}/{:?}", u.causality, u.variability),
        "Output/Discrete"
    );
    for (name, start) in [
        ("Kp", 8.032),
        ("Ki", 13.207),
        ("Kd", 0.0076),
        ("wc", 40.0),
        ("pm", 55.0),
        ("a", 9.968),
        ("plant_K", 47979.257),
    ] {
        let model_description::VariableValue::Real(r) = &md.variable(name).unwrap().value else {
            panic!()
        };
        assert_eq!(r.start, Some(start), "{name}");
    }
    for name in [
        "approximation",
        "oustaloup_order",
        "gl_memory",
        "design_mode",
        "limit_output",
        "irid_order",
        "refined_b",
        "refined_d",
    ] {
        let v = md.variable(name).unwrap();
        assert_eq!(format!("{:?}", v.causality), "Parameter", "{name}");
    }
    // FOMCON's weights, Chen's order, and the four approximations' range.
    for (name, start) in [("refined_b", 10.0), ("refined_d", 9.0)] {
        let model_description::VariableValue::Real(r) = &md.variable(name).unwrap().value else {
            panic!("{name} is not a Real")
        };
        assert_eq!(r.start, Some(start), "{name}");
    }
    let xml_has = |needle: &str| xml.contains(needle);
    assert!(xml_has(r#"name="irid_order""#) && xml_has(r#"start="5""#));
    assert!(xml_has(r#"min="1" max="4""#), "approximation range 1..4");
    assert!(md.unit("deg").is_some() && md.unit("rad/s").is_some() && md.unit("rpm").is_some());
    // u depends on the two inputs (indices 1 and 2).
    let outputs = &md.model_structure.outputs;
    assert_eq!(
        (outputs[0].index, outputs[0].dependencies.as_deref()),
        (3, Some(&[1, 2][..]))
    );
    let initial: Vec<u32> = md
        .model_structure
        .initial_unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    // u and the calculated parameters: active_Kp … active_mu, and active_a (the last variable).
    assert_eq!(initial, [3, 20, 21, 22, 23, 24, 33]);
    assert_eq!(md.model_variables[32].name, "active_a");
}

#[test]
fn constant_error_response_equals_the_core_controller_bit_for_bit() {
    for (approximation, limits) in [
        (Approximation::default(), None),
        (Approximation::default_irid(), None),
        (
            Approximation::Irid { order: 4 },
            Some(OutputLimits {
                min: -40.0,
                max: 40.0,
            }),
        ),
        (Approximation::default_refined_oustaloup(), None),
        (
            Approximation::RefinedOustaloup {
                wb: 1e-3,
                wh: 1e4,
                order: 4,
                b: 8.0,
                d: 7.0,
            },
            None,
        ),
        (
            Approximation::GrunwaldLetnikov { memory: 500 },
            Some(OutputLimits {
                min: -40.0,
                max: 40.0,
            }),
        ),
    ] {
        let c = inst();
        assert_eq!(c.set(vr::REFERENCE, 1000.0), fmi2OK);
        assert_eq!(c.set(vr::MEASUREMENT, 400.0), fmi2OK);
        let set_int =
            |vr: u32, v: i32| assert_eq!(unsafe { fmi2SetInteger(c.c, &vr, 1, &v) }, fmi2OK);
        match approximation {
            Approximation::GrunwaldLetnikov { memory } => {
                set_int(vr::APPROXIMATION, 2);
                set_int(vr::GL_MEMORY, memory as i32);
            }
            Approximation::Irid { order } => {
                set_int(vr::APPROXIMATION, 3);
                set_int(vr::IRID_ORDER, order as i32);
            }
            Approximation::RefinedOustaloup {
                wb,
                wh,
                order,
                b,
                d,
            } => {
                set_int(vr::APPROXIMATION, 4);
                set_int(vr::OUSTALOUP_ORDER, order as i32);
                for (vr, v) in [
                    (vr::OUSTALOUP_WB, wb),
                    (vr::OUSTALOUP_WH, wh),
                    (vr::REFINED_B, b),
                    (vr::REFINED_D, d),
                ] {
                    assert_eq!(c.set(vr, v), fmi2OK);
                }
            }
            Approximation::Oustaloup { .. } => {}
        }
        if let Some(l) = limits {
            assert_eq!(
                unsafe { fmi2SetBoolean(c.c, &vr::LIMIT_OUTPUT, 1, &1) },
                fmi2OK
            );
            assert_eq!(c.set(vr::U_MIN, l.min), fmi2OK);
            assert_eq!(c.set(vr::U_MAX, l.max), fmi2OK);
        }
        c.init(0.0);
        let mut core = DiscreteFopid::new(ControllerConfig {
            approximation,
            limits,
            ..c1_config()
        })
        .unwrap();
        assert_eq!(
            c.get(vr::U).to_bits(),
            core.step(600.0).unwrap().to_bits(),
            "first sample at t0"
        );
        let mut t = 0.0;
        for k in 0..300 {
            // Mix one-sample and five-sample communication steps.
            let n = if k % 3 == 0 { 5 } else { 1 };
            let h = n as f64 * 1e-4;
            assert_eq!(
                unsafe { fmi2DoStep(c.c, t, h, 1) },
                fmi2OK,
                "{:?}",
                c.log.take()
            );
            t += h;
            let mut expected = 0.0;
            for _ in 0..n {
                expected = core.step(600.0).unwrap();
            }
            assert_eq!(c.get(vr::U).to_bits(), expected.to_bits(), "step {k}");
        }
        for (vr, x) in [
            (vr::ACTIVE_KP, 8.032),
            (vr::ACTIVE_KI, 13.207),
            (vr::ACTIVE_KD, 0.0076),
            (vr::ACTIVE_LAMBDA, 0.983),
        ] {
            assert_eq!(c.get(vr), x);
        }
    }
}

#[test]
fn design_mode_uses_the_papers_tuning() {
    let c = inst();
    assert_eq!(
        unsafe { fmi2SetBoolean(c.c, &vr::DESIGN_MODE, 1, &1) },
        fmi2OK
    );
    c.enter(0.0);
    // Calculated parameters are available in initialization mode already.
    let in_init = c.get(vr::ACTIVE_KP);
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(c.c) },
        fmi2OK,
        "{:?}",
        c.log.take()
    );
    let tuned = tune_fopid(
        &Plant::PMSM,
        Spec {
            wc: 40.0,
            pm_deg: 55.0,
        },
        9.968,
    )
    .unwrap()
    .params;
    let active = [
        vr::ACTIVE_KP,
        vr::ACTIVE_KI,
        vr::ACTIVE_KD,
        vr::ACTIVE_LAMBDA,
        vr::ACTIVE_MU,
    ]
    .map(|v| c.get(v));
    assert_eq!(
        active,
        [tuned.kp, tuned.ki, tuned.kd, tuned.lambda, tuned.mu]
    );
    assert_eq!(in_init, tuned.kp);
    println!("design mode gains {active:?}; paper C1: 8.032 13.207 0.0076 0.983 0.983");
    // The paper prints C1 to 3-4 significant digits.
    assert!((active[0] - 8.032).abs() < 5e-3 && (active[1] - 13.207).abs() < 5e-2);
    assert!((active[3] - 0.983).abs() < 5e-3 && (active[2] - 0.0076).abs() < 1e-4);
    // A value no design can use is refused when it is set, naming the variable.
    let c = inst();
    assert_eq!(
        unsafe { fmi2SetBoolean(c.c, &vr::DESIGN_MODE, 1, &1) },
        fmi2OK
    );
    assert_eq!(c.set(vr::A, -1.0), fmi2Error);
    assert!(c.log.last_error().unwrap().contains("a = -1"));
    // A specification the tuning rejects: fmi2Error carrying the core's own message.
    let candidates = [40.0, 1.0, 1e3, 1e5].into_iter().flat_map(|wc| {
        [55.0, 1.0, 10.0, 120.0, 170.0]
            .into_iter()
            .flat_map(move |pm_deg| [9.968, 1e-3, 1.0, 1e6].map(|a| (wc, pm_deg, a)))
    });
    let (spec, a, core_error) = candidates
        .into_iter()
        .find_map(|(wc, pm_deg, a)| {
            let spec = Spec { wc, pm_deg };
            tune_fopid(&Plant::PMSM, spec, a)
                .err()
                .map(|e| (spec, a, e))
        })
        .expect("one of these specifications is infeasible");
    let c = inst();
    assert_eq!(
        unsafe { fmi2SetBoolean(c.c, &vr::DESIGN_MODE, 1, &1) },
        fmi2OK
    );
    assert_eq!(c.set(vr::WC, spec.wc), fmi2OK);
    assert_eq!(c.set(vr::PM, spec.pm_deg), fmi2OK);
    assert_eq!(c.set(vr::A, a), fmi2OK);
    c.enter(0.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c.c) }, fmi2Error);
    let message = c.log.last_error().unwrap();
    assert!(message.contains(&core_error.to_string()), "{message}");
    println!("infeasible design: {message}");
}

/// ITAE ∫₀² t|e| dt of the unit-step error of the PMSM loop tuned with a for (40 rad/s, 55°),
/// from the core's de Hoog reference on 4001 times (not the search's Talbot engine).
fn reference_itae(a: f64) -> f64 {
    let spec = Spec {
        wc: 40.0,
        pm_deg: 55.0,
    };
    let params = tune_fopid(&Plant::PMSM, spec, a).unwrap().params;
    let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 5e-4).collect();
    let mut e = vec![1.0];
    let y = fopid::reference::step_response(&params, &Plant::PMSM, &t[1..]).unwrap();
    e.extend(y.iter().map(|v| 1.0 - v));
    fopid::metrics::itae(&t, &e).unwrap()
}

#[test]
fn design_mode_with_a_zero_tunes_with_the_itae_optimal_a() {
    let design = |a: f64| {
        let c = inst();
        assert_eq!(
            unsafe { fmi2SetBoolean(c.c, &vr::DESIGN_MODE, 1, &1) },
            fmi2OK
        );
        assert_eq!(c.set(vr::A, a), fmi2OK, "{:?}", c.log.take());
        c
    };
    let c = design(0.0);
    c.init(0.0);
    let active_a = c.get(vr::ACTIVE_A);
    // The a is the exact search's (`fopid tune --a auto`), bit for bit, and the gains are its.
    let spec = Spec {
        wc: 40.0,
        pm_deg: 55.0,
    };
    let engine = estimation::response::ItaeEngine::paper_default();
    let optimum = estimation::exact::optimal_a(
        &engine,
        &Plant::PMSM,
        spec,
        &estimation::exact::ExactConfig::default(),
    )
    .unwrap();
    assert_eq!(active_a, optimum.a);
    let active = [
        vr::ACTIVE_KP,
        vr::ACTIVE_KI,
        vr::ACTIVE_KD,
        vr::ACTIVE_LAMBDA,
    ]
    .map(|v| c.get(v));
    let p = optimum.params;
    assert_eq!(active, [p.kp, p.ki, p.kd, p.lambda]);
    // Independent truth: under the de Hoog reference it is a minimum against ±1 % and beats the
    // paper's C1 (a = 9.968, 0.33 % more ITAE: estimation README).
    let j = reference_itae(active_a);
    assert!(j < reference_itae(0.99 * active_a) && j < reference_itae(1.01 * active_a));
    assert!(j < reference_itae(9.968) / 1.003, "{j}");
    // A given a is the a in use; manual gains have none.
    let given = design(9.968);
    given.init(0.0);
    assert_eq!(given.get(vr::ACTIVE_A), 9.968);
    let manual = inst();
    manual.init(0.0);
    assert_eq!(manual.get(vr::ACTIVE_A), 0.0);
    // An FMU state of the searched design is restored by another instance (which searches
    // again to check it) and by the same one (which reuses its result), and runs on alike.
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c.c, &mut state) }, fmi2OK);
    let first = run_segment(&c, 0.0);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(c.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(c.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    for target in [&design(0.0), &c] {
        let mut restored: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            unsafe { fmi2DeSerializeFMUstate(target.c, bytes.as_ptr(), size, &mut restored) },
            fmi2OK,
            "{:?}",
            target.log.take()
        );
        assert_eq!(unsafe { fmi2SetFMUstate(target.c, restored) }, fmi2OK);
        assert_eq!(target.get(vr::ACTIVE_A), active_a);
        assert_eq!(run_segment(target, 0.0), first);
        unsafe { fmi2FreeFMUstate(target.c, &mut restored) };
    }
    unsafe { fmi2FreeFMUstate(c.c, &mut state) };
    // A specification no a can meet: fmi2Error naming the search; a < 0 is refused when set.
    let c = design(0.0);
    assert_eq!(c.set(vr::WC, 400.0), fmi2OK);
    assert_eq!(c.set(vr::PM, 85.0), fmi2OK);
    c.enter(0.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c.c) }, fmi2Error);
    let message = c.log.last_error().unwrap();
    assert!(
        message.contains("ITAE-optimal a") && message.contains("no optimal a for wc = 400"),
        "{message}"
    );
    let c = inst();
    assert_eq!(c.set(vr::A, -0.5), fmi2Error);
    assert!(c
        .log
        .last_error()
        .unwrap()
        .contains("or 0 for the ITAE-optimal a"));
}

#[test]
fn any_step_size_is_accepted_and_bad_parameters_are_refused_when_set() {
    // Steps that are not multiples of Ts, shorter than Ts, or long (variable_step.rs checks
    // the values against the controller stepped directly).
    for h in [1.5e-4, 0.4e-4, 0.3] {
        let c = inst();
        c.init(0.0);
        assert_eq!(unsafe { fmi2DoStep(c.c, 0.0, h, 1) }, fmi2OK, "h = {h}");
    }
    let c = inst();
    assert_eq!(
        unsafe { fmi2SetInteger(c.c, &vr::APPROXIMATION, 1, &5) },
        fmi2Error
    );
    assert!(c.log.last_error().unwrap().contains("approximation = 5"));
    for (vr, value, name) in [
        (vr::KP, -1.0, "Kp = -1"),
        (vr::SAMPLE_PERIOD, 0.0, "sample_period = 0"),
        (vr::SAMPLE_PERIOD, 1e-300, "sample_period = 1e-300"),
        (vr::LAMBDA, 2.0, "lambda = 2"),
        (vr::REFINED_B, -1.0, "refined_b = -1"),
        (vr::REFINED_D, 0.0, "refined_d = 0"),
    ] {
        let c = inst();
        assert_eq!(c.set(vr, value), fmi2Error, "{name}");
        assert!(c.log.last_error().unwrap().contains(name), "{name}");
    }
    for (vr, value, name) in [
        (vr::GL_MEMORY, 100_001, "gl_memory = 100001"),
        (vr::OUSTALOUP_ORDER, 0, "oustaloup_order = 0"),
        (
            vr::OUSTALOUP_ORDER,
            i32::MAX,
            "oustaloup_order = 2147483647",
        ),
        (vr::IRID_ORDER, 11, "irid_order = 11"),
        (vr::IRID_ORDER, 1, "irid_order = 1"),
    ] {
        let c = inst();
        assert_eq!(
            unsafe { fmi2SetInteger(c.c, &vr, 1, &value) },
            fmi2Error,
            "{name}"
        );
        assert!(c.log.last_error().unwrap().contains(name), "{name}");
    }
    // Relations are checked when leaving initialization.
    let c = inst();
    assert_eq!(
        unsafe { fmi2SetBoolean(c.c, &vr::LIMIT_OUTPUT, 1, &1) },
        fmi2OK
    );
    assert_eq!(c.set(vr::U_MIN, 5.0), fmi2OK);
    assert_eq!(c.set(vr::U_MAX, 1.0), fmi2OK);
    c.enter(0.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c.c) }, fmi2Error);
    assert!(c.log.last_error().unwrap().contains("min < max"));
    let c = inst();
    c.init(0.0);
    assert_eq!(c.set(vr::KP, 2.0), fmi2Error);
    assert!(c.log.last_error().unwrap().contains("`Kp`"));
    let c = inst();
    c.init(0.0);
    assert_eq!(c.set(vr::MEASUREMENT, f64::NAN), fmi2Error);
    assert!(c.log.last_error().unwrap().contains("`measurement`"));
}

fn run_segment(c: &Inst, t0: f64) -> Vec<u64> {
    (0..50)
        .map(|k| {
            assert_eq!(c.set(vr::MEASUREMENT, 10.0 * k as f64), fmi2OK);
            assert_eq!(
                unsafe { fmi2DoStep(c.c, t0 + k as f64 * 1e-4, 1e-4, 0) },
                fmi2OK
            );
            c.get(vr::U).to_bits()
        })
        .collect()
}

#[test]
fn restored_fmu_state_reproduces_outputs_bit_for_bit() {
    for approximation in [1, 3, 4] {
        restored_state_case(approximation);
    }
}

/// One approximation (1 Oustaloup, 3 IRID, 4 refined): the state holds every section.
fn restored_state_case(approximation: i32) {
    let c = inst();
    assert_eq!(c.set(vr::REFERENCE, 1000.0), fmi2OK);
    assert_eq!(
        unsafe { fmi2SetInteger(c.c, &vr::APPROXIMATION, 1, &approximation) },
        fmi2OK
    );
    c.init(0.0);
    let _ = run_segment(&c, 0.0);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c.c, &mut state) }, fmi2OK);
    let first = run_segment(&c, 50e-4);
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, state) }, fmi2OK);
    assert_eq!(run_segment(&c, 50e-4), first);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(c.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(c.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    let d = inst();
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(d.c, bytes.as_ptr(), size, &mut restored) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(d.c, restored) }, fmi2OK);
    assert_eq!(run_segment(&d, 50e-4), first);
    // Into an initialized instance of the same configuration, whose controller the check
    // compares with instead of rebuilding one (an IRID refit): accepted and continued alike,
    // and a changed filter gain is still refused.
    let mut again: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(c.c, bytes.as_ptr(), size, &mut again) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, again) }, fmi2OK);
    assert_eq!(run_segment(&c, 50e-4), first);
    unsafe { fmi2FreeFMUstate(c.c, &mut again) };
    let guid = fmi_export::description::token::<FopidController, fmi_export::fmi2::Fmi2>();
    // fmi2Byte is a C char: the envelope's bytes as u8.
    let raw: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
    let mut payload: serde_json::Value = fmi_export::snapshot::deserialize(&guid, &raw).unwrap();
    assert!(
        nudge_first_gain(&mut payload),
        "no filter gain in the state"
    );
    let tampered = fmi_export::snapshot::serialize(&guid, &payload).unwrap();
    let mut bad: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(c.c, tampered.as_ptr().cast(), tampered.len(), &mut bad) },
        fmi2Error
    );
    let error = c.log.last_error().unwrap();
    assert!(error.contains("coefficients"), "{error}");
    bytes[size - 1] ^= 1;
    let mut bad: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(d.c, bytes.as_ptr(), size, &mut bad) },
        fmi2Error
    );
    assert!(d.log.last_error().unwrap().contains("checksum"));
    unsafe { fmi2FreeFMUstate(c.c, &mut state) };
    unsafe { fmi2FreeFMUstate(d.c, &mut restored) };
}

/// Multiplies the first `gain` in a serialized state by 1 + 2^-40; false if there is none.
fn nudge_first_gain(node: &mut serde_json::Value) -> bool {
    match node {
        serde_json::Value::Object(map) => {
            if let Some(gain) = map.get_mut("gain").and_then(|g| g.as_f64()) {
                map["gain"] = serde_json::json!(gain * (1.0 + f64::EPSILON * 4096.0));
                return true;
            }
            map.values_mut().any(nudge_first_gain)
        }
        serde_json::Value::Array(items) => items.iter_mut().any(nudge_first_gain),
        _ => false,
    }
}

fn trajectory(reference: f64) -> Vec<u64> {
    let c = inst();
    assert_eq!(c.set(vr::REFERENCE, reference), fmi2OK);
    c.init(0.0);
    (0..2000)
        .map(|k| {
            assert_eq!(
                c.set(vr::MEASUREMENT, (k as f64 * 0.01).sin() * reference),
                fmi2OK
            );
            assert_eq!(unsafe { fmi2DoStep(c.c, k as f64 * 1e-4, 1e-4, 1) }, fmi2OK);
            c.get(vr::U).to_bits()
        })
        .collect()
}

#[test]
fn instances_on_several_threads_give_the_single_threaded_results() {
    let refs = [100.0, 500.0, 1000.0, 1500.0];
    let expected: Vec<Vec<u64>> = refs.iter().map(|&r| trajectory(r)).collect();
    let handles: Vec<_> = refs
        .iter()
        .map(|&r| std::thread::spawn(move || trajectory(r)))
        .collect();
    for (h, e) in handles.into_iter().zip(&expected) {
        assert_eq!(&h.join().unwrap(), e);
    }
}
