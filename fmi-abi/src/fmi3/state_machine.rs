//! The co-simulation state machine of FMI 3.0 (sections 2.3 "State Machine and Semantics" and
//! 4.2 "State Machine for Co-Simulation"), as data: for every one of the 75 functions the set of
//! states in which it may be called, and the state a successful call leads to.
//!
//! It describes the standard, not an implementation: the export front end consults it before
//! every call and returns `fmi3Error` with a log line for a call in any other state; a host may
//! consult it to check its own calling sequence. The table holds the co-simulation interface
//! only: the Model Exchange and Scheduled Execution functions are allowed in no state.
//!
//! Rules of the standard that the table encodes, briefly:
//! * `fmi3Get{T}` is allowed from Instantiated on (it returns the start values there), and in
//!   Terminated; `fmi3Set{T}` in Instantiated, the configuration modes, Initialization Mode,
//!   Event Mode, Step Mode and Intermediate Update Mode, never in Terminated. Which variables a
//!   setter may touch in each state is a per-variable rule the front end applies on top.
//! * `fmi3ExitInitializationMode` leads to Event Mode when the instance was created with
//!   `eventModeUsed = true`, else directly to Step Mode; `fmi3EnterStepMode` is called in Event
//!   Mode only.
//! * `fmi3Reset`, `fmi3FreeInstance` and the FMU-state functions belong to the super state
//!   "FMU State Settable" (every state of an instance except Intermediate Update Mode).
//! * A call that returns `fmi3Error` moves the instance to Terminated ([`State::after_error`]);
//!   `fmi3Fatal` leaves it unusable except for `fmi3FreeInstance`.

use State::*;

const NONE: u16 = 0;
const ANY: u16 = mask(&State::ALL);
/// Every state of an existing instance.
const INSTANCE: u16 = ANY & !StartAndEnd.bit();
/// Super state "FMU State Settable": Reset, FreeInstance, the FMU-state functions.
const SETTABLE: u16 = INSTANCE & !IntermediateUpdateMode.bit();
/// Every state of an instance but the configuration modes.
const GETTERS: u16 = INSTANCE & !mask(&[ConfigurationMode, ReconfigurationMode]);
/// Every state of an instance but Terminated.
const SETTERS: u16 = INSTANCE & !Terminated.bit();
/// Clocks are active in Event Mode only.
const CLOCKS: u16 = mask(&[EventMode]);
const DEPENDENCIES: u16 = GETTERS;
const DERIVATIVES: u16 = mask(&[InitializationMode, EventMode, StepMode, Terminated]);

