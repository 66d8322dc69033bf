//! [`crate::export_fmi3!`]: the 75 `#[no_mangle]` C functions of a model's FMI 3.0 FMU.

/// Emits all 75 functions of `fmi3Functions.h` for a model type (`unsafe extern "C"`: the
/// caller keeps the standard's pointer contract, see [`crate::fmi3::entry`]), each checked
/// against its type in `fmi3FunctionTypes.h`: the provided ones over the shared instance, the
/// others declined by [`crate::api::decline`]; the non-FMI symbols
/// `fopid_fmu3_model_description` and `fopid_fmu3_documentation` for the packer; and the test
/// `model_description_follows_the_standard`. The FMI 2.0 and 3.0 symbols have
/// different names, so one binary carries both. Use once per cdylib, at the crate root (or
/// through [`crate::export_fmu!`]).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::__export_module! {
            __fmi3_exports: $model, fmi3::Fmi3, fopid_fmu3_model_description, fopid_fmu3_documentation;

            $crate::__c_functions! {
                fmi3GetVersion: fmi3GetVersionTYPE() -> *const c_char = c"3.0".as_ptr();
                fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE(i: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status = a::set_debug_logging::<M, V>(i, Func::SetDebugLogging, on, n, cats);
                fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE(_name: fmi3String, _token: fmi3String, _resources: fmi3String, _visible: fmi3Boolean, _logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>) -> fmi3Instance = e::instantiate_other(Func::InstantiateModelExchange, env, log);
                fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE(name: fmi3String, token: fmi3String, resources: fmi3String, visible: fmi3Boolean, logging: fmi3Boolean, event_mode: fmi3Boolean, early_return: fmi3Boolean, required: *const fmi3ValueReference, n_required: usize, env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>, intermediate: Option<fmi3IntermediateUpdateCallback>) -> fmi3Instance = e::instantiate_co_simulation::<M>(name, token, resources, visible, logging, event_mode, early_return, required, n_required, env, log, intermediate);
                fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE(_name: fmi3String, _token: fmi3String, _resources: fmi3String, _visible: fmi3Boolean, _logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>, _clock: Option<fmi3ClockUpdateCallback>, _lock: Option<fmi3LockPreemptionCallback>, _unlock: Option<fmi3UnlockPreemptionCallback>) -> fmi3Instance = e::instantiate_other(Func::InstantiateScheduledExecution, env, log);
                fmi3FreeInstance: fmi3FreeInstanceTYPE(i: fmi3Instance) -> () = a::free_instance::<M, V>(i);
                fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE(i: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status = a::experiment::<M, V, _>(i, Func::EnterInitializationMode, tol_defined, tol, start, stop_defined, stop, |b| b, true);
                fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE(i: fmi3Instance) -> fmi3Status = a::exit_initialization_mode::<M, V>(i, Func::ExitInitializationMode);
                fmi3EnterEventMode: fmi3EnterEventModeTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::EnterEventMode);
                fmi3Terminate: fmi3TerminateTYPE(i: fmi3Instance) -> fmi3Status = a::terminate::<M, V>(i, Func::Terminate);
                fmi3Reset: fmi3ResetTYPE(i: fmi3Instance) -> fmi3Status = a::reset::<M, V>(i, Func::Reset);
                fmi3GetFloat32: fmi3GetFloat32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Float32, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetFloat32, "Float32", vr, nvr);
                fmi3GetFloat64: fmi3GetFloat64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status = a::get::<M, V, _>(i, Func::GetFloat64, VarType::Real, vr, nvr, v, nv, cv::to_real);
                fmi3GetInt8: fmi3GetInt8TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int8, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetInt8, "Int8", vr, nvr);
                fmi3GetUInt8: fmi3GetUInt8TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt8, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetUInt8, "UInt8", vr, nvr);
                fmi3GetInt16: fmi3GetInt16TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int16, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetInt16, "Int16", vr, nvr);
                fmi3GetUInt16: fmi3GetUInt16TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt16, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetUInt16, "UInt16", vr, nvr);
                fmi3GetInt32: fmi3GetInt32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status = a::get::<M, V, _>(i, Func::GetInt32, VarType::Integer, vr, nvr, v, nv, cv::to_integer);
                fmi3GetUInt32: fmi3GetUInt32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt32, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetUInt32, "UInt32", vr, nvr);
                fmi3GetInt64: fmi3GetInt64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int64, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetInt64, "Int64", vr, nvr);
                fmi3GetUInt64: fmi3GetUInt64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt64, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetUInt64, "UInt64", vr, nvr);
                fmi3GetBoolean: fmi3GetBooleanTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status = a::get::<M, V, u8>(i, Func::GetBoolean, VarType::Boolean, vr, nvr, v as *mut u8, nv, cv::to_boolean);
                fmi3GetString: fmi3GetStringTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3String, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetString, "String", vr, nvr);
                fmi3GetBinary: fmi3GetBinaryTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *mut usize, _v: *mut fmi3Binary, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetBinary, "Binary", vr, nvr);
                fmi3GetClock: fmi3GetClockTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status = a::absent_type::<M, V>(i, Func::GetClock, "Clock", vr, nvr);
                fmi3SetFloat32: fmi3SetFloat32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Float32, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetFloat32, "Float32", vr, nvr);
                fmi3SetFloat64: fmi3SetFloat64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status = a::set::<M, V, _>(i, Func::SetFloat64, VarType::Real, vr, nvr, v, nv, $crate::Value::Real);
                fmi3SetInt8: fmi3SetInt8TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int8, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetInt8, "Int8", vr, nvr);
                fmi3SetUInt8: fmi3SetUInt8TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt8, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetUInt8, "UInt8", vr, nvr);
                fmi3SetInt16: fmi3SetInt16TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int16, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetInt16, "Int16", vr, nvr);
                fmi3SetUInt16: fmi3SetUInt16TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt16, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetUInt16, "UInt16", vr, nvr);
                fmi3SetInt32: fmi3SetInt32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status = a::set::<M, V, _>(i, Func::SetInt32, VarType::Integer, vr, nvr, v, nv, $crate::Value::Integer);
                fmi3SetUInt32: fmi3SetUInt32TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt32, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetUInt32, "UInt32", vr, nvr);
                fmi3SetInt64: fmi3SetInt64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int64, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetInt64, "Int64", vr, nvr);
                fmi3SetUInt64: fmi3SetUInt64TYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt64, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetUInt64, "UInt64", vr, nvr);
                fmi3SetBoolean: fmi3SetBooleanTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status = a::set::<M, V, u8>(i, Func::SetBoolean, VarType::Boolean, vr, nvr, v as *const u8, nv, cv::from_boolean);
                fmi3SetString: fmi3SetStringTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3String, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetString, "String", vr, nvr);
                fmi3SetBinary: fmi3SetBinaryTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _s: *const usize, _v: *const fmi3Binary, _nv: usize) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetBinary, "Binary", vr, nvr);
                fmi3SetClock: fmi3SetClockTYPE(i: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Clock) -> fmi3Status = a::absent_type::<M, V>(i, Func::SetClock, "Clock", vr, nvr);
                fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE(i: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetNumberOfVariableDependencies);
                fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE(i: fmi3Instance, _d: fmi3ValueReference, _e: *mut usize, _ind: *mut fmi3ValueReference, _ei: *mut usize, _k: *mut fmi3DependencyKind, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetVariableDependencies);
                fmi3GetFMUState: fmi3GetFMUStateTYPE(i: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status = a::get_fmu_state::<M, V>(i, Func::GetFMUState, s);
                fmi3SetFMUState: fmi3SetFMUStateTYPE(i: fmi3Instance, s: fmi3FMUState) -> fmi3Status = a::set_fmu_state::<M, V>(i, Func::SetFMUState, s);
                fmi3FreeFMUState: fmi3FreeFMUStateTYPE(i: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status = a::free_fmu_state::<M, V>(i, Func::FreeFMUState, s);
                fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE(i: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status = a::serialized_fmu_state_size::<M, V>(i, Func::SerializedFMUStateSize, s, size);
                fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE(i: fmi3Instance, s: fmi3FMUState, bytes: *mut fmi3Byte, size: usize) -> fmi3Status = a::serialize_fmu_state::<M, V>(i, Func::SerializeFMUState, s, bytes, size);
                fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE(i: fmi3Instance, bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status = a::deserialize_fmu_state::<M, V>(i, Func::DeserializeFMUState, bytes, size, s);
                fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE(i: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize, _s: *const fmi3Float64, _ns: usize, _o: *mut fmi3Float64, _no: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetDirectionalDerivative);
                fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE(i: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize, _s: *const fmi3Float64, _ns: usize, _o: *mut fmi3Float64, _no: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetAdjointDerivative);
                fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::EnterConfigurationMode);
                fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::ExitConfigurationMode);
                fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _x: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status = a::decline::<M, V>(i, Func::GetIntervalDecimal);
                fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier) -> fmi3Status = a::decline::<M, V>(i, Func::GetIntervalFraction);
                fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _x: *mut fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::GetShiftDecimal);
                fmi3GetShiftFraction: fmi3GetShiftFractionTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _c: *mut fmi3UInt64, _r: *mut fmi3UInt64) -> fmi3Status = a::decline::<M, V>(i, Func::GetShiftFraction);
                fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _x: *const fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::SetIntervalDecimal);
                fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status = a::decline::<M, V>(i, Func::SetIntervalFraction);
                fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _x: *const fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::SetShiftDecimal);
                fmi3SetShiftFraction: fmi3SetShiftFractionTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _c: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status = a::decline::<M, V>(i, Func::SetShiftFraction);
                fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::EvaluateDiscreteStates);
                fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE(i: fmi3Instance, _a: *mut fmi3Boolean, _b: *mut fmi3Boolean, _c: *mut fmi3Boolean, _d: *mut fmi3Boolean, _e: *mut fmi3Boolean, _t: *mut fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::UpdateDiscreteStates);
                fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::EnterContinuousTimeMode);
                fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE(i: fmi3Instance, _n: fmi3Boolean, _e: *mut fmi3Boolean, _t: *mut fmi3Boolean) -> fmi3Status = a::decline::<M, V>(i, Func::CompletedIntegratorStep);
                fmi3SetTime: fmi3SetTimeTYPE(i: fmi3Instance, _t: fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::SetTime);
                fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE(i: fmi3Instance, _x: *const fmi3Float64, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::SetContinuousStates);
                fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE(i: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetContinuousStateDerivatives);
                fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE(i: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetEventIndicators);
                fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE(i: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetContinuousStates);
                fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE(i: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetNominalsOfContinuousStates);
                fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE(i: fmi3Instance, _n: *mut usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetNumberOfEventIndicators);
                fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE(i: fmi3Instance, _n: *mut usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetNumberOfContinuousStates);
                fmi3EnterStepMode: fmi3EnterStepModeTYPE(i: fmi3Instance) -> fmi3Status = a::decline::<M, V>(i, Func::EnterStepMode);
                fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE(i: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _o: *const fmi3Int32, _v: *mut fmi3Float64, _nv: usize) -> fmi3Status = a::decline::<M, V>(i, Func::GetOutputDerivatives);
                fmi3DoStep: fmi3DoStepTYPE(i: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_prior: fmi3Boolean, event: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status = e::do_step::<M>(i, t, h, no_prior, event, terminate, early, last);
                fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE(i: fmi3Instance, _c: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status = a::decline::<M, V>(i, Func::ActivateModelPartition);
            }
        }
    };
}
