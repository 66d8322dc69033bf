//! The C functions whose arguments mean the same in both versions, once, generic over the
//! model and the version: logging, leaving initialization, terminate, reset, free, typed
//! get/set, the experiment's times and the FMU-state functions. The version modules add only
//! what differs (instantiation, doStep's outputs, FMI 2.0's status getters).
//! Each takes the version's function it stands for (`func`, from the export macros) for the
//! state table and the log.
//!
//! # Safety (all functions)
//! The caller keeps the standard's calling contract for pointer arguments: an array argument
//! with length `n` is NULL or points to `n` valid elements, a string is NULL or
//! NUL-terminated, output pointers are NULL or writable. Instances and FMU states need no
//! trust: they are looked up in the layer's registries before use.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{c_char, c_void};

use fmi_abi::KnownStatus;

use crate::barrier::{self, run};
use crate::ffi::{slice, slice_mut, texts};
use crate::instance::Instance;
use crate::version::FmiVersion;
use crate::{Model, ModelError, Value, VarType};

pub unsafe fn set_debug_logging<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    logging_on: bool,
    n_categories: usize,
    categories: *const *const c_char,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        // SAFETY: an array of strings (calling contract).
        let names = unsafe { texts(categories, n_categories) }?;
        // Logged under the new switches: switching logCalls off logs nothing.
        inst.set_debug_logging(logging_on, &names)?;
        inst.log_call(|| {
            format!(
                "{}(loggingOn={logging_on}, categories={names:?})",
                V::c_name(func)
            )
        });
        Ok(KnownStatus::OK)
    })
}

pub unsafe fn free_instance<M: Model, V: FmiVersion>(c: *mut c_void) {
    barrier::free_instance::<M, V>(c)
}

/// A call logged by its name alone that returns OK when `body` succeeds.
fn named<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    body: impl FnOnce(&mut Instance<M, V>) -> Result<(), ModelError>,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        inst.log_call(|| V::c_name(func).to_string());
        body(inst)?;
        Ok(KnownStatus::OK)
    })
}

/// The calls logged by their name alone that return OK when their body succeeds ([`named`]):
/// `name(instance, arguments) => body;`, each taking the instance and the function it stands
/// for first.
macro_rules! named_calls {
    ($($(#[$doc:meta])* $name:ident($inst:ident $(, $arg:ident: $ty:ty)*) => $body:expr;)*) => {$(
        $(#[$doc])*
        pub unsafe fn $name<M: Model, V: FmiVersion>(
            c: *mut c_void,
            func: V::Func,
            $($arg: $ty),*
        ) -> V::Status {
            named::<M, V>(c, func, |$inst| $body)
        }
    )*};
}

named_calls! {
    enter_initialization_mode(inst) => {
        inst.enter_initialization();
        Ok(())
    };
    exit_initialization_mode(inst) => inst.exit_initialization();
    terminate(inst) => {
        inst.terminate();
        Ok(())
    };
    reset(inst) => inst.reset();
    get_fmu_state(inst, state: *mut *mut c_void) => {
        // SAFETY: the output pointer of the calling contract.
        unsafe { inst.get_state(state) }
    };
    set_fmu_state(inst, state: *mut c_void) => inst.set_state(state);
    free_fmu_state(inst, state: *mut *mut c_void) => {
        // SAFETY: the in/out pointer of the calling contract.
        unsafe { inst.free_state(state) }
    };
    serialized_fmu_state_size(inst, state: *mut c_void, size: *mut usize) => {
        if size.is_null() {
            return Err(ModelError::error("argument `size` is NULL"));
        }
        let bytes = inst.serialized(state)?;
        // SAFETY: non-NULL output pointer (calling contract).
        unsafe { *size = bytes.len() };
        Ok(())
    };
}

/// FMI 2.0's SetupExperiment, or FMI 3.0's EnterInitializationMode (`enter`), which takes the
/// same arguments and then enters initialization; `defined` reads the version's Boolean.
pub unsafe fn experiment<M: Model, V: FmiVersion, B: Copy + std::fmt::Display>(
    c: *mut c_void,
    func: V::Func,
    tolerance_defined: B,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: B,
    stop_time: f64,
    defined: fn(B) -> bool,
    enter: bool,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        inst.log_call(|| {
            format!("{}(toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, stopTimeDefined={stop_time_defined}, stopTime={stop_time})", V::c_name(func))
        });
        let stop = defined(stop_time_defined).then_some(stop_time);
        inst.set_experiment(
            start_time,
            stop,
            defined(tolerance_defined).then_some(tolerance),
        )?;
        if enter {
            inst.enter_initialization();
        }
        Ok(KnownStatus::OK)
    })
}

