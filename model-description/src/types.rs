//! The data model: one Rust type per element of the FMI 2.0 `fmiModelDescription` schema.
//!
//! Attributes the standard gives a default (for example `causality="local"`) are stored as plain
//! values holding that default; attributes whose absence carries meaning are `Option`s.

pub use crate::vocabulary::{
    BaseType, Causality, DependencyKind, Initial, UnknownEnumValue, Variability,
    VariableNamingConvention,
};
// These elements are the same in both versions.
pub use crate::common::{
    BaseUnit, BooleanVariable, DefaultExperiment, DisplayUnit, LogCategory, StringVariable,
    UnitDefinition,
};

crate::common::model_description! {
    /// Root element `fmiModelDescription`.
    fmi_version: "2.0",
    token: guid = "guid",
    variable: ScalarVariable,
    read: crate::read::read_root,
    own: {
        number_of_event_indicators: Option<u32> = "numberOfEventIndicators",
        model_exchange: Option<ModelExchange>,
        type_definitions: Vec<SimpleType>,
    }
}

impl ModelDescription {
    /// The variable at a 1-based ModelVariables index (as used by ModelStructure), if in range.
    pub fn variable_at(&self, index: u32) -> Option<&ScalarVariable> {
        (index as usize)
            .checked_sub(1)
            .and_then(|i| self.model_variables.get(i))
    }

    /// The 1-based ModelVariables index of the variable with this name, if any.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        self.model_variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32 + 1)
    }

    /// The modelIdentifier of the CoSimulation element, if present.
    pub fn co_simulation_model_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str())
    }

    /// The type definition with this name, if any.
    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions.iter().find(|t| t.name == name)
    }
}

crate::common::element! {
    /// `ModelExchange` element (read and written so that files describing both interfaces
    /// survive). All flags default to `false`.
    ModelExchange {
        model_identifier: String = "modelIdentifier",
        needs_execution_tool: bool = "needsExecutionTool" default false,
        completed_integrator_step_not_needed: bool =
            "completedIntegratorStepNotNeeded" default false,
        can_be_instantiated_only_once_per_process: bool =
            "canBeInstantiatedOnlyOncePerProcess" default false,
        can_not_use_memory_management_functions: bool =
            "canNotUseMemoryManagementFunctions" default false,
        can_get_and_set_fmu_state: bool = "canGetAndSetFMUstate" default false,
        can_serialize_fmu_state: bool = "canSerializeFMUstate" default false,
        provides_directional_derivative: bool = "providesDirectionalDerivative" default false,
    }
    /// The element with this modelIdentifier and every capability at its default (off).
    new(model_identifier: impl Into<String>);
}

crate::common::element! {
    /// `CoSimulation` element. All flags default to `false`, `maxOutputDerivativeOrder` to 0.
    CoSimulation {
        model_identifier: String = "modelIdentifier",
        needs_execution_tool: bool = "needsExecutionTool" default false,
        can_handle_variable_communication_step_size: bool =
            "canHandleVariableCommunicationStepSize" default false,
        can_interpolate_inputs: bool = "canInterpolateInputs" default false,
        max_output_derivative_order: u32 = "maxOutputDerivativeOrder" default 0,
        /// Spelled `canRunAsynchronuously` in the standard (sic).
        can_run_asynchronuously: bool = "canRunAsynchronuously" default false,
        can_be_instantiated_only_once_per_process: bool =
            "canBeInstantiatedOnlyOncePerProcess" default false,
        can_not_use_memory_management_functions: bool =
            "canNotUseMemoryManagementFunctions" default false,
        can_get_and_set_fmu_state: bool = "canGetAndSetFMUstate" default false,
        can_serialize_fmu_state: bool = "canSerializeFMUstate" default false,
        provides_directional_derivative: bool = "providesDirectionalDerivative" default false,
    }
    /// The element with this modelIdentifier and every capability at its default (off).
    new(model_identifier: impl Into<String>);
}

/// `UnitDefinitions/Unit`.
pub type Unit = UnitDefinition<DisplayUnit>;

/// `TypeDefinitions/SimpleType`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: SimpleTypeKind,
}

/// The single type element inside a `SimpleType`.
#[derive(Debug, Clone, PartialEq)]
pub enum SimpleTypeKind {
    Real(RealType),
    Integer(IntegerType),
    Boolean,
    String,
    Enumeration(EnumerationType),
}

impl SimpleTypeKind {
    /// The base type of this definition.
    pub fn base_type(&self) -> BaseType {
        match self {
            SimpleTypeKind::Real(_) => BaseType::Real,
            SimpleTypeKind::Integer(_) => BaseType::Integer,
            SimpleTypeKind::Boolean => BaseType::Boolean,
            SimpleTypeKind::String => BaseType::String,
            SimpleTypeKind::Enumeration(_) => BaseType::Enumeration,
        }
    }
}

crate::common::element! {
    /// `SimpleType/Real` attributes.
    RealType {
        quantity: Option<String> = "quantity",
        unit: Option<String> = "unit",
        display_unit: Option<String> = "displayUnit",
        relative_quantity: Option<bool> = "relativeQuantity",
        min: Option<f64> = "min",
        max: Option<f64> = "max",
        nominal: Option<f64> = "nominal",
        unbounded: Option<bool> = "unbounded",
    }
}

crate::common::element! {
    /// `SimpleType/Integer` attributes.
    IntegerType {
        quantity: Option<String> = "quantity",
        min: Option<i32> = "min",
        max: Option<i32> = "max",
    }
}

crate::common::element! {
    /// `SimpleType/Enumeration`.
    EnumerationType {
        quantity: Option<String> = "quantity",
        items: Vec<EnumerationItem>,
    }
}

