//! The data model: one Rust type per element of the FMI 3.0 `fmiModelDescription` schema that
//! a co-simulation FMU of this project (or a similar one) uses.
//!
//! Attributes with a schema default (`causality="local"`, the capability flags) are plain
//! fields holding the default; attributes whose absence means something are `Option`s.
//! `variability` is an `Option` because its default depends on the type and the causality
//! ([`Variable::effective_variability`]); `initial` likewise ([`Variable::effective_initial`]).

/// `variableNamingConvention`: the same attribute as in FMI 2.0.
pub use crate::vocabulary::VariableNamingConvention as NamingConvention;
// The enumerations are those of FMI 2.0, `Causality` with FMI 3.0's `structuralParameter`.
pub use crate::vocabulary::{Causality, DependencyKind, Initial, ValueType, Variability};
// These elements are the same in both versions.
pub use crate::common::{
    BaseUnit, BooleanVariable, DefaultExperiment, LogCategory, StringVariable, UnitDefinition,
};

crate::common::model_description! {
    /// Root element `fmiModelDescription` (FMI 3.0).
    fmi_version: "3.0",
    token: instantiation_token = "instantiationToken",
    variable: Variable,
    read: super::read::read_root,
    own: {
        /// Present when the file has a `<ModelExchange>` element (only its identifier is kept).
        model_exchange_identifier: Option<String>,
        /// Present when the file has a `<ScheduledExecution>` element (only its identifier is
        /// kept).
        scheduled_execution_identifier: Option<String>,
    }
}

impl ModelDescription {
    /// The variable with this value reference, if any (value references are unique in 3.0).
    pub fn variable_by_reference(&self, value_reference: u32) -> Option<&Variable> {
        self.model_variables
            .iter()
            .find(|v| v.value_reference == value_reference)
    }
}

crate::common::element! {
    /// `<CoSimulation>` with its capabilities (schema defaults: false, 0, absent).
    CoSimulation {
        model_identifier: String = "modelIdentifier",
        needs_execution_tool: bool = "needsExecutionTool" or false,
        can_be_instantiated_only_once_per_process: bool =
            "canBeInstantiatedOnlyOncePerProcess" or false,
        can_get_and_set_fmu_state: bool = "canGetAndSetFMUState" or false,
        can_serialize_fmu_state: bool = "canSerializeFMUState" or false,
        provides_directional_derivatives: bool = "providesDirectionalDerivatives" or false,
        provides_adjoint_derivatives: bool = "providesAdjointDerivatives" or false,
        provides_per_element_dependencies: bool = "providesPerElementDependencies" or false,
        can_handle_variable_communication_step_size: bool =
            "canHandleVariableCommunicationStepSize" or false,
        fixed_internal_step_size: Option<f64> = "fixedInternalStepSize",
        max_output_derivative_order: u32 = "maxOutputDerivativeOrder" or 0,
        recommended_intermediate_input_smoothness: i32 =
            "recommendedIntermediateInputSmoothness" or 0,
        provides_intermediate_update: bool = "providesIntermediateUpdate" or false,
        might_return_early_from_do_step: bool = "mightReturnEarlyFromDoStep" or false,
        can_return_early_after_intermediate_update: bool =
            "canReturnEarlyAfterIntermediateUpdate" or false,
        has_event_mode: bool = "hasEventMode" or false,
        provides_evaluate_discrete_states: bool = "providesEvaluateDiscreteStates" or false,
    }
    /// The element with this modelIdentifier and every capability at its default (off).
    new(model_identifier: impl Into<String>);
}

/// `UnitDefinitions/Unit`.
pub type Unit = UnitDefinition<DisplayUnit>;

crate::common::element! {
    /// `Unit/DisplayUnit`: FMI 2.0's attributes and `inverse`.
    DisplayUnit {
        name: String = "name",
        factor: f64 = "factor" or 1.0,
        offset: f64 = "offset" or 0.0,
        inverse: bool = "inverse" or false,
    }
}

crate::common::element! {
    /// One element of `ModelVariables` (`<Float64>`, `<Int32>`, `<Boolean>`, ...). Array
    /// variables (`<Dimension>` children) are not represented; the reader rejects them with a
    /// clear error.
    Variable {
        name: String = "name",
        value_reference: u32 = "valueReference",
        description: Option<String> = "description",
        /// Default `local`.
        causality: Causality = "causality" default Causality::Local,
        /// Absent: the default of the type and causality ([`Variable::effective_variability`]).
        variability: Option<Variability> = "variability",
        /// Absent: the default of the causality/variability combination. Written after the
        /// type's `declaredType`.
        initial: Option<Initial> = "initial",
        can_handle_multiple_set_per_time_instant: Option<bool> =
            "canHandleMultipleSetPerTimeInstant",
        intermediate_update: Option<bool> = "intermediateUpdate",
        /// The type element with its type-specific attributes.
        value: VariableValue,
    }
    /// A local variable with no description and default variability and initial.
    new(name: impl Into<String>, value_reference: u32, value: VariableValue);
}

