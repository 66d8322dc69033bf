//! The co-simulation state machine of FMI 2.0.4 section 4.2.4, as a table: for every function,
//! the set of states in which it may be called. It describes the standard: the export layer
//! answers a call in any other state with `fmi2Error`, and a host may check its own calling
//! sequence against it.

/// The states of a co-simulation slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    StartAndEnd,
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl Mode {
    /// Every state, in declaration order.
    pub const ALL: [Mode; 10] = [
        Mode::StartAndEnd,
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::StepComplete,
        Mode::StepInProgress,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
        Mode::Fatal,
    ];

    /// The mode after a call that returned `fmi2Error`: the Error state, whatever the mode.
    pub const fn after_error(self) -> Mode {
        Mode::Error
    }
}

/// The functions of the FMI 2.0 co-simulation API.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

use Mode::*;

crate::state_masks!(Mode);

const ALL: u16 = mask(&[
    StartAndEnd,
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
]);
const DEBUG_LOGGING: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// FreeInstance, Reset and the FMU-state functions.
const LIFECYCLE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const GETTERS: u16 = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Which variables may be set in which of these states is refined per variable by the
/// footnotes of the standard's table (the export layer's `Variable::settable_in`).
const SETTERS: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const OUTPUT_DERIVATIVES: u16 = mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

/// `ALLOWED[f as usize]` is the set of states in which `f` may be called.
const ALLOWED: [u16; 34] = [
    ALL,                                                     // GetTypesPlatform
    ALL,                                                     // GetVersion
    DEBUG_LOGGING,                                           // SetDebugLogging
    mask(&[StartAndEnd]),                                    // Instantiate
    LIFECYCLE,                                               // FreeInstance
    mask(&[Instantiated]),                                   // SetupExperiment
    mask(&[Instantiated]),                                   // EnterInitializationMode
    mask(&[InitializationMode]),                             // ExitInitializationMode
    mask(&[StepComplete, StepFailed]),                       // Terminate
    LIFECYCLE,                                               // Reset
    GETTERS,                                                 // GetReal
    GETTERS,                                                 // GetInteger
    GETTERS,                                                 // GetBoolean
    GETTERS,                                                 // GetString
    SETTERS,                                                 // SetReal
    SETTERS,                                                 // SetInteger
    SETTERS,                                                 // SetBoolean
    SETTERS,                                                 // SetString
    LIFECYCLE,                                               // GetFMUstate
    LIFECYCLE,                                               // SetFMUstate
    LIFECYCLE,                                               // FreeFMUstate
    LIFECYCLE,                                               // SerializedFMUstateSize
    LIFECYCLE,                                               // SerializeFMUstate
    LIFECYCLE,                                               // DeSerializeFMUstate
    GETTERS,                                                 // GetDirectionalDerivative
    mask(&[Instantiated, InitializationMode, StepComplete]), // SetRealInputDerivatives
    OUTPUT_DERIVATIVES,                                      // GetRealOutputDerivatives
    mask(&[StepComplete]),                                   // DoStep
    mask(&[StepInProgress]),                                 // CancelStep
    STATUS,                                                  // GetStatus
    STATUS,                                                  // GetRealStatus
    STATUS,                                                  // GetIntegerStatus
    STATUS,                                                  // GetBooleanStatus
    STATUS,                                                  // GetStringStatus
];

impl Func {
    /// Whether the standard allows calling this function in `mode`.
    pub const fn allowed_in(self, mode: Mode) -> bool {
        ALLOWED[self as usize] & mode.bit() != 0
    }

    /// The C name, e.g. `"fmi2DoStep"`.
    pub fn c_name(self) -> &'static str {
        NAMES[self as usize]
    }
}

/// The C names in the enum's order: the ABI's lists, common functions first.
const NAMES: [&str; 34] = {
    let common = super::COMMON_FUNCTIONS;
    let cosim = super::COSIMULATION_FUNCTIONS;
    let mut names = [""; 34];
    let mut i = 0;
    while i < 34 {
        names[i] = if i < common.len() {
            common[i]
        } else {
            cosim[i - common.len()]
        };
        i += 1;
    }
    names
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_has_its_own_c_name() {
        // Each variant is the C name without its `fmi2` prefix: checks that the enum's order
        // matches the ABI's lists the names are taken from.
        use Func::*;
        let all = [
            GetTypesPlatform,
            GetVersion,
            SetDebugLogging,
            Instantiate,
            FreeInstance,
            SetupExperiment,
            EnterInitializationMode,
            ExitInitializationMode,
            Terminate,
            Reset,
            GetReal,
            GetInteger,
            GetBoolean,
            GetString,
            SetReal,
            SetInteger,
            SetBoolean,
            SetString,
            GetFMUstate,
            SetFMUstate,
            FreeFMUstate,
            SerializedFMUstateSize,
            SerializeFMUstate,
            DeSerializeFMUstate,
            GetDirectionalDerivative,
            SetRealInputDerivatives,
            GetRealOutputDerivatives,
            DoStep,
            CancelStep,
            GetStatus,
            GetRealStatus,
            GetIntegerStatus,
            GetBooleanStatus,
            GetStringStatus,
        ];
        for f in all {
            assert_eq!(f.c_name(), format!("fmi2{f:?}"));
        }
    }

    #[test]
    fn spot_checks_against_the_standards_table() {
        // Rows of FMI 2.0.4 section 4.2.4, checked cell by cell for a few functions.
        assert!(Func::DoStep.allowed_in(StepComplete));
        assert!(!Func::DoStep.allowed_in(InitializationMode));
        assert!(!Func::DoStep.allowed_in(Terminated));
        assert!(!Func::GetReal.allowed_in(Instantiated));
        assert!(Func::GetReal.allowed_in(Error));
        assert!(Func::SetReal.allowed_in(StepComplete));
        assert!(!Func::SetReal.allowed_in(Terminated));
        assert!(!Func::SetupExperiment.allowed_in(InitializationMode));
        assert!(Func::Terminate.allowed_in(StepFailed));
        assert!(!Func::Terminate.allowed_in(Instantiated));
        assert!(!Func::FreeInstance.allowed_in(Fatal));
        assert!(!Func::SetDebugLogging.allowed_in(Fatal));
        assert!(Func::GetTypesPlatform.allowed_in(Fatal));
        assert!(Func::CancelStep.allowed_in(StepInProgress));
        assert!(!Func::CancelStep.allowed_in(StepComplete));
        assert!(!Func::GetStatus.allowed_in(StepCanceled));
        assert!(!Func::GetRealOutputDerivatives.allowed_in(InitializationMode));
    }
}
