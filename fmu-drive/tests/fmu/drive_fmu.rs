//! PmsmDrive through its exported C functions: the interface, the limit-free response against
//! the reduced plant (eq. 29), the limits, misuse, FMU states and threads.

use std::ptr;
use std::sync::OnceLock;

use fmi_abi::fmi2::{fmi2FMUstate, fmi2Status};
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};
use fmu_drive::*;
use fopid::plant::{Plant, PlantSim};

#[allow(non_upper_case_globals)]
mod statuses {
    use super::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
    pub const fmi2Discard: fmi2Status = fmi2Status::fmi2Discard;
    pub const fmi2Error: fmi2Status = fmi2Status::fmi2Error;
}
use statuses::*;

type Inst = Host<'static, Fmi2>;

fn inst() -> Inst {
    static FMU: OnceLock<Fmu<Fmi2>> = OnceLock::new();
    Host::new(FMU.get_or_init(|| fmu2!(fmu_drive)))
}

#[test]
fn model_description_lists_the_interface_and_validates() {
    let xml = fmi_export::description::model_description_xml::<PmsmDrive, fmi_export::fmi2::Fmi2>();
    let md = model_description::ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.validate(), Ok(()));
    assert_eq!(md.model_name, "PmsmDrive");
    let names: Vec<(&str, String)> = md
        .model_variables
        .iter()
        .map(|v| (v.name.as_str(), format!("{:?}", v.causality).to_lowercase()))
        .collect();
    for (name, causality) in [
        ("iq_ref", "input"),
        ("load_torque", "input"),
        ("speed", "output"),
        ("iq", "output"),
        ("uq", "output"),
        ("torque", "output"),
        ("R", "parameter"),
        ("iq_max", "parameter"),
        ("uq_max", "parameter"),
        ("limit_current", "parameter"),
        ("limit_voltage", "parameter"),
    ] {
        assert!(names.contains(&(name, causality.to_string())), "{name}");
    }
    // Four outputs without direct feedthrough.
    let outputs = &md.model_structure.outputs;
    assert_eq!(outputs.len(), 4);
    assert!(outputs
        .iter()
        .all(|o| o.dependencies.as_deref() == Some(&[][..])));
    assert!(md.unit("V/rpm").is_some() && md.unit("Ohm").is_some());
}

#[test]
fn defaults_without_limits_give_the_eq29_plant_for_a_current_step() {
    for h in [1e-4f64, 2.5e-3, 0.1] {
        let d = inst();
        assert_eq!(d.set(vr::IQ_REF, 10.0), fmi2OK);
        d.init(0.0);
        let mut p = PlantSim::new(Plant::PMSM, 0.0).unwrap();
        let steps = (1.0 / h).round() as usize;
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for n in 0..steps {
            assert_eq!(d.step(n as f64 * h, h), fmi2OK);
            p.advance(10.0, 0.0, h).unwrap();
            worst = worst.max((d.get(vr::SPEED) - p.speed()).abs());
            peak = peak.max(p.speed().abs());
        }
        assert!(worst <= 1e-9 * peak, "h = {h}: {worst:e} of {peak}");
        assert_eq!(d.get(vr::TORQUE), d.get(vr::IQ) * d.get(vr::CM));
    }
}

#[test]
fn the_limits_act_when_switched_on() {
    let d = inst();
    assert_eq!(d.set_bool(vr::LIMIT_CURRENT, true), fmi2OK);
    assert_eq!(d.set(vr::IQ_MAX, 200.0), fmi2OK);
    assert_eq!(d.set_bool(vr::LIMIT_VOLTAGE, true), fmi2OK);
    assert_eq!(d.set(vr::UQ_MAX, 50.0), fmi2OK);
    assert_eq!(d.set(vr::IQ_REF, 5000.0), fmi2OK);
    d.init(0.0);
    let mut max_iq: f64 = 0.0;
    for n in 0..3000 {
        assert_eq!(d.step(n as f64 * 1e-4, 1e-4), fmi2OK);
        assert!(d.get(vr::UQ).abs() <= 50.0);
        max_iq = max_iq.max(d.get(vr::IQ));
    }
    // At most the current a voltage of 50 V can drive through R = 0.5 Ohm (back-EMF only
    // lowers it), and the current limit's 200 A plus the current loop's overshoot.
    assert!(max_iq <= 100.0 + 1e-9, "{max_iq}");
    assert!(max_iq > 50.0);
}