impl Variable {
    /// The variable's type (the element name).
    pub fn value_type(&self) -> ValueType {
        self.value.value_type()
    }

    /// The variability in force: the attribute, or the standard's default: `fixed` for
    /// parameters, `continuous` for floating-point variables, else `discrete`.
    pub fn effective_variability(&self) -> Variability {
        let default = match self.causality {
            Causality::Parameter
            | Causality::CalculatedParameter
            | Causality::StructuralParameter => Variability::Fixed,
            _ if self.value_type().is_float() => Variability::Continuous,
            _ => Variability::Discrete,
        };
        self.variability.unwrap_or(default)
    }

    /// The `initial` in force: the attribute, or the default of the combination (FMI 3.0
    /// "Definition of initial" table). `None` where the combination takes no `initial`
    /// (independent) or is not allowed.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial.or_else(|| {
            crate::fmi3::validate::allowed_initials(self.causality, self.effective_variability())
                .and_then(|allowed| allowed.first().copied())
        })
    }

    /// Whether the type element carries a start value.
    pub fn has_start(&self) -> bool {
        self.value.has_start()
    }
}

/// The type element of a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableValue {
    /// `<Float32>` or `<Float64>` (`single` says which; values are held as f64, exactly for
    /// Float32).
    Float(FloatVariable),
    /// `<Int8>` ... `<UInt64>`; values held as i128, which contains every one of them.
    Integer(IntegerVariable),
    Boolean(BooleanVariable),
    String(StringVariable),
}

/// An empty Float64 element.
impl Default for VariableValue {
    fn default() -> Self {
        VariableValue::float64(None)
    }
}

impl VariableValue {
    pub fn value_type(&self) -> ValueType {
        match self {
            VariableValue::Float(f) if f.single => ValueType::Float32,
            VariableValue::Float(_) => ValueType::Float64,
            VariableValue::Integer(i) => i.value_type,
            VariableValue::Boolean(_) => ValueType::Boolean,
            VariableValue::String(_) => ValueType::String,
        }
    }

    pub fn has_start(&self) -> bool {
        match self {
            VariableValue::Float(v) => v.start.is_some(),
            VariableValue::Integer(v) => v.start.is_some(),
            VariableValue::Boolean(v) => v.start.is_some(),
            VariableValue::String(v) => v.start.is_some(),
        }
    }

    /// A Float64 element with this start value and nothing else.
    pub fn float64(start: Option<f64>) -> Self {
        VariableValue::Float(FloatVariable {
            start,
            ..Default::default()
        })
    }
}

crate::common::element! {
    /// `<Float32>` / `<Float64>`.
    FloatVariable {
        /// `true` for `<Float32>`.
        single: bool,
        declared_type: Option<String> = "declaredType",
        quantity: Option<String> = "quantity",
        unit: Option<String> = "unit",
        display_unit: Option<String> = "displayUnit",
        relative_quantity: Option<bool> = "relativeQuantity",
        unbounded: Option<bool> = "unbounded",
        min: Option<f64> = "min",
        max: Option<f64> = "max",
        nominal: Option<f64> = "nominal",
        start: Option<f64> = "start",
        /// Value reference of the variable this one is the derivative of.
        derivative: Option<u32> = "derivative",
        reinit: Option<bool> = "reinit",
    }
}

crate::common::element! {
    /// `<Int8>` ... `<UInt64>`.
    IntegerVariable {
        /// Which of them (not an attribute: the element name).
        value_type: ValueType,
        declared_type: Option<String> = "declaredType",
        quantity: Option<String> = "quantity",
        min: Option<i128> = "min",
        max: Option<i128> = "max",
        start: Option<i128> = "start",
    }
    /// An integer element of this type with nothing but the start value.
    new(value_type: ValueType, start: Option<i128>);
}

/// `<ModelStructure>`: the ordered lists of unknowns, by value reference.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub continuous_state_derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub event_indicators: Vec<Unknown>,
}

crate::common::element! {
    /// `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>` or `<EventIndicator>`.
    Unknown {
        value_reference: u32 = "valueReference",
        /// `None`: attribute absent (may depend on every known); `Some(vec![])`: on none.
        dependencies: Option<Vec<u32>> = "dependencies",
        dependencies_kind: Option<Vec<DependencyKind>> = "dependenciesKind",
    }
}

impl Unknown {
    /// An unknown with an explicit (possibly empty) dependency list and no kinds.
    pub fn with_dependencies(value_reference: u32, dependencies: Vec<u32>) -> Self {
        Unknown {
            value_reference,
            dependencies: Some(dependencies),
            ..Default::default()
        }
    }
}
