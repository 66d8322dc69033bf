//! The FMI 3.0 functions whose arguments differ from FMI 2.0's, as generic Rust functions
//! instantiated for a model by [`crate::export_fmi3!`] (the others are [`crate::api`]'s):
//! instantiation and doStep.
//!
//! # Safety (all functions)
//! The caller keeps the FMI 3.0 calling contract for pointer arguments: an array argument
//! with length `n` is NULL or points to `n` valid elements, a string is NULL or
//! NUL-terminated, output pointers are NULL or writable, and the callback functions are valid
//! for the instance's life. `fmi3Instance` and `fmi3FMUState` need no trust: they are looked
//! up in the layer's registries before use. Boolean arrays are read as bytes (non-zero is
//! true), so a host byte other than 0 or 1 is not undefined behaviour.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ptr;

use fmi_abi::fmi3::state_machine::Func;
use fmi_abi::fmi3::*;
use fmi_abi::KnownStatus;

use super::Fmi3;
use crate::barrier::{self, run};
use crate::ffi::text;
use crate::version::FmiVersion;
use crate::{Model, ModelError};

pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    environment: fmi3InstanceEnvironment,
    log: Option<fmi3LogMessageCallback>,
    _intermediate_update: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    // SAFETY: strings are NULL or NUL-terminated (calling contract).
    let name = unsafe { text(instance_name) };
    let empty_name = name.as_deref().is_some_and(|n| n.trim().is_empty());
    barrier::instantiate::<M, Fmi3>(
        Func::InstantiateCoSimulation,
        name,
        // SAFETY: as above.
        unsafe { text(instantiation_token) },
        log,
        environment,
        logging_on,
        || {
            if empty_name {
                return Err("instanceName is empty".into());
            }
            if event_mode_used {
                return Err(
                    "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false)"
                        .into(),
                );
            }
            if n_required_intermediate_variables > 0 {
                let first = if required_intermediate_variables.is_null() {
                    "NULL".to_string()
                } else {
                    // SAFETY: non-NULL with at least one element (contract).
                    unsafe { *required_intermediate_variables }.to_string()
                };
                return Err(format!(
                    "{n_required_intermediate_variables} requiredIntermediateVariables (first: {first}), but no variable of this FMU has intermediateUpdate = true"
                ));
            }
            Ok(())
        },
    )
}

/// fmi3InstantiateModelExchange and fmi3InstantiateScheduledExecution: NULL with the reason.
pub unsafe fn instantiate_other(
    func: Func,
    environment: fmi3InstanceEnvironment,
    log: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    barrier::instantiating(|| {
        let reason = Fmi3::not_provided(func).unwrap_or("not provided");
        // SAFETY: the host's callback for this call (contract).
        unsafe {
            crate::instance::log_to::<Fmi3>(
                log,
                environment,
                c"",
                KnownStatus::Error,
                crate::log_categories::ERROR,
                &format!("{}: {reason}", func.c_name()),
            )
        };
        ptr::null_mut()
    })
}

/// One step; the four output arguments are written whenever they can be: no event handling,
/// no termination, no early return, and the end of the last successful step.
pub unsafe fn do_step<M: Model>(
    i: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    run::<M, Fmi3>(i, Func::DoStep, |inst| {
        inst.log_call(|| {
            format!("fmi3DoStep(currentCommunicationPoint={current_communication_point}, communicationStepSize={communication_step_size})")
        });
        for (null, name) in [
            (event_handling_needed.is_null(), "eventHandlingNeeded"),
            (terminate_simulation.is_null(), "terminateSimulation"),
            (early_return.is_null(), "earlyReturn"),
            (last_successful_time.is_null(), "lastSuccessfulTime"),
        ] {
            if null {
                return Err(ModelError::error(format!(
                    "output argument `{name}` is NULL"
                )));
            }
        }
        let outcome = inst.do_step(current_communication_point, communication_step_size);
        // SAFETY: the four output pointers are non-NULL (checked) and writable (contract).
        unsafe {
            *event_handling_needed = false;
            *terminate_simulation = false;
            *early_return = false;
            *last_successful_time = inst.core.time;
        }
        outcome?;
        Ok(KnownStatus::OK)
    })
}
