//! The function tables of both versions: one field per C function, named like it and typed by
//! `fmi_abi`'s `…TYPE` alias, filled from the symbols an FMU crate exports at its root
//! ([`crate::fmi2_functions!`], [`crate::fmi3_functions!`]). One list per version below gives
//! both the struct and the macro that fills it.

/// Expands the list of one version (`typed`: symbols that coerce to their `…TYPE`; `cast`:
/// symbols whose exported signature spells a transparent `int` wrapper of `fmi_abi` as a plain
/// `c_int`, the same C ABI, taken by address) into its struct or into a filled table.
#[doc(hidden)]
#[macro_export]
macro_rules! __table {
    ([struct $name:ident] $abi:ident typed [$($f:ident: $t:ident),* $(,)?] cast [$($g:ident: $u:ident),* $(,)?]) => {
        #[doc = concat!("Every `", stringify!($abi), "…` function of one FMU, as exported by its crate.")]
        #[allow(non_snake_case)]
        #[derive(Clone, Copy)]
        pub struct $name {
            $(pub $f: $crate::fmi_abi::$abi::$t,)*
            $(pub $g: $crate::fmi_abi::$abi::$u,)*
        }
    };
    ([fill $name:ident $fmu:ident] $abi:ident typed [$($f:ident: $t:ident),* $(,)?] cast [$($g:ident: $u:ident),* $(,)?]) => {
        $crate::$name {
            $($f: $fmu::$f,)*
            // SAFETY: the exported function has this type's C signature; only a parameter
            // spelled `c_int` is a `#[repr(transparent)]` wrapper of `c_int` here.
            $($g: unsafe {
                std::mem::transmute::<*const (), $crate::fmi_abi::$abi::$u>($fmu::$g as *const ())
            },)*
        }
    };
}

/// The [`Fmi2Functions`] of the FMU crate `$fmu` (an rlib that exports the `fmi2…` symbols at
/// its root); `@` and a mode expand the list of the 34 FMI 2.0 co-simulation functions into `__table!`.
#[macro_export]
macro_rules! fmi2_functions {
    ($fmu:ident) => {
        $crate::fmi2_functions!(@ fill Fmi2Functions $fmu)
    };
    (@ $($mode:tt)*) => {
        $crate::__table! { [$($mode)*] fmi2 typed [
            fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
            fmi2GetVersion: fmi2GetVersionTYPE,
            fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
            fmi2FreeInstance: fmi2FreeInstanceTYPE,
            fmi2SetupExperiment: fmi2SetupExperimentTYPE,
            fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
            fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
            fmi2Terminate: fmi2TerminateTYPE,
            fmi2Reset: fmi2ResetTYPE,
            fmi2GetReal: fmi2GetRealTYPE,
            fmi2GetInteger: fmi2GetIntegerTYPE,
            fmi2GetBoolean: fmi2GetBooleanTYPE,
            fmi2GetString: fmi2GetStringTYPE,
            fmi2SetReal: fmi2SetRealTYPE,
            fmi2SetInteger: fmi2SetIntegerTYPE,
            fmi2SetBoolean: fmi2SetBooleanTYPE,
            fmi2SetString: fmi2SetStringTYPE,
            fmi2GetFMUstate: fmi2GetFMUstateTYPE,
            fmi2SetFMUstate: fmi2SetFMUstateTYPE,
            fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
            fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
            fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
            fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
            fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
            fmi2DoStep: fmi2DoStepTYPE,
            fmi2CancelStep: fmi2CancelStepTYPE,
        ] cast [
            fmi2Instantiate: fmi2InstantiateTYPE,
            fmi2GetStatus: fmi2GetStatusTYPE,
            fmi2GetRealStatus: fmi2GetRealStatusTYPE,
            fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
            fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
            fmi2GetStringStatus: fmi2GetStringStatusTYPE,
        ] }
    };
}

