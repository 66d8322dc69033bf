//! The export layer exercised through the C functions that `export_fmi2!` emits for the toy
//! model of `fmi2_support`, as a C host would call them: state machine, argument checks with
//! their log messages, FMU states, and the generated modelDescription checked by the
//! independent reader and validator of the `model-description` crate.

// SAFETY (every `unsafe` block below): the tests call the exported functions as a C host
// would, with valid pointers and lengths, except where a test passes a bad pointer on purpose
// to check that it is refused without being read.

use crate::common::{assert_child_passes_silently, assert_refused};
use crate::fmi2_support::*;
use fmi_abi::fmi2::{fmi2FMUstate, fmi2StatusKind, fmi2Type};
use fmi_test_kit::LogRecorder;
use std::ffi::CString;
use std::ptr;

#[test]
fn generated_model_description_passes_the_independent_validator() {
    let xml = fmi_export::description::model_description_xml::<Toy, fmi_export::fmi2::Fmi2>();
    let md = model_description::ModelDescription::from_xml(&xml).expect("well-formed");
    assert_eq!(md.validate(), Ok(()), "{xml}");
    assert_eq!(
        md.guid,
        fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>()
    );
    assert_eq!(md.model_name, "Toy");
    assert_eq!(
        md.description.as_deref(),
        Some("toy integrator <&> \"quoted\"")
    );
    let names: Vec<&str> = md.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["x", "y", "gain", "y0", "n", "flag", "gain_twice"]);
    // y (index 2) has no direct feedthrough; initial unknowns are y and gain_twice.
    let outputs = &md.model_structure.outputs;
    assert_eq!(outputs.len(), 1);
    assert_eq!(outputs[0].index, 2);
    assert_eq!(outputs[0].dependencies.as_deref(), Some(&[][..]));
    let initial: Vec<u32> = md
        .model_structure
        .initial_unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    assert_eq!(initial, [2, 7]);
    assert_eq!(
        md.model_structure.initial_unknowns[0]
            .dependencies
            .as_deref(),
        Some(&[4][..])
    );
    let guid = fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>();
    assert_eq!(guid.len(), 38);
    assert!(guid.starts_with('{') && guid.ends_with('}') && guid.matches('-').count() == 4);
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_log_message() {
    let log = LogRecorder::new();
    let guid = fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>();
    let c = instantiate_with(
        &log,
        "toy",
        "{00000000-0000-0000-0000-000000000000}",
        1,
        false,
    );
    assert_refused(
        c,
        log.last_error(),
        "fmi2Instantiate: the GUID {00000000-0000-0000-0000-000000000000} does not match this binary's",
    );
    let c = instantiate_with(&log, "toy", &guid, fmi2Type::fmi2ModelExchange.0, false);
    assert_refused(c, log.last_error(), "co-simulation only");
    let c = instantiate_with(&log, "toy", &guid, 77, false);
    assert_refused(c, log.last_error(), "fmuType 77");
    let callbacks = log.callbacks();
    let g = CString::new(guid.clone()).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            ptr::null(),
            fmi2Type::fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert_refused(c, log.last_error(), "instanceName is NULL");
    let n = CString::new("toy").unwrap();
    let c = unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            fmi2Type::fmi2CoSimulation,
            ptr::null(),
            ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert_refused(c, log.last_error(), "the GUID is NULL");
    let c = unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            fmi2Type::fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null(), "NULL callbacks");
    // A NULL logger is tolerated: messages are dropped.
    let mut quiet = callbacks;
    quiet.logger = None;
    let c = unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            fmi2Type::fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &quiet,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1.0, 0) }, fmi2Error);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn calls_out_of_order_are_errors_and_enter_the_error_state() {
    let h = Host::new(false);
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) },
        "fmi2DoStep is not allowed in state Instantiated",
    );
    // Now in the error state: only getters, reset, free and FMU-state functions work.
    h.expect_error(
        unsafe { fmi2EnterInitializationMode(h.c) },
        "not allowed in state Error",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    let mut v = 0.0;
    h.expect_error(
        unsafe { fmi2GetReal(h.c, &0, 1, &mut v) },
        "fmi2GetReal is not allowed in state Instantiated",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2ExitInitializationMode(h.c) },
        "not allowed in state Instantiated",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2Terminate(h.c) },
        "fmi2Terminate is not allowed",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    // Nothing is pending, so there is nothing to cancel: declined (logged only with logging on,
    // as every fmi2Discard), in any state, harmlessly.
    assert_eq!(unsafe { fmi2CancelStep(h.c) }, fmi2Discard);
    assert_eq!(
        unsafe { fmi2SetupExperiment(h.c, 0, 0.0, 0.0, 0, 0.0) },
        fmi2OK
    );
    let h = Host::initialized();
    h.expect_error(
        unsafe { fmi2SetupExperiment(h.c, 0, 0.0, 0.0, 0, 0.0) },
        "not allowed in state StepComplete",
    );
    let h = Host::initialized();
    assert_eq!(unsafe { fmi2Terminate(h.c) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) },
        "not allowed in state Terminated",
    );
    // NULL component: an error status, nothing to log to.
    assert_eq!(
        unsafe { fmi2DoStep(ptr::null_mut(), 0.0, 0.1, 0) },
        fmi2Error
    );
    assert_eq!(unsafe { fmi2Reset(ptr::null_mut()) }, fmi2Error);
    unsafe { fmi2FreeInstance(ptr::null_mut()) };
}