/// The 75 functions of `fmi3Functions.h`, in the header's order: per function its variant of
/// [`Func`], its C name and type (of [`crate::fmi3`]) and the states in which the standard allows
/// it (the state table's row). `fmi3_function_list!([callback] args)` expands to
/// `callback! { args [rows] }`: the state table and every table of the functions are made from
/// this one list.
#[macro_export]
macro_rules! fmi3_function_list {
    ([$($callback:tt)*] $($args:tt)*) => {
        $($callback)*! { $($args)* [
            GetVersion fmi3GetVersion: fmi3GetVersionTYPE => ANY,
            SetDebugLogging fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE => SETTABLE,
            // This interface type only: the others need their own XML elements.
            InstantiateModelExchange fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE => NONE,
            InstantiateCoSimulation fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE => mask(&[StartAndEnd]),
            InstantiateScheduledExecution fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE => NONE,
            FreeInstance fmi3FreeInstance: fmi3FreeInstanceTYPE => SETTABLE,
            EnterInitializationMode fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE => mask(&[Instantiated]),
            ExitInitializationMode fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE => mask(&[InitializationMode]),
            EnterEventMode fmi3EnterEventMode: fmi3EnterEventModeTYPE => mask(&[StepMode]),
            Terminate fmi3Terminate: fmi3TerminateTYPE => mask(&[EventMode, StepMode]),
            Reset fmi3Reset: fmi3ResetTYPE => SETTABLE,
            GetFloat32 fmi3GetFloat32: fmi3GetFloat32TYPE => GETTERS,
            GetFloat64 fmi3GetFloat64: fmi3GetFloat64TYPE => GETTERS,
            GetInt8 fmi3GetInt8: fmi3GetInt8TYPE => GETTERS,
            GetUInt8 fmi3GetUInt8: fmi3GetUInt8TYPE => GETTERS,
            GetInt16 fmi3GetInt16: fmi3GetInt16TYPE => GETTERS,
            GetUInt16 fmi3GetUInt16: fmi3GetUInt16TYPE => GETTERS,
            GetInt32 fmi3GetInt32: fmi3GetInt32TYPE => GETTERS,
            GetUInt32 fmi3GetUInt32: fmi3GetUInt32TYPE => GETTERS,
            GetInt64 fmi3GetInt64: fmi3GetInt64TYPE => GETTERS,
            GetUInt64 fmi3GetUInt64: fmi3GetUInt64TYPE => GETTERS,
            GetBoolean fmi3GetBoolean: fmi3GetBooleanTYPE => GETTERS,
            GetString fmi3GetString: fmi3GetStringTYPE => GETTERS,
            GetBinary fmi3GetBinary: fmi3GetBinaryTYPE => GETTERS,
            GetClock fmi3GetClock: fmi3GetClockTYPE => CLOCKS,
            SetFloat32 fmi3SetFloat32: fmi3SetFloat32TYPE => SETTERS,
            SetFloat64 fmi3SetFloat64: fmi3SetFloat64TYPE => SETTERS,
            SetInt8 fmi3SetInt8: fmi3SetInt8TYPE => SETTERS,
            SetUInt8 fmi3SetUInt8: fmi3SetUInt8TYPE => SETTERS,
            SetInt16 fmi3SetInt16: fmi3SetInt16TYPE => SETTERS,
            SetUInt16 fmi3SetUInt16: fmi3SetUInt16TYPE => SETTERS,
            SetInt32 fmi3SetInt32: fmi3SetInt32TYPE => SETTERS,
            SetUInt32 fmi3SetUInt32: fmi3SetUInt32TYPE => SETTERS,
            SetInt64 fmi3SetInt64: fmi3SetInt64TYPE => SETTERS,
            SetUInt64 fmi3SetUInt64: fmi3SetUInt64TYPE => SETTERS,
            SetBoolean fmi3SetBoolean: fmi3SetBooleanTYPE => SETTERS,
            SetString fmi3SetString: fmi3SetStringTYPE => SETTERS,
            SetBinary fmi3SetBinary: fmi3SetBinaryTYPE => SETTERS,
            SetClock fmi3SetClock: fmi3SetClockTYPE => CLOCKS,
            GetNumberOfVariableDependencies fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE => DEPENDENCIES,
            GetVariableDependencies fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE => DEPENDENCIES,
            GetFMUState fmi3GetFMUState: fmi3GetFMUStateTYPE => SETTABLE,
            SetFMUState fmi3SetFMUState: fmi3SetFMUStateTYPE => SETTABLE,
            FreeFMUState fmi3FreeFMUState: fmi3FreeFMUStateTYPE => SETTABLE,
            SerializedFMUStateSize fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE => SETTABLE,
            SerializeFMUState fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE => SETTABLE,
            DeserializeFMUState fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE => SETTABLE,
            GetDirectionalDerivative fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE => DERIVATIVES,
            GetAdjointDerivative fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE => DERIVATIVES,
            EnterConfigurationMode fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE => mask(&[Instantiated, EventMode, StepMode]),
            ExitConfigurationMode fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE => mask(&[ConfigurationMode, ReconfigurationMode]),
            GetIntervalDecimal fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE => mask(&[InitializationMode, EventMode]),
            GetIntervalFraction fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE => mask(&[InitializationMode, EventMode]),
            GetShiftDecimal fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE => mask(&[InitializationMode]),
            GetShiftFraction fmi3GetShiftFraction: fmi3GetShiftFractionTYPE => mask(&[InitializationMode]),
            SetIntervalDecimal fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE => mask(&[InitializationMode]),
            SetIntervalFraction fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE => mask(&[InitializationMode]),
            SetShiftDecimal fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE => mask(&[InitializationMode]),
            SetShiftFraction fmi3SetShiftFraction: fmi3SetShiftFractionTYPE => mask(&[InitializationMode]),
            EvaluateDiscreteStates fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE => mask(&[EventMode]),
            UpdateDiscreteStates fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE => mask(&[EventMode]),
            EnterContinuousTimeMode fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE => NONE,
            CompletedIntegratorStep fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE => NONE,
            SetTime fmi3SetTime: fmi3SetTimeTYPE => NONE,
            SetContinuousStates fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE => NONE,
            GetContinuousStateDerivatives fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE => NONE,
            GetEventIndicators fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE => NONE,
            GetContinuousStates fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE => NONE,
            GetNominalsOfContinuousStates fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE => NONE,
            GetNumberOfEventIndicators fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE => NONE,
            GetNumberOfContinuousStates fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE => NONE,
            EnterStepMode fmi3EnterStepMode: fmi3EnterStepModeTYPE => mask(&[EventMode]),
            GetOutputDerivatives fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE => mask(&[StepMode, IntermediateUpdateMode, Terminated]),
            DoStep fmi3DoStep: fmi3DoStepTYPE => mask(&[StepMode]),
            ActivateModelPartition fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE => NONE,
        ] }
    };
}

