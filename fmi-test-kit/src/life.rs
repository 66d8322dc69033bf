//! One instance's whole life through the C functions, for either version: what every model's
//! leak test runs many times.

use std::ffi::c_int;
use std::ptr;

use crate::reader::Reader;
use crate::version::Experiment;
use crate::{Fmi, Fmu, LogRecorder, Value, OK};

/// Instantiate (with a logger), set `settings` (value reference, value), initialize at t = 0,
/// five steps of `step` s, get, serialize, deserialize, set and free FMU states, one refused
/// step (an error path that logs), free; every call asserted. The recorder is freed at the end,
/// so a leak-free FMU leaves nothing behind.
pub fn life_cycle<V: Fmi>(fmu: &Fmu<V>, settings: &[(u32, Value)], step: f64) {
    let f = &fmu.functions;
    let log = LogRecorder::new();
    let (c, _) = (V::INSTANTIATE)(f, &fmu.token_c, &log, 0, &mut Reader::new(&[]));
    assert!(
        !c.is_null(),
        "{}Instantiate: {:?}",
        V::PREFIX,
        log.last_error()
    );
    for &(vr, value) in settings {
        let status = match value {
            Value::Real(x) => (V::SET_REAL)(f, c, &[vr], &[x], 1),
            Value::Integer(n) => (V::SET_INTEGER)(f, c, &[vr], &[n], 1),
            Value::Boolean(b) => (V::SET_BOOLEAN)(f, c, &[vr], &[c_int::from(b)], 1),
        };
        assert_eq!(status, OK, "set {vr} = {value:?}: {:?}", log.last_error());
    }
    V::enter(f, c, &Experiment::default());
    assert_eq!(
        (V::EXIT_INITIALIZATION_MODE)(f, c),
        OK,
        "{:?}",
        log.last_error()
    );
    for n in 0..5 {
        let status = (V::DO_STEP)(f, c, f64::from(n) * step, step, true, 0);
        assert_eq!(status, OK, "step {n}: {:?}", log.last_error());
    }
    let mut state = ptr::null_mut();
    assert_eq!((V::GET_STATE)(f, c, &mut state), OK);
    let mut size = 0;
    assert_eq!((V::STATE_SIZE)(f, c, state, &mut size), OK);
    let mut bytes = vec![0u8; size];
    assert_eq!((V::SERIALIZE)(f, c, state, &mut bytes, size), OK);
    let mut restored = ptr::null_mut();
    let status = (V::DESERIALIZE)(f, c, &bytes, &mut restored);
    assert_eq!(status, OK, "{:?}", log.last_error());
    assert_eq!((V::SET_STATE)(f, c, restored), OK);
    assert_eq!((V::FREE_STATE)(f, c, &mut state), OK);
    assert_eq!((V::FREE_STATE)(f, c, &mut restored), OK);
    // An error path too (its message is logged and then dropped).
    assert_ne!((V::DO_STEP)(f, c, 5.0 * step, -1.0, true, 0), OK);
    assert!(
        log.count(crate::ERROR) > 0,
        "the refused step logged nothing"
    );
    (V::FREE_INSTANCE)(f, c);
}
