//! The FMI 2.0 importer: [`Fmi2`]'s side of the version trait [`FmiApi`] (types, function
//! types, names and the state table from `fmi_abi::fmi2`; the description read with
//! `model-description`, and what its variables are to the master). `FmuSlave<Fmi2>` is the
//! importer's one slave for this version ([`crate::importer::FmuSlave`]).
//!
//! What is FMI 2.0's own: `fmi2GetTypesPlatform` is checked too; the logger is C-variadic, so
//! it is `fmi_abi`'s trampoline, which hands the formatted text to `receive_log`; the GUID and
//! a `file://` resource URI go to `fmi2Instantiate`, the start and stop time to
//! `fmi2SetupExperiment`; booleans are `int`s; a pending step is canceled before the instance
//! is freed. The state table has no transitions, so [`Fmi2::after`] states them (FMI 2.0.4
//! section 4.2.4): Discard from `fmi2DoStep` is StepFailed, Pending StepInProgress, Error the
//! Error state.

use std::ffi::CStr;
use std::os::raw::{c_char, c_int, c_void};
use std::path::Path;

use fmi_abi::fmi2::host::{host_logger, lossy_string, LogSink};
use fmi_abi::fmi2::state_machine::{Func, Mode};
pub use fmi_abi::fmi2::Fmi2;
use fmi_abi::fmi2::*;
use fmi_abi::KnownStatus;
use model_description::{BaseType, Initial, ModelDescription, Rule, ScalarVariable};

use crate::importer::api::{functions, or_null, Call, FmiApi, Instance};
use crate::log::FmuLog;
use crate::model::{Causality, ValueKind, Variability};

functions!(Functions {
    get_types_platform: fmi2GetTypesPlatformTYPE,
    get_version: fmi2GetVersionTYPE,
    set_debug_logging: fmi2SetDebugLoggingTYPE,
    instantiate: fmi2InstantiateTYPE,
    free_instance: fmi2FreeInstanceTYPE,
    setup_experiment: fmi2SetupExperimentTYPE,
    enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    terminate: fmi2TerminateTYPE,
    reset: fmi2ResetTYPE,
    get_real: fmi2GetRealTYPE,
    get_integer: fmi2GetIntegerTYPE,
    get_boolean: fmi2GetBooleanTYPE,
    set_real: fmi2SetRealTYPE,
    set_integer: fmi2SetIntegerTYPE,
    set_boolean: fmi2SetBooleanTYPE,
    do_step: fmi2DoStepTYPE,
    cancel_step: fmi2CancelStepTYPE,
});

/// The environment handed to the FMU as `componentEnvironment`: the [`LogSink`] must come
/// first; the callback table lives here too, as long as the instance (an FMU may keep the
/// pointer to it).
#[repr(C)]
pub struct Environment {
    sink: LogSink,
    log: FmuLog,
    callbacks: fmi2CallbackFunctions,
}

/// The trampoline's receiver of the FMU's formatted messages.
unsafe extern "C" fn receive_log(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `env` is NULL or the boxed Environment handed over at instantiation, alive as
    // long as the instance.
    let env = unsafe { (env as *const Environment).as_ref() };
    let log = env.map_or(std::ptr::null(), |env| &env.log as *const FmuLog);
    FmuLog::record_c(log, status, category, message);
}

// The C library's allocator, handed to the FMU as its memory callbacks.
extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(obj: *mut c_void);
}

