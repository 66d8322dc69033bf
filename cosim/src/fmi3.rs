//! The FMI 3.0 importer: [`Fmi3`]'s side of the version trait [`FmiApi`] (types, function
//! types, names and the state table from `fmi_abi::fmi3`; the description read with
//! `model_description::fmi3`, and what its variables are to the master: Float64 is the
//! master's Real, Int32 its Integer; the other FMI 3.0 types are [`ValueKind::Other`], which
//! the master neither reads nor writes). `FmuSlave<Fmi3>` is the importer's one slave for this
//! version; the master steps it exactly like an FMI 2.0 component, and one system may mix both.
//!
//! What is FMI 3.0's own: the instance is created with `eventModeUsed = false` and
//! `earlyReturnAllowed = false`, i.e. the same fixed-step semantics as an FMI 2.0 component; the
//! logger is not variadic, so messages arrive as finished text; there is no
//! `fmi3SetupExperiment` (the start and stop time go to `fmi3EnterInitializationMode`); get and
//! set take the number of values too; booleans the FMU writes are read as bytes; `fmi3DoStep`
//! returns four values besides its status, of which eventHandlingNeeded and earlyReturn are
//! errors here and terminateSimulation ends the run.

use std::ffi::CStr;
use std::os::raw::{c_int, c_void};
use std::path::Path;

use fmi_abi::fmi3::state_machine::{Func, State};
pub use fmi_abi::fmi3::Fmi3;
use fmi_abi::fmi3::*;
use model_description::fmi3::{Initial, ModelDescription, Rule, ValueType, Variable};

use crate::importer::api::{functions, or_null, Call, FmiApi, Instance};
use crate::log::FmuLog;
use crate::model::{Causality, ValueKind, Variability};

functions!(Functions {
    get_version: fmi3GetVersionTYPE,
    set_debug_logging: fmi3SetDebugLoggingTYPE,
    instantiate_co_simulation: fmi3InstantiateCoSimulationTYPE,
    free_instance: fmi3FreeInstanceTYPE,
    enter_initialization_mode: fmi3EnterInitializationModeTYPE,
    exit_initialization_mode: fmi3ExitInitializationModeTYPE,
    terminate: fmi3TerminateTYPE,
    reset: fmi3ResetTYPE,
    get_float64: fmi3GetFloat64TYPE,
    get_int32: fmi3GetInt32TYPE,
    get_boolean: fmi3GetBooleanTYPE,
    set_float64: fmi3SetFloat64TYPE,
    set_int32: fmi3SetInt32TYPE,
    set_boolean: fmi3SetBooleanTYPE,
    do_step: fmi3DoStepTYPE,
});

/// The FMU's log callback; its `instanceEnvironment` is the instance's boxed [`FmuLog`], alive
/// as long as the instance.
unsafe extern "C" fn receive_log(
    env: *mut c_void,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    FmuLog::record_c(env as *const FmuLog, status.0, category, message);
}

