//! The FMI 3.0 C ABI as Rust types: the platform types of `fmi3PlatformTypes.h`, the status and
//! enumeration types, the callback types and the function-pointer types of
//! `fmi3FunctionTypes.h`, and the names of the 75 functions of `fmi3Functions.h`.
//!
//! Differences from FMI 2.0 worth knowing:
//! * `fmi3Boolean` is C `bool` (one byte), not `int`;
//! * the logger is an ordinary (non-variadic) function taking a finished message, so a Rust host
//!   needs no C trampoline;
//! * every get/set function takes the number of values besides the number of value references
//!   (arrays), and `fmi3DoStep` returns four values through pointers.

use std::os::raw::{c_char, c_void};

/// `fmi3Version` of the standard headers.
pub const FMI3_VERSION: &str = "3.0";

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C `bool`: a host hands in 0 or 1; Rust's `bool` has the same size and ABI.
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = bool;

pub const fmi3True: fmi3Boolean = true;
pub const fmi3False: fmi3Boolean = false;
pub const fmi3ClockActive: fmi3Clock = true;
pub const fmi3ClockInactive: fmi3Clock = false;

crate::status_type!(fmi3Status: fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal);

pub use crate::KnownStatus;

crate::c_enum!(
    /// `fmi3DependencyKind` (a C enum: an FMU may write any `int`).
    fmi3DependencyKind:
        fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete, fmi3Dependent
);

crate::c_enum!(
    /// `fmi3IntervalQualifier` (a C enum: an FMU may write any `int`).
    fmi3IntervalQualifier: fmi3IntervalNotYetKnown, fmi3IntervalUnchanged, fmi3IntervalChanged
);

// Callback types. The host may pass NULL for each, hence `Option<...>` at the use sites, which
// has the layout of a nullable C function pointer.
pub type fmi3LogMessageCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
);
pub type fmi3ClockUpdateCallback =
    unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment);
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    intermediateUpdateTime: fmi3Float64,
    intermediateVariableSetRequested: fmi3Boolean,
    intermediateVariableGetAllowed: fmi3Boolean,
    intermediateStepFinished: fmi3Boolean,
    canReturnEarly: fmi3Boolean,
    earlyReturnRequested: *mut fmi3Boolean,
    earlyReturnTime: *mut fmi3Float64,
);
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();

// Function types of fmi3FunctionTypes.h: those that take no instance or return no status, and
// the aliases of shared shapes; the others follow in `instance_functions!`.
pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> *const c_char;
pub type fmi3InstantiateModelExchangeTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance;
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance;
pub type fmi3InstantiateScheduledExecutionTYPE = unsafe extern "C" fn(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    clockUpdate: Option<fmi3ClockUpdateCallback>,
    lockPreemption: Option<fmi3LockPreemptionCallback>,
    unlockPreemption: Option<fmi3UnlockPreemptionCallback>,
) -> fmi3Instance;
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(instance: fmi3Instance);

pub type fmi3GetFloat32TYPE = GetValuesTYPE<fmi3Float32>;
pub type fmi3GetFloat64TYPE = GetValuesTYPE<fmi3Float64>;
pub type fmi3GetInt8TYPE = GetValuesTYPE<fmi3Int8>;
pub type fmi3GetUInt8TYPE = GetValuesTYPE<fmi3UInt8>;
pub type fmi3GetInt16TYPE = GetValuesTYPE<fmi3Int16>;
pub type fmi3GetUInt16TYPE = GetValuesTYPE<fmi3UInt16>;
pub type fmi3GetInt32TYPE = GetValuesTYPE<fmi3Int32>;
pub type fmi3GetUInt32TYPE = GetValuesTYPE<fmi3UInt32>;
pub type fmi3GetInt64TYPE = GetValuesTYPE<fmi3Int64>;
pub type fmi3GetUInt64TYPE = GetValuesTYPE<fmi3UInt64>;
pub type fmi3GetBooleanTYPE = GetValuesTYPE<fmi3Boolean>;
pub type fmi3GetStringTYPE = GetValuesTYPE<fmi3String>;
pub type fmi3SetFloat32TYPE = SetValuesTYPE<fmi3Float32>;
pub type fmi3SetFloat64TYPE = SetValuesTYPE<fmi3Float64>;
pub type fmi3SetInt8TYPE = SetValuesTYPE<fmi3Int8>;
pub type fmi3SetUInt8TYPE = SetValuesTYPE<fmi3UInt8>;
pub type fmi3SetInt16TYPE = SetValuesTYPE<fmi3Int16>;
pub type fmi3SetUInt16TYPE = SetValuesTYPE<fmi3UInt16>;
pub type fmi3SetInt32TYPE = SetValuesTYPE<fmi3Int32>;
pub type fmi3SetUInt32TYPE = SetValuesTYPE<fmi3UInt32>;
pub type fmi3SetInt64TYPE = SetValuesTYPE<fmi3Int64>;
pub type fmi3SetUInt64TYPE = SetValuesTYPE<fmi3UInt64>;
pub type fmi3SetBooleanTYPE = SetValuesTYPE<fmi3Boolean>;
pub type fmi3SetStringTYPE = SetValuesTYPE<fmi3String>;
pub type fmi3GetDirectionalDerivativeTYPE = DerivativeTYPE;
pub type fmi3GetAdjointDerivativeTYPE = DerivativeTYPE;

