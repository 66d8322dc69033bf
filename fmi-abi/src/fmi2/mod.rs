//! The FMI 2.0 C ABI as Rust types: the platform types of `fmi2TypesPlatform.h`, the callback
//! structure and the function-pointer types of `fmi2FunctionTypes.h`, the names of the 34
//! common and co-simulation functions, and the co-simulation state machine ([`state_machine`]).
//! The layout follows the FMI 2.0.4 standard headers (default platform "default").
//!
//! [`host`] adds the one piece a Rust *host* cannot write in stable Rust: a C-variadic logger
//! callback (a few lines of C, built by `build.rs`) that formats the FMU's message and passes the
//! text to a plain Rust function.

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// `fmi2TypesPlatform` of the standard headers.
pub const FMI2_TYPES_PLATFORM: &str = "default";
/// `fmi2Version` of the standard headers.
pub const FMI2_VERSION: &str = "2.0";

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

crate::status_type!(
    fmi2Status: fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending
);

crate::c_enum!(
    /// `fmi2Type` argument of `fmi2Instantiate` (a C enum: any `int` may arrive).
    fmi2Type: fmi2ModelExchange, fmi2CoSimulation
);

crate::c_enum!(
    /// `fmi2StatusKind` argument of the `fmi2Get*Status` functions (a C enum: any `int` may
    /// arrive).
    fmi2StatusKind: fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated
);

/// The importer's logger: a C variadic function. Call it with the format `"%s"` and the message
/// as the single variadic argument, never with user text as the format.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    componentEnvironment: fmi2ComponentEnvironment,
    instanceName: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(obj: *mut c_void);
pub type fmi2StepFinished =
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status);

