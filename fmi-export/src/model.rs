//! The model trait and its errors.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::{UnitDecl, Value, Variable, Variables};

/// `<DefaultExperiment>` of the model description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Text about the model for the model description and the documentation page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// One sentence, the model description's `description`.
    pub description: &'static str,
    /// HTML fragment explaining the step semantics (goes into documentation/index.html).
    pub semantics_html: &'static str,
    pub default_experiment: DefaultExperiment,
}

/// How bad a [`ModelError`] is; the front end maps it to the FMI status of the same name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// The call did what it was asked and the result is usable, with a remark.
    Warning,
    /// The call did not do what it was asked (a set: nothing changed; a step: not taken, the
    /// instance is where the last successful step left it); the host may retry otherwise.
    Discard,
    /// The instance cannot go on; it can be reset or given a saved state.
    Error,
    /// The model's memory is beyond repair; only freeing the instance is allowed.
    Fatal,
}

/// A model's answer to a call it did not simply complete: a status and a message naming the
/// offending variable or value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError {
    pub status: Status,
    pub message: String,
}

impl ModelError {
    pub fn new(status: Status, message: impl Into<String>) -> Self {
        ModelError {
            status,
            message: message.into(),
        }
    }
    pub fn warning(message: impl Into<String>) -> Self {
        Self::new(Status::Warning, message)
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Self::new(Status::Discard, message)
    }
    pub fn error(message: impl Into<String>) -> Self {
        Self::new(Status::Error, message)
    }
    pub fn fatal(message: impl Into<String>) -> Self {
        Self::new(Status::Fatal, message)
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ModelError {}

/// A co-simulation model. Its variables are declared with `#[derive(Variables)]`; the front
/// end applies the start values through the setters, checks type, phase and finiteness of
/// every value before a setter runs, and keeps the time (so `do_step` is only called with
/// h > 0 and t continuing the previous step).
pub trait Model: Variables + Clone + Serialize + DeserializeOwned + Send + 'static {
    /// `modelIdentifier` and `modelName`; the binary is `<MODEL_IDENTIFIER>.so`.
    const MODEL_IDENTIFIER: &'static str;

    /// The units the variables name (only those used are written).
    const UNITS: &'static [UnitDecl] = &[];

    fn info() -> ModelInfo;

    /// The model before any start value is applied (fields that are no variables at their
    /// initial values; variables arbitrary, the start values follow).
    fn new() -> Self;

    /// Called before `value` is stored into `var` (type, phase and finiteness already checked):
    /// the place for range checks that must fail at the set rather than at initialization.
    #[inline]
    fn check_set(&self, _var: &'static Variable, _value: Value) -> Result<(), ModelError> {
        Ok(())
    }

    /// Leaves initialization at `start_time`: validate parameters, compute calculated values
    /// and outputs. Also run on a clone to answer gets in initialization mode.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError>;

    /// The relative tolerance an importer gives with the experiment (FMI 2.0's
    /// SetupExperiment, FMI 3.0's EnterInitializationMode, when toleranceDefined): a model
    /// with a solver uses it ([`crate::ode`]), the others ignore it.
    fn set_experiment_tolerance(&mut self, _relative: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advances from `t` over the communication step `(t, t + h]`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError>;

    /// Called on a model restored from serialized bytes (checksum and format already checked):
    /// reject any field a set or initialization would not have produced. `current` is the
    /// receiving instance's model as it is (built by this library from checked values): a model
    /// whose derived data is costly to recompute may compare against it when the parameters are
    /// the same, instead of recomputing.
    fn check_restored(&self, _current: &Self) -> Result<(), ModelError> {
        Ok(())
    }
}

/// Checks every variable's value of `model` as a set would (finite Reals, then
/// [`Model::check_set`]): the first step of validating a restored state, before the model's own
/// [`Model::check_restored`]. Outputs and calculated values pass through `check_set` too; a
/// model's `check_set` accepts whatever it computes itself.
pub fn check_values<M: Model>(model: &M) -> Result<(), ModelError> {
    for var in M::VARIABLES {
        let Some(value) = model.get_value(var.value_reference, var.var_type) else {
            continue;
        };
        if !value.is_finite() {
            return Err(ModelError::error(format!(
                "{} = {value} is not a finite number",
                var.name
            )));
        }
        model.check_set(var, value)?;
    }
    Ok(())
}

/// Messages of the front end's own checks (NULL arguments, wrong phase, ...) are errors.
impl<S: Into<String>> From<S> for ModelError {
    fn from(message: S) -> Self {
        ModelError::error(message)
    }
}

/// `M::new()` with every start value a host may set after instantiation applied: the model a new
/// instance holds, and so the one a model's own tests start from when they call
/// [`Model::exit_initialization`] and [`Model::do_step`] directly.
pub fn with_start_values<M: Model>() -> Result<M, ModelError> {
    let mut model = M::new();
    for var in M::VARIABLES {
        if !var.settable_in(crate::Phase::Instantiated) {
            continue;
        }
        if let Some(start) = var.start_value() {
            if !model.set_value(var.value_reference, start) {
                return Err(ModelError::fatal(format!(
                    "internal error: the start value of `{}` cannot be set",
                    var.name
                )));
            }
        }
    }
    Ok(model)
}