#[test]
fn variable_access_is_checked_per_value_reference_type_and_state() {
    let h = Host::new(false);
    h.expect_error(h.set(99, 1.0), "unknown value reference 99");
    unsafe { fmi2Reset(h.c) };
    h.expect_error(h.set(1, 1.0), "`y` (value reference 1");
    unsafe { fmi2Reset(h.c) };
    h.expect_error(
        h.set(0, f64::NAN),
        "value NaN for `x` (value reference 0) is not a finite number",
    );
    unsafe { fmi2Reset(h.c) };
    h.expect_error(h.set(2, f64::INFINITY), "`gain`");
    unsafe { fmi2Reset(h.c) };
    h.expect_error(
        unsafe { fmi2SetInteger(h.c, &0, 1, &3) },
        "`x`, a Real variable, not a Integer one",
    );
    unsafe { fmi2Reset(h.c) };
    h.expect_error(
        unsafe { fmi2SetReal(h.c, ptr::null(), 1, &1.0) },
        "argument `vr` is NULL but its length is 1",
    );
    unsafe { fmi2Reset(h.c) };
    h.expect_error(
        unsafe { fmi2SetReal(h.c, &0, 1, ptr::null()) },
        "argument `value` is NULL",
    );
    unsafe { fmi2Reset(h.c) };
    // A rejected batch changes nothing, even its valid entries.
    let vrs = [2u32, 99];
    let vals = [5.0, 1.0];
    h.expect_error(
        unsafe { fmi2SetReal(h.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        "unknown value reference 99",
    );
    unsafe { fmi2Reset(h.c) };
    assert_eq!(
        unsafe { fmi2SetReal(h.c, ptr::null(), 0, ptr::null()) },
        fmi2OK,
        "empty call"
    );
    assert_eq!(h.set(2, 3.0), fmi2OK);
    assert_eq!(unsafe { fmi2SetInteger(h.c, &4, 1, &2) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetBoolean(h.c, &5, 1, &1) }, fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
    // Calculated values in initialization mode reflect what was set.
    assert_eq!(h.get(6), 6.0);
    assert_eq!(unsafe { fmi2ExitInitializationMode(h.c) }, fmi2OK);
    let (mut n, mut flag) = (0, 0);
    assert_eq!(unsafe { fmi2GetInteger(h.c, &4, 1, &mut n) }, fmi2OK);
    assert_eq!(unsafe { fmi2GetBoolean(h.c, &5, 1, &mut flag) }, fmi2OK);
    assert_eq!((n, flag), (2, 1));
    // Inputs may be set in step mode, fixed parameters not.
    assert_eq!(h.set(0, 0.5), fmi2OK);
    h.expect_error(h.set(2, 1.0), "`gain` (value reference 2, causality parameter, variability fixed) cannot be set in state StepComplete");
    let mut s: *const std::ffi::c_char = ptr::null();
    let h = Host::initialized();
    h.expect_error(
        unsafe { fmi2GetString(h.c, &0, 1, &mut s) },
        "value reference 0 is `x`, a Real variable; this model has no String variables",
    );
}

#[test]
fn do_step_checks_step_size_and_communication_point() {
    let h = Host::initialized();
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        h.expect_error(
            unsafe { fmi2DoStep(h.c, 0.0, bad, 0) },
            "communicationStepSize",
        );
        unsafe { fmi2Reset(h.c) };
        unsafe { fmi2EnterInitializationMode(h.c) };
        unsafe { fmi2ExitInitializationMode(h.c) };
    }
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.25, 0) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 0.5, 0.25, 0) },
        "currentCommunicationPoint 0.5 does not continue the previous step, which ended at 0.25",
    );
    let h = Host::initialized();
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2OK);
    // Rounding-level mismatches are accepted (0.1 + 0.2 != 0.3 in binary).
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.1 + 1e-17, 0.2, 0) }, fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.3, 0.2, 0) }, fmi2OK);
    // y' = gain·x = 2 over 0.5 s.
    assert!((h.get(1) - 1.0).abs() < 1e-15);
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(h.c, fmi2StatusKind(2), &mut t) },
        fmi2OK
    );
    assert!((t - 0.5).abs() < 1e-15);
    let mut terminated = 7;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(h.c, fmi2StatusKind(3), &mut terminated) },
        fmi2OK
    );
    assert_eq!(terminated, 0);
    let mut status = fmi2OK;
    assert_eq!(
        unsafe { fmi2GetStatus(h.c, fmi2StatusKind(0), &mut status) },
        fmi2Discard
    );
    let mut i = 0;
    assert_eq!(
        unsafe { fmi2GetIntegerStatus(h.c, fmi2StatusKind(0), &mut i) },
        fmi2Discard
    );
    h.expect_error(
        unsafe { fmi2GetRealStatus(h.c, fmi2StatusKind(9), &mut t) },
        "fmi2StatusKind 9",
    );
    // Stop time from fmi2SetupExperiment is enforced.
    let h = Host::new(false);
    assert_eq!(
        unsafe { fmi2SetupExperiment(h.c, 0, 0.0, 1.0, 1, 1.5) },
        fmi2OK
    );
    unsafe { fmi2EnterInitializationMode(h.c) };
    unsafe { fmi2ExitInitializationMode(h.c) };
    assert_eq!(unsafe { fmi2DoStep(h.c, 1.0, 0.5, 0) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 1.5, 0.5, 0) },
        "beyond stopTime 1.5",
    );
}

