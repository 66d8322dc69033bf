//! What differs between FMI 2.0 and FMI 3.0 for a host: the C signatures, decoded here once per
//! version behind [`Fmi`], so that the life cycle and the hostile session are written once.
//!
//! Its per-call constants (function pointers, one per C call) and methods are safe functions
//! over the FMU's C functions: every pointer they pass is NULL, one of the caller's live
//! buffers (at least as long as the count passed with it), or an instance or FMU state handle
//! that the FMU under test must check before use (what the hostile host tests). Statuses come
//! back as raw integers.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::ptr;

use fmi_abi::fmi2::host::host_logger;
use fmi_abi::fmi2::{fmi2CallbackFunctions, fmi2Status, fmi2StatusKind, fmi2Type};
use fmi_abi::fmi3::fmi3LogMessageCallback;

use crate::reader::Reader;
use crate::session::Session;
use crate::{Fmi2Functions, Fmi3Functions, Fmu, Kind, LogRecorder, Status, OK};

mod fmi3_other;

/// An instance handle (`fmi2Component`, `fmi3Instance`).
pub type Instance = *mut c_void;
/// An FMU state handle (`fmi2FMUstate`, `fmi3FMUState`).
pub type State = *mut c_void;

/// The experiment an instance is initialized with: FMI 2.0 passes it to
/// `fmi2SetupExperiment`, FMI 3.0 to `fmi3EnterInitializationMode`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Experiment {
    pub tolerance_defined: bool,
    pub tolerance: f64,
    pub start: f64,
    pub stop_defined: bool,
    pub stop: f64,
}

/// Instantiation flags every version reads alike (the others are the version's own).
pub mod flag {
    /// No logger callback.
    pub const NO_LOGGER: u8 = 1;
    /// A GUID / instantiationToken that is not the FMU's.
    pub const WRONG_TOKEN: u8 = 2;
    /// instanceName = NULL.
    pub const NULL_NAME: u8 = 4;
    /// loggingOn = true.
    pub const LOGGING_ON: u8 = 32;
}

const WRONG_TOKEN: &CStr = c"{00000000-0000-0000-0000-000000000000}";

/// `values` converted (wrapping) to another type.
fn cast<S: Copy, T>(values: &[S], convert: impl Fn(S) -> T) -> Vec<T> {
    values.iter().map(|&x| convert(x)).collect()
}

/// A pointer argument, or NULL when `null`.
fn out<T>(p: *mut T, null: bool) -> *mut T {
    if null {
        ptr::null_mut()
    } else {
        p
    }
}

/// The instanceName and the GUID / instantiationToken that `flags` ask for.
fn name_and_token(flags: u8, token: &CStr) -> (*const c_char, *const c_char) {
    let name = (flags & flag::NULL_NAME == 0).then_some(c"hostile");
    let wrong = flags & flag::WRONG_TOKEN != 0;
    let token = if wrong { WRONG_TOKEN } else { token };
    (name.map_or(ptr::null(), CStr::as_ptr), token.as_ptr())
}

/// A get of [`Fmi`]: value references, values, `nValues`.
pub type Get<V, T> = fn(&<V as Fmi>::Functions, Instance, &[u32], &mut [T], usize) -> Status;
/// A set of [`Fmi`]: value references, values, `nValues`.
pub type Set<V, T> = fn(&<V as Fmi>::Functions, Instance, &[u32], &[T], usize) -> Status;
/// A call of [`Fmi`] on an instance, with no further arguments.
pub type Call<V> = fn(&<V as Fmi>::Functions, Instance) -> Status;
/// A call of [`Fmi`] on an FMU state slot.
pub type StateCall<V> = fn(&<V as Fmi>::Functions, Instance, &mut State) -> Status;
/// [`Fmi::INSTANTIATE`].
pub type Instantiate<V> =
    fn(&<V as Fmi>::Functions, &CStr, &LogRecorder, u8, &mut Reader) -> (Instance, bool);