#[test]
fn misuse_is_reported_with_a_message() {
    let d = inst();
    assert_eq!(d.set(vr::IQ_REF, f64::NAN), fmi2Error);
    assert!(d.log.last_error().unwrap().contains("iq_ref"));
    assert_eq!(unsafe { fmi2Reset(d.c) }, fmi2OK);
    assert_eq!(d.set(vr::L, -1.0), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(d.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(d.c) }, fmi2Error);
    assert!(d.log.last_error().unwrap().contains("inductance L"));
    assert_eq!(unsafe { fmi2Reset(d.c) }, fmi2OK);
    assert_eq!(d.set(vr::INVERTER_LAG, -1e-3), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(d.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(d.c) }, fmi2Error);
    assert!(d.log.last_error().unwrap().contains("inverter_lag"));
    assert_eq!(unsafe { fmi2Reset(d.c) }, fmi2OK);
    assert_eq!(d.set_bool(vr::LIMIT_VOLTAGE, true), fmi2OK);
    assert_eq!(d.set(vr::UQ_MAX, 10.0), fmi2OK);
    assert_eq!(d.set(vr::INITIAL_SPEED, 1000.0), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(d.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(d.c) }, fmi2Error);
    assert!(d.log.last_error().unwrap().contains("uq_max"));
    let d = inst();
    d.init(0.0);
    assert_eq!(d.step(0.0, -1e-4), fmi2Error);
    let d = inst();
    d.init(0.0);
    assert_eq!(d.set(vr::R, 1.0), fmi2Error, "fixed parameter after init");
    let message = d.log.last_error().unwrap();
    assert!(message.contains("`R`"), "{message}");
    let d = inst();
    d.init(0.0);
    assert_eq!(d.step(1e-3, 1e-4), fmi2Error);
    let message = d.log.last_error().unwrap();
    assert!(message.contains("does not continue"), "{message}");
    // A step too long for a finite state is discarded, with the reason, and leaves the
    // outputs as they were.
    let d = inst();
    assert_eq!(
        unsafe { fmi2SetDebugLogging(d.c, 1, 0, ptr::null()) },
        fmi2OK
    );
    d.init(0.0);
    assert_eq!(d.set(vr::IQ_REF, 1e308), fmi2OK);
    assert_eq!(d.step(0.0, 1e5), fmi2Discard);
    let records = d.log.take();
    assert!(
        records.iter().any(|r| r.message.contains("overflow")),
        "{records:?}"
    );
    assert_eq!(d.get(vr::SPEED), 0.0);
}

fn limited_run(d: &Inst, t0: f64) -> Vec<u64> {
    (0..40)
        .map(|n| {
            let iq = if (n / 5) % 2 == 0 { 900.0 } else { -700.0 };
            assert_eq!(d.set(vr::IQ_REF, iq), fmi2OK);
            assert_eq!(d.step(t0 + n as f64 * 2e-3, 2e-3), fmi2OK);
            d.get(vr::SPEED).to_bits() ^ d.get(vr::UQ).to_bits()
        })
        .collect()
}

#[test]
fn restored_fmu_state_reproduces_outputs_bit_for_bit_across_switches() {
    let d = inst();
    assert_eq!(d.set_bool(vr::LIMIT_VOLTAGE, true), fmi2OK);
    assert_eq!(d.set(vr::UQ_MAX, 200.0), fmi2OK);
    assert_eq!(d.set(vr::INVERTER_LAG, 2e-3), fmi2OK);
    d.init(0.0);
    for n in 0..10 {
        assert_eq!(d.set(vr::IQ_REF, 800.0), fmi2OK);
        assert_eq!(d.step(n as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(d.c, &mut state) }, fmi2OK);
    let first = limited_run(&d, 0.01);
    assert_eq!(unsafe { fmi2SetFMUstate(d.c, state) }, fmi2OK);
    assert_eq!(limited_run(&d, 0.01), first);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(d.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(d.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    let q = inst();
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(q.c, bytes.as_ptr(), size, &mut restored) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(q.c, restored) }, fmi2OK);
    assert_eq!(limited_run(&q, 0.01), first);
    // A corrupted state is refused.
    bytes[size / 2] ^= 0x55;
    let mut bad: fmi2FMUstate = ptr::null_mut();
    assert_ne!(
        unsafe { fmi2DeSerializeFMUstate(q.c, bytes.as_ptr(), size, &mut bad) },
        fmi2OK
    );
    unsafe { fmi2FreeFMUstate(d.c, &mut state) };
    unsafe { fmi2FreeFMUstate(q.c, &mut restored) };
}

fn trajectory(h: f64) -> Vec<u64> {
    let d = inst();
    assert_eq!(d.set_bool(vr::LIMIT_VOLTAGE, true), fmi2OK);
    assert_eq!(d.set(vr::UQ_MAX, 150.0), fmi2OK);
    d.init(0.0);
    (0..1000)
        .map(|n| {
            assert_eq!(
                d.set(vr::IQ_REF, 300.0 * ((n / 100) % 3) as f64 - 300.0),
                fmi2OK
            );
            assert_eq!(d.step(n as f64 * h, h), fmi2OK);
            d.get(vr::SPEED).to_bits()
        })
        .collect()
}

#[test]
fn instances_on_several_threads_give_the_single_threaded_results() {
    let reference: Vec<Vec<u64>> = (1..=4).map(|k| trajectory(k as f64 * 1e-4)).collect();
    let threads: Vec<_> = (1..=4)
        .map(|k| std::thread::spawn(move || trajectory(k as f64 * 1e-4)))
        .collect();
    for (thread, expected) in threads.into_iter().zip(&reference) {
        assert_eq!(&thread.join().unwrap(), expected);
    }
}
