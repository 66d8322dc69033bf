//! [`crate::export_fmi2!`]: the 34 `#[no_mangle]` C functions of a model's FMI 2.0 FMU.

/// Emits the 34 FMI 2.0 co-simulation functions for a model type (`unsafe extern "C"`: the
/// caller keeps the standard's pointer contract, see [`crate::api`] and [`crate::fmi2::entry`]), each checked
/// against its type in `fmi2FunctionTypes.h`; the non-FMI symbols
/// `fopid_fmu_model_identifier`, `fopid_fmu_model_description` and `fopid_fmu_documentation`
/// (`fn(buffer: *mut c_char, size: usize) -> usize`, see [`crate::ffi::copy_text`]) from
/// which the packer builds the `.fmu`; and the test `model_description_follows_the_standard`.
/// Use once per cdylib, at the crate root (or through [`crate::export_fmu!`]).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::__export_module! {
            __fmi2_exports: $model, fmi2::Fmi2, fopid_fmu_model_description, fopid_fmu_documentation;

            #[no_mangle]
            pub unsafe extern "C" fn fopid_fmu_model_identifier(buffer: *mut c_char, size: usize) -> usize {
                let text = <M as $crate::Model>::MODEL_IDENTIFIER;
                // SAFETY: the caller passes `size` writable bytes or NULL.
                unsafe { $crate::ffi::copy_text(text, buffer, size) }
            }

            $crate::__c_functions! {
                fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE() -> *const c_char = c"default".as_ptr();
                fmi2GetVersion: fmi2GetVersionTYPE() -> *const c_char = c"2.0".as_ptr();
                fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status = a::set_debug_logging::<M, V>(c, Func::SetDebugLogging, on != fmi2False, n, cats);
                fmi2Instantiate: fmi2InstantiateTYPE(name: fmi2String, kind: fmi2Type, guid: fmi2String, resources: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component = e::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on);
                fmi2FreeInstance: fmi2FreeInstanceTYPE(c: fmi2Component) -> () = a::free_instance::<M, V>(c);
                fmi2SetupExperiment: fmi2SetupExperimentTYPE(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real, start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status = a::experiment::<M, V, _>(c, Func::SetupExperiment, tol_defined, tol, start, stop_defined, stop, |b| b != fmi2False, false);
                fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE(c: fmi2Component) -> fmi2Status = a::enter_initialization_mode::<M, V>(c, Func::EnterInitializationMode);
                fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE(c: fmi2Component) -> fmi2Status = a::exit_initialization_mode::<M, V>(c, Func::ExitInitializationMode);
                fmi2Terminate: fmi2TerminateTYPE(c: fmi2Component) -> fmi2Status = a::terminate::<M, V>(c, Func::Terminate);
                fmi2Reset: fmi2ResetTYPE(c: fmi2Component) -> fmi2Status = a::reset::<M, V>(c, Func::Reset);
                fmi2GetReal: fmi2GetRealTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status = a::get::<M, V, _>(c, Func::GetReal, VarType::Real, vr, n, v, n, cv::to_real);
                fmi2GetInteger: fmi2GetIntegerTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status = a::get::<M, V, _>(c, Func::GetInteger, VarType::Integer, vr, n, v, n, cv::to_integer);
                fmi2GetBoolean: fmi2GetBooleanTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status = a::get::<M, V, _>(c, Func::GetBoolean, VarType::Boolean, vr, n, v, n, cv::to_boolean);
                fmi2GetString: fmi2GetStringTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status = a::absent_type::<M, V>(c, Func::GetString, "String", vr, n);
                fmi2SetReal: fmi2SetRealTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status = a::set::<M, V, _>(c, Func::SetReal, VarType::Real, vr, n, v, n, $crate::Value::Real);
                fmi2SetInteger: fmi2SetIntegerTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status = a::set::<M, V, _>(c, Func::SetInteger, VarType::Integer, vr, n, v, n, $crate::Value::Integer);
                fmi2SetBoolean: fmi2SetBooleanTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status = a::set::<M, V, _>(c, Func::SetBoolean, VarType::Boolean, vr, n, v, n, cv::from_boolean);
                fmi2SetString: fmi2SetStringTYPE(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status = a::absent_type::<M, V>(c, Func::SetString, "String", vr, n);
                fmi2GetFMUstate: fmi2GetFMUstateTYPE(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status = a::get_fmu_state::<M, V>(c, Func::GetFMUstate, s);
                fmi2SetFMUstate: fmi2SetFMUstateTYPE(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status = a::set_fmu_state::<M, V>(c, Func::SetFMUstate, s);
                fmi2FreeFMUstate: fmi2FreeFMUstateTYPE(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status = a::free_fmu_state::<M, V>(c, Func::FreeFMUstate, s);
                fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status = a::serialized_fmu_state_size::<M, V>(c, Func::SerializedFMUstateSize, s, size);
                fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE(c: fmi2Component, s: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status = a::serialize_fmu_state::<M, V>(c, Func::SerializeFMUstate, s, bytes as *mut u8, size);
                fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE(c: fmi2Component, bytes: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status = a::deserialize_fmu_state::<M, V>(c, Func::DeSerializeFMUstate, bytes as *const u8, size, s);
                fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE(c: fmi2Component, _u: *const fmi2ValueReference, _nu: usize, _k: *const fmi2ValueReference, _nk: usize, _dk: *const fmi2Real, _du: *mut fmi2Real) -> fmi2Status = a::decline::<M, V>(c, Func::GetDirectionalDerivative);
                fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize, _order: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status = a::decline::<M, V>(c, Func::SetRealInputDerivatives);
                fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize, _order: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status = a::decline::<M, V>(c, Func::GetRealOutputDerivatives);
                fmi2DoStep: fmi2DoStepTYPE(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status = e::do_step::<M>(c, t, h, no_prior);
                fmi2CancelStep: fmi2CancelStepTYPE(c: fmi2Component) -> fmi2Status = a::decline::<M, V>(c, Func::CancelStep);
                fmi2GetStatus: fmi2GetStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status = e::status_query::<M, _>(c, Func::GetStatus, kind, v, |_, _| None);
                fmi2GetRealStatus: fmi2GetRealStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status = e::status_query::<M, _>(c, Func::GetRealStatus, kind, v, |t, k| (k == fmi2StatusKind::fmi2LastSuccessfulTime).then_some(t));
                fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status = e::status_query::<M, _>(c, Func::GetIntegerStatus, kind, v, |_, _| None);
                fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status = e::status_query::<M, _>(c, Func::GetBooleanStatus, kind, v, |_, k| (k == fmi2StatusKind::fmi2Terminated).then_some(fmi2False));
                fmi2GetStringStatus: fmi2GetStringStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status = e::status_query::<M, _>(c, Func::GetStringStatus, kind, v, |_, _| None);
            }
        }
    };
}
