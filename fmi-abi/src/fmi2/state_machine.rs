//! The co-simulation state machine of FMI 2.0.4 section 4.2.4, as a table: for every function,
//! the set of states in which it may be called. It describes the standard: the export layer
//! answers a call in any other state with `fmi2Error`, and a host may check its own calling
//! sequence against it.

use Mode::*;

const ALL: u16 = mask(&Mode::ALL);
/// Every state of an instance that is not Fatal.
const DEBUG_LOGGING: u16 = ALL & !mask(&[StartAndEnd, Fatal]);
/// FreeInstance, Reset and the FMU-state functions: as SetDebugLogging, but not while a step
/// is in progress.
const LIFECYCLE: u16 = DEBUG_LOGGING & !StepInProgress.bit();
const GETTERS: u16 = LIFECYCLE & !Instantiated.bit();
/// Which variables may be set in which of these states is refined per variable by the
/// footnotes of the standard's table (the export layer's `Variable::settable_in`).
const SETTERS: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const OUTPUT_DERIVATIVES: u16 = mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

/// The 34 functions of the FMI 2.0 co-simulation API, the common ones first: per function its
/// variant of [`Func`], its C name and type (of [`crate::fmi2`]; `as c_enum`: it takes a C enum
/// by value) and the states in which the standard allows it (the state table's row).
/// `fmi2_function_list!([callback] args)` expands to `callback! { args [rows] }`.
#[macro_export]
macro_rules! fmi2_function_list {
    ([$($callback:tt)*] $($args:tt)*) => {
        $($callback)*! { $($args)* [
            GetTypesPlatform fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE => ALL,
            GetVersion fmi2GetVersion: fmi2GetVersionTYPE => ALL,
            SetDebugLogging fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE => DEBUG_LOGGING,
            Instantiate fmi2Instantiate: fmi2InstantiateTYPE as c_enum => mask(&[StartAndEnd]),
            FreeInstance fmi2FreeInstance: fmi2FreeInstanceTYPE => LIFECYCLE,
            SetupExperiment fmi2SetupExperiment: fmi2SetupExperimentTYPE => mask(&[Instantiated]),
            EnterInitializationMode fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE => mask(&[Instantiated]),
            ExitInitializationMode fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE => mask(&[InitializationMode]),
            Terminate fmi2Terminate: fmi2TerminateTYPE => mask(&[StepComplete, StepFailed]),
            Reset fmi2Reset: fmi2ResetTYPE => LIFECYCLE,
            GetReal fmi2GetReal: fmi2GetRealTYPE => GETTERS,
            GetInteger fmi2GetInteger: fmi2GetIntegerTYPE => GETTERS,
            GetBoolean fmi2GetBoolean: fmi2GetBooleanTYPE => GETTERS,
            GetString fmi2GetString: fmi2GetStringTYPE => GETTERS,
            SetReal fmi2SetReal: fmi2SetRealTYPE => SETTERS,
            SetInteger fmi2SetInteger: fmi2SetIntegerTYPE => SETTERS,
            SetBoolean fmi2SetBoolean: fmi2SetBooleanTYPE => SETTERS,
            SetString fmi2SetString: fmi2SetStringTYPE => SETTERS,
            GetFMUstate fmi2GetFMUstate: fmi2GetFMUstateTYPE => LIFECYCLE,
            SetFMUstate fmi2SetFMUstate: fmi2SetFMUstateTYPE => LIFECYCLE,
            FreeFMUstate fmi2FreeFMUstate: fmi2FreeFMUstateTYPE => LIFECYCLE,
            SerializedFMUstateSize fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE => LIFECYCLE,
            SerializeFMUstate fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE => LIFECYCLE,
            DeSerializeFMUstate fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE => LIFECYCLE,
            GetDirectionalDerivative fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE => GETTERS,
            SetRealInputDerivatives fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE => mask(&[Instantiated, InitializationMode, StepComplete]),
            GetRealOutputDerivatives fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE => OUTPUT_DERIVATIVES,
            DoStep fmi2DoStep: fmi2DoStepTYPE => mask(&[StepComplete]),
            CancelStep fmi2CancelStep: fmi2CancelStepTYPE => mask(&[StepInProgress]),
            GetStatus fmi2GetStatus: fmi2GetStatusTYPE as c_enum => STATUS,
            GetRealStatus fmi2GetRealStatus: fmi2GetRealStatusTYPE as c_enum => STATUS,
            GetIntegerStatus fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE as c_enum => STATUS,
            GetBooleanStatus fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE as c_enum => STATUS,
            GetStringStatus fmi2GetStringStatus: fmi2GetStringStatusTYPE as c_enum => STATUS,
        ] }
    };
}

crate::fmi2_function_list! { [crate::state_table]
    /// The states of a co-simulation slave.
    Mode {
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
    /// The functions of the FMI 2.0 co-simulation API: the common functions of the ABI's
    /// lists, then the co-simulation ones.
    Func
}

impl Mode {
    /// The mode after a call that returned `fmi2Error`: the Error state, whatever the mode.
    pub const fn after_error(self) -> Mode {
        Mode::Error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_has_its_own_c_name() {
        // The enum's order matches the ABI's lists, common functions first.
        let lists = [
            &super::super::COMMON_FUNCTIONS[..],
            &super::super::COSIMULATION_FUNCTIONS,
        ];
        assert_eq!(Func::NAMES[..], lists.concat());
        for f in Func::ALL {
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
