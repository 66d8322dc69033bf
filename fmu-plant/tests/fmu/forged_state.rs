//! Re-signed FMU states: a host can change the payload and recompute the envelope's checksum.
//! The plant either refuses the state or continues exactly as from the state it was made from
//! (its scaling and discretisation are derived from the plant, never read from the payload).

use std::sync::OnceLock;

use fmi_abi::fmi2::fmi2Status;
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};

#[allow(non_upper_case_globals)]
mod statuses {
    use super::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
}
use fmu_plant::*;
use serde_json::Value;
use statuses::*;

type Inst = Host<'static, Fmi2>;

fn inst() -> Inst {
    static FMU: OnceLock<Fmu<Fmi2>> = OnceLock::new();
    Host::new(FMU.get_or_init(|| fmu2!(fmu_plant)))
}

/// 20 steps of 1 ms from t0 (the step size of the saved run, so a cached discretisation would
/// be used): the speeds.
fn continuation(p: &Inst, t0: f64) -> Vec<u64> {
    (0..20)
        .map(|n| {
            assert_eq!(p.set(vr::IQ_REF, 5.0), fmi2OK);
            assert_eq!(p.step(t0 + n as f64 * 1e-3, 1e-3), fmi2OK);
            p.get(vr::SPEED).to_bits()
        })
        .collect()
}

fn saved_plant() -> (Vec<u8>, Vec<u64>) {
    let p = inst();
    assert_eq!(p.set(vr::IQ_REF, 1.0), fmi2OK);
    assert_eq!(
        unsafe { fmi2SetupExperiment(p.c, 0, 0.0, 0.0, 0, 0.0) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2EnterInitializationMode(p.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(p.c) }, fmi2OK);
    for n in 0..10 {
        assert_eq!(unsafe { fmi2DoStep(p.c, n as f64 * 1e-3, 1e-3, 1) }, fmi2OK);
    }
    let bytes = p.serialized();
    let expected = continuation(&p, 0.01);
    (bytes, expected)
}

fn resigned(bytes: &[u8], forge: impl FnOnce(&mut Value)) -> Vec<u8> {
    let guid = fmi_export::description::token::<PmsmPlant, fmi_export::fmi2::Fmi2>();
    let mut payload: Value = fmi_export::snapshot::deserialize(&guid, bytes).unwrap();
    forge(&mut payload);
    fmi_export::snapshot::serialize(&guid, &payload).unwrap()
}

/// The simulator's object in a payload: the value of the field `sim`.
fn sim(payload: &mut Value) -> &mut serde_json::Map<String, Value> {
    fn find(node: &mut Value) -> Option<&mut serde_json::Map<String, Value>> {
        if node.get("sim").is_some_and(Value::is_object) {
            return node["sim"].as_object_mut();
        }
        match node {
            Value::Object(map) => map.values_mut().find_map(find),
            Value::Array(items) => items.iter_mut().find_map(find),
            _ => None,
        }
    }
    find(payload).expect("no `sim` in the payload")
}

#[test]
fn the_state_carries_the_plant_and_its_motion_only() {
    let (bytes, _) = saved_plant();
    let mut keys = Vec::new();
    resigned(&bytes, |p| {
        keys = sim(p).keys().cloned().collect();
    });
    assert_eq!(keys, ["plant", "z"]);
}

#[test]
fn a_cached_discretisation_in_a_resigned_state_is_not_used() {
    let (bytes, expected) = saved_plant();
    // What a host would try: a discretisation of the saved step size with a doubled input
    // gain, in the place an earlier format kept it.
    let forged = resigned(&bytes, |p| {
        sim(p).insert(
            "cache".into(),
            serde_json::json!({
                "h": 1e-3,
                "phi": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                "gamma": [2e-3, 0.0, 0.0]
            }),
        );
    });
    let q = inst();
    match q.restore(&forged) {
        Ok(()) => assert_eq!(continuation(&q, 0.01), expected),
        Err(message) => assert!(message.contains("cache"), "{message}"),
    }
}

#[test]
fn a_restored_plant_or_speed_that_the_parameters_do_not_give_is_refused() {
    let (bytes, expected) = saved_plant();
    let q = inst();
    q.restore(&bytes).unwrap();
    assert_eq!(continuation(&q, 0.01), expected);
    for (what, forge) in [
        (
            "plant",
            &(|p: &mut Value| sim(p)["plant"]["k"] = Value::from(1.0)) as &dyn Fn(&mut Value),
        ),
        ("speed", &|p: &mut Value| {
            let z0 = sim(p)["z"][0].as_f64().unwrap();
            sim(p)["z"][0] = Value::from(z0 + 1.0);
        }),
    ] {
        let message = inst().restore(&resigned(&bytes, forge)).expect_err(what);
        assert!(message.contains(what), "{what}: {message}");
    }
}