impl FmiApi for Fmi3 {
    /// The FMI 3.0 platform tuple of this build (`<arch>-<os>`, section 2.5.1.4 of the standard).
    const PLATFORM: &'static str = if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        "x86_64-linux"
    } else if cfg!(all(target_arch = "aarch64", target_os = "linux")) {
        "aarch64-linux"
    } else if cfg!(all(target_arch = "x86_64", target_os = "macos")) {
        "x86_64-darwin"
    } else if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
        "aarch64-darwin"
    } else {
        "x86_64-windows"
    };
    const ALL_FUNCTIONS: &'static [&'static [&'static str]] = &[&ALL_FUNCTIONS];
    type Functions = Functions;

    type Description = ModelDescription;
    const FMI_VERSIONS: &'static str = "3.x";
    fn reads(fmi_version: &str) -> bool {
        fmi_version.starts_with("3.")
    }
    /// A required attribute must not be empty (the modelIdentifier, the token, the names).
    const LOAD_RULES: &'static [Rule] = &[Rule::EmptyRequiredAttribute];
    fn variability(v: &Variable) -> Variability {
        v.effective_variability()
    }
    fn kind(v: &Variable) -> ValueKind {
        match v.value_type() {
            ValueType::Float64 => ValueKind::Real,
            ValueType::Int32 => ValueKind::Integer,
            ValueType::Boolean => ValueKind::Boolean,
            ValueType::String => ValueKind::String,
            _ => ValueKind::Other,
        }
    }
    /// FMI 3.0, state Instantiated: variables with initial exact or approx that are not
    /// constants (inputs have initial exact in 3.0). Structural parameters need Configuration
    /// Mode, which the master does not use.
    fn settable_at_start(c: Causality, v: Variability, initial: Option<Initial>) -> bool {
        v != Variability::Constant
            && c != Causality::StructuralParameter
            && c != Causality::Independent
            && matches!(initial, Some(Initial::Exact | Initial::Approx))
    }
    /// The reader skips TypeDefinitions: a Float64 declares its unit itself or not at all.
    fn unit(_: &ModelDescription, v: &Variable) -> (Option<String>, bool) {
        match &v.value {
            model_description::fmi3::VariableValue::Float(f) if !f.single => {
                (f.unit.clone(), f.relative_quantity.unwrap_or(false))
            }
            _ => (None, false),
        }
    }

    /// C `bool`, read as a byte.
    type Boolean = u8;
    type Environment = FmuLog;
    fn resource_location(resources: &Path) -> String {
        let mut path = resources.to_string_lossy().into_owned();
        path.push(std::path::MAIN_SEPARATOR);
        path
    }

    fn environment(log: FmuLog) -> Box<FmuLog> {
        Box::new(log)
    }

    fn log(environment: &FmuLog) -> &FmuLog {
        environment
    }

    unsafe fn instantiate(
        functions: &Functions,
        name: &CStr,
        token: &CStr,
        resources: &CStr,
        environment: &mut FmuLog,
        logging_on: bool,
    ) -> Instance {
        (functions.instantiate_co_simulation)(
            name.as_ptr(),
            token.as_ptr(),
            resources.as_ptr(),
            false,
            logging_on,
            false,
            false,
            std::ptr::null(),
            0,
            environment as *mut FmuLog as *mut c_void,
            Some(receive_log),
            None,
        )
    }

    fn after(func: Func, state: State, status: KnownStatus) -> Option<State> {
        match status {
            // eventModeUsed = false.
            KnownStatus::OK | KnownStatus::Warning => func.after_success(state, false),
            // "The FMU is in the same state as before the call."
            KnownStatus::Discard => Some(state),
            KnownStatus::Fatal => None,
            KnownStatus::Error | KnownStatus::Pending => Some(state.after_error()),
        }
    }

    #[inline(always)]
    unsafe fn invoke(f: &Functions, i: Instance, call: Call<'_, u8>) -> c_int {
        // Booleans cross as bytes: 0 and 1 from `to_c` are valid C bools, and what the FMU
        // writes is read as an integer, so a value other than 0/1 is no undefined behaviour.
        // A get or set passes the number of values too: the buffer's own length, so the FMU
        // never reaches past it whatever the caller checked.
        macro_rules! values {
            ($f:ident, $vrs:expr, $v:expr, $ptr:expr) => {
                (f.$f)(i, $vrs.as_ptr(), $vrs.len(), $ptr, $v.len())
            };
        }
        let status = match call {
            Call::SetDebugLogging(on, categories) => {
                (f.set_debug_logging)(i, on, categories.len(), or_null(categories))
            }
            Call::EnterInitializationMode(start, stop) => {
                let (stop_defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
                (f.enter_initialization_mode)(i, false, 0.0, start, stop_defined, stop)
            }
            Call::ExitInitializationMode => (f.exit_initialization_mode)(i),
            Call::GetReal(vrs, v) => values!(get_float64, vrs, v, v.as_mut_ptr()),
            Call::SetReal(vrs, v) => values!(set_float64, vrs, v, v.as_ptr()),
            Call::GetInteger(vrs, v) => values!(get_int32, vrs, v, v.as_mut_ptr()),
            Call::SetInteger(vrs, v) => values!(set_int32, vrs, v, v.as_ptr()),
            Call::GetBoolean(vrs, v) => values!(get_boolean, vrs, v, v.as_mut_ptr() as *mut bool),
            Call::SetBoolean(vrs, v) => values!(set_boolean, vrs, v, v.as_ptr() as *const bool),
            Call::DoStep(t, h, out) => {
                let byte = |b: &mut u8| b as *mut u8 as *mut bool;
                let event = byte(&mut out.event_handling_needed);
                let terminate = byte(&mut out.terminate_simulation);
                let early = byte(&mut out.early_return);
                let last = &mut out.last_successful_time;
                (f.do_step)(i, t, h, true, event, terminate, early, last)
            }
            Call::Terminate => (f.terminate)(i),
            Call::Reset => (f.reset)(i),
            Call::FreeInstance => {
                (f.free_instance)(i);
                fmi3Status::fmi3OK
            }
            // No FMI 3.0 function (see `OpFunc::func`), or instantiated by `instantiate`: never invoked.
            Call::SetupExperiment(..) | Call::CancelStep | Call::Instantiate => fmi3Status::fmi3OK,
        };
        status.0
    }
}

#[cfg(test)]
mod tests {
    use super::{Fmi3, FmiApi};

    #[test]
    fn the_platform_tuple_of_this_build() {
        if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
            assert_eq!(Fmi3::PLATFORM, "x86_64-linux");
        }
        if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
            assert_eq!(Fmi3::PLATFORM, "aarch64-darwin");
        }
    }
}
