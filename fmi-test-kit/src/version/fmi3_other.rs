//! The 53 FMI 3.0 functions that no common operation of the hostile session calls (the 22 it
//! calls are in [`COMMON`]): typed get/set of the other types, Binary and Clock, dependencies,
//! derivatives, configuration, clocks' intervals and shifts, discrete states, Model Exchange
//! and Scheduled Execution. Each gets arguments from the input that keep the pointer contract
//! (every array as long as the count passed with it), with `nValues` sometimes mismatched, and
//! its status is checked like every other call's.

use std::ffi::{c_int, CStr};
use std::ptr;

use std::sync::LazyLock;

use fmi_abi::fmi3::{GetValuesTYPE, SetValuesTYPE, ALL_FUNCTIONS};

use super::{cast, instantiate3, out};
use crate::reader::Reader;
use crate::session::Session;
use crate::{Fmi3, LogRecorder, Status};

/// How many functions [`call`] calls.
pub const COUNT: usize = 53;

/// The functions [`call`] calls, in the header's order: those of `fmi3Functions.h` not in
/// [`COMMON`].
static NAMES: LazyLock<Vec<&str>> = LazyLock::new(|| {
    let names: Vec<&str> = ALL_FUNCTIONS
        .iter()
        .copied()
        .filter(|name| !COMMON.contains(&&name[4..]))
        .collect();
    assert_eq!(names.len(), COUNT);
    names
});

/// The functions the session's common operations call (without the prefix `fmi3`).
pub const COMMON: [&str; 22] = [
    "SetDebugLogging",
    "InstantiateCoSimulation",
    "FreeInstance",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "Terminate",
    "Reset",
    "GetFloat64",
    "GetInt32",
    "GetBoolean",
    "GetString",
    "SetFloat64",
    "SetInt32",
    "SetBoolean",
    "SetString",
    "GetFMUState",
    "SetFMUState",
    "FreeFMUState",
    "SerializedFMUStateSize",
    "SerializeFMUState",
    "DeserializeFMUState",
    "DoStep",
];

/// Value references and a number of values (usually as many, sometimes not).
struct Args {
    vrs: Vec<u32>,
    n_values: usize,
}

impl Args {
    fn read(r: &mut Reader) -> Args {
        let n = (r.byte() % 4) as usize;
        let vrs = r.value_references(n);
        let n_values = match r.byte() {
            b if b >= 192 => (b % 8) as usize,
            _ => n,
        };
        Args { vrs, n_values }
    }
    /// Elements of each array: enough for both counts, never zero (no dangling pointers).
    fn len(&self) -> usize {
        self.vrs.len().max(self.n_values).max(1)
    }
}

// SAFETY (every `unsafe` block of this module): arrays are buffers of `Args::len()` (or the
// stated count of) elements, outputs are locals or NULL, strings are literals; the instance
// is checked by the FMU.
fn get<T: Copy + Default>(s: &mut Session<Fmi3>, what: &str, fp: GetValuesTYPE<T>, a: &Args) {
    let mut v = vec![T::default(); a.len()];
    s.call(what, |_, c| unsafe {
        fp(c, a.vrs.as_ptr(), a.vrs.len(), v.as_mut_ptr(), a.n_values).0
    });
}

fn set<T: Copy>(s: &mut Session<Fmi3>, what: &str, fp: SetValuesTYPE<T>, a: &Args, v: Vec<T>) {
    s.call(what, |_, c| unsafe {
        fp(c, a.vrs.as_ptr(), a.vrs.len(), v.as_ptr(), a.n_values).0
    });
}

/// Checks that fmi3GetVersion gives "3.0".
fn check_version(s: &Session<Fmi3>) {
    let version = unsafe { (s.fmu.functions.fmi3GetVersion)() };
    assert!(
        !version.is_null(),
        "{}: fmi3GetVersion gave NULL",
        s.fmu.name
    );
    let version = unsafe { CStr::from_ptr(version) };
    assert_eq!(version, c"3.0", "{}: fmi3GetVersion", s.fmu.name);
}

/// Instantiates interface `kind` (of [`instantiate3`]) and frees the instance at once: an
/// interface the FMU does offer gives one, not this session's to use.
fn other_instance(s: &Session<Fmi3>, kind: c_int, logging_on: bool) {
    let f = &s.fmu.functions;
    let log = LogRecorder::new();
    let (name, token) = (c"other".as_ptr(), s.fmu.token_c.as_ptr());
    let (env, logger) = (log.environment(), Some(LogRecorder::FMI3_LOGGER));
    let bools = [false, logging_on, false];
    let c = instantiate3(f, kind, name, token, bools, [0], env, logger);
    unsafe { (f.fmi3FreeInstance)(c) };
}