crate::instance_functions! {
    instance: fmi3Instance => fmi3Status;
    vrs: [valueReferences: *const fmi3ValueReference, nValueReferences: usize,];
    /// `fmi3Get{T}TYPE` for a value type `T` (all but Binary and Clock share this shape).
    GetValuesTYPE<T>[vrs](values: *mut T, nValues: usize);
    /// `fmi3Set{T}TYPE` for a value type `T` (all but Binary and Clock share this shape).
    SetValuesTYPE<T>[vrs](values: *const T, nValues: usize);

    fmi3SetDebugLoggingTYPE(
        loggingOn: fmi3Boolean,
        nCategories: usize,
        categories: *const fmi3String,
    );

    fmi3EnterInitializationModeTYPE(
        toleranceDefined: fmi3Boolean,
        tolerance: fmi3Float64,
        startTime: fmi3Float64,
        stopTimeDefined: fmi3Boolean,
        stopTime: fmi3Float64,
    );
    fmi3ExitInitializationModeTYPE();
    fmi3EnterEventModeTYPE();
    fmi3TerminateTYPE();
    fmi3ResetTYPE();

    fmi3GetBinaryTYPE[vrs](valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize);
    fmi3GetClockTYPE[vrs](values: *mut fmi3Clock);

    fmi3SetBinaryTYPE[vrs](valueSizes: *const usize, values: *const fmi3Binary, nValues: usize);
    fmi3SetClockTYPE[vrs](values: *const fmi3Clock);

    fmi3GetNumberOfVariableDependenciesTYPE(
        valueReference: fmi3ValueReference,
        nDependencies: *mut usize,
    );
    fmi3GetVariableDependenciesTYPE(
        dependent: fmi3ValueReference,
        elementIndicesOfDependent: *mut usize,
        independents: *mut fmi3ValueReference,
        elementIndicesOfIndependents: *mut usize,
        dependencyKinds: *mut fmi3DependencyKind,
        nDependencies: usize,
    );

    fmi3GetFMUStateTYPE(FMUState: *mut fmi3FMUState);
    fmi3SetFMUStateTYPE(FMUState: fmi3FMUState);
    fmi3FreeFMUStateTYPE(FMUState: *mut fmi3FMUState);
    fmi3SerializedFMUStateSizeTYPE(FMUState: fmi3FMUState, size: *mut usize);
    fmi3SerializeFMUStateTYPE(FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize);
    fmi3DeserializeFMUStateTYPE(
        serializedState: *const fmi3Byte,
        size: usize,
        FMUState: *mut fmi3FMUState,
    );

    /// `fmi3GetDirectionalDerivativeTYPE` and `fmi3GetAdjointDerivativeTYPE` share this shape.
    DerivativeTYPE(
        unknowns: *const fmi3ValueReference,
        nUnknowns: usize,
        knowns: *const fmi3ValueReference,
        nKnowns: usize,
        seed: *const fmi3Float64,
        nSeed: usize,
        sensitivity: *mut fmi3Float64,
        nSensitivity: usize,
    );

    fmi3EnterConfigurationModeTYPE();
    fmi3ExitConfigurationModeTYPE();

    fmi3GetIntervalDecimalTYPE[vrs](
        intervals: *mut fmi3Float64,
        qualifiers: *mut fmi3IntervalQualifier,
    );
    fmi3GetIntervalFractionTYPE[vrs](
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier,
    );
    fmi3GetShiftDecimalTYPE[vrs](shifts: *mut fmi3Float64);
    fmi3GetShiftFractionTYPE[vrs](counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
    fmi3SetIntervalDecimalTYPE[vrs](intervals: *const fmi3Float64);
    fmi3SetIntervalFractionTYPE[vrs](counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3SetShiftDecimalTYPE[vrs](shifts: *const fmi3Float64);
    fmi3SetShiftFractionTYPE[vrs](counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3EvaluateDiscreteStatesTYPE();
    fmi3UpdateDiscreteStatesTYPE(
        discreteStatesNeedUpdate: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
        valuesOfContinuousStatesChanged: *mut fmi3Boolean,
        nextEventTimeDefined: *mut fmi3Boolean,
        nextEventTime: *mut fmi3Float64,
    );

    // Model Exchange functions.
    fmi3EnterContinuousTimeModeTYPE();
    fmi3CompletedIntegratorStepTYPE(
        noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        enterEventMode: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
    );
    fmi3SetTimeTYPE(time: fmi3Float64);
    fmi3SetContinuousStatesTYPE(continuousStates: *const fmi3Float64, nContinuousStates: usize);
    fmi3GetContinuousStateDerivativesTYPE(derivatives: *mut fmi3Float64, nContinuousStates: usize);
    fmi3GetEventIndicatorsTYPE(eventIndicators: *mut fmi3Float64, nEventIndicators: usize);
    fmi3GetContinuousStatesTYPE(continuousStates: *mut fmi3Float64, nContinuousStates: usize);
    fmi3GetNominalsOfContinuousStatesTYPE(nominals: *mut fmi3Float64, nContinuousStates: usize);
    fmi3GetNumberOfEventIndicatorsTYPE(nEventIndicators: *mut usize);
    fmi3GetNumberOfContinuousStatesTYPE(nContinuousStates: *mut usize);

    // Co-Simulation functions.
    fmi3EnterStepModeTYPE();
    fmi3GetOutputDerivativesTYPE[vrs](
        orders: *const fmi3Int32,
        values: *mut fmi3Float64,
        nValues: usize,
    );
    fmi3DoStepTYPE(
        currentCommunicationPoint: fmi3Float64,
        communicationStepSize: fmi3Float64,
        noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        eventHandlingNeeded: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        earlyReturn: *mut fmi3Boolean,
        lastSuccessfulTime: *mut fmi3Float64,
    );

    // Scheduled Execution functions.
    fmi3ActivateModelPartitionTYPE(clockReference: fmi3ValueReference, activationTime: fmi3Float64);
}

/// The 61 functions of `fmi3Functions.h` common to all interface types, in the header's order.
pub const COMMON_FUNCTIONS: [&str; 61] = *ALL_FUNCTIONS.first_chunk().unwrap();
/// The 10 functions specific to Model Exchange.
pub const MODEL_EXCHANGE_FUNCTIONS: [&str; 10] =
    *ALL_FUNCTIONS.split_at(61).1.first_chunk().unwrap();
/// The 3 functions specific to Co-Simulation.
pub const CO_SIMULATION_FUNCTIONS: [&str; 3] = *ALL_FUNCTIONS.split_at(71).1.first_chunk().unwrap();
/// The function specific to Scheduled Execution.
pub const SCHEDULED_EXECUTION_FUNCTIONS: [&str; 1] = *ALL_FUNCTIONS.last_chunk().unwrap();

/// Every function of `fmi3Functions.h`, in the header's order (75 names, those of the state
/// table's functions). A co-simulation FMU exports all of them: FMPy 0.3.32 resolves every one
/// when it loads a binary, whatever the interface type, and an importer must never meet a
/// missing symbol.
pub const ALL_FUNCTIONS: [&str; 75] = state_machine::Func::NAMES;

pub mod state_machine;

crate::version!(
    /// FMI 3.0.
    Fmi3 {
        prefix: "fmi3",
        version: FMI3_VERSION,
        token: "instantiationToken",
        status: fmi3Status,
        states: state_machine::State,
        functions: state_machine::Func,
        stepping: StepMode,
    }
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seventy_five_distinct_function_names() {
        let mut all = ALL_FUNCTIONS.to_vec();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 75);
        assert!(all.iter().all(|n| n.starts_with("fmi3")));
        assert_eq!(ALL_FUNCTIONS[0], "fmi3GetVersion");
        assert_eq!(ALL_FUNCTIONS[73], "fmi3DoStep");
        assert_eq!(ALL_FUNCTIONS[74], "fmi3ActivateModelPartition");
    }

    #[test]
    fn status_classifies_raw_values() {
        for raw in 0..=fmi3Status::MAX {
            assert!(fmi3Status(raw).known().is_some());
        }
        assert_eq!(fmi3Status::MAX, 4);
        assert_eq!(fmi3Status(5).known(), None);
        assert_eq!(fmi3Status(-1).known(), None);
        assert_eq!(fmi3Status::fmi3Error.name(), Some("fmi3Error"));
        assert_eq!(fmi3Status(5).name(), None);
        assert_eq!(fmi3DependencyKind(5).name(), Some("fmi3Dependent"));
        assert_eq!(fmi3DependencyKind(6).name(), None);
        assert_eq!(fmi3Status::from(KnownStatus::Fatal), fmi3Status::fmi3Fatal);
        assert!(fmi3Status::fmi3Warning.is_success());
        assert!(!fmi3Status::fmi3Discard.is_success());
    }

    #[test]
    fn nullable_callbacks_are_one_pointer() {
        assert_eq!(
            std::mem::size_of::<Option<fmi3LogMessageCallback>>(),
            std::mem::size_of::<*const c_void>()
        );
    }
}
