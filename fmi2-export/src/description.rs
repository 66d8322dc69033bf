//! modelDescription.xml of a model: built as a typed [`ModelDescription`] from the model's
//! declarations and written by the `model-description` crate; the GUID is derived from it.

use model_description::{
    BooleanVariable, CoSimulation, DefaultExperiment, DisplayUnit, IntegerVariable, LogCategory,
    ModelDescription, RealVariable, ScalarVariable, Unit, Unknown, VariableValue,
};
use sha2::{Digest, Sha256};

use fmi_export::{Causality, Dependencies, Initial, Model, Value, VarType, Variable};

use crate::instance::LOG_CATEGORIES;

/// The GUID placeholder's value while hashing.
const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// Whether the variable is a ModelStructure/InitialUnknown (FMI 2.0 section 2.2.8).
pub fn is_initial_unknown(var: &Variable) -> bool {
    match var.causality {
        Causality::Output => matches!(
            var.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

fn real(value: Option<Value>) -> Option<f64> {
    match value {
        Some(Value::Real(x)) => Some(x),
        Some(Value::Integer(x)) => Some(f64::from(x)),
        _ => None,
    }
}

fn integer(value: Option<Value>) -> Option<i32> {
    match value {
        Some(Value::Integer(x)) => Some(x),
        _ => None,
    }
}

fn scalar_variable(v: &Variable) -> ScalarVariable {
    let text = |s: Option<&str>| s.map(str::to_string);
    let value = match v.var_type {
        VarType::Real => VariableValue::Real(RealVariable {
            quantity: text(v.quantity),
            unit: text(v.unit),
            display_unit: text(v.display_unit),
            min: real(v.min),
            max: real(v.max),
            start: real(v.start_value()),
            ..Default::default()
        }),
        VarType::Integer => VariableValue::Integer(IntegerVariable {
            quantity: text(v.quantity),
            min: integer(v.min),
            max: integer(v.max),
            start: integer(v.start_value()),
            ..Default::default()
        }),
        VarType::Boolean => VariableValue::Boolean(BooleanVariable {
            start: match v.start_value() {
                Some(Value::Boolean(b)) => Some(b),
                _ => None,
            },
            ..Default::default()
        }),
    };
    let mut sv = ScalarVariable::new(v.name, v.value_reference, value);
    sv.description = (!v.description.is_empty()).then(|| v.description.to_string());
    sv.causality = v.causality;
    sv.variability = v.variability;
    sv.initial = v.initial;
    sv
}

/// An Unknown with its dependencies as sorted 1-based indices. The names were checked when
/// the model was compiled; a name not found (impossible for derived tables) is left out and
/// then reported by [`check`] through the validator.
fn unknown(variables: &[Variable], index: usize, deps: Dependencies) -> Unknown {
    match deps {
        Dependencies::AllKnowns => Unknown::new(index as u32 + 1),
        Dependencies::On(names) => {
            let mut indices: Vec<u32> = names
                .iter()
                .filter_map(|n| variables.iter().position(|v| v.name == *n))
                .map(|i| i as u32 + 1)
                .collect();
            indices.sort_unstable();
            Unknown::with_dependencies(index as u32 + 1, indices)
        }
    }
}

/// The typed model description of `M` with the given GUID.
pub fn description<M: Model>(guid: &str) -> ModelDescription {
    let variables = M::VARIABLES;
    let info = M::info();
    let id = M::MODEL_IDENTIFIER;
    let mut md = ModelDescription::new(id, guid);
    md.description = Some(info.description.to_string());
    md.generation_tool = Some(format!(
        "fopid-fmu fmi2-export {}",
        env!("CARGO_PKG_VERSION")
    ));
    md.number_of_event_indicators = Some(0);
    md.co_simulation = Some(CoSimulation {
        model_identifier: id.to_string(),
        can_handle_variable_communication_step_size: true,
        can_not_use_memory_management_functions: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        ..Default::default()
    });
    let mut used: Vec<&str> = Vec::new();
    for unit in variables.iter().filter_map(|v| v.unit) {
        if !used.contains(&unit) {
            used.push(unit);
        }
    }
    md.unit_definitions = used
        .iter()
        .filter_map(|name| M::UNITS.iter().find(|u| u.name == *name))
        .map(|u| Unit {
            name: u.name.to_string(),
            base_unit: Some(u.base_unit.clone()),
            display_units: u
                .display_units
                .iter()
                .map(|d| DisplayUnit {
                    name: d.name.to_string(),
                    factor: d.factor,
                    offset: d.offset,
                })
                .collect(),
        })
        .collect();
    md.log_categories = LOG_CATEGORIES
        .iter()
        .map(|(name, description)| LogCategory {
            name: name.to_string(),
            description: Some(description.to_string()),
        })
        .collect();
    let e = info.default_experiment;
    md.default_experiment = Some(DefaultExperiment {
        start_time: Some(e.start_time),
        stop_time: Some(e.stop_time),
        tolerance: None,
        step_size: Some(e.step_size),
    });
    md.model_variables = variables.iter().map(scalar_variable).collect();
    for (i, v) in variables.iter().enumerate() {
        if v.causality == Causality::Output {
            md.model_structure
                .outputs
                .push(unknown(variables, i, v.dependencies));
        }
        if is_initial_unknown(v) {
            md.model_structure
                .initial_unknowns
                .push(unknown(variables, i, v.initial_dependencies));
        }
    }
    md
}

/// The GUID: the first 128 bits of SHA-256 over the modelDescription written with a zero
/// GUID, as `{8-4-4-4-12}` hex. Any change of the declarations, the capabilities or the
/// layer's version changes it.
pub fn guid<M: Model>() -> String {
    let digest = Sha256::digest(description::<M>(GUID_PLACEHOLDER).to_xml().as_bytes());
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The complete modelDescription.xml of model `M`.
pub fn model_description_xml<M: Model>() -> String {
    description::<M>(&guid::<M>()).to_xml()
}

/// The checks every model gets as a test from [`crate::export_fmi2!`]: the description
/// passes every rule of `model-description`'s validator (units defined, ModelStructure
/// complete and with valid dependencies, start within min/max, ...), every dependency name
/// resolves, value references are the declaration positions, units are declared once, and
/// the XML reads back to the same description.
pub fn check<M: Model>() -> Result<(), String> {
    let variables = M::VARIABLES;
    let mut problems = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        if v.value_reference as usize != i {
            problems.push(format!(
                "`{}` has value reference {} at position {i}",
                v.name, v.value_reference
            ));
        }
        for deps in [v.dependencies, v.initial_dependencies] {
            if let Dependencies::On(names) = deps {
                for name in names
                    .iter()
                    .filter(|n| !variables.iter().any(|w| w.name == **n))
                {
                    problems.push(format!(
                        "`{}` depends on the unknown variable `{name}`",
                        v.name
                    ));
                }
            }
        }
        if let Some(start) = v.start_value() {
            if start.var_type() != v.var_type || !start.is_finite() {
                problems.push(format!("`{}` has the start value {start}", v.name));
            }
        }
    }
    for (i, u) in M::UNITS.iter().enumerate() {
        if M::UNITS[..i].iter().any(|w| w.name == u.name) {
            problems.push(format!("unit `{}` is declared twice", u.name));
        }
    }
    let md = description::<M>(&guid::<M>());
    if let Err(found) = md.validate() {
        problems.extend(found.into_iter().map(|p| p.message));
    }
    match ModelDescription::from_xml(&md.to_xml()) {
        Ok(read) if read == md => {}
        Ok(_) => problems.push("the written XML reads back differently".into()),
        Err(e) => problems.push(format!("the written XML does not read back: {e}")),
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}