/// Calls function `which` of [`NAMES`] with arguments read from `r`.
pub fn call(s: &mut Session<Fmi3>, which: usize, r: &mut Reader) {
    let what = &NAMES[which][4..];
    let f = s.fmu.functions;
    let a = Args::read(r);
    let len = a.len();
    let (vrs, nvr, nv) = (a.vrs.as_ptr(), a.vrs.len(), a.n_values);
    let reals: Vec<f64> = (0..len).map(|_| r.real()).collect();
    let ints: Vec<c_int> = (0..len).map(|_| r.integer()).collect();
    let flags = r.byte();
    let bit = |k: u8| flags & (1 << k) != 0;
    let vr = a.vrs.first().copied().unwrap_or(0);
    // Inputs made from the input's values, and zeroed outputs, each `len` long.
    let (counts, bytes) = (cast(&ints, |x| x as u64), cast(&ints, |x| x as u8));
    let blob = [0u8, 1, 2, 3, 4, 5, 6, 7];
    let (blob_sizes, blobs) = (cast(&ints, |x| x as usize % 9), vec![blob.as_ptr(); len]);
    let (sizes_in, blobs_in) = (blob_sizes.as_ptr(), blobs.as_ptr());
    let (x_in, k_in) = (reals.as_ptr(), counts.as_ptr());
    let (mut x, mut counters, mut resolutions) = (vec![0.0; len], vec![0u64; len], vec![0u64; len]);
    let (mut sizes, mut elements) = (vec![0usize; len], vec![0usize; len]);
    let (mut independents, mut kinds) = (vec![0u32; len], vec![0 as c_int; len]);
    let (mut binaries, mut clocks) = (vec![ptr::null::<u8>(); len], vec![0u8; len]);
    let (xs, q) = (x.as_mut_ptr(), kinds.as_mut_ptr());
    let (ks, rs) = (counters.as_mut_ptr(), resolutions.as_mut_ptr());
    let (sz, bin, clk) = (
        sizes.as_mut_ptr(),
        binaries.as_mut_ptr(),
        clocks.as_mut_ptr(),
    );
    let (mut n, mut b, mut next, mut event, mut terminate) =
        (0usize, [false; 5], 0.0, false, false);
    let n_out = out(&mut n, bit(0));
    // `$fp` on the current instance with the arguments after the instance, its status checked.
    macro_rules! c {
        ($fp:expr $(, $arg:expr)*) => {
            s.call(what, |_, c| unsafe { ($fp)(c $(, $arg)*).0 })
        };
    }
    let _: Status = match what {
        "GetVersion" => return check_version(s),
        "InstantiateModelExchange" => return other_instance(s, 1, bit(0)),
        "InstantiateScheduledExecution" => return other_instance(s, 2, bit(0)),
        "EnterEventMode" => c!(f.fmi3EnterEventMode),
        "GetFloat32" => return get::<f32>(s, what, f.fmi3GetFloat32, &a),
        "GetInt8" => return get::<i8>(s, what, f.fmi3GetInt8, &a),
        "GetUInt8" => return get::<u8>(s, what, f.fmi3GetUInt8, &a),
        "GetInt16" => return get::<i16>(s, what, f.fmi3GetInt16, &a),
        "GetUInt16" => return get::<u16>(s, what, f.fmi3GetUInt16, &a),
        "GetUInt32" => return get::<u32>(s, what, f.fmi3GetUInt32, &a),
        "GetInt64" => return get::<i64>(s, what, f.fmi3GetInt64, &a),
        "GetUInt64" => return get::<u64>(s, what, f.fmi3GetUInt64, &a),
        "GetBinary" => c!(f.fmi3GetBinary, vrs, nvr, sz, bin, nv),
        "GetClock" => c!(f.fmi3GetClock, vrs, nvr, clk.cast()),
        "SetFloat32" => return set(s, what, f.fmi3SetFloat32, &a, cast(&reals, |x| x as f32)),
        "SetInt8" => return set(s, what, f.fmi3SetInt8, &a, cast(&ints, |x| x as i8)),
        "SetUInt8" => return set(s, what, f.fmi3SetUInt8, &a, cast(&ints, |x| x as u8)),
        "SetInt16" => return set(s, what, f.fmi3SetInt16, &a, cast(&ints, |x| x as i16)),
        "SetUInt16" => return set(s, what, f.fmi3SetUInt16, &a, cast(&ints, |x| x as u16)),
        "SetUInt32" => return set(s, what, f.fmi3SetUInt32, &a, cast(&ints, |x| x as u32)),
        "SetInt64" => return set(s, what, f.fmi3SetInt64, &a, cast(&ints, |x| x as i64)),
        "SetUInt64" => return set(s, what, f.fmi3SetUInt64, &a, cast(&ints, |x| x as u64)),
        "SetBinary" => c!(f.fmi3SetBinary, vrs, nvr, sizes_in, blobs_in, nv),
        "SetClock" => c!(f.fmi3SetClock, vrs, nvr, bytes.as_ptr().cast()),
        "GetNumberOfVariableDependencies" => c!(f.fmi3GetNumberOfVariableDependencies, vr, n_out),
        "GetVariableDependencies" => {
            let (deps, e) = (independents.as_mut_ptr(), elements.as_mut_ptr());
            c!(f.fmi3GetVariableDependencies, vr, sz, deps, e, q.cast(), nv)
        }
        "GetDirectionalDerivative" | "GetAdjointDerivative" => {
            let knowns = r.value_references((flags % 3) as usize);
            let n_seed = if bit(2) { nv.min(len) } else { knowns.len() };
            let fp = if what == "GetDirectionalDerivative" {
                f.fmi3GetDirectionalDerivative
            } else {
                f.fmi3GetAdjointDerivative
            };
            let (k, nk) = (knowns.as_ptr(), knowns.len());
            c!(fp, vrs, nvr, k, nk, x_in, n_seed.min(len), xs, nv)
        }
        "EnterConfigurationMode" => c!(f.fmi3EnterConfigurationMode),
        "ExitConfigurationMode" => c!(f.fmi3ExitConfigurationMode),
        "GetIntervalDecimal" => c!(f.fmi3GetIntervalDecimal, vrs, nvr, xs, q.cast()),
        "GetIntervalFraction" => c!(f.fmi3GetIntervalFraction, vrs, nvr, ks, rs, q.cast()),
        "GetShiftDecimal" => c!(f.fmi3GetShiftDecimal, vrs, nvr, xs),
        "GetShiftFraction" => c!(f.fmi3GetShiftFraction, vrs, nvr, ks, rs),
        "SetIntervalDecimal" => c!(f.fmi3SetIntervalDecimal, vrs, nvr, x_in),
        "SetIntervalFraction" => c!(f.fmi3SetIntervalFraction, vrs, nvr, k_in, k_in),
        "SetShiftDecimal" => c!(f.fmi3SetShiftDecimal, vrs, nvr, x_in),
        "SetShiftFraction" => c!(f.fmi3SetShiftFraction, vrs, nvr, k_in, k_in),
        "EvaluateDiscreteStates" => c!(f.fmi3EvaluateDiscreteStates),
        "UpdateDiscreteStates" => {
            let [b0, b1, b2, b3, b4]: [*mut bool; 5] =
                std::array::from_fn(|k| out(&mut b[k], bit(k as u8)));
            let next = out(&mut next, bit(5));
            c!(f.fmi3UpdateDiscreteStates, b0, b1, b2, b3, b4, next)
        }
        "EnterContinuousTimeMode" => c!(f.fmi3EnterContinuousTimeMode),
        "CompletedIntegratorStep" => {
            let (e, t) = (out(&mut event, bit(1)), out(&mut terminate, bit(2)));
            c!(f.fmi3CompletedIntegratorStep, bit(0), e, t)
        }
        "SetTime" => c!(f.fmi3SetTime, reals[0]),
        "SetContinuousStates" => c!(f.fmi3SetContinuousStates, x_in, nv.min(len)),
        "GetContinuousStateDerivatives" => c!(f.fmi3GetContinuousStateDerivatives, xs, nv.min(len)),
        "GetEventIndicators" => c!(f.fmi3GetEventIndicators, xs, nv.min(len)),
        "GetContinuousStates" => c!(f.fmi3GetContinuousStates, xs, nv.min(len)),
        "GetNominalsOfContinuousStates" => c!(f.fmi3GetNominalsOfContinuousStates, xs, nv.min(len)),
        "GetNumberOfEventIndicators" => c!(f.fmi3GetNumberOfEventIndicators, n_out),
        "GetNumberOfContinuousStates" => c!(f.fmi3GetNumberOfContinuousStates, n_out),
        "EnterStepMode" => c!(f.fmi3EnterStepMode),
        "GetOutputDerivatives" => c!(f.fmi3GetOutputDerivatives, vrs, nvr, ints.as_ptr(), xs, nv),
        "ActivateModelPartition" => c!(f.fmi3ActivateModelPartition, vr, reals[0]),
        other => unreachable!("fmi3{other} has no arm"),
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_common_operations_and_these_call_every_function_once() {
        assert_eq!(NAMES.len() + COMMON.len(), ALL_FUNCTIONS.len());
        assert!(COMMON
            .iter()
            .all(|c| ALL_FUNCTIONS.contains(&&*format!("fmi3{c}"))));
        assert_eq!(NAMES[0], "fmi3GetVersion");
        assert_eq!(NAMES[COUNT - 1], "fmi3ActivateModelPartition");
    }
}
