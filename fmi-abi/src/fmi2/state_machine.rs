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

crate::state_table! {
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
    Func("fmi2") {
        GetTypesPlatform => ALL,
        GetVersion => ALL,
        SetDebugLogging => DEBUG_LOGGING,
        Instantiate => mask(&[StartAndEnd]),
        FreeInstance => LIFECYCLE,
        SetupExperiment => mask(&[Instantiated]),
        EnterInitializationMode => mask(&[Instantiated]),
        ExitInitializationMode => mask(&[InitializationMode]),
        Terminate => mask(&[StepComplete, StepFailed]),
        Reset => LIFECYCLE,
        GetReal => GETTERS,
        GetInteger => GETTERS,
        GetBoolean => GETTERS,
        GetString => GETTERS,
        SetReal => SETTERS,
        SetInteger => SETTERS,
        SetBoolean => SETTERS,
        SetString => SETTERS,
        GetFMUstate => LIFECYCLE,
        SetFMUstate => LIFECYCLE,
        FreeFMUstate => LIFECYCLE,
        SerializedFMUstateSize => LIFECYCLE,
        SerializeFMUstate => LIFECYCLE,
        DeSerializeFMUstate => LIFECYCLE,
        GetDirectionalDerivative => GETTERS,
        SetRealInputDerivatives => mask(&[Instantiated, InitializationMode, StepComplete]),
        GetRealOutputDerivatives => OUTPUT_DERIVATIVES,
        DoStep => mask(&[StepComplete]),
        CancelStep => mask(&[StepInProgress]),
        GetStatus => STATUS,
        GetRealStatus => STATUS,
        GetIntegerStatus => STATUS,
        GetBooleanStatus => STATUS,
        GetStringStatus => STATUS,
    }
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
