//! PmsmPlant through its exported C functions: the interface as its crate docs and the README
//! describe it, the step response against the analytic solution, misuse, FMU states and threads.

use std::ptr;
use std::sync::OnceLock;

use fmi_abi::fmi2::{fmi2FMUstate, fmi2Status};
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};
use fmu_plant::*;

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
    Host::new(FMU.get_or_init(|| fmu2!(fmu_plant)))
}

#[test]
fn model_description_matches_the_interface_and_validates() {
    let xml = fmi_export::description::model_description_xml::<PmsmPlant, fmi_export::fmi2::Fmi2>();
    let md = model_description::ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.validate(), Ok(()));
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "PmsmPlant");
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "PmsmPlant");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert!(!cs.can_be_instantiated_only_once_per_process && !cs.needs_execution_tool);
    let expected = [
        ("iq_ref", 0, "input", Some("A"), Some(0.0)),
        ("load_torque", 1, "input", Some("N.m"), Some(0.0)),
        ("speed", 2, "output", Some("rpm"), None),
        ("K", 3, "parameter", None, Some(47979.257)),
        ("tau1", 4, "parameter", Some("1/s"), Some(127.38)),
        ("tau2", 5, "parameter", Some("1/s2"), Some(9995.678)),
        ("torque_constant", 6, "parameter", Some("N.m/A"), Some(1.0)),
        ("initial_speed", 7, "parameter", Some("rpm"), Some(0.0)),
    ];
    assert_eq!(md.model_variables.len(), expected.len());
    for (v, (name, vr, causality, unit, start)) in md.model_variables.iter().zip(expected) {
        assert_eq!(v.name, name);
        assert_eq!(v.value_reference, vr);
        assert_eq!(format!("{:?}", v.causality).to_lowercase(), causality);
        let model_description::VariableValue::Real(real) = &v.value else {
            panic!("{name} is not Real")
        };
        assert_eq!(real.unit.as_deref(), unit, "{name}");
        assert_eq!(real.start, start, "{name}");
    }
    let rpm = md.unit("rpm").unwrap();
    let base = rpm.base_unit.as_ref().unwrap();
    assert_eq!(
        (base.s, base.rad, base.factor),
        (-1, 1, 0.10471975511965977)
    );
    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.step_size),
        (Some(0.0), Some(1.0), Some(1e-4))
    );
    let outputs = &md.model_structure.outputs;
    assert_eq!(outputs.len(), 1);
    assert_eq!(
        (outputs[0].index, outputs[0].dependencies.as_deref()),
        (3, Some(&[][..]))
    );
    let initial = &md.model_structure.initial_unknowns;
    assert_eq!(initial.len(), 1);
    assert_eq!(
        (initial[0].index, initial[0].dependencies.as_deref()),
        (3, Some(&[8][..]))
    );
}

/// y(t) for G(s) = K/(s(s² + a s + b)) driven by a constant u from rest at y0, by partial
/// fractions: Y = K u [A/s² + B/s + (C s + D)/(s² + a s + b)] with A = 1/b, B = −a/b²,
/// C = a/b², D = a²/b² − 1/b (the quadratic has complex roots −σ ± jω for the PMSM).
fn analytic_speed(k: f64, a: f64, b: f64, u: f64, y0: f64, t: f64) -> f64 {
    let (ca, cb, cc, cd) = (
        1.0 / b,
        -a / (b * b),
        a / (b * b),
        a * a / (b * b) - 1.0 / b,
    );
    let sigma = a / 2.0;
    let omega = (b - sigma * sigma).sqrt();
    let decay = (-sigma * t).exp();
    y0 + k
        * u
        * (ca * t
            + cb
            + cc * decay * (omega * t).cos()
            + (cd - cc * sigma) / omega * decay * (omega * t).sin())
}

#[test]
fn constant_input_response_matches_the_analytic_solution_for_several_step_sizes() {
    let (k, tau1, tau2) = (47979.257, 127.38, 9995.678);
    let (iq, load, cm, y0) = (2.0, 0.9, 1.5, 100.0);
    let u = iq - load / cm;
    assert!(
        tau1 * tau1 < 4.0 * tau2,
        "complex poles assumed by the formula"
    );
    for h in [1e-4f64, 1e-3, 0.0137, 0.1] {
        let p = inst();
        assert_eq!(p.set(vr::TORQUE_CONSTANT, cm), fmi2OK);
        assert_eq!(p.set(vr::INITIAL_SPEED, y0), fmi2OK);
        assert_eq!(p.set(vr::IQ_REF, iq), fmi2OK);
        assert_eq!(p.set(vr::LOAD_TORQUE, load), fmi2OK);
        p.init(0.0);
        assert_eq!(p.get(vr::SPEED), y0);
        let steps = (1.0 / h).round() as usize;
        let mut worst: f64 = 0.0;
        for n in 1..=steps {
            let t = (n - 1) as f64 * h;
            assert_eq!(unsafe { fmi2DoStep(p.c, t, h, 1) }, fmi2OK);
            let exact = analytic_speed(k, tau1, tau2, u, y0, n as f64 * h);
            worst = worst.max((p.get(vr::SPEED) - exact).abs() / (1.0 + exact.abs()));
        }
        println!("h = {h}: worst relative error {worst:e}");
        assert!(worst < 1e-10, "h = {h}: worst relative error {worst:e}");
    }
}