/// A function of a capability this FMU does not have, with the reason from
/// [`FmiVersion::not_provided`] (see `barrier::decline`).
pub unsafe fn decline<M: Model, V: FmiVersion>(c: *mut c_void, func: V::Func) -> V::Status {
    barrier::decline::<M, V>(c, func, V::not_provided(func).unwrap_or("not provided"))
}

/// Every variable is a scalar: one value per value reference (FMI 3.0 passes both counts).
#[inline(always)]
fn check_counts(n_refs: usize, n_values: usize) -> Result<(), ModelError> {
    if n_refs == n_values {
        Ok(())
    } else {
        Err(ModelError::error(format!(
            "nValues = {n_values} but the {n_refs} value references are scalars, so {n_refs} values are expected"
        )))
    }
}

/// Get{T}: reads `n_values` values of type `wanted` into the host's array; the usual call
/// through the barrier's `fast` path, anything else (and what it declines) through every check,
/// logging and failures.
#[inline(always)]
pub unsafe fn get<M: Model, V: FmiVersion, T: Copy + Default>(
    c: *mut c_void,
    func: V::Func,
    wanted: VarType,
    vr: *const u32,
    n_vr: usize,
    values: *mut T,
    n_values: usize,
    convert: impl Fn(Value) -> T,
) -> V::Status {
    if n_vr == n_values && !vr.is_null() && !values.is_null() {
        if let Some(mut call) = barrier::fast::<M, V>(c, func) {
            // SAFETY: non-NULL arrays of the announced lengths (calling contract).
            let (vrs, out) = unsafe {
                (
                    std::slice::from_raw_parts(vr, n_vr),
                    std::slice::from_raw_parts_mut(values, n_values),
                )
            };
            let done = call.instance().get_fast(vrs, out, wanted, &convert);
            if let Some(status) = call.finish(done.is_some()) {
                return status;
            }
        }
    }
    // The arguments moved into the closure: by reference they cost the fast path registers.
    barrier::run_checked::<M, V>(c, func, &mut move |inst| {
        // SAFETY: arrays of the announced lengths or NULL (calling contract).
        let vrs = unsafe { slice(vr, n_vr, V::ARRAY_NAMES.0) }?;
        check_counts(n_vr, n_values)?;
        // SAFETY: as above, writable.
        let out = unsafe { slice_mut(values, n_values, V::ARRAY_NAMES.1) }?;
        inst.log_call(|| format!("{}({}={vrs:?})", V::c_name(func), V::ARRAY_NAMES.0));
        inst.get(vrs, out, wanted, &convert)?;
        Ok(KnownStatus::OK)
    })
}