impl FmiApi for Fmi2 {
    /// The FMI 2.0 platform folder of this build.
    const PLATFORM: &'static str = if cfg!(target_os = "linux") {
        "linux64"
    } else if cfg!(target_os = "macos") {
        "darwin64"
    } else {
        "win64"
    };
    const ALL_FUNCTIONS: &'static [&'static [&'static str]] =
        &[&COMMON_FUNCTIONS, &COSIMULATION_FUNCTIONS];
    type Functions = Functions;
    unsafe fn check_binary(functions: &Functions) -> Result<(), String> {
        // A static string per the standard; NULL is handled.
        let platform = lossy_string((functions.get_types_platform)());
        if platform != FMI2_TYPES_PLATFORM {
            return Err(format!(
                "fmi2GetTypesPlatform is \"{platform}\", expected \"{FMI2_TYPES_PLATFORM}\""
            ));
        }
        Ok(())
    }

    type Description = ModelDescription;
    const FMI_VERSIONS: &'static str = FMI2_VERSION;
    fn reads(fmi_version: &str) -> bool {
        fmi_version == FMI2_VERSION
    }
    /// A modelIdentifier must be a C identifier: it names the binary.
    const LOAD_RULES: &'static [Rule] = &[Rule::ModelIdentifier];
    fn variability(v: &ScalarVariable) -> Variability {
        v.variability
    }
    fn kind(v: &ScalarVariable) -> ValueKind {
        match v.base_type() {
            BaseType::Real => ValueKind::Real,
            BaseType::Integer => ValueKind::Integer,
            BaseType::Boolean => ValueKind::Boolean,
            BaseType::String => ValueKind::String,
            BaseType::Enumeration => ValueKind::Enumeration,
        }
    }
    /// FMI 2.0 section 4.2.4: inputs and variables with initial exact or approx, not
    /// constants.
    fn settable_at_start(c: Causality, v: Variability, initial: Option<Initial>) -> bool {
        v != Variability::Constant
            && (c == Causality::Input || matches!(initial, Some(Initial::Exact | Initial::Approx)))
    }
    /// Its own attributes, else its declared type's.
    fn unit(description: &ModelDescription, v: &ScalarVariable) -> (Option<String>, bool) {
        let model_description::VariableValue::Real(real) = &v.value else {
            return (None, false);
        };
        let declared = (real.declared_type.as_deref())
            .and_then(|t| description.simple_type(t))
            .and_then(|t| match &t.kind {
                model_description::SimpleTypeKind::Real(r) => Some(r),
                _ => None,
            });
        (
            (real.unit.clone()).or_else(|| declared.and_then(|d| d.unit.clone())),
            (real.relative_quantity)
                .or_else(|| declared.and_then(|d| d.relative_quantity))
                .unwrap_or(false),
        )
    }

    type Boolean = fmi2Boolean;
    type Environment = Environment;
    /// A `file://` URI, percent-encoded (RFC 3986 unreserved characters and `/` kept).
    fn resource_location(resources: &Path) -> String {
        let mut uri = String::from("file://");
        for byte in resources.to_string_lossy().bytes() {
            if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
                uri.push(byte as char);
            } else {
                uri.push_str(&format!("%{byte:02X}"));
            }
        }
        uri
    }

    fn environment(log: FmuLog) -> Box<Environment> {
        Box::new(Environment {
            sink: LogSink {
                sink: Some(receive_log),
            },
            log,
            callbacks: fmi2CallbackFunctions {
                logger: Some(host_logger()),
                allocateMemory: Some(calloc),
                freeMemory: Some(free),
                stepFinished: None,
                // Set by `instantiate`, from the environment's final address.
                componentEnvironment: std::ptr::null_mut(),
            },
        })
    }

    fn log(environment: &Environment) -> &FmuLog {
        &environment.log
    }

    unsafe fn instantiate(
        functions: &Functions,
        name: &CStr,
        token: &CStr,
        resources: &CStr,
        environment: &mut Environment,
        logging_on: bool,
    ) -> Instance {
        environment.callbacks.componentEnvironment = environment as *mut Environment as *mut c_void;
        (functions.instantiate)(
            name.as_ptr(),
            fmi2Type::fmi2CoSimulation,
            token.as_ptr(),
            resources.as_ptr(),
            &environment.callbacks,
            fmi2False,
            logging_on.into(),
        )
    }

    fn after(func: Func, mode: Mode, status: KnownStatus) -> Option<Mode> {
        use KnownStatus as S;
        Some(match (status, func) {
            (S::OK | S::Warning, Func::Instantiate | Func::Reset) => Mode::Instantiated,
            (S::OK | S::Warning, Func::EnterInitializationMode) => Mode::InitializationMode,
            (S::OK | S::Warning, Func::ExitInitializationMode) => Mode::StepComplete,
            (S::OK | S::Warning, Func::Terminate) => Mode::Terminated,
            (S::OK | S::Warning, Func::CancelStep) => Mode::StepCanceled,
            (S::OK | S::Warning, Func::FreeInstance) => Mode::StartAndEnd,
            (S::Discard, Func::DoStep) => Mode::StepFailed,
            (S::Pending, Func::DoStep) => Mode::StepInProgress,
            // Any other success, and Discard elsewhere (the call was not done), keep the mode.
            (S::OK | S::Warning | S::Discard, _) => mode,
            (S::Fatal, _) => return None,
            (S::Error | S::Pending, _) => Mode::Error,
        })
    }

    #[inline(always)]
    unsafe fn invoke(f: &Functions, i: Instance, call: Call<'_, fmi2Boolean>) -> c_int {
        let status = match call {
            Call::SetDebugLogging(on, categories) => {
                (f.set_debug_logging)(i, on.into(), categories.len(), or_null(categories))
            }
            Call::SetupExperiment(start, stop) => {
                let stop_defined = stop.is_some().into();
                (f.setup_experiment)(i, fmi2False, 0.0, start, stop_defined, stop.unwrap_or(0.0))
            }
            Call::EnterInitializationMode(..) => (f.enter_initialization_mode)(i),
            Call::ExitInitializationMode => (f.exit_initialization_mode)(i),
            Call::GetReal(vrs, v) => (f.get_real)(i, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
            Call::SetReal(vrs, v) => (f.set_real)(i, vrs.as_ptr(), vrs.len(), v.as_ptr()),
            Call::GetInteger(vrs, v) => (f.get_integer)(i, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
            Call::SetInteger(vrs, v) => (f.set_integer)(i, vrs.as_ptr(), vrs.len(), v.as_ptr()),
            Call::GetBoolean(vrs, v) => (f.get_boolean)(i, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
            Call::SetBoolean(vrs, v) => (f.set_boolean)(i, vrs.as_ptr(), vrs.len(), v.as_ptr()),
            Call::DoStep(t, h, _) => (f.do_step)(i, t, h, fmi2True),
            Call::CancelStep => (f.cancel_step)(i),
            Call::Terminate => (f.terminate)(i),
            Call::Reset => (f.reset)(i),
            Call::FreeInstance => {
                (f.free_instance)(i);
                fmi2Status::fmi2OK
            }
            Call::Instantiate => unreachable!("instantiated by FmiApi::instantiate"),
        };
        status.0
    }
}