#[test]
fn misuse_is_reported_with_a_message() {
    let p = inst();
    assert_eq!(p.set(vr::IQ_REF, f64::NAN), fmi2Error);
    assert!(p
        .log
        .last_error()
        .unwrap()
        .contains("`iq_ref` (value reference 0) is not a finite number"));
    assert_eq!(unsafe { fmi2Reset(p.c) }, fmi2OK);
    // Out-of-range parameters are refused when set, naming the variable.
    assert_eq!(p.set(vr::TORQUE_CONSTANT, 0.0), fmi2Error);
    assert!(p
        .log
        .last_error()
        .unwrap()
        .contains("torque_constant = 0.0 is out of range: it must be > 0"));
    assert_eq!(unsafe { fmi2Reset(p.c) }, fmi2OK);
    assert_eq!(p.set(vr::TAU1, -3.0), fmi2Error);
    assert!(p.log.last_error().unwrap().contains("tau1 = -3"));
    assert_eq!(unsafe { fmi2Reset(p.c) }, fmi2OK);
    let p = inst();
    p.init(0.0);
    assert_eq!(unsafe { fmi2DoStep(p.c, 0.0, -1e-4, 1) }, fmi2Error);
    assert!(p.log.last_error().unwrap().contains("h = -0.0001"));
    let p = inst();
    p.init(0.0);
    assert_eq!(p.set(vr::K, 1.0), fmi2Error, "fixed parameter after init");
    assert!(p.log.last_error().unwrap().contains("`K`"));
    let p = inst();
    p.init(0.0);
    assert_eq!(unsafe { fmi2DoStep(p.c, 1e-3, 1e-4, 1) }, fmi2Error);
    assert!(p.log.last_error().unwrap().contains("does not continue"));
}

#[test]
fn restored_fmu_state_reproduces_outputs_bit_for_bit() {
    let p = inst();
    assert_eq!(p.set(vr::IQ_REF, 1.0), fmi2OK);
    p.init(0.0);
    for n in 0..10 {
        assert_eq!(unsafe { fmi2DoStep(p.c, n as f64 * 1e-3, 1e-3, 1) }, fmi2OK);
    }
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(p.c, &mut state) }, fmi2OK);
    let run = || -> Vec<u64> {
        (0..20)
            .map(|n| {
                assert_eq!(p.set(vr::IQ_REF, (n as f64 * 0.37).sin()), fmi2OK);
                assert_eq!(
                    unsafe { fmi2DoStep(p.c, 0.01 + n as f64 * 2e-3, 2e-3, 0) },
                    fmi2OK
                );
                p.get(vr::SPEED).to_bits()
            })
            .collect()
    };
    let first = run();
    assert_eq!(unsafe { fmi2SetFMUstate(p.c, state) }, fmi2OK);
    assert_eq!(run(), first);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(p.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(p.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    // Deserialized into a fresh instance: same outputs.
    let q = inst();
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(q.c, bytes.as_ptr(), size, &mut restored) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(q.c, restored) }, fmi2OK);
    let second: Vec<u64> = (0..20)
        .map(|n| {
            assert_eq!(q.set(vr::IQ_REF, (n as f64 * 0.37).sin()), fmi2OK);
            assert_eq!(
                unsafe { fmi2DoStep(q.c, 0.01 + n as f64 * 2e-3, 2e-3, 0) },
                fmi2OK
            );
            q.get(vr::SPEED).to_bits()
        })
        .collect();
    assert_eq!(second, first);
    unsafe { fmi2FreeFMUstate(p.c, &mut state) };
    unsafe { fmi2FreeFMUstate(q.c, &mut restored) };
}

fn trajectory(h: f64, steps: usize) -> Vec<u64> {
    let p = inst();
    p.init(0.0);
    (0..steps)
        .map(|n| {
            assert_eq!(p.set(vr::IQ_REF, 1.0 + (n % 7) as f64), fmi2OK);
            assert_eq!(unsafe { fmi2DoStep(p.c, n as f64 * h, h, 1) }, fmi2OK);
            p.get(vr::SPEED).to_bits()
        })
        .collect()
}

#[test]
fn instances_on_several_threads_give_the_single_threaded_results() {
    let reference: Vec<Vec<u64>> = (1..=4).map(|k| trajectory(k as f64 * 1e-4, 2000)).collect();
    let threads: Vec<_> = (1..=4)
        .map(|k| std::thread::spawn(move || trajectory(k as f64 * 1e-4, 2000)))
        .collect();
    for (thread, expected) in threads.into_iter().zip(&reference) {
        assert_eq!(&thread.join().unwrap(), expected);
    }
}
