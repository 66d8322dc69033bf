//! What to simulate, as typed values: no text to parse and no command-line words (a CLI maps
//! its flags to these).

use std::fmt;

use crate::{LogLevel, Signal};

/// The coupling algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Sequential: each component sees the outputs of those stepped before it at t + h.
    #[default]
    GaussSeidel,
    /// Parallel: every component sees the outputs at t (one step of delay on every link).
    Jacobi,
}

/// `component.variable`: a variable of one component of the system.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct VariableName {
    pub component: String,
    pub variable: String,
}

impl VariableName {
    pub fn new(component: impl Into<String>, variable: impl Into<String>) -> Self {
        VariableName {
            component: component.into(),
            variable: variable.into(),
        }
    }

    /// Splits `component.variable` at the first dot (variable names may contain dots
    /// themselves); `None` unless both halves are non-empty.
    pub fn from_qualified(text: &str) -> Option<VariableName> {
        match text.split_once('.') {
            Some((c, v)) if !c.is_empty() && !v.is_empty() => Some(VariableName::new(c, v)),
            _ => None,
        }
    }
}

impl fmt::Display for VariableName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.component, self.variable)
    }
}

/// A typed start value or parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

/// A start value or parameter for one variable, applied before initialization (after the
/// system's own parameter bindings, so it wins).
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    pub variable: VariableName,
    pub value: Value,
}

impl Assignment {
    pub fn new(variable: VariableName, value: Value) -> Self {
        Assignment { variable, value }
    }

    /// `component.variable` = a Real value.
    pub fn real(component: &str, variable: &str, value: f64) -> Self {
        Self::new(VariableName::new(component, variable), Value::Real(value))
    }

    /// `component.variable` = an Integer value.
    pub fn integer(component: &str, variable: &str, value: i64) -> Self {
        Self::new(
            VariableName::new(component, variable),
            Value::Integer(value),
        )
    }

    /// `component.variable` = a Boolean value.
    pub fn boolean(component: &str, variable: &str, value: bool) -> Self {
        Self::new(
            VariableName::new(component, variable),
            Value::Boolean(value),
        )
    }
}

/// What an external signal drives.
#[derive(Debug, Clone, PartialEq)]
pub enum InputTarget {
    /// A component's Real input that no connection drives.
    Variable(VariableName),
    /// A system input connector: every component input it is connected to.
    Connector(String),
}

impl fmt::Display for InputTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputTarget::Variable(v) => v.fmt(f),
            InputTarget::Connector(c) => f.write_str(c),
        }
    }
}

/// An external signal and what it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub target: InputTarget,
    pub signal: Signal,
}

impl Input {
    pub fn new(target: InputTarget, signal: Signal) -> Self {
        Input { target, signal }
    }
}

/// Default bound on the number of communication steps of one run (10^10: hours of stepping even
/// for the cheapest system). Memory does not grow with the step count when rows are streamed;
/// the bound catches a stop time or step size off by orders of magnitude.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000_000;

/// Largest bound [`SimulationOptions::max_steps`] may be raised to: 2^53, up to which the step
/// counter, kept as a float, is exact.
pub const MAX_STEPS_LIMIT: u64 = 1 << 53;

/// What to simulate and how. `None` fields take the system's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Start time; default the SSD's DefaultExperiment startTime, else 0.
    pub start: Option<f64>,
    /// Stop time; default the SSD's stopTime, else the smallest FMU DefaultExperiment stopTime.
    pub stop: Option<f64>,
    /// Communication step; default the SSD's OSP FixedStepAlgorithm baseStepSize, else the
    /// smallest FMU DefaultExperiment stepSize.
    pub step: Option<f64>,
    pub algorithm: Algorithm,
    /// Start values and parameters, applied in order after the SSD's bindings.
    pub parameters: Vec<Assignment>,
    /// External signals for undriven inputs.
    pub inputs: Vec<Input>,
    /// Variables to record (Real); default every Real output.
    pub record: Option<Vec<VariableName>>,
    /// Log level for this run; default: leave the components' level as it is.
    pub log_level: Option<LogLevel>,
    /// A run needing more communication steps is refused before it starts (at most
    /// [`MAX_STEPS_LIMIT`]).
    pub max_steps: u64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            start: None,
            stop: None,
            step: None,
            algorithm: Algorithm::default(),
            parameters: Vec::new(),
            inputs: Vec::new(),
            record: None,
            log_level: None,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}
