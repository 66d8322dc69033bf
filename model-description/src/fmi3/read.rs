//! The FMI 3.0 reader: XML text → the crate's shared element tree ([`crate::xml`], bounded in
//! size, depth and element count) → the typed model. Tolerant of elements and attributes it does
//! not know (Annotations, TypeDefinitions, Aliases, vendor extensions); strict about what it
//! reads: malformed XML, a missing required attribute, an unparsable value or a construct it
//! cannot represent (array variables, Binary, Clock and Enumeration variables) gives a typed
//! [`Error`] with line and column. Attribute parsing, the error-reporting element wrapper
//! ([`crate::attributes`]), the root's shared attributes and the elements both versions have
//! ([`crate::common`]) are read as by the FMI 2.0 reader.

use super::types::*;
use crate::attributes::{AttributeValue, Element};
use crate::common::{read_list, read_unit_definitions, Attributes};
use crate::error::Error;

pub(super) fn read_root(root: &Element<'_>) -> Result<ModelDescription, Error> {
    // Only the exact spellings: unlike the other enumerations, no surrounding white space.
    if let Some(raw) = root.node.attr("variableNamingConvention") {
        raw.parse::<NamingConvention>().map_err(|_| {
            root.invalid(
                "variableNamingConvention",
                raw,
                NamingConvention::expected(),
            )
        })?;
    }
    let mut md = ModelDescription::read(root)?;
    // Of ModelExchange and ScheduledExecution only the modelIdentifier is kept.
    let identifier = |element| {
        root.child(element)
            .map(|node| root.sub(node).req("modelIdentifier"))
    };
    md.model_exchange_identifier = identifier("ModelExchange").transpose()?;
    md.scheduled_execution_identifier = identifier("ScheduledExecution").transpose()?;
    md.co_simulation = root.read_child("CoSimulation")?;
    md.unit_definitions = read_unit_definitions(root)?;
    md.log_categories = read_list(root, "LogCategories", "Category", LogCategory::read)?;
    md.default_experiment = root.read_child("DefaultExperiment")?;
    let vars = root.required("ModelVariables")?;
    for node in vars.node.children() {
        if node.name() == "Annotations" {
            continue;
        }
        md.model_variables.push(read_variable(&vars.sub(node))?);
    }
    let s = root.required("ModelStructure")?;
    for node in s.node.children() {
        let list = match node.name() {
            "Output" => &mut md.model_structure.outputs,
            "ContinuousStateDerivative" => &mut md.model_structure.continuous_state_derivatives,
            "InitialUnknown" => &mut md.model_structure.initial_unknowns,
            "EventIndicator" => &mut md.model_structure.event_indicators,
            _ => continue,
        };
        list.push(Unknown::read(&s.sub(node))?);
    }
    Ok(md)
}

fn read_variable(e: &Element<'_>) -> Result<Variable, Error> {
    let value_type: ValueType = e.node.name().parse().map_err(|_| Error::InvalidAttribute {
        element: e.label.clone(),
        attribute: "element name",
        value: e.node.name().to_string(),
        expected: "a variable of a supported type (Float32, Float64, Int8 ... UInt64, \
                   Boolean, String; Binary, Clock and Enumeration are not supported)"
            .into(),
        position: e.position(),
    })?;
    if e.child("Dimension").is_some() {
        return Err(Error::MissingElement {
            element: format!(
                "{} (an array variable; only scalars are supported)",
                e.label
            ),
            child: "no Dimension",
            position: e.position(),
        });
    }
    let value = match value_type {
        ValueType::Float32 | ValueType::Float64 => VariableValue::Float(FloatVariable {
            single: value_type == ValueType::Float32,
            ..FloatVariable::read(e)?
        }),
        ValueType::Boolean => VariableValue::Boolean(BooleanVariable::read(e)?),
        ValueType::String => VariableValue::String(StringVariable {
            declared_type: e.opt("declaredType")?,
            start: match e.child("Start") {
                Some(node) => Some(e.sub(node).req("value")?),
                None => None,
            },
        }),
        integer => {
            let (low, high) = integer.integer_range().expect("an integer type");
            // Only min, max and start can fail to read, each checked here in that order: so
            // an out-of-range value is reported before a later attribute's parse error.
            for name in ["min", "max", "start"] {
                if let Some(x) = e.opt::<i128>(name)?.filter(|x| *x < low || *x > high) {
                    let expected = format!("an integer in [{low}, {high}] ({integer})");
                    return Err(e.invalid(name, &x.to_string(), expected));
                }
            }
            VariableValue::Integer(IntegerVariable {
                value_type: integer,
                ..IntegerVariable::read(e)?
            })
        }
    };
    Ok(Variable {
        value,
        ..Variable::read(e)?
    })
}
