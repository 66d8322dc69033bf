//! `fmi2-export`: the one FMI 2.0 co-simulation export layer shared by the workspace's FMUs.
//!
//! A model implements [`CoSimModel`]: a variable table ([`Variable`], the single source of
//! truth), typed getters and setters by value reference, `exit_initialization` and `do_step`.
//! It never sees a C pointer. [`export_fmi2!`] then emits, in the model's `cdylib`, the 34
//! `fmi2…` functions of the standard, which forward to the generic implementations in
//! [`entry`], plus three non-FMI symbols (`fopid_fmu_model_identifier`,
//! `fopid_fmu_model_description`, `fopid_fmu_documentation`) from which [`package`] builds the
//! `.fmu` archive, so that the archived XML is exactly the one compiled into the binary.
//!
//! What the layer guarantees (details in [`entry`] and [`instance`]):
//! * the state machine of FMI 2.0.4 section 4.2.4 as a table ([`state_machine`]); every
//!   fmi2Error is logged (category `logStatusError`, always on) and enters the error state;
//! * no panic crosses the C boundary; NULL pointers, unknown value references, wrong types,
//!   non-finite Reals (fmi2Error: a NaN input is a host error, not a step to retry), h ≤ 0 and
//!   a `currentCommunicationPoint` that does not continue the previous step are rejected;
//! * per-instance state only; FMU states are clones of model + layer state and serialize to a
//!   versioned, checksummed byte format ([`fmu_state`]);
//! * the GUID is a hash of the generated modelDescription ([`xml::guid`]).

pub mod docs;
pub mod entry;
pub mod fmu_state;
pub mod instance;
pub mod package;
pub mod state_machine;
pub mod test_host;
pub mod units;
pub mod variable;
pub mod xml;

pub use fmi2_abi as abi;
pub use variable::{
    validate_table, Causality, Dependencies, Initial, Start, VarType, Variability, Variable,
};

use serde::de::DeserializeOwned;
use serde::Serialize;

/// `<DefaultExperiment>` of the modelDescription.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Text about the model for the modelDescription and the documentation page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// One sentence, the modelDescription's `description`.
    pub description: &'static str,
    /// HTML fragment explaining the doStep semantics (goes into documentation/index.html).
    pub semantics_html: &'static str,
    pub default_experiment: DefaultExperiment,
}

/// A co-simulation model. The layer has already checked, before calling a setter, that the
/// value reference exists with this type, that the variable may be set in the current state,
/// and that a Real is finite; the model checks what only it knows (ranges), at the latest in
/// `exit_initialization`. Errors are messages naming the offending variable.
pub trait CoSimModel: Clone + Serialize + DeserializeOwned + Send + 'static {
    /// `modelIdentifier` and `modelName`; the binary is `<MODEL_IDENTIFIER>.so`.
    const MODEL_IDENTIFIER: &'static str;

    fn info() -> ModelInfo;

    /// The variable table (immutable, one per model).
    fn variables() -> &'static [Variable];

    /// A model with arbitrary values; the layer then applies every start value of the table
    /// through the setters, so start values live only in the table.
    fn new() -> Self;

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    fn get_real(&self, vr: u32) -> Result<f64, String>;

    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), String> {
        Err(format!("no Integer variable with value reference {vr}"))
    }
    fn get_integer(&self, vr: u32) -> Result<i32, String> {
        Err(format!("no Integer variable with value reference {vr}"))
    }
    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), String> {
        Err(format!("no Boolean variable with value reference {vr}"))
    }
    fn get_boolean(&self, vr: u32) -> Result<bool, String> {
        Err(format!("no Boolean variable with value reference {vr}"))
    }

    /// Leaves initialization mode at `start_time`: validate parameters, compute calculated
    /// values and outputs. Also run on a clone to answer fmi2Get* in initialization mode.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String>;

    /// Advances from `t` to `t + h` (h > 0 and t continuing the last step are checked).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
}

/// Emits the 34 FMI 2.0 co-simulation functions for a model type, and the three non-FMI
/// symbols `fopid_fmu_model_identifier`, `fopid_fmu_model_description` and
/// `fopid_fmu_documentation` (NUL-terminated UTF-8, valid for the life of the library).
/// Use once per cdylib, at the crate root: `fmi2_export::export_fmi2!(MyModel);`
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        mod __fmi2_exports {
            #![allow(
                non_snake_case,
                clippy::not_unsafe_ptr_arg_deref,
                clippy::missing_safety_doc
            )]
            use super::*;
            use std::ffi::{c_char, c_int, CString};
            use std::sync::OnceLock;
            use $crate::abi::*;
            use $crate::entry as e;
            type M = $model;

            // The signatures must be those of fmi2FunctionTypes.h; these coercions check it
            // (enum arguments are c_int on purpose, see `entry`).
            const _: fmi2DoStepTYPE = fmi2DoStep;
            const _: fmi2GetRealTYPE = fmi2GetReal;
            const _: fmi2SetRealTYPE = fmi2SetReal;
            const _: fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging;
            const _: fmi2GetFMUstateTYPE = fmi2GetFMUstate;
            const _: fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate;
            const _: fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative;
            const _: fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives;
            const _: fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives;
            const _: fmi2FreeInstanceTYPE = fmi2FreeInstance;

            fn leak_text(cell: &'static OnceLock<CString>, make: fn() -> String) -> *const c_char {
                cell.get_or_init(|| CString::new(make().replace('\0', "?")).unwrap_or_default())
                    .as_ptr()
            }

            #[no_mangle]
            pub extern "C" fn fopid_fmu_model_identifier() -> *const c_char {
                static CELL: OnceLock<CString> = OnceLock::new();
                leak_text(&CELL, || {
                    <M as $crate::CoSimModel>::MODEL_IDENTIFIER.to_string()
                })
            }
            #[no_mangle]
            pub extern "C" fn fopid_fmu_model_description() -> *const c_char {
                static CELL: OnceLock<CString> = OnceLock::new();
                leak_text(&CELL, $crate::xml::model_description::<M>)
            }
            #[no_mangle]
            pub extern "C" fn fopid_fmu_documentation() -> *const c_char {
                static CELL: OnceLock<CString> = OnceLock::new();
                leak_text(&CELL, $crate::docs::documentation_html::<M>)
            }

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                e::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                e::get_version()
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { e::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Instantiate(
                name: fmi2String,
                fmu_type: c_int,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    e::instantiate::<M>(
                        name, fmu_type, guid, resources, functions, visible, logging_on,
                    )
                }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { e::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_defined: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { e::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { e::enter_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { e::exit_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { e::terminate::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { e::reset::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { e::get_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { e::get_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { e::get_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { e::get_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { e::set_real::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { e::set_integer::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { e::set_boolean::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { e::set_string::<M>(c, vr, n, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { e::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { e::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { e::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { e::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { e::serialize_fmu_state::<M>(c, s, bytes, size) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { e::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _u: *const fmi2ValueReference,
                _nu: usize,
                _k: *const fmi2ValueReference,
                _nk: usize,
                _dk: *const fmi2Real,
                _du: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { e::get_directional_derivative::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { e::set_real_input_derivatives::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { e::get_real_output_derivatives::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { e::do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { e::cancel_step::<M>(c) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { e::get_status::<M>(c, kind, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { e::get_real_status::<M>(c, kind, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { e::get_integer_status::<M>(c, kind, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { e::get_boolean_status::<M>(c, kind, v) }
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: c_int,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { e::get_string_status::<M>(c, kind, v) }
            }
        }
        pub use __fmi2_exports::*;
    };
}