/// The [`Fmi3Functions`] of the FMU crate `$fmu` (an rlib that exports the `fmi3…` symbols at
/// its root); `@` and a mode expand the list of the 75 functions of `fmi3Functions.h` into `__table!`.
#[macro_export]
macro_rules! fmi3_functions {
    ($fmu:ident) => {
        $crate::fmi3_functions!(@ fill Fmi3Functions $fmu)
    };
    (@ $($mode:tt)*) => {
        $crate::__table! { [$($mode)*] fmi3 typed [
            fmi3GetVersion: fmi3GetVersionTYPE,
            fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE,
            fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
            fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
            fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE,
            fmi3FreeInstance: fmi3FreeInstanceTYPE,
            fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
            fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
            fmi3EnterEventMode: fmi3EnterEventModeTYPE,
            fmi3Terminate: fmi3TerminateTYPE,
            fmi3Reset: fmi3ResetTYPE,
            fmi3GetFloat32: fmi3GetFloat32TYPE,
            fmi3GetFloat64: fmi3GetFloat64TYPE,
            fmi3GetInt8: fmi3GetInt8TYPE,
            fmi3GetUInt8: fmi3GetUInt8TYPE,
            fmi3GetInt16: fmi3GetInt16TYPE,
            fmi3GetUInt16: fmi3GetUInt16TYPE,
            fmi3GetInt32: fmi3GetInt32TYPE,
            fmi3GetUInt32: fmi3GetUInt32TYPE,
            fmi3GetInt64: fmi3GetInt64TYPE,
            fmi3GetUInt64: fmi3GetUInt64TYPE,
            fmi3GetBoolean: fmi3GetBooleanTYPE,
            fmi3GetString: fmi3GetStringTYPE,
            fmi3GetBinary: fmi3GetBinaryTYPE,
            fmi3GetClock: fmi3GetClockTYPE,
            fmi3SetFloat32: fmi3SetFloat32TYPE,
            fmi3SetFloat64: fmi3SetFloat64TYPE,
            fmi3SetInt8: fmi3SetInt8TYPE,
            fmi3SetUInt8: fmi3SetUInt8TYPE,
            fmi3SetInt16: fmi3SetInt16TYPE,
            fmi3SetUInt16: fmi3SetUInt16TYPE,
            fmi3SetInt32: fmi3SetInt32TYPE,
            fmi3SetUInt32: fmi3SetUInt32TYPE,
            fmi3SetInt64: fmi3SetInt64TYPE,
            fmi3SetUInt64: fmi3SetUInt64TYPE,
            fmi3SetBoolean: fmi3SetBooleanTYPE,
            fmi3SetString: fmi3SetStringTYPE,
            fmi3SetBinary: fmi3SetBinaryTYPE,
            fmi3SetClock: fmi3SetClockTYPE,
            fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE,
            fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE,
            fmi3GetFMUState: fmi3GetFMUStateTYPE,
            fmi3SetFMUState: fmi3SetFMUStateTYPE,
            fmi3FreeFMUState: fmi3FreeFMUStateTYPE,
            fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE,
            fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE,
            fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE,
            fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE,
            fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE,
            fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE,
            fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE,
            fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE,
            fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE,
            fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE,
            fmi3GetShiftFraction: fmi3GetShiftFractionTYPE,
            fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE,
            fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE,
            fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE,
            fmi3SetShiftFraction: fmi3SetShiftFractionTYPE,
            fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE,
            fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
            fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE,
            fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
            fmi3SetTime: fmi3SetTimeTYPE,
            fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE,
            fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
            fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE,
            fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE,
            fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
            fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE,
            fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
            fmi3EnterStepMode: fmi3EnterStepModeTYPE,
            fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE,
            fmi3DoStep: fmi3DoStepTYPE,
            fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE,
        ] cast [] }
    };
}

fmi2_functions!(@ struct Fmi2Functions);
fmi3_functions!(@ struct Fmi3Functions);