crate::fmi3_function_list! { [crate::state_table]
    /// The states of an FMI 3.0 co-simulation instance, in the order of the columns of the
    /// tests' table.
    State {
        /// No instance (before instantiation, after freeing).
        StartAndEnd,
        Instantiated,
        ConfigurationMode,
        InitializationMode,
        EventMode,
        StepMode,
        IntermediateUpdateMode,
        ReconfigurationMode,
        Terminated,
    }
    /// The 75 functions of `fmi3Functions.h`, in the header's order (that of
    /// [`super::ALL_FUNCTIONS`]).
    Func
}

impl State {
    /// The state after a call that returned `fmi3Error`: the standard sends every instance of
    /// the super state "FMU State Settable" to Terminated.
    pub fn after_error(self) -> State {
        match self {
            State::StartAndEnd => State::StartAndEnd,
            _ => State::Terminated,
        }
    }
}

impl Func {
    /// The state after a successful call (`fmi3OK` or `fmi3Warning`) made in `state`, where it
    /// is allowed; `None` where it is not. `event_mode_used` is the flag the instance was
    /// created with.
    pub fn after_success(self, state: State, event_mode_used: bool) -> Option<State> {
        use Func::*;
        if !self.allowed_in(state) {
            return None;
        }
        Some(match (self, state) {
            (InstantiateCoSimulation | Reset, _) => Instantiated,
            (ExitConfigurationMode, ConfigurationMode) => Instantiated,
            (FreeInstance, _) => StartAndEnd,
            (EnterInitializationMode, _) => InitializationMode,
            (ExitInitializationMode, _) if event_mode_used => EventMode,
            (EnterEventMode, _) => EventMode,
            (ExitInitializationMode | EnterStepMode | ExitConfigurationMode, _) => StepMode,
            (Terminate, _) => Terminated,
            (EnterConfigurationMode, Instantiated) => ConfigurationMode,
            (EnterConfigurationMode, _) => ReconfigurationMode,
            // Everything else (get/set, doStep, FMU state, ...) stays in its state.
            (_, s) => s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_has_its_c_name() {
        for f in Func::ALL {
            assert_eq!(f.c_name(), format!("fmi3{f:?}"));
        }
    }

    /// The standard's table written out independently of the masks above, one row per
    /// function, one column per state in the order of [`State::ALL`]:
    /// S = StartAndEnd, I = Instantiated, C = ConfigurationMode, N = InitializationMode,
    /// E = EventMode, P = StepMode, U = IntermediateUpdateMode, R = ReconfigurationMode,
    /// T = Terminated; `x` allowed, `.` not.
    const TABLE: &str = "
        function                          S I C N E P U R T
        GetVersion                        x x x x x x x x x
        SetDebugLogging                   . x x x x x . x x
        InstantiateModelExchange          . . . . . . . . .
        InstantiateCoSimulation           x . . . . . . . .
        InstantiateScheduledExecution     . . . . . . . . .
        FreeInstance                      . x x x x x . x x
        EnterInitializationMode           . x . . . . . . .
        ExitInitializationMode            . . . x . . . . .
        EnterEventMode                    . . . . . x . . .
        Terminate                         . . . . x x . . .
        Reset                             . x x x x x . x x
        GetFloat32                        . x . x x x x . x
        GetFloat64                        . x . x x x x . x
        GetInt8                           . x . x x x x . x
        GetUInt8                          . x . x x x x . x
        GetInt16                          . x . x x x x . x
        GetUInt16                         . x . x x x x . x
        GetInt32                          . x . x x x x . x
        GetUInt32                         . x . x x x x . x
        GetInt64                          . x . x x x x . x
        GetUInt64                         . x . x x x x . x
        GetBoolean                        . x . x x x x . x
        GetString                         . x . x x x x . x
        GetBinary                         . x . x x x x . x
        GetClock                          . . . . x . . . .
        SetFloat32                        . x x x x x x x .
        SetFloat64                        . x x x x x x x .
        SetInt8                           . x x x x x x x .
        SetUInt8                          . x x x x x x x .
        SetInt16                          . x x x x x x x .
        SetUInt16                         . x x x x x x x .
        SetInt32                          . x x x x x x x .
        SetUInt32                         . x x x x x x x .
        SetInt64                          . x x x x x x x .
        SetUInt64                         . x x x x x x x .
        SetBoolean                        . x x x x x x x .
        SetString                         . x x x x x x x .
        SetBinary                         . x x x x x x x .
        SetClock                          . . . . x . . . .
        GetNumberOfVariableDependencies   . x . x x x x . x
        GetVariableDependencies           . x . x x x x . x
        GetFMUState                       . x x x x x . x x
        SetFMUState                       . x x x x x . x x
        FreeFMUState                      . x x x x x . x x
        SerializedFMUStateSize            . x x x x x . x x
        SerializeFMUState                 . x x x x x . x x
        DeserializeFMUState               . x x x x x . x x
        GetDirectionalDerivative          . . . x x x . . x
        GetAdjointDerivative              . . . x x x . . x
        EnterConfigurationMode            . x . . x x . . .
        ExitConfigurationMode             . . x . . . . x .
        GetIntervalDecimal                . . . x x . . . .
        GetIntervalFraction               . . . x x . . . .
        GetShiftDecimal                   . . . x . . . . .
        GetShiftFraction                  . . . x . . . . .
        SetIntervalDecimal                . . . x . . . . .
        SetIntervalFraction               . . . x . . . . .
        SetShiftDecimal                   . . . x . . . . .
        SetShiftFraction                  . . . x . . . . .
        EvaluateDiscreteStates            . . . . x . . . .
        UpdateDiscreteStates              . . . . x . . . .
        EnterContinuousTimeMode           . . . . . . . . .
        CompletedIntegratorStep           . . . . . . . . .
        SetTime                           . . . . . . . . .
        SetContinuousStates               . . . . . . . . .
        GetContinuousStateDerivatives     . . . . . . . . .
        GetEventIndicators                . . . . . . . . .
        GetContinuousStates               . . . . . . . . .
        GetNominalsOfContinuousStates     . . . . . . . . .
        GetNumberOfEventIndicators        . . . . . . . . .
        GetNumberOfContinuousStates       . . . . . . . . .
        EnterStepMode                     . . . . x . . . .
        GetOutputDerivatives              . . . . . x x . x
        DoStep                            . . . . . x . . .
        ActivateModelPartition            . . . . . . . . .
    ";

    #[test]
    fn every_cell_matches_the_standards_table() {
        let mut rows = TABLE.lines().map(str::trim).filter(|l| !l.is_empty());
        let header: Vec<&str> = rows.next().unwrap().split_whitespace().collect();
        assert_eq!(header[1..], ["S", "I", "C", "N", "E", "P", "U", "R", "T"]);
        let mut seen = 0;
        for (row, f) in rows.zip(Func::ALL) {
            let cells: Vec<&str> = row.split_whitespace().collect();
            assert_eq!(cells[0], format!("{f:?}"), "row order");
            assert_eq!(cells.len(), 10, "row {}", cells[0]);
            for (cell, state) in cells[1..].iter().zip(State::ALL) {
                assert_eq!(
                    f.allowed_in(state),
                    *cell == "x",
                    "{} in {state:?}",
                    f.c_name()
                );
            }
            seen += 1;
        }
        assert_eq!(seen, 75);
    }

    #[test]
    fn transitions_of_the_co_simulation_calling_sequence() {
        use Func::*;
        // Without event mode: instantiate, initialize, step, terminate, reset, free.
        let mut s = StartAndEnd;
        for (f, expected) in [
            (InstantiateCoSimulation, Instantiated),
            (SetFloat64, Instantiated),
            (EnterInitializationMode, InitializationMode),
            (GetFloat64, InitializationMode),
            (ExitInitializationMode, StepMode),
            (DoStep, StepMode),
            (GetFMUState, StepMode),
            (Terminate, Terminated),
            (Reset, Instantiated),
            (FreeInstance, StartAndEnd),
        ] {
            s = f
                .after_success(s, false)
                .unwrap_or_else(|| panic!("{f:?} in {s:?}"));
            assert_eq!(s, expected, "after {f:?}");
        }
        // With event mode, initialization ends in Event Mode and EnterStepMode leaves it.
        assert_eq!(
            ExitInitializationMode.after_success(InitializationMode, true),
            Some(EventMode)
        );
        assert_eq!(EnterStepMode.after_success(EventMode, true), Some(StepMode));
        assert_eq!(
            EnterEventMode.after_success(StepMode, true),
            Some(EventMode)
        );
        assert_eq!(Terminate.after_success(EventMode, true), Some(Terminated));
        // Configuration modes.
        assert_eq!(
            EnterConfigurationMode.after_success(Instantiated, false),
            Some(ConfigurationMode)
        );
        assert_eq!(
            EnterConfigurationMode.after_success(StepMode, false),
            Some(ReconfigurationMode)
        );
        assert_eq!(
            ExitConfigurationMode.after_success(ConfigurationMode, false),
            Some(Instantiated)
        );
        assert_eq!(
            ExitConfigurationMode.after_success(ReconfigurationMode, false),
            Some(StepMode)
        );
        // Calls out of order have no successor, and errors terminate.
        assert_eq!(DoStep.after_success(InitializationMode, false), None);
        assert_eq!(EnterStepMode.after_success(InitializationMode, false), None);
        assert_eq!(Terminate.after_success(Instantiated, false), None);
        assert_eq!(StepMode.after_error(), Terminated);
        assert_eq!(Instantiated.after_error(), Terminated);
        assert_eq!(Reset.after_success(Terminated, false), Some(Instantiated));
    }
}
