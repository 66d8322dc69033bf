//! What the master knows about a component's model, independent of the FMI version.
//!
//! The importer translates each FMI version's model description
//! ([`crate::importer::DescriptionView::model_info`]) into a [`ModelInfo`] once, at load; the master, the system
//! checks and the CLI read only this, so they never depend on the FMI version.

use std::collections::HashMap;
use std::fmt;

pub use model_description::BaseUnit;

/// The role of a variable and when its value may change: the one vocabulary of
/// `model_description`, shared by both FMI versions (FMI 2.0 descriptions never carry
/// `structuralParameter`).
pub use model_description::{Causality, Variability};

/// The value type of a variable, in the master's terms: `Real` is FMI 2.0's Real and FMI 3.0's
/// Float64; `Integer` is FMI 2.0's Integer and FMI 3.0's Int32; everything the master cannot
/// exchange is `Other`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueKind {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
    /// A type the master does not read or write (e.g. FMI 3.0's Float32, Binary, Clock).
    Other,
}

/// The variant's name, "unsupported" for [`ValueKind::Other`].
impl fmt::Display for ValueKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueKind::Other => f.write_str("unsupported"),
            kind => fmt::Debug::fmt(kind, f),
        }
    }
}

/// One variable of a component's model.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: ValueKind,
    /// Whether the master may set it before initialization (inputs, and variables with
    /// `initial` exact or approx that are not constants), per the importer's standard.
    pub settable_at_start: bool,
    /// A Real variable's `unit` (FMI 2.0: its own, else its declared type's; FMI 3.0: its own),
    /// a name in [`ModelInfo::units`]; `None` if it states none.
    pub unit: Option<String>,
    /// A Real variable's `relativeQuantity`: unit offsets do not apply (a difference, such as a
    /// temperature step).
    pub relative_quantity: bool,
}

/// A unit of the description's `UnitDefinitions` (SI exponents, `factor` and `offset`: value in
/// SI = factor·value + offset) and its display units (display value = factor·value + offset;
/// `inverse` ones show 1/that): FMI 3.0's types, which hold FMI 2.0's units too (their display
/// units are never `inverse`).
pub use model_description::fmi3::{DisplayUnit as DisplayUnitInfo, Unit as UnitInfo};

/// A component's model as the master sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// `modelName` of the description.
    pub model_name: String,
    /// `fmiVersion` of the description, e.g. "2.0".
    pub fmi_version: String,
    variables: Vec<VariableInfo>,
    by_name: HashMap<String, usize>,
    /// DefaultExperiment stopTime, if the model states one.
    pub default_stop: Option<f64>,
    /// DefaultExperiment stepSize, if the model states one.
    pub default_step: Option<f64>,
    /// The description's `UnitDefinitions`.
    pub units: Vec<UnitInfo>,
}

impl ModelInfo {
    /// A model with these variables (a later duplicate name is ignored by the lookup).
    pub fn new(
        model_name: impl Into<String>,
        fmi_version: impl Into<String>,
        variables: Vec<VariableInfo>,
    ) -> ModelInfo {
        let mut by_name = HashMap::with_capacity(variables.len());
        for (i, v) in variables.iter().enumerate() {
            by_name.entry(v.name.clone()).or_insert(i);
        }
        ModelInfo {
            model_name: model_name.into(),
            fmi_version: fmi_version.into(),
            variables,
            by_name,
            default_stop: None,
            default_step: None,
            units: Vec::new(),
        }
    }

    /// The unit definition with this name, if any.
    pub fn unit(&self, name: &str) -> Option<&UnitInfo> {
        self.units.iter().find(|u| u.name == name)
    }

    /// The variable with this name, if any.
    pub fn variable(&self, name: &str) -> Option<&VariableInfo> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// Every variable, in the description's order.
    pub fn variables(&self) -> &[VariableInfo] {
        &self.variables
    }
}
