//! The FMI 2.0 functions whose arguments differ from FMI 3.0's, as generic Rust functions
//! instantiated for a model by [`crate::export_fmi2!`] (the others are [`crate::api`]'s):
//! instantiation, doStep and the status getters. Each decodes its C arguments and calls the shared instance through the
//! barrier (registry look-up, re-entrancy guard, state table, panics).
//!
//! # Safety (all functions)
//! The caller keeps the FMI 2.0 calling contract for pointer arguments: an array argument
//! with length `n` is NULL or points to `n` valid elements, a string is NULL or
//! NUL-terminated, output pointers are NULL or writable, and the callback functions are
//! valid for the instance's life. `fmi2Component` and `fmi2FMUstate` need no trust: they are
//! looked up in the layer's registries before use, so a foreign, freed or garbage pointer is
//! an error, never dereferenced.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]
#![allow(clippy::missing_safety_doc)]

use std::ptr;

use fmi_abi::fmi2::state_machine::Func;
use fmi_abi::fmi2::*;
use fmi_abi::KnownStatus;

use super::Fmi2;
use crate::barrier::{self, run};
use crate::ffi::text;
use crate::{Model, ModelError};

pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    // SAFETY: non-NULL, points to the host's callback structure (calling contract).
    let callbacks = unsafe { *functions };
    barrier::instantiate::<M, Fmi2>(
        Func::Instantiate,
        // SAFETY: strings are NULL or NUL-terminated (calling contract).
        unsafe { text(instance_name) },
        unsafe { text(guid) },
        callbacks.logger,
        callbacks.componentEnvironment,
        logging_on != fmi2False,
        || {
            if fmu_type == fmi2Type::fmi2CoSimulation {
                Ok(())
            } else {
                Err(format!(
                    "fmuType {} is not fmi2CoSimulation ({}): {} supports co-simulation only",
                    fmu_type.0,
                    fmi2Type::fmi2CoSimulation.0,
                    M::MODEL_IDENTIFIER
                ))
            }
        },
    )
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    run::<M, Fmi2>(c, Func::DoStep, |inst| {
        inst.log_call(|| {
            format!("fmi2DoStep(currentCommunicationPoint={current_communication_point}, communicationStepSize={communication_step_size})")
        });
        inst.do_step(current_communication_point, communication_step_size)?;
        Ok(KnownStatus::OK)
    })
}

/// The five status getters: `answer` returns Some(value) for the kinds it provides (from the
/// time of the last successful step); other kinds give fmi2Discard, as the standard asks for a
/// status the slave cannot provide. Provided are fmi2GetRealStatus(fmi2LastSuccessfulTime), the
/// end of the last successful step, and fmi2GetBooleanStatus(fmi2Terminated), always fmi2False:
/// the slave never asks to end the simulation.
pub unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    func: Func,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(f64, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    run::<M, Fmi2>(c, func, |inst| {
        let Some(kind_name) = kind.name() else {
            return Err(ModelError::error(format!(
                "fmi2StatusKind {} is not defined by the standard",
                kind.0
            )));
        };
        if value.is_null() {
            return Err(ModelError::error("value is NULL"));
        }
        match answer(inst.core.time, kind) {
            Some(v) => {
                // SAFETY: non-NULL output pointer (calling contract).
                unsafe { *value = v };
                Ok(KnownStatus::OK)
            }
            None => Ok(inst.discard(&format!(
                "{}: status kind {kind_name} is not provided (doStep is synchronous: no step is ever pending)",
                func.c_name()
            ))),
        }
    })
}