#[test]
fn model_errors_and_panics_become_logged_errors() {
    let h = Host::new(false);
    assert_eq!(h.set(2, 500.0), fmi2OK);
    unsafe { fmi2EnterInitializationMode(h.c) };
    h.expect_error(
        unsafe { fmi2ExitInitializationMode(h.c) },
        "gain = 500 must be at most 100",
    );
    let h = Host::initialized();
    assert_eq!(h.set(0, 1234.0), fmi2OK);
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) },
        "caught panic): the toy model panics on purpose",
    );
    // The instance survives: reset and run again.
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(h.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2OK);
    assert_eq!(h.get(0), 1.0, "reset restored the start value of x");
    // A panic in the model's check of a set, with logCalls off (the one-value set of every
    // step, on the fast path): an error with the message, nothing stored.
    let h = stepping_quietly();
    assert_eq!(h.set(0, 2.0), fmi2OK);
    h.expect_error(
        h.set(0, 4321.0),
        "caught panic): the toy model's check panics on purpose",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(h.c) }, fmi2OK);
    assert_eq!(h.get(0), 1.0);
}

/// An initialized Toy with logCalls off, so that gets and sets take the barrier's fast path.
fn stepping_quietly() -> Host {
    let h = Host::new(false);
    unsafe {
        assert_eq!(fmi2SetupExperiment(h.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(h.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(h.c), fmi2OK);
    }
    h
}

#[test]
fn unsupported_capabilities_and_logging_categories() {
    // Unsupported optional functions are declined (fmi2Discard), write nothing, and leave the
    // instance as it was: the next step succeeds.
    let h = Host::initialized();
    let mut out = 0.0;
    h.expect_declined(
        unsafe { fmi2GetDirectionalDerivative(h.c, &1, 1, &0, 1, &1.0, &mut out) },
        "providesDirectionalDerivative",
    );
    h.expect_declined(
        unsafe { fmi2SetRealInputDerivatives(h.c, &0, 1, &1, &1.0) },
        "canInterpolateInputs",
    );
    h.expect_declined(
        unsafe { fmi2GetRealOutputDerivatives(h.c, &1, 1, &1, &mut out) },
        "maxOutputDerivativeOrder",
    );
    h.expect_declined(
        unsafe { fmi2CancelStep(h.c) },
        "no asynchronous step is pending",
    );
    assert_eq!(out, 0.0, "nothing written");
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2OK);
    let h = Host::initialized();
    let bogus = CString::new("logEverything").unwrap();
    let cats = [bogus.as_ptr()];
    h.expect_error(
        unsafe { fmi2SetDebugLogging(h.c, 1, 1, cats.as_ptr()) },
        "unknown log category `logEverything`",
    );
    // logCalls on: every call is logged; off: nothing but errors.
    let h = Host::initialized();
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2OK);
    let records = h.log.take();
    assert!(records.iter().any(|r| r.category == "logCalls"
        && r.message.starts_with("fmi2DoStep(")
        && r.instance == "toy"));
    let calls = CString::new("logCalls").unwrap();
    let cats = [calls.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(h.c, 0, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.1, 0.1, 0) }, fmi2OK);
    assert!(h.log.take().is_empty());
    let h = Host::new(false);
    assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
    assert!(h.log.take().is_empty(), "loggingOn=false logs no calls");
}