/// [`Fmi::SETUP_EXPERIMENT`] and [`Fmi::ENTER_INITIALIZATION_MODE`].
pub type WithExperiment<V> = fn(&<V as Fmi>::Functions, Instance, &Experiment) -> Status;
/// [`Fmi::DO_STEP`]: t, h, noSetFMUStatePriorToCurrentPoint and the NULL outputs.
pub type DoStep<V> = fn(&<V as Fmi>::Functions, Instance, f64, f64, bool, u8) -> Status;

/// One FMI version as a host sees it.
pub trait Fmi: Sized + 'static {
    /// "FMI 2.0" or "FMI 3.0".
    const NAME: &'static str;
    /// The prefix of the C names, for messages.
    const PREFIX: &'static str;
    /// The root attribute the instantiation must repeat (`guid`, `instantiationToken`).
    const TOKEN_ATTRIBUTE: &'static str;
    /// Whether get/set calls pass the number of values (FMI 3.0's `nValues`); the hostile host
    /// then reads one byte more per call.
    const N_VALUES: bool;
    type Functions: Copy + Send + Sync + 'static;
    /// The status type the version's C functions return.
    type CStatus: Copy + PartialEq + std::fmt::Debug;

    /// A raw status as the version's type.
    const C_STATUS: fn(Status) -> Self::CStatus;

    /// Instantiates a co-simulation instance (of the GUID / instantiationToken given) with the
    /// recorder as environment. Flags 0 is the ordinary instantiation; bits of [`flag`] and
    /// the version's own (which may read the [`Reader`]) make it hostile. Returns the instance
    /// and whether its errors must reach the log.
    const INSTANTIATE: Instantiate<Self>;
    const FREE_INSTANCE: fn(&Self::Functions, Instance);
    /// loggingOn and the categories.
    const SET_DEBUG_LOGGING: fn(&Self::Functions, Instance, bool, &[*const c_char]) -> Status;
    /// FMI 2.0's `fmi2SetupExperiment`; FMI 3.0 passes the experiment to
    /// fmi3EnterInitializationMode instead.
    const SETUP_EXPERIMENT: Option<WithExperiment<Self>>;
    const ENTER_INITIALIZATION_MODE: WithExperiment<Self>;
    /// The experiment set up (FMI 2.0) and initialization mode entered; both must succeed.
    fn enter(f: &Self::Functions, c: Instance, e: &Experiment) {
        if let Some(setup) = Self::SETUP_EXPERIMENT {
            assert_eq!(setup(f, c, e), OK);
        }
        assert_eq!((Self::ENTER_INITIALIZATION_MODE)(f, c, e), OK);
    }
    const EXIT_INITIALIZATION_MODE: Call<Self>;
    const TERMINATE: Call<Self>;
    const RESET: Call<Self>;
    /// Get/set with `vrs.len()` value references and `n` values (FMI 2.0 passes no `n`);
    /// `values` has at least as many elements as both.
    const GET_REAL: Get<Self, f64>;
    const SET_REAL: Set<Self, f64>;
    const GET_INTEGER: Get<Self, c_int>;
    const SET_INTEGER: Set<Self, c_int>;
    /// Booleans as `int`s: FMI 3.0 passes each as one byte (`v as u8`, so 2..=255 arrive too).
    const GET_BOOLEAN: Get<Self, c_int>;
    const SET_BOOLEAN: Set<Self, c_int>;
    const GET_STRING: Get<Self, *const c_char>;
    const SET_STRING: Set<Self, *const c_char>;
    /// A step; FMI 3.0 passes NULL for its output argument `k` when bit `k` of the last
    /// argument is set.
    const DO_STEP: DoStep<Self>;
    const GET_STATE: StateCall<Self>;
    const SET_STATE: fn(&Self::Functions, Instance, State) -> Status;
    const FREE_STATE: StateCall<Self>;
    const STATE_SIZE: fn(&Self::Functions, Instance, State, &mut usize) -> Status;
    /// Serializes into the first `size` bytes of the buffer (`size <= len`).
    const SERIALIZE: fn(&Self::Functions, Instance, State, &mut [u8], usize) -> Status;
    const DESERIALIZE: fn(&Self::Functions, Instance, &[u8], &mut State) -> Status;
    /// The instance's time into `t` (FMI 2.0: `fmi2LastSuccessfulTime`; FMI 3.0: the
    /// independent variable, left alone if the description has none).
    fn time(fmu: &Fmu<Self>, c: Instance, t: &mut f64) -> Status;
    /// The hostile session's version operation `OPTIONAL_FUNCTIONS`.
    fn optional_functions(s: &mut Session<Self>, r: &mut Reader);
    /// The hostile session's version operation `VERSION_EXTRA`.
    fn extra(s: &mut Session<Self>, r: &mut Reader);
}
/// Constants whose C calls have one shape in both versions, from the version's C names (booleans
/// converted with `into`, byte pointers cast to the version's byte type).
macro_rules! same_shape {
    (free: $free:ident, debug: $debug:ident, instance: [$($m:ident: $call:ident),*],
     states: [$get:ident, $set:ident, $release:ident, $size:ident, $ser:ident, $de:ident]) => {
        const FREE_INSTANCE: fn(&Self::Functions, Instance) = |f, c| unsafe { (f.$free)(c) };
        const SET_DEBUG_LOGGING: fn(&Self::Functions, Instance, bool, &[*const c_char]) -> Status =
            |f, c, on, cats| unsafe { (f.$debug)(c, on.into(), cats.len(), cats.as_ptr()).0 };
        $(const $m: Call<Self> = |f, c| unsafe { (f.$call)(c).0 };)*
        const GET_STATE: StateCall<Self> = |f, c, s| unsafe { (f.$get)(c, s).0 };
        const SET_STATE: fn(&Self::Functions, Instance, State) -> Status =
            |f, c, s| unsafe { (f.$set)(c, s).0 };
        const FREE_STATE: StateCall<Self> = |f, c, s| unsafe { (f.$release)(c, s).0 };
        const STATE_SIZE: fn(&Self::Functions, Instance, State, &mut usize) -> Status =
            |f, c, s, size| unsafe { (f.$size)(c, s, size).0 };
        const SERIALIZE: fn(&Self::Functions, Instance, State, &mut [u8], usize) -> Status =
            |f, c, s, bytes, size| unsafe {
                (f.$ser)(c, s, bytes.as_mut_ptr() as _, size.min(bytes.len())).0
            };
        const DESERIALIZE: fn(&Self::Functions, Instance, &[u8], &mut State) -> Status =
            |f, c, bytes, s| unsafe { (f.$de)(c, bytes.as_ptr() as _, bytes.len(), s).0 };
    };
}