crate::common::element! {
    /// `Enumeration/Item`.
    EnumerationItem {
        name: String = "name",
        value: i32 = "value",
        description: Option<String> = "description",
    }
}

crate::common::element! {
    /// `ModelVariables/ScalarVariable`.
    ScalarVariable {
        name: String = "name",
        value_reference: u32 = "valueReference",
        description: Option<String> = "description",
        /// Default `local`.
        causality: Causality = "causality" via crate::read::Fmi2Causality(Causality::Local),
        /// Default `continuous`.
        variability: Variability = "variability" default Variability::Continuous,
        /// Absent means "the default of the causality/variability combination"; see
        /// [`ScalarVariable::effective_initial`].
        initial: Option<Initial> = "initial",
        can_handle_multiple_set_per_time_instant: Option<bool> =
            "canHandleMultipleSetPerTimeInstant",
        /// The type element (`Real`, `Integer`, ...) with its attributes.
        value: VariableValue,
    }
    /// A local continuous variable with no description and no initial attribute.
    new(name: impl Into<String>, value_reference: u32, value: VariableValue);
}

impl ScalarVariable {
    /// The base type of the variable's type element.
    pub fn base_type(&self) -> BaseType {
        self.value.base_type()
    }

    /// The `initial` value in force: the explicit attribute, or the default of the
    /// causality/variability combination (FMI 2.0 section 2.2.7). `None` for the
    /// combinations that take no `initial` (inputs, the independent variable) and for
    /// combinations the standard forbids.
    pub fn effective_initial(&self) -> Option<Initial> {
        let case = || crate::validate::initial_case(self.causality, self.variability);
        self.initial
            .or_else(|| case().and_then(|case| case.default_initial()))
    }

    /// Whether the type element carries a `start` attribute.
    pub fn has_start(&self) -> bool {
        self.value.has_start()
    }
}

/// The type element of a `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableValue {
    Real(RealVariable),
    Integer(IntegerVariable),
    Boolean(BooleanVariable),
    String(StringVariable),
    Enumeration(EnumerationVariable),
}

/// An empty Real element.
impl Default for VariableValue {
    fn default() -> Self {
        VariableValue::Real(RealVariable::default())
    }
}

impl VariableValue {
    /// The base type (element name) of this type element.
    pub fn base_type(&self) -> BaseType {
        match self {
            VariableValue::Real(_) => BaseType::Real,
            VariableValue::Integer(_) => BaseType::Integer,
            VariableValue::Boolean(_) => BaseType::Boolean,
            VariableValue::String(_) => BaseType::String,
            VariableValue::Enumeration(_) => BaseType::Enumeration,
        }
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            VariableValue::Real(v) => v.declared_type.as_deref(),
            VariableValue::Integer(v) => v.declared_type.as_deref(),
            VariableValue::Boolean(v) => v.declared_type.as_deref(),
            VariableValue::String(v) => v.declared_type.as_deref(),
            VariableValue::Enumeration(v) => Some(v.declared_type.as_str()),
        }
    }

    /// Whether a `start` attribute is present.
    pub fn has_start(&self) -> bool {
        match self {
            VariableValue::Real(v) => v.start.is_some(),
            VariableValue::Integer(v) => v.start.is_some(),
            VariableValue::Boolean(v) => v.start.is_some(),
            VariableValue::String(v) => v.start.is_some(),
            VariableValue::Enumeration(v) => v.start.is_some(),
        }
    }
}

crate::common::element! {
    /// `ScalarVariable/Real`.
    RealVariable {
        declared_type: Option<String> = "declaredType",
        quantity: Option<String> = "quantity",
        unit: Option<String> = "unit",
        display_unit: Option<String> = "displayUnit",
        relative_quantity: Option<bool> = "relativeQuantity",
        min: Option<f64> = "min",
        max: Option<f64> = "max",
        nominal: Option<f64> = "nominal",
        unbounded: Option<bool> = "unbounded",
        start: Option<f64> = "start",
        /// 1-based ModelVariables index of the state this variable is the derivative of.
        derivative: Option<u32> = "derivative",
        reinit: Option<bool> = "reinit",
    }
}

crate::common::element! {
    /// `ScalarVariable/Integer`.
    IntegerVariable {
        declared_type: Option<String> = "declaredType",
        quantity: Option<String> = "quantity",
        min: Option<i32> = "min",
        max: Option<i32> = "max",
        start: Option<i32> = "start",
    }
}

crate::common::element! {
    /// `ScalarVariable/Enumeration` (`declaredType` is required by the standard).
    EnumerationVariable {
        declared_type: String = "declaredType",
        quantity: Option<String> = "quantity",
        min: Option<i32> = "min",
        max: Option<i32> = "max",
        start: Option<i32> = "start",
    }
}

/// `ModelStructure`: the three ordered lists of unknowns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

crate::common::element! {
    /// `Unknown` in a ModelStructure list.
    Unknown {
        /// 1-based index into ModelVariables.
        index: u32 = "index",
        /// `None`: attribute absent (may depend on all knowns); `Some(vec![])`: depends on none.
        dependencies: Option<Vec<u32>> = "dependencies",
        dependencies_kind: Option<Vec<DependencyKind>> = "dependenciesKind",
    }
    /// An unknown with no dependency information.
    new(index: u32);
}

impl Unknown {
    /// An unknown with an explicit (possibly empty) dependency list and no kinds.
    pub fn with_dependencies(index: u32, dependencies: Vec<u32>) -> Self {
        Unknown {
            dependencies: Some(dependencies),
            ..Unknown::new(index)
        }
    }
}