#[test]
fn fmu_state_restores_bit_for_bit_and_serialization_rejects_garbage() {
    let h = Host::initialized();
    assert_eq!(h.set(0, 0.3), fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2OK);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(h.c, &mut state) }, fmi2OK);
    let run = |t0: f64| -> Vec<u64> {
        let mut out = Vec::new();
        for k in 0..5 {
            let x = 0.1 * k as f64 + 0.7;
            assert_eq!(h.set(0, x), fmi2OK);
            assert_eq!(
                unsafe { fmi2DoStep(h.c, t0 + 0.1 * k as f64, 0.1, 0) },
                fmi2OK
            );
            out.push(h.get(1).to_bits());
        }
        out
    };
    let first = run(0.1);
    assert_eq!(unsafe { fmi2SetFMUstate(h.c, state) }, fmi2OK);
    let second = run(0.1);
    assert_eq!(first, second);
    // Serialize, deserialize, restore: same again.
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(h.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0 as std::ffi::c_char; size];
    h.expect_error(
        unsafe { fmi2SerializeFMUstate(h.c, state, bytes.as_mut_ptr(), size - 1) },
        "too small",
    );
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(h.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(h.c, bytes.as_ptr(), size, &mut restored) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(h.c, restored) }, fmi2OK);
    assert_eq!(run(0.1), first);
    // Garbage: flipped byte, truncation, random bytes, trailing bytes.
    let mut garbage: Vec<Vec<std::ffi::c_char>> = Vec::new();
    let mut flipped = bytes.clone();
    flipped[size / 2] ^= 0x10;
    garbage.push(flipped);
    garbage.push(bytes[..size - 3].to_vec());
    garbage.push(
        (0..size)
            .map(|i| (i * 7919 % 251) as std::ffi::c_char)
            .collect(),
    );
    let mut longer = bytes.clone();
    longer.push(0);
    garbage.push(longer);
    garbage.push(Vec::new());
    for g in &garbage {
        let mut out: fmi2FMUstate = ptr::null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(h.c, g.as_ptr(), g.len(), &mut out) };
        h.expect_error(status, "serialized");
        assert!(out.is_null());
        assert_eq!(
            unsafe { fmi2SetFMUstate(h.c, state) },
            fmi2OK,
            "recovery from the error state"
        );
    }
    // A NULL state is an error; freeing NULL is fine.
    h.expect_error(
        unsafe { fmi2SetFMUstate(h.c, ptr::null_mut()) },
        "FMU state 0x0 is not a live FMU state of Toy",
    );
    assert_eq!(unsafe { fmi2FreeFMUstate(h.c, &mut state) }, fmi2OK);
    assert!(state.is_null());
    assert_eq!(unsafe { fmi2FreeFMUstate(h.c, &mut restored) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(h.c, &mut state) }, fmi2OK);
}