/// Get/set constants passing the value references and the values, and for FMI 3.0 their number:
/// per type the get's and the set's name, the type, and the version's get and set.
macro_rules! values {
    (fmi2 $($get:ident, $set:ident: $t:ty = $g:ident, $s:ident;)*) => {
        $(const $get: Get<Self, $t> = |f, c, vrs, v, _| unsafe {
            (f.$g)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()).0
        };
        const $set: Set<Self, $t> = |f, c, vrs, v, _| unsafe {
            (f.$s)(c, vrs.as_ptr(), vrs.len(), v.as_ptr()).0
        };)*
    };
    (fmi3 $($get:ident, $set:ident: $t:ty = $g:ident, $s:ident;)*) => {
        $(const $get: Get<Self, $t> = |f, c, vrs, v, n| unsafe {
            (f.$g)(c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n).0
        };
        const $set: Set<Self, $t> = |f, c, vrs, v, n| unsafe {
            (f.$s)(c, vrs.as_ptr(), vrs.len(), v.as_ptr(), n).0
        };)*
    };
}

/// FMI 2.0.
pub struct Fmi2;

/// [`Session::call`] of `$fp` (named without its prefix) on the current instance, with the
/// arguments after the instance.
macro_rules! c2 {
    ($s:ident, $fp:ident $(, $arg:expr)*) => {
        $s.call(&stringify!($fp)[4..], |f, c| unsafe { (f.$fp)(c $(, $arg)*).0 })
    };
}