/// Set{T}: checks every value, then stores them all (or none); the usual call through
/// the barrier's `fast` path, as [`get`].
#[inline(always)]
pub unsafe fn set<M: Model, V: FmiVersion, T: Copy + std::fmt::Debug>(
    c: *mut c_void,
    func: V::Func,
    wanted: VarType,
    vr: *const u32,
    n_vr: usize,
    values: *const T,
    n_values: usize,
    convert: impl Fn(T) -> Value,
) -> V::Status {
    if n_vr == 1 && n_values == 1 && !vr.is_null() && !values.is_null() {
        if let Some(mut call) = barrier::fast::<M, V>(c, func) {
            // SAFETY: non-NULL arrays of one element (calling contract).
            let (vr, raw) = unsafe { (*vr, *values) };
            let done = call.instance().set_fast(vr, convert(raw), wanted);
            if let Some(status) = call.finish(done.is_some()) {
                return status;
            }
        }
    }
    barrier::run_checked::<M, V>(c, func, &mut |inst| {
        // SAFETY: arrays of the announced lengths or NULL (calling contract).
        let vrs = unsafe { slice(vr, n_vr, V::ARRAY_NAMES.0) }?;
        check_counts(n_vr, n_values)?;
        // SAFETY: as above.
        let given = unsafe { slice(values, n_values, V::ARRAY_NAMES.1) }?;
        inst.log_call(|| {
            format!(
                "{}({}={vrs:?}, {}={given:?})",
                V::c_name(func),
                V::ARRAY_NAMES.0,
                V::ARRAY_NAMES.1
            )
        });
        inst.set(vrs, given, wanted, &convert)?;
        Ok(KnownStatus::OK)
    })
}

/// Get/Set of a type no variable of the model has (FMI 2.0's String; FMI 3.0's Float32, ...,
/// Binary, Clock): nothing to do for zero value references, else an error naming what the
/// first value reference really is.
pub unsafe fn absent_type<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    type_label: &'static str,
    vr: *const u32,
    n_vr: usize,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        // SAFETY: an array of the announced length or NULL (contract).
        let vrs = unsafe { slice(vr, n_vr, V::ARRAY_NAMES.0) }?;
        inst.log_call(|| format!("{}({}={vrs:?})", V::c_name(func), V::ARRAY_NAMES.0));
        let Some(&vr) = vrs.first() else {
            return Ok(KnownStatus::OK);
        };
        let what = Instance::<M, V>::what_is(vr).unwrap_or_else(|| "unknown".into());
        Err(ModelError::error(format!(
            "value reference {vr} is {what}; this model has no {type_label} variables"
        )))
    })
}

/// SerializeFMUstate: the bytes into the host's buffer of `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        inst.log_call(|| format!("{}(size={size})", V::c_name(func)));
        let bytes = inst.serialized(state)?;
        if size < bytes.len() {
            return Err(ModelError::error(format!(
                "the buffer of {size} bytes is too small: the state needs {} (the size {} reports)",
                bytes.len(),
                V::c_name(V::STATE_SIZE)
            )));
        }
        // SAFETY: the host's buffer of `size` >= bytes.len() writable bytes (contract).
        let out = unsafe { slice_mut(buffer, bytes.len(), "serializedState") }?;
        out.copy_from_slice(&bytes);
        Ok(KnownStatus::OK)
    })
}

pub unsafe fn deserialize_fmu_state<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    serialized: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> V::Status {
    run::<M, V>(c, func, |inst| {
        inst.log_call(|| format!("{}(size={size})", V::c_name(func)));
        // SAFETY: the host's buffer of `size` bytes (calling contract).
        let bytes = unsafe { slice(serialized, size, "serializedState") }?;
        // SAFETY: the output pointer of the calling contract.
        unsafe { inst.deserialize_state(bytes, state) }?;
        Ok(KnownStatus::OK)
    })
}

/// The conversions between C values and [`Value`] of both versions.
pub mod convert {
    use crate::Value;

    pub fn to_real(v: Value) -> f64 {
        match v {
            Value::Real(x) => x,
            _ => f64::NAN,
        }
    }
    pub fn to_integer(v: Value) -> i32 {
        match v {
            Value::Integer(x) => x,
            _ => 0,
        }
    }
    /// FMI 2.0's `fmi2Boolean` (an `int`) and FMI 3.0's `bool` read as a byte hold 0 or 1.
    pub fn to_boolean<B: From<bool>>(v: Value) -> B {
        B::from(v == Value::Boolean(true))
    }
    /// Any non-zero value is true (C convention; for FMI 3.0 a host byte other than 0 or 1
    /// is then no undefined behaviour).
    pub fn from_boolean<B: Default + PartialEq>(b: B) -> Value {
        Value::Boolean(b != B::default())
    }
}
