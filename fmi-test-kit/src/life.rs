//! One instance's whole life through the C functions, for either version: what every model's
//! leak test runs many times.

use crate::{Fmi, Fmu, Host, Value, OK};

/// Instantiate (with a logger), set `settings` (value reference, value), initialize at t = 0,
/// five steps of `step` s, get, serialize, free, deserialize, set and free FMU states, one
/// refused step (an error path that logs), free; every call asserted. The recorder is freed at
/// the end, so a leak-free FMU leaves nothing behind.
pub fn life_cycle<V: Fmi>(fmu: &Fmu<V>, settings: &[(u32, Value)], step: f64) {
    let host = Host::new(fmu);
    let ok = (V::C_STATUS)(OK);
    for &(vr, value) in settings {
        let status = match value {
            Value::Real(x) => host.set(vr, x),
            Value::Integer(n) => host.set_integer(vr, n),
            Value::Boolean(b) => host.set_bool(vr, b),
        };
        assert_eq!(
            status,
            ok,
            "set {vr} = {value:?}: {:?}",
            host.log.last_error()
        );
    }
    host.init(0.0);
    for n in 0..5 {
        let status = host.step(f64::from(n) * step, step);
        assert_eq!(status, ok, "step {n}: {:?}", host.log.last_error());
    }
    let bytes = host.serialized();
    host.restore(&bytes)
        .expect("the FMU's own state is refused");
    // An error path too (its message is logged and then dropped).
    assert_ne!(host.step(5.0 * step, -1.0), ok);
    assert!(
        host.log.count(crate::ERROR) > 0,
        "the refused step logged nothing"
    );
}