// SAFETY (every `unsafe` block of both implementations, their constants and their macros): the
// module's pointer contract.
impl Fmi for Fmi2 {
    const NAME: &'static str = "FMI 2.0";
    const PREFIX: &'static str = "fmi2";
    const TOKEN_ATTRIBUTE: &'static str = "guid";
    const N_VALUES: bool = false;
    type Functions = Fmi2Functions;
    type CStatus = fmi_abi::fmi2::fmi2Status;

    const C_STATUS: fn(Status) -> Self::CStatus = fmi_abi::fmi2::fmi2Status;

    /// Own flags: 8 = fmuType read from the reader, 16 = callbacks NULL.
    const INSTANTIATE: Instantiate<Self> = |f, guid, log, flags, r| {
        let mut callbacks: fmi2CallbackFunctions = log.callbacks();
        callbacks.logger = (flags & flag::NO_LOGGER == 0).then(host_logger);
        let kind = if flags & 8 == 0 { 1 } else { r.integer() };
        let callbacks_ptr = out(&mut callbacks, flags & 16 != 0);
        let (name, guid) = name_and_token(flags, guid);
        let c = unsafe {
            (f.fmi2Instantiate)(
                name,
                fmi2Type(kind),
                guid,
                ptr::null(),
                callbacks_ptr,
                0,
                (flags & flag::LOGGING_ON != 0).into(),
            )
        };
        (c, flags & (flag::NO_LOGGER | 16) == 0)
    };
    same_shape! {
        free: fmi2FreeInstance,
        debug: fmi2SetDebugLogging,
        instance: [
            EXIT_INITIALIZATION_MODE: fmi2ExitInitializationMode,
            TERMINATE: fmi2Terminate,
            RESET: fmi2Reset
        ],
        states: [
            fmi2GetFMUstate,
            fmi2SetFMUstate,
            fmi2FreeFMUstate,
            fmi2SerializedFMUstateSize,
            fmi2SerializeFMUstate,
            fmi2DeSerializeFMUstate
        ]
    }
    values! { fmi2
        GET_REAL, SET_REAL: f64 = fmi2GetReal, fmi2SetReal;
        GET_INTEGER, SET_INTEGER: c_int = fmi2GetInteger, fmi2SetInteger;
        GET_BOOLEAN, SET_BOOLEAN: c_int = fmi2GetBoolean, fmi2SetBoolean;
        GET_STRING, SET_STRING: *const c_char = fmi2GetString, fmi2SetString;
    }
    const SETUP_EXPERIMENT: Option<WithExperiment<Self>> = Some(|f, c, e| {
        let (tolerance, stop) = (e.tolerance_defined.into(), e.stop_defined.into());
        unsafe { (f.fmi2SetupExperiment)(c, tolerance, e.tolerance, e.start, stop, e.stop).0 }
    });
    const ENTER_INITIALIZATION_MODE: WithExperiment<Self> =
        |f, c, _| unsafe { (f.fmi2EnterInitializationMode)(c).0 };
    const DO_STEP: DoStep<Self> =
        |f, c, t, h, no_prior, _| unsafe { (f.fmi2DoStep)(c, t, h, no_prior.into()).0 };
    fn time(fmu: &Fmu<Fmi2>, c: Instance, t: &mut f64) -> Status {
        let kind = fmi2StatusKind::fmi2LastSuccessfulTime;
        unsafe { (fmu.functions.fmi2GetRealStatus)(c, kind, t).0 }
    }
    /// The optional functions: derivatives and cancel step.
    fn optional_functions(s: &mut Session<Fmi2>, r: &mut Reader) {
        let which = r.byte() % 4;
        let vr = r.value_reference();
        let order: c_int = r.integer();
        let value = r.real();
        let mut out = 0.0;
        match which {
            0 => c2!(s, fmi2SetRealInputDerivatives, &vr, 1, &order, &value),
            1 => c2!(s, fmi2GetRealOutputDerivatives, &vr, 1, &order, &mut out),
            2 => {
                let (v, x) = (&vr, &value);
                c2!(s, fmi2GetDirectionalDerivative, v, 1, v, 1, x, &mut out)
            }
            _ => c2!(s, fmi2CancelStep),
        };
    }
    /// The status getters.
    fn extra(s: &mut Session<Fmi2>, r: &mut Reader) {
        let which = r.byte() % 5;
        let kind = fmi2StatusKind(r.integer() & 7);
        let mut status_out = fmi2Status(0);
        let mut int_out: c_int = 0;
        let mut real_out = 0.0;
        let mut string_out: *const c_char = ptr::null();
        match which {
            0 => c2!(s, fmi2GetStatus, kind, &mut status_out),
            1 => c2!(s, fmi2GetRealStatus, kind, &mut real_out),
            2 => c2!(s, fmi2GetIntegerStatus, kind, &mut int_out),
            3 => c2!(s, fmi2GetBooleanStatus, kind, &mut int_out),
            _ => c2!(s, fmi2GetStringStatus, kind, &mut string_out),
        };
    }
}

