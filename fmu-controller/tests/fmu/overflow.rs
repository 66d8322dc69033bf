//! An error signal that overflows the filters (reference 1e305 for three samples, then 1000):
//! the step that overflows returns fmi2Error with a log line naming the overflow instead of
//! holding the last finite output for good; the instance's state stays serializable, a state
//! saved before the overflow is the way back, and a saved poisoned state stays poisoned.

use std::cell::Cell;
use std::ptr;
use std::sync::OnceLock;

use fmi_abi::fmi2::{fmi2FMUstate, fmi2Status};
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host};
use fmu_controller::*;

#[allow(non_upper_case_globals)]
mod statuses {
    use super::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
    pub const fmi2Discard: fmi2Status = fmi2Status::fmi2Discard;
    pub const fmi2Error: fmi2Status = fmi2Status::fmi2Error;
}
use statuses::*;

const TS: f64 = 1e-4;

/// An initialized controller and the time of its next step.
struct Inst {
    host: Host<'static, Fmi2>,
    t: Cell<f64>,
}

impl std::ops::Deref for Inst {
    type Target = Host<'static, Fmi2>;
    fn deref(&self) -> &Self::Target {
        &self.host
    }
}

impl Inst {
    /// Initialized at t = 0 with `approximation` and reference 0.
    fn new(approximation: i32) -> Inst {
        static FMU: OnceLock<Fmu<Fmi2>> = OnceLock::new();
        let host = Host::new(FMU.get_or_init(|| fmu2!(fmu_controller)));
        assert_eq!(host.set_integer(vr::APPROXIMATION, approximation), fmi2OK);
        host.init(0.0);
        Inst {
            host,
            t: Cell::new(0.0),
        }
    }
    /// One sample with `reference`: the status and u after it.
    /// (In the error state the set is refused already; then that is the status.)
    fn sample(&self, reference: f64) -> (fmi2Status, f64) {
        let t = self.t.get();
        let mut status = self.set(vr::REFERENCE, reference);
        if status == fmi2OK {
            status = self.step(t, TS);
        }
        if status == fmi2OK {
            self.t.set(t + TS);
        }
        (status, self.get(vr::U))
    }
    fn get_state(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = ptr::null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut state) }, fmi2OK);
        state
    }
    fn serialize(&self, state: fmi2FMUstate) -> Vec<i8> {
        let mut size = 0;
        assert_eq!(
            unsafe { fmi2SerializedFMUstateSize(self.c, state, &mut size) },
            fmi2OK
        );
        let mut bytes = vec![0; size];
        assert_eq!(
            unsafe { fmi2SerializeFMUstate(self.c, state, bytes.as_mut_ptr(), size) },
            fmi2OK
        );
        bytes.into_iter().map(|b| b as i8).collect()
    }
}

#[test]
fn a_sample_that_overflows_the_filters_is_an_error_with_a_message_not_a_frozen_output() {
    for approximation in [
        APPROXIMATION_OUSTALOUP,
        APPROXIMATION_GRUNWALD_LETNIKOV,
        APPROXIMATION_IRID,
        APPROXIMATION_REFINED_OUSTALOUP,
    ] {
        let c = Inst::new(approximation);
        for _ in 0..20 {
            assert_eq!(c.sample(1000.0).0, fmi2OK);
        }
        let before = c.get_state();
        let time_before = c.t.get();
        // Reference 1e305 for three samples: one of them overflows, and says so.
        let mut statuses: Vec<(fmi2Status, f64)> = Vec::new();
        while statuses.len() < 3 && statuses.last().is_none_or(|(s, _)| *s == fmi2OK) {
            statuses.push(c.sample(1e305));
        }
        let failed = statuses
            .iter()
            .position(|(s, _)| *s != fmi2OK)
            .unwrap_or_else(|| {
                panic!("approximation {approximation}: 1e305 for 3 samples, all OK: {statuses:?}")
            });
        assert_eq!(statuses[failed].0, fmi2Error, "{statuses:?}");
        assert!(statuses.iter().all(|(_, u)| u.is_finite()));
        let message = c.log.last_error().expect("the error is logged");
        assert!(message.contains("overflow"), "{message}");
        // Then 1000: no step is OK any more (the instance is in its error state).
        for _ in 0..10 {
            assert_ne!(c.sample(1000.0).0, fmi2OK);
        }
        // The errored instance's state serializes into bytes that read back, and stays
        // poisoned there (it does not continue from rest as if nothing happened).
        let poisoned = c.get_state();
        let bytes = c.serialize(poisoned);
        let d = Inst::new(approximation);
        let mut restored: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            unsafe { fmi2DeSerializeFMUstate(d.c, bytes.as_ptr(), bytes.len(), &mut restored) },
            fmi2OK,
            "{:?}",
            d.log.take()
        );
        assert_eq!(unsafe { fmi2SetFMUstate(d.c, restored) }, fmi2OK);
        d.t.set(c.t.get() + TS * (failed + 1) as f64);
        assert_ne!(d.sample(1000.0).0, fmi2OK);
        // The state saved before the overflow is the way back: the run then continues as one
        // that never saw the huge reference.
        assert_eq!(unsafe { fmi2SetFMUstate(c.c, before) }, fmi2OK);
        c.t.set(time_before);
        let e = Inst::new(approximation);
        for _ in 0..20 {
            assert_eq!(e.sample(1000.0).0, fmi2OK);
        }
        for k in 0..50 {
            let (status, u) = c.sample(1000.0);
            let (expected_status, expected) = e.sample(1000.0);
            assert_eq!((status, expected_status), (fmi2OK, fmi2OK), "sample {k}");
            assert_eq!(u.to_bits(), expected.to_bits(), "sample {k}");
        }
        for mut state in [before, poisoned] {
            unsafe { fmi2FreeFMUstate(c.c, &mut state) };
        }
        unsafe { fmi2FreeFMUstate(d.c, &mut restored) };
    }
}

