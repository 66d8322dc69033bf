//! Re-signed FMU states: the envelope's checksum guards integrity, not authenticity, so a host
//! can change the payload and recompute it. Whatever it changes, the drive either refuses the
//! state or continues exactly as from the state it was made from, within a deadline (the
//! derived data, mode tables and grid exponentials, is not taken from the payload).

use std::sync::mpsc;
use std::sync::OnceLock;
use std::time::Duration;

use fmi_abi::fmi2::fmi2Status;
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};

#[allow(non_upper_case_globals)]
mod statuses {
    use super::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
}
use fmu_drive::*;
use serde_json::Value;
use statuses::*;

type Inst = Host<'static, Fmi2>;

fn inst() -> Inst {
    static FMU: OnceLock<Fmu<Fmi2>> = OnceLock::new();
    Host::new(FMU.get_or_init(|| fmu2!(fmu_drive)))
}

/// Outputs of 40 steps of 2 ms from t0 with a current reference switching between +900 and
/// -700 A (through the voltage limit when it is on): speed, iq, uq per step, and the statuses.
fn continuation(d: &Inst, t0: f64) -> Vec<(fmi2Status, [u64; 3])> {
    (0..40)
        .map(|n| {
            let iq = if (n / 5) % 2 == 0 { 900.0 } else { -700.0 };
            assert_eq!(d.set(vr::IQ_REF, iq), fmi2OK);
            let status = d.step(t0 + n as f64 * 2e-3, 2e-3);
            (
                status,
                [vr::SPEED, vr::IQ, vr::UQ].map(|v| d.get(v).to_bits()),
            )
        })
        .collect()
}

/// A drive with the voltage limit on (so its modes have guards and a watching grid), run for
/// 10 ms: its serialized state and the continuation from it.
fn saved_limited_drive(limit_voltage: bool) -> (Vec<u8>, Vec<(fmi2Status, [u64; 3])>) {
    let d = inst();
    assert_eq!(d.set_bool(vr::LIMIT_VOLTAGE, limit_voltage), fmi2OK);
    assert_eq!(d.set(vr::UQ_MAX, 200.0), fmi2OK);
    d.init(0.0);
    for n in 0..5 {
        assert_eq!(d.set(vr::IQ_REF, 800.0), fmi2OK);
        assert_eq!(d.step(n as f64 * 2e-3, 2e-3), fmi2OK);
    }
    let bytes = d.serialized();
    let expected = continuation(&d, 0.01);
    assert!(expected.iter().all(|(s, _)| *s == fmi2OK));
    (bytes, expected)
}

/// Applies `forge` to the payload of `bytes` and signs the result again, as any host can.
fn resigned(bytes: &[u8], forge: impl FnOnce(&mut Value)) -> Vec<u8> {
    let guid = fmi_export::description::token::<PmsmDrive, fmi_export::fmi2::Fmi2>();
    let mut payload: Value = fmi_export::snapshot::deserialize(&guid, bytes).unwrap();
    forge(&mut payload);
    fmi_export::snapshot::serialize(&guid, &payload).unwrap()
}

/// The model's object in a payload: the object that has the field `sim`.
fn model(payload: &mut Value) -> &mut serde_json::Map<String, Value> {
    fn find(node: &mut Value) -> Option<&mut serde_json::Map<String, Value>> {
        if node.get("sim").is_some() {
            return node.as_object_mut();
        }
        match node {
            Value::Object(map) => map.values_mut().find_map(find),
            Value::Array(items) => items.iter_mut().find_map(find),
            _ => None,
        }
    }
    find(payload).expect("no model with a `sim` in the payload")
}

/// Replaces every value of a field named `key` anywhere below `node`; the count.
fn replace_all(node: &mut Value, key: &str, with: &dyn Fn(&Value) -> Value) -> usize {
    match node {
        Value::Object(map) => {
            let mut n = 0;
            for (k, v) in map.iter_mut() {
                if k == key {
                    *v = with(v);
                    n += 1;
                } else {
                    n += replace_all(v, key, with);
                }
            }
            n
        }
        Value::Array(items) => items.iter_mut().map(|v| replace_all(v, key, with)).sum(),
        _ => 0,
    }
}