/// FMI 3.0.
pub struct Fmi3;

/// `fmi3Instantiate…` of interface `kind`: 1 Model Exchange, 2 Scheduled Execution, any other
/// Co-Simulation (eventModeUsed when 0, `required` the one required intermediate variable when
/// 3). `[visible, loggingOn, earlyReturnAllowed]` (the last for Co-Simulation only).
#[allow(clippy::too_many_arguments)]
fn instantiate3(
    f: &Fmi3Functions,
    kind: c_int,
    name: *const c_char,
    token: *const c_char,
    [visible, logging_on, early_return]: [bool; 3],
    required: [u32; 1],
    env: *mut c_void,
    logger: Option<fmi3LogMessageCallback>,
) -> Instance {
    // `$fp` with the arguments every interface begins with, then `$arg`s.
    macro_rules! instantiate {
        ($fp:expr $(, $arg:expr)*) => {
            unsafe { ($fp)(name, token, ptr::null(), visible, logging_on $(, $arg)*) }
        };
    }
    match kind {
        1 => instantiate!(f.fmi3InstantiateModelExchange, env, logger),
        // No clockUpdate, lockPreemption, unlockPreemption.
        2 => instantiate!(
            f.fmi3InstantiateScheduledExecution,
            env,
            logger,
            None,
            None,
            None
        ),
        _ => {
            let (required, n_required) = (required.as_ptr(), usize::from(kind == 3));
            let cs = [kind == 0, early_return];
            instantiate!(
                f.fmi3InstantiateCoSimulation,
                cs[0],
                cs[1],
                required,
                n_required,
                env,
                logger,
                None
            )
        }
    }
}

impl Fmi for Fmi3 {
    const NAME: &'static str = "FMI 3.0";
    const PREFIX: &'static str = "fmi3";
    const TOKEN_ATTRIBUTE: &'static str = "instantiationToken";
    const N_VALUES: bool = true;
    type Functions = Fmi3Functions;
    type CStatus = fmi_abi::fmi3::fmi3Status;

    const C_STATUS: fn(Status) -> Self::CStatus = fmi_abi::fmi3::fmi3Status;

