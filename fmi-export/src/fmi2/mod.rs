//! The FMI 2.0 front end: [`Fmi2`] (`fmi_abi`'s, with the statuses and the state table of
//! FMI 2.0.4 section 4.2.4) and its differences from FMI 3.0 (the variadic logger, the type
//! names, what its description writes differently), the C argument decoding of the 34
//! functions ([`entry`]) and [`crate::export_fmi2!`].

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

pub mod entry;
mod export;

use std::ffi::c_void;

use fmi_abi::fmi2::state_machine::{Func, Mode};
pub use fmi_abi::fmi2::Fmi2;
use fmi_abi::fmi2::{fmi2CallbackLogger, fmi2Status};
use model_description::ModelDescription;

use crate::description::Describe;
use crate::version::{FmiVersion, LogText};
use crate::{Initial, VarType, Variable};

impl FmiVersion for Fmi2 {
    const ARRAY_NAMES: (&'static str, &'static str) = ("vr", "value");
    const TIME_VARIABLE: bool = false;

    fn after_discarded_step(_: Mode) -> Mode {
        Mode::StepFailed
    }

    fn type_name(var_type: VarType) -> &'static str {
        var_type.name()
    }

    type Logger = fmi2CallbackLogger;
    /// The logger is C-variadic: the format is "%s" and the message its argument, so that no
    /// text of the FMU's is ever read as a format.
    unsafe fn call_logger(logger: Self::Logger, env: *mut c_void, s: fmi2Status, t: LogText) {
        // SAFETY: the caller's contract; every text lives until the call returns.
        unsafe {
            logger(
                env,
                t.instance.as_ptr(),
                s,
                t.category.as_ptr(),
                c"%s".as_ptr(),
                t.message.as_ptr(),
            )
        }
    }

    const SET_EXPERIMENT: Func = Func::SetupExperiment;
    const FREE_INSTANCE: Func = Func::FreeInstance;
    const STATE_SIZE: Func = Func::SerializedFMUstateSize;

    fn not_provided(func: Func) -> Option<&'static str> {
        Some(match func {
            Func::GetDirectionalDerivative => {
                "directional derivatives are not provided (providesDirectionalDerivative=\"false\"); the output is not written"
            }
            Func::SetRealInputDerivatives => {
                "this FMU cannot interpolate inputs (canInterpolateInputs=\"false\"): inputs are held constant over each step"
            }
            Func::GetRealOutputDerivatives => {
                "output derivatives are not provided (maxOutputDerivativeOrder=\"0\"); the output is not written"
            }
            // Only meaningful while an asynchronous step is pending (fmi2DoStep returned
            // fmi2Pending), which never happens here: doStep is synchronous.
            Func::CancelStep => {
                "no asynchronous step is pending (fmi2DoStep is synchronous and never returns fmi2Pending): nothing to cancel"
            }
            _ => return None,
        })
    }
}

impl Describe for Fmi2 {
    const ERROR_STATUSES: &'static str = "fmi2Error";
    const CONVENTIONS_HTML: &'static str = "<li>Calls are checked against the state machine of FMI 2.0.4 section 4.2.4; a call in the wrong state returns fmi2Error, is logged under <code>logStatusError</code> and puts the instance into the error state (leave it with fmi2Reset or fmi2SetFMUstate).</li>\n<li>fmi2GetStatus, fmi2GetIntegerStatus and fmi2GetStringStatus return fmi2Discard (doStep is synchronous); fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi2GetBooleanStatus(fmi2Terminated) are answered.</li>";

    type Description = ModelDescription;

    /// The declared `initial` (the derive writes the causality's default explicitly).
    fn initial(var: &Variable) -> Option<Initial> {
        var.initial
    }

    /// FMI 2.0 names the ModelStructure's variables by 1-based index.
    fn unknown_key(_: &[Variable], position: usize) -> u32 {
        position as u32 + 1
    }

    /// No event indicators, and the layer never calls the host's memory functions.
    fn finish(md: &mut ModelDescription) {
        md.number_of_event_indicators = Some(0);
        if let Some(cs) = md.co_simulation.as_mut() {
            cs.can_not_use_memory_management_functions = true;
        }
    }
}

crate::description::typed!(model_description {
    variable: ScalarVariable,
    real: Real(RealVariable),
    integer: IntegerVariable::default(),
    display_unit: {},
    unknown: index,
    derivatives: derivatives,
});