#[test]
fn model_errors_return_the_status_they_carry() {
    // Warning: the step is taken and time advances.
    let h = Host::initialized();
    assert_eq!(h.set(0, -2.0), fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.5, 0) }, fmi2Warning);
    assert_eq!(h.get(1), -2.0, "y = gain·x·h = 2·(-2)·0.5");
    let records = h.log.take();
    assert!(records
        .iter()
        .any(|r| r.status == 1 && r.message.contains("step taken, with a remark")));
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.5, 0.5, 0) }, fmi2Warning);
    // Discard: not taken; the instance is in stepFailed, where the status is still readable
    // and a further step is refused.
    let h = Host::initialized();
    assert_eq!(h.set(0, -1.0), fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.5, 0) }, fmi2Discard);
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { fmi2GetRealStatus(h.c, fmi2StatusKind(2), &mut t) },
        fmi2OK
    );
    assert_eq!(t, 0.0, "last successful time");
    h.expect_error(
        unsafe { fmi2DoStep(h.c, 0.0, 0.5, 0) },
        "not allowed in state StepFailed",
    );
    // Fatal: only freeing is left.
    let h = Host::initialized();
    assert_eq!(h.set(0, -3.0), fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.5, 0) }, fmi2Fatal);
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2Error);
    assert_eq!(h.set(0, 1.0), fmi2Error);
    // A set refused by the model changes nothing; a warning keeps the value.
    let h = Host::new(false);
    h.expect_error(h.set(2, -1.0), "gain = -1 must not be negative");
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    let vrs = [3u32, 2];
    let values = [2e6, 5.0];
    assert_eq!(
        unsafe { fmi2SetReal(h.c, vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Warning
    );
    assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
    assert_eq!(h.get(6), 10.0, "gain was set with the warned y0");
    assert_eq!(h.get(1), 2e6);
}

#[test]
fn freed_and_made_up_pointers_are_refused_without_being_read() {
    let h = Host::initialized();
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(h.c, &mut state) }, fmi2OK);
    let mut copy = state;
    assert_eq!(unsafe { fmi2FreeFMUstate(h.c, &mut state) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2SetFMUstate(h.c, copy) },
        "is not a live FMU state of Toy",
    );
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2FreeFMUstate(h.c, &mut copy) },
        "is not a live FMU state of Toy",
    );
    assert!(!copy.is_null(), "a refused free leaves the pointer");
    // Memory that looks like anything at all: never read, never a state or an instance.
    let mut fake = [0u64; 64];
    let fake_ptr = fake.as_mut_ptr() as fmi2FMUstate;
    assert_eq!(unsafe { fmi2Reset(h.c) }, fmi2OK);
    h.expect_error(
        unsafe { fmi2SetFMUstate(h.c, fake_ptr) },
        "not a live FMU state",
    );
    assert_eq!(unsafe { fmi2DoStep(fake_ptr, 0.0, 0.1, 0) }, fmi2Error);
    assert_eq!(unsafe { fmi2Terminate(fake_ptr) }, fmi2Error);
    unsafe { fmi2FreeInstance(fake_ptr) };
    assert!(fake.iter().all(|&w| w == 0), "nothing was written");
    // A freed instance: every call is an error, a second free does nothing.
    let log = LogRecorder::new();
    let c = instantiate_with(
        &log,
        "gone",
        &fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>(),
        1,
        false,
    );
    assert!(!c.is_null());
    unsafe { fmi2FreeInstance(c) };
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, fmi2Error);
    unsafe { fmi2FreeInstance(c) };
}

/// The body of [`a_panic_inside_the_fmu_reaches_the_host_only_through_the_logger`], run in a
/// child process so that its stderr can be read.
#[test]
#[ignore = "run as a child process by a_panic_inside_the_fmu_reaches_the_host_only_through_the_logger"]
fn panic_in_a_child_process() {
    let h = Host::initialized();
    assert_eq!(h.set(0, 1234.0), fmi2OK);
    assert_eq!(unsafe { fmi2DoStep(h.c, 0.0, 0.1, 0) }, fmi2Error);
    let message = h.log.last_error().expect("the panic is logged");
    assert!(
        message.contains("the toy model panics on purpose"),
        "{message}"
    );
    assert!(
        message.contains("fmi2_support.rs:"),
        "the location is logged: {message}"
    );
    // The same for a panic in the model's check of a one-value set.
    let h = stepping_quietly();
    assert_eq!(h.set(0, 4321.0), fmi2Error);
    let message = h.log.last_error().expect("the panic is logged");
    assert!(message.contains("check panics on purpose"), "{message}");
    println!("CHILD-DONE");
}

#[test]
fn a_panic_inside_the_fmu_reaches_the_host_only_through_the_logger() {
    assert_child_passes_silently("fmi2::panic_in_a_child_process");
    // A panic outside any FMU call still reaches the hook installed before (the harness's).
    let outside = std::panic::catch_unwind(|| panic!("outside the FMU"));
    assert!(outside.is_err());
}