    /// Own flags: 8 = read a kind from `r` (0: eventModeUsed, 1: Model Exchange, 2: Scheduled
    /// Execution, 3: a required intermediate variable), 16 = environment NULL (the logger then
    /// cannot record), 64 = visible, 128 = earlyReturnAllowed.
    const INSTANTIATE: Instantiate<Self> = |f, instantiation_token, log, flags, r| {
        let logger = (flags & flag::NO_LOGGER == 0).then_some(LogRecorder::FMI3_LOGGER);
        let env = out(log.environment(), flags & 16 != 0);
        let kind = if flags & 8 == 0 { -1 } else { r.integer() & 3 };
        let required = [if kind == 3 { r.value_reference() } else { 0 }];
        let (name, token) = name_and_token(flags, instantiation_token);
        let bools = [
            flags & 64 != 0,
            flags & flag::LOGGING_ON != 0,
            flags & 128 != 0,
        ];
        let c = instantiate3(f, kind, name, token, bools, required, env, logger);
        (c, flags & (flag::NO_LOGGER | 16) == 0)
    };
    same_shape! {
        free: fmi3FreeInstance,
        debug: fmi3SetDebugLogging,
        instance: [
            EXIT_INITIALIZATION_MODE: fmi3ExitInitializationMode,
            TERMINATE: fmi3Terminate,
            RESET: fmi3Reset
        ],
        states: [
            fmi3GetFMUState,
            fmi3SetFMUState,
            fmi3FreeFMUState,
            fmi3SerializedFMUStateSize,
            fmi3SerializeFMUState,
            fmi3DeserializeFMUState
        ]
    }
    values! { fmi3
        GET_REAL, SET_REAL: f64 = fmi3GetFloat64, fmi3SetFloat64;
        GET_INTEGER, SET_INTEGER: c_int = fmi3GetInt32, fmi3SetInt32;
        GET_STRING, SET_STRING: *const c_char = fmi3GetString, fmi3SetString;
    }
    const SETUP_EXPERIMENT: Option<WithExperiment<Self>> = None;
    const ENTER_INITIALIZATION_MODE: WithExperiment<Self> = |f, c, e| unsafe {
        (f.fmi3EnterInitializationMode)(
            c,
            e.tolerance_defined,
            e.tolerance,
            e.start,
            e.stop_defined,
            e.stop,
        )
        .0
    };
    const GET_BOOLEAN: Get<Self, c_int> = |f, c, vrs, v, n| {
        // Booleans as the bytes a C host may pass (any value, not only 0 and 1).
        let mut bytes = cast(v, |x| x as u8);
        let p = bytes.as_mut_ptr() as *mut bool;
        let status = unsafe { (f.fmi3GetBoolean)(c, vrs.as_ptr(), vrs.len(), p, n).0 };
        for (x, b) in v.iter_mut().zip(bytes) {
            *x = c_int::from(b);
        }
        status
    };
    const SET_BOOLEAN: Set<Self, c_int> = |f, c, vrs, v, n| {
        let bytes = cast(v, |x| x as u8);
        let p = bytes.as_ptr() as *const bool;
        unsafe { (f.fmi3SetBoolean)(c, vrs.as_ptr(), vrs.len(), p, n).0 }
    };
    const DO_STEP: DoStep<Self> = |f, c, t, h, no_prior, null| {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        unsafe {
            (f.fmi3DoStep)(
                c,
                t,
                h,
                no_prior,
                out(&mut event, null & 1 != 0),
                out(&mut terminate, null & 2 != 0),
                out(&mut early, null & 4 != 0),
                out(&mut last, null & 8 != 0),
            )
            .0
        }
    };
    fn time(fmu: &Fmu<Fmi3>, c: Instance, t: &mut f64) -> Status {
        match fmu.references(Kind::Real, "independent").first() {
            Some(vr) => (Self::GET_REAL)(&fmu.functions, c, &[*vr], std::slice::from_mut(t), 1),
            None => OK,
        }
    }
    fn optional_functions(s: &mut Session<Fmi3>, r: &mut Reader) {
        let which = r.byte() as usize % fmi3_other::COUNT;
        fmi3_other::call(s, which, r);
    }
    fn extra(s: &mut Session<Fmi3>, r: &mut Reader) {
        for which in 0..fmi3_other::COUNT {
            fmi3_other::call(s, which, r);
        }
    }
}