#[test]
fn an_error_signal_that_overflows_is_discarded_before_anything_is_computed() {
    let c = Inst::new(APPROXIMATION_OUSTALOUP);
    // Discard messages go to the category logStatusWarning, logged when debug logging is on.
    assert_eq!(
        unsafe { fmi2SetDebugLogging(c.c, 1, 0, ptr::null()) },
        fmi2OK
    );
    assert_eq!(c.sample(1000.0).0, fmi2OK);
    let (_, u_before) = c.sample(1000.0);
    let m = -1e308;
    assert_eq!(unsafe { fmi2SetReal(c.c, &vr::MEASUREMENT, 1, &m) }, fmi2OK);
    let (status, u) = c.sample(1e308);
    assert_eq!(status, fmi2Discard);
    assert_eq!(u.to_bits(), u_before.to_bits());
    let records = c.log.take();
    assert!(
        records.iter().any(|r| r.message.contains("overflows")),
        "{records:?}"
    );
}

/// Sets every filter section state (`state`, Oustaloup's sections) in a payload to `value`;
/// the count.
fn set_section_states(node: &mut serde_json::Value, value: f64) -> usize {
    match node {
        serde_json::Value::Object(map) => {
            let mut n = 0;
            for (k, v) in map.iter_mut() {
                if k == "state" && v.is_number() {
                    *v = serde_json::Value::from(value);
                    n += 1;
                } else {
                    n += set_section_states(v, value);
                }
            }
            n
        }
        serde_json::Value::Array(items) => {
            items.iter_mut().map(|v| set_section_states(v, value)).sum()
        }
        _ => 0,
    }
}

/// A re-signed state whose filter states are 1e308 (finite, so the checks at rest accept it):
/// the next sample overflows, and that is an error rather than a frozen output.
#[test]
fn a_resigned_state_with_huge_filter_states_fails_its_next_step() {
    let c = Inst::new(APPROXIMATION_OUSTALOUP);
    for _ in 0..20 {
        assert_eq!(c.sample(1000.0).0, fmi2OK);
    }
    let state = c.get_state();
    let bytes: Vec<u8> = c.serialize(state).into_iter().map(|b| b as u8).collect();
    let guid = fmi_export::description::token::<FopidController, fmi_export::fmi2::Fmi2>();
    let mut payload: serde_json::Value = fmi_export::snapshot::deserialize(&guid, &bytes).unwrap();
    assert!(set_section_states(&mut payload, 1e308) > 0);
    let forged = fmi_export::snapshot::serialize(&guid, &payload).unwrap();
    let d = Inst::new(APPROXIMATION_OUSTALOUP);
    let mut restored: fmi2FMUstate = ptr::null_mut();
    let status = unsafe {
        fmi2DeSerializeFMUstate(d.c, forged.as_ptr().cast(), forged.len(), &mut restored)
    };
    if status == fmi2OK {
        assert_eq!(unsafe { fmi2SetFMUstate(d.c, restored) }, fmi2OK);
        d.t.set(c.t.get());
        let (status, u) = d.sample(1000.0);
        assert_eq!(status, fmi2Error, "u = {u}");
        let message = d.log.last_error().unwrap();
        assert!(message.contains("overflow"), "{message}");
        assert_ne!(d.sample(1000.0).0, fmi2OK);
        unsafe { fmi2FreeFMUstate(d.c, &mut restored) };
    } else {
        assert_eq!(status, fmi2Error);
    }
    let mut state = state;
    unsafe { fmi2FreeFMUstate(c.c, &mut state) };
}

/// A re-signed state whose controller configuration has output limits min > max (found by the
/// fuzz target fmu_state3_controller): refused by the restore check with a message naming the
/// configuration, before anything is computed with it (the check once reset the controller
/// first, and the clamp with min > max panicked).
#[test]
fn a_resigned_state_with_inverted_output_limits_is_refused_naming_the_configuration() {
    let c = Inst::new(APPROXIMATION_OUSTALOUP);
    assert_eq!(c.sample(1000.0).0, fmi2OK);
    let mut state = c.get_state();
    let bytes: Vec<u8> = c.serialize(state).into_iter().map(|b| b as u8).collect();
    let guid = fmi_export::description::token::<FopidController, fmi_export::fmi2::Fmi2>();
    let mut payload: serde_json::Value = fmi_export::snapshot::deserialize(&guid, &bytes).unwrap();
    let config = payload
        .pointer_mut("/model/controller/config")
        .expect("the state holds the controller's configuration");
    config["limits"] = serde_json::json!({ "min": 1e308, "max": 1e6 });
    let forged = fmi_export::snapshot::serialize(&guid, &payload).unwrap();
    let d = Inst::new(APPROXIMATION_OUSTALOUP);
    let mut restored: fmi2FMUstate = ptr::null_mut();
    let status = unsafe {
        fmi2DeSerializeFMUstate(d.c, forged.as_ptr().cast(), forged.len(), &mut restored)
    };
    assert_eq!(status, fmi2Error);
    let message = d.log.last_error().unwrap();
    assert!(message.contains("configuration"), "{message}");
    assert!(!message.contains("panic"), "{message}");
    unsafe { fmi2FreeFMUstate(c.c, &mut state) };
}
