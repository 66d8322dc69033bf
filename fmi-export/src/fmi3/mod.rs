//! The FMI 3.0 co-simulation front end: [`Fmi3`] (`fmi_abi`'s, with the statuses and the
//! co-simulation state table) and its differences from FMI 2.0 (the plain logger, typed
//! variables, the independent variable `time`, what its description writes differently), the
//! C argument decoding ([`entry`]) and [`crate::export_fmi3!`], which emits all 75 functions
//! of `fmi3Functions.h` (FMPy resolves every one when it loads a binary): the provided ones
//! over the shared instance, the others from one table of what this FMU does not have
//! ([`FmiVersion::not_provided`]).

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

pub mod entry;
mod export;

use std::ffi::c_void;

use fmi_abi::fmi3::state_machine::{Func, State};
pub use fmi_abi::fmi3::Fmi3;
use fmi_abi::fmi3::{fmi3LogMessageCallback, fmi3Status};
use model_description::fmi3::ModelDescription;

use crate::description::Describe;
use crate::version::{FmiVersion, LogText};
use crate::{Causality, Initial, VarType, Variable};

impl FmiVersion for Fmi3 {
    const ARRAY_NAMES: (&'static str, &'static str) = ("valueReferences", "values");
    const TIME_VARIABLE: bool = true;

    /// A discarded step leaves the instance in Step Mode at the time before the step.
    fn after_discarded_step(state: State) -> State {
        state
    }

    fn type_name(var_type: VarType) -> &'static str {
        match var_type {
            VarType::Real => "Float64",
            VarType::Integer => "Int32",
            VarType::Boolean => "Boolean",
        }
    }

    type Logger = fmi3LogMessageCallback;
    /// FMI 3.0's logger takes the finished message (not variadic) and no instance name.
    unsafe fn call_logger(logger: Self::Logger, env: *mut c_void, s: fmi3Status, t: LogText) {
        // SAFETY: the caller's contract; every text lives until the call returns.
        unsafe { logger(env, s, t.category.as_ptr(), t.message.as_ptr()) }
    }

    const SET_EXPERIMENT: Func = Func::EnterInitializationMode;
    const FREE_INSTANCE: Func = Func::FreeInstance;
    const STATE_SIZE: Func = Func::SerializedFMUStateSize;

    fn not_provided(func: Func) -> Option<&'static str> {
        use Func::*;
        Some(match func {
            InstantiateModelExchange
            | InstantiateScheduledExecution
            | ActivateModelPartition
            | EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates
            | GetNumberOfEventIndicators
            | GetNumberOfContinuousStates => {
                "this FMU implements the Co-Simulation interface only (no <ModelExchange> or <ScheduledExecution> element)"
            }
            GetDirectionalDerivative | GetAdjointDerivative => {
                "directional and adjoint derivatives are not provided (providesDirectionalDerivatives = providesAdjointDerivatives = false)"
            }
            EnterConfigurationMode | ExitConfigurationMode => {
                "this FMU has no structural parameters, hence no Configuration Mode"
            }
            GetIntervalDecimal | GetIntervalFraction | GetShiftDecimal | GetShiftFraction
            | SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal | SetShiftFraction => {
                "this FMU has no clocks"
            }
            EvaluateDiscreteStates | UpdateDiscreteStates | EnterEventMode | EnterStepMode => {
                "this FMU has no Event Mode (hasEventMode = false)"
            }
            GetNumberOfVariableDependencies | GetVariableDependencies => {
                "per-element dependencies are not provided (providesPerElementDependencies = false); the ModelStructure lists every dependency"
            }
            GetOutputDerivatives => "output derivatives are not provided (maxOutputDerivativeOrder = 0)",
            _ => return None,
        })
    }
}

impl Describe for Fmi3 {
    const ERROR_STATUSES: &'static str = "fmi3Error or fmi3Fatal";
    const CONVENTIONS_HTML: &'static str = "<li>Calls are checked against the co-simulation state machine of FMI 3.0; a call in the wrong state returns fmi3Error, is logged under <code>logStatusError</code> and, as the standard says, leaves the instance in Terminated (leave it with fmi3Reset or fmi3SetFMUState).</li>\n<li>No Event Mode (<code>hasEventMode=false</code>): instantiate with <code>eventModeUsed=false</code>; after fmi3ExitInitializationMode the FMU is in Step Mode. fmi3DoStep never requests event handling, termination or an early return, and sets <code>lastSuccessfulTime</code> to the end of the last successful step.</li>\n<li><code>nValues</code> different from the number of value references (all variables are scalars) returns fmi3Error. Typed get/set exist for Float64, Int32 and Boolean; the other types have no variables (a call with value references returns fmi3Error naming the variable's real type).</li>";

    type Description = ModelDescription;

    /// FMI 3.0 gives inputs initial="exact" (FMI 2.0 gives them none).
    fn initial(var: &Variable) -> Option<Initial> {
        match var.causality {
            Causality::Input => Some(Initial::Exact),
            _ => var.effective_initial(),
        }
    }

    /// FMI 3.0 names the ModelStructure's variables by value reference.
    fn unknown_key(variables: &[Variable], position: usize) -> u32 {
        variables[position].value_reference
    }
}

crate::description::typed!(model_description::fmi3 {
    variable: Variable,
    real: Float(FloatVariable),
    integer: IntegerVariable::new(model_description::fmi3::ValueType::Int32, None),
    display_unit: { inverse: false },
    unknown: value_reference,
    derivatives: continuous_state_derivatives,
});
