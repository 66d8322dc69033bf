//! A logger that calls back into the instance it logs for: a nested call is refused and
//! changes nothing; a free from inside the call frees the instance once, after the call, so
//! nothing touches freed memory (counted here; `scripts/valgrind_check.sh` runs this binary
//! under memcheck).

// SAFETY (every `unsafe` block): the tests call the exported functions as a C host would,
// with valid pointers and lengths.

use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void};
use std::ptr;

use fmi_abi::fmi2::host::{host_logger, LogSink};
use fmi_abi::fmi2::*;
use fmi_abi::fmi3::*;
use fmi_test_kit::live_bytes_after;

use crate::fmi2_support::*;
use crate::fmi3_support::{self as acc, *};

fn toy_token() -> String {
    fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>()
}

fn accumulator_token() -> String {
    fmi_export::description::token::<Accumulator, fmi_export::fmi3::Fmi3>()
}

/// An FMI 2.0 logger environment that frees (or resets) the instance it logs for.
#[repr(C)]
struct Reentrant2 {
    sink: LogSink,
    c: Cell<fmi2Component>,
    /// What the logger does on an error: free the instance, or call Reset on it.
    free: bool,
    nested: Cell<Option<fmi2Status>>,
    errors: Cell<u32>,
}

unsafe extern "C" fn reentrant2(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    let env = unsafe { &*(env as *const Reentrant2) };
    if status == fmi2Status::fmi2Error.0 {
        env.errors.set(env.errors.get() + 1);
        let c = env.c.get();
        if env.free {
            unsafe { fmi2FreeInstance(c) };
        } else {
            env.nested.set(Some(unsafe { fmi2Reset(c) }));
        }
    }
}

/// An FMI 3.0 logger environment, the same.
struct Reentrant3 {
    i: Cell<fmi3Instance>,
    free: bool,
    nested: Cell<Option<fmi3Status>>,
    errors: Cell<u32>,
}

unsafe extern "C" fn reentrant3(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    _message: fmi3String,
) {
    let env = unsafe { &*(env as *const Reentrant3) };
    if status == fmi3Status::fmi3Error {
        env.errors.set(env.errors.get() + 1);
        let i = env.i.get();
        if env.free {
            unsafe { fmi3FreeInstance(i) };
        } else {
            env.nested.set(Some(unsafe { fmi3Reset(i) }));
        }
    }
}

/// Instantiates a Toy with the re-entrant logger, initialized.
fn toy_with(env: &Reentrant2) -> fmi2Component {
    let callbacks = fmi2CallbackFunctions {
        logger: Some(host_logger()),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env as *const Reentrant2 as *mut c_void,
    };
    let token = std::ffi::CString::new(toy_token()).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            c"reentrant".as_ptr(),
            fmi2Type::fmi2CoSimulation,
            token.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        env.c.set(c);
        assert_eq!(
            fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status::fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Status::fmi2OK);
        c
    }
}

fn accumulator_with(env: &Reentrant3) -> fmi3Instance {
    let token = std::ffi::CString::new(accumulator_token()).unwrap();
    unsafe {
        let i = fmi3InstantiateCoSimulation(
            c"reentrant".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            env as *const Reentrant3 as *mut c_void,
            Some(reentrant3),
            None,
        );
        assert!(!i.is_null());
        env.i.set(i);
        assert_eq!(
            fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(i), fmi3Status::fmi3OK);
        i
    }
}

#[test]
fn a_logger_that_frees_its_instance_during_an_error_frees_it_once_after_the_call() {
    let _serial = fmi_test_kit::one_at_a_time();
    // Warm-up: lazily built tables and thread-locals are allocated once and kept.
    for free in [true, false] {
        let env = Reentrant2 {
            sink: LogSink {
                sink: Some(reentrant2),
            },
            c: Cell::new(ptr::null_mut()),
            free,
            nested: Cell::new(None),
            errors: Cell::new(0),
        };
        let c = toy_with(&env);
        unsafe { fmi2DoStep(c, 0.0, -1.0, 0) };
        unsafe { fmi2FreeInstance(c) };
        let env = Reentrant3 {
            i: Cell::new(ptr::null_mut()),
            free,
            nested: Cell::new(None),
            errors: Cell::new(0),
        };
        let i = accumulator_with(&env);
        acc::step(i, 0.0, -1.0);
        unsafe { fmi3FreeInstance(i) };
    }
    let env2 = Reentrant2 {
        sink: LogSink {
            sink: Some(reentrant2),
        },
        c: Cell::new(ptr::null_mut()),
        free: true,
        nested: Cell::new(None),
        errors: Cell::new(0),
    };
    let env3 = Reentrant3 {
        i: Cell::new(ptr::null_mut()),
        free: true,
        nested: Cell::new(None),
        errors: Cell::new(0),
    };
    let leaked = live_bytes_after(|| unsafe {
        // The refused step logs an error; the logger frees the instance meanwhile.
        let c = toy_with(&env2);
        assert_eq!(fmi2DoStep(c, 0.0, -1.0, 0), fmi2Status::fmi2Error);
        assert_eq!(env2.errors.get(), 1);
        // Freed: every later call is refused without reading it, and a second free is ignored.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), fmi2Status::fmi2Error);
        fmi2FreeInstance(c);
        let i = accumulator_with(&env3);
        assert_eq!(acc::step(i, 0.0, -1.0).0, fmi3Status::fmi3Error);
        assert_eq!(env3.errors.get(), 1);
        assert_eq!(acc::step(i, 0.0, 0.1).0, fmi3Status::fmi3Error);
        fmi3FreeInstance(i);
    });
    assert_eq!(
        leaked, 0,
        "each instance freed exactly once, after its call"
    );
}

#[test]
fn a_nested_call_from_the_logger_is_refused_and_the_failure_stands() {
    // Creates instances: not while the other test of this binary counts bytes (the registry's
    // table is shared by every thread).
    let _serial = fmi_test_kit::one_at_a_time();
    let env2 = Reentrant2 {
        sink: LogSink {
            sink: Some(reentrant2),
        },
        c: Cell::new(ptr::null_mut()),
        free: false,
        nested: Cell::new(None),
        errors: Cell::new(0),
    };
    let c = toy_with(&env2);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, -1.0, 0), fmi2Status::fmi2Error);
        assert_eq!(
            env2.nested.get(),
            Some(fmi2Status::fmi2Error),
            "the nested Reset is refused"
        );
        // The instance is in the error state the failed step put it in, not reset: a step is
        // not allowed there, a Reset from the host is.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), fmi2Status::fmi2Error);
        env2.nested.set(None);
        assert_eq!(fmi2Reset(c), fmi2Status::fmi2OK);
        fmi2FreeInstance(c);
    }
    let env3 = Reentrant3 {
        i: Cell::new(ptr::null_mut()),
        free: false,
        nested: Cell::new(None),
        errors: Cell::new(0),
    };
    let i = accumulator_with(&env3);
    unsafe {
        assert_eq!(acc::step(i, 0.0, -1.0).0, fmi3Status::fmi3Error);
        assert_eq!(
            env3.nested.get(),
            Some(fmi3Status::fmi3Error),
            "the nested Reset is refused"
        );
        let mut k = 0.0;
        assert_eq!(
            fmi3GetFloat64(i, &acc::vrs::K, 1, &mut k, 1),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            acc::step(i, 0.0, 0.1).0,
            fmi3Status::fmi3Error,
            "Terminated, not reset"
        );
        assert_eq!(fmi3Reset(i), fmi3Status::fmi3OK);
        fmi3FreeInstance(i);
    }
}