/// Restores `forged` into a new instance and runs the continuation on another thread, so that
/// a hang fails the test instead of stalling it: `None` if the state is refused.
fn run_forged(forged: Vec<u8>) -> Option<Vec<(fmi2Status, [u64; 3])>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let q = inst();
        let outcome = q.restore(&forged).ok().map(|()| continuation(&q, 0.01));
        let _ = tx.send(outcome);
    });
    rx.recv_timeout(Duration::from_secs(20))
        .expect("the forged state hangs the drive (no answer within 20 s)")
}

fn assert_refused_or_faithful(forged: Vec<u8>, expected: &[(fmi2Status, [u64; 3])], what: &str) {
    if let Some(got) = run_forged(forged) {
        assert_eq!(
            got, expected,
            "{what}: accepted, but the outputs are not those of the saved state"
        );
    }
}

#[test]
fn a_zero_grid_spacing_in_a_resigned_state_neither_hangs_nor_changes_the_outputs() {
    let (bytes, expected) = saved_limited_drive(true);
    let forged = resigned(&bytes, |p| {
        replace_all(p, "max_dt", &|_| Value::from(0.0));
    });
    assert_refused_or_faithful(forged, &expected, "max_dt = 0");
}

#[test]
fn a_replaced_grid_exponential_in_a_resigned_state_does_not_change_the_outputs() {
    let (bytes, expected) = saved_limited_drive(true);
    let forged = resigned(&bytes, |p| {
        // Every matrix entry of every cached exponential scaled by 1.5.
        replace_all(p, "phi", &|phi| {
            let rows = phi.as_array().unwrap();
            Value::from(
                rows.iter()
                    .map(|row| {
                        Value::from(
                            row.as_array()
                                .unwrap()
                                .iter()
                                .map(|x| x.as_f64().unwrap() * 1.5)
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect::<Vec<_>>(),
            )
        });
    });
    assert_refused_or_faithful(forged, &expected, "phi scaled");
}

#[test]
fn a_clamped_mode_without_a_voltage_limit_is_refused() {
    let (bytes, expected) = saved_limited_drive(false);
    let forged = resigned(&bytes, |p| {
        model(p)["sim"]["mode"] =
            serde_json::json!({"Clamped": {"high": true, "integrating": false}});
    });
    // Accepted, the integrator would stay frozen for good: the outputs would go wrong.
    assert_refused_or_faithful(forged.clone(), &expected, "mode Clamped, no voltage limit");
    let message = inst()
        .restore(&forged)
        .expect_err("a clamped mode without a voltage limit accepted");
    assert!(message.contains("voltage limit"), "{message}");
}

#[test]
fn outputs_that_are_not_the_simulator_s_are_refused() {
    let (bytes, _) = saved_limited_drive(true);
    for output in ["speed", "iq", "uq", "torque"] {
        let forged = resigned(&bytes, |p| {
            let m = model(p);
            let v = m[output].as_f64().unwrap();
            m[output] = Value::from(v + 1.0);
        });
        let message = inst()
            .restore(&forged)
            .expect_err(&format!("{output} + 1 accepted"));
        assert!(message.contains(output), "{message}");
    }
}

#[test]
fn a_state_with_fields_the_format_does_not_have_is_refused() {
    let (bytes, _) = saved_limited_drive(true);
    let forged = resigned(&bytes, |p| {
        model(p)["sim"]
            .as_object_mut()
            .unwrap()
            .insert("extra".into(), Value::from(1.0));
    });
    let message = inst()
        .restore(&forged)
        .expect_err("an unknown field accepted");
    assert!(message.contains("extra"), "{message}");
}