/// `fmi2CallbackFunctions`: every pointer may be NULL when handed in by a careless host, hence
/// `Option`, which has the same layout as a nullable C function pointer.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// Function types of fmi2FunctionTypes.h: those that take no instance or return no status, and
// the aliases of shared shapes; the others (common, then co-simulation functions) follow in
// `instance_functions!`.
pub type fmi2GetTypesPlatformTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi2InstantiateTYPE = unsafe extern "C" fn(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component;
pub type fmi2FreeInstanceTYPE = unsafe extern "C" fn(c: fmi2Component);
pub type fmi2GetRealTYPE = GetValuesTYPE<fmi2Real>;
pub type fmi2GetIntegerTYPE = GetValuesTYPE<fmi2Integer>;
pub type fmi2GetBooleanTYPE = GetValuesTYPE<fmi2Boolean>;
pub type fmi2GetStringTYPE = GetValuesTYPE<fmi2String>;
pub type fmi2SetRealTYPE = SetValuesTYPE<fmi2Real>;
pub type fmi2SetIntegerTYPE = SetValuesTYPE<fmi2Integer>;
pub type fmi2SetBooleanTYPE = SetValuesTYPE<fmi2Boolean>;
pub type fmi2SetStringTYPE = SetValuesTYPE<fmi2String>;

crate::instance_functions! {
    c: fmi2Component => fmi2Status;
    vrs: [vr: *const fmi2ValueReference, nvr: usize,];
    /// `fmi2Get{T}TYPE` for a value type `T`.
    GetValuesTYPE<T>[vrs](value: *mut T);
    /// `fmi2Set{T}TYPE` for a value type `T`.
    SetValuesTYPE<T>[vrs](value: *const T);

    fmi2SetDebugLoggingTYPE(
        loggingOn: fmi2Boolean,
        nCategories: usize,
        categories: *const fmi2String,
    );

    fmi2SetupExperimentTYPE(
        toleranceDefined: fmi2Boolean,
        tolerance: fmi2Real,
        startTime: fmi2Real,
        stopTimeDefined: fmi2Boolean,
        stopTime: fmi2Real,
    );
    fmi2EnterInitializationModeTYPE();
    fmi2ExitInitializationModeTYPE();
    fmi2TerminateTYPE();
    fmi2ResetTYPE();

    fmi2GetFMUstateTYPE(FMUstate: *mut fmi2FMUstate);
    fmi2SetFMUstateTYPE(FMUstate: fmi2FMUstate);
    fmi2FreeFMUstateTYPE(FMUstate: *mut fmi2FMUstate);
    fmi2SerializedFMUstateSizeTYPE(FMUstate: fmi2FMUstate, size: *mut usize);
    fmi2SerializeFMUstateTYPE(FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize);
    fmi2DeSerializeFMUstateTYPE(
        serializedState: *const fmi2Byte,
        size: usize,
        FMUstate: *mut fmi2FMUstate,
    );
    fmi2GetDirectionalDerivativeTYPE(
        vUnknown_ref: *const fmi2ValueReference,
        nUnknown: usize,
        vKnown_ref: *const fmi2ValueReference,
        nKnown: usize,
        dvKnown: *const fmi2Real,
        dvUnknown: *mut fmi2Real,
    );

    fmi2SetRealInputDerivativesTYPE[vrs](order: *const fmi2Integer, value: *const fmi2Real);
    fmi2GetRealOutputDerivativesTYPE[vrs](order: *const fmi2Integer, value: *mut fmi2Real);
    fmi2DoStepTYPE(
        currentCommunicationPoint: fmi2Real,
        communicationStepSize: fmi2Real,
        noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    );
    fmi2CancelStepTYPE();
    fmi2GetStatusTYPE(s: fmi2StatusKind, value: *mut fmi2Status);
    fmi2GetRealStatusTYPE(s: fmi2StatusKind, value: *mut fmi2Real);
    fmi2GetIntegerStatusTYPE(s: fmi2StatusKind, value: *mut fmi2Integer);
    fmi2GetBooleanStatusTYPE(s: fmi2StatusKind, value: *mut fmi2Boolean);
    fmi2GetStringStatusTYPE(s: fmi2StatusKind, value: *mut fmi2String);
}

/// The 25 functions common to Model Exchange and Co-Simulation (the first of the state
/// table's functions).
pub const COMMON_FUNCTIONS: [&str; 25] = *state_machine::Func::NAMES.first_chunk().unwrap();

/// The 10 functions specific to Model Exchange (not exported by a co-simulation FMU, not
/// typed here: listed so that the header check can account for every declaration).
pub const MODEL_EXCHANGE_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The 9 functions specific to Co-Simulation (the rest of the state table's functions).
pub const COSIMULATION_FUNCTIONS: [&str; 9] = *state_machine::Func::NAMES.last_chunk().unwrap();

pub mod host;
pub mod state_machine;

crate::version!(
    /// FMI 2.0.
    Fmi2 {
        prefix: "fmi2",
        version: FMI2_VERSION,
        token: "GUID",
        status: fmi2Status,
        states: state_machine::Mode,
        functions: state_machine::Func,
        stepping: StepComplete,
    }
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_four_distinct_function_names() {
        let mut all: Vec<&str> = COMMON_FUNCTIONS
            .iter()
            .chain(COSIMULATION_FUNCTIONS.iter())
            .copied()
            .collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 34);
        assert!(all.iter().all(|n| n.starts_with("fmi2")));
    }

    #[test]
    fn status_classifies_raw_values() {
        for raw in 0..=fmi2Status::MAX {
            assert!(fmi2Status(raw).known().is_some(), "{raw}");
        }
        assert_eq!(fmi2Status(6).known(), None);
        assert_eq!(fmi2Status(-1).known(), None);
        assert_eq!(fmi2Status::fmi2Pending.name(), Some("fmi2Pending"));
        assert_eq!(fmi2Status::MAX, 5);
        assert_eq!(fmi2Status(7).name(), None);
        assert_eq!(fmi2Status(-1).name(), None);
        assert!(fmi2Status::fmi2Warning.is_success());
        assert!(!fmi2Status::fmi2Discard.is_success());
        assert_eq!(fmi2StatusKind(3).name(), Some("fmi2Terminated"));
        assert_eq!(fmi2StatusKind(4).name(), None);
    }

    #[test]
    fn callback_struct_has_c_layout() {
        // Five pointers, no padding, as in fmi2FunctionTypes.h.
        assert_eq!(
            std::mem::size_of::<fmi2CallbackFunctions>(),
            5 * std::mem::size_of::<*const c_void>()
        );
    }
}
