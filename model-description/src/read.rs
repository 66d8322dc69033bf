//! The reader: XML text → the shared element tree ([`crate::xml`], bounded in size and depth)
//! → the typed model.
//!
//! It ignores elements and attributes it does not know (Annotations, VendorAnnotations,
//! SourceFiles, namespaced schema hints...), so files written by other tools load. Attribute
//! parsing and the error-reporting element wrapper ([`crate::attributes`]), the root's shared
//! attributes and the elements both versions have ([`crate::common`]) are read as by the FMI 3.0
//! reader.

use crate::attributes::{AttributeValue, Element};
use crate::common::{read_list, read_unit_definitions, Attributes};
use crate::error::Error;
use crate::types::*;
use crate::xml::Element as Node;

/// `causality` in an FMI 2.0 file: one of [`Causality::FMI2`]; FMI 3.0's
/// `structuralParameter` is refused like any other spelling FMI 2.0 does not have.
pub(crate) struct Fmi2Causality(pub(crate) Causality);

impl AttributeValue for Fmi2Causality {
    fn expected() -> String {
        format!("one of {}", crate::rules::spellings(Causality::FMI2))
    }
    fn parse_attribute(text: &str) -> Option<Self> {
        Causality::parse_attribute(text)
            .filter(|c| Causality::FMI2.contains(c))
            .map(Fmi2Causality)
    }
    fn text(&self) -> String {
        self.0.text()
    }
}

pub(crate) fn read_root(root: &Element<'_>) -> Result<ModelDescription, Error> {
    let mut md = ModelDescription::read(root)?;

    md.model_exchange = root.read_child("ModelExchange")?;
    md.co_simulation = root.read_child("CoSimulation")?;
    md.unit_definitions = read_unit_definitions(root)?;
    md.type_definitions = read_list(root, "TypeDefinitions", "SimpleType", read_simple_type)?;
    md.log_categories = read_list(root, "LogCategories", "Category", LogCategory::read)?;
    md.default_experiment = root.read_child("DefaultExperiment")?;
    let variables = root.required("ModelVariables")?;
    for (i, node) in variables.node.children_named("ScalarVariable").enumerate() {
        md.model_variables
            .push(read_variable(&variables, node, i + 1)?);
    }
    let structure = root.required("ModelStructure")?;
    md.model_structure = ModelStructure {
        outputs: read_unknowns(&structure, "Outputs")?,
        derivatives: read_unknowns(&structure, "Derivatives")?,
        initial_unknowns: read_unknowns(&structure, "InitialUnknowns")?,
    };
    Ok(md)
}

const TYPE_ELEMENTS: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

fn type_element<'d>(e: &Element<'d>) -> Result<Node<'d>, Error> {
    e.node
        .children()
        .find(|c| TYPE_ELEMENTS.contains(&c.name()))
        .ok_or_else(|| e.missing("Real, Integer, Boolean, String or Enumeration"))
}

fn read_simple_type(e: &Element<'_>) -> Result<SimpleType, Error> {
    let name: String = e.req("name")?;
    let e = e.labelled(e.node, format!("<SimpleType> \"{name}\""));
    let node = type_element(&e)?;
    let t = e.sub(node);
    let kind = match node.name() {
        "Real" => SimpleTypeKind::Real(RealType::read(&t)?),
        "Integer" => SimpleTypeKind::Integer(IntegerType::read(&t)?),
        "Boolean" => SimpleTypeKind::Boolean,
        "String" => SimpleTypeKind::String,
        _ => {
            let items = t.node.children_named("Item");
            let items = items.map(|item| EnumerationItem::read(&t.sub(item)));
            SimpleTypeKind::Enumeration(EnumerationType {
                items: items.collect::<Result<_, _>>()?,
                ..EnumerationType::read(&t)?
            })
        }
    };
    Ok(SimpleType {
        name,
        description: e.opt("description")?,
        kind,
    })
}

fn read_variable(
    list: &Element<'_>,
    node: Node<'_>,
    index: usize,
) -> Result<ScalarVariable, Error> {
    let e = list.labelled(node, format!("<ScalarVariable> number {index}"));
    let name: String = e.req("name")?;
    let e = list.labelled(node, format!("<ScalarVariable> \"{name}\""));
    let t = e.sub(type_element(&e)?);
    let value = match t.node.name() {
        "Real" => VariableValue::Real(RealVariable::read(&t)?),
        "Integer" => VariableValue::Integer(IntegerVariable::read(&t)?),
        "Boolean" => VariableValue::Boolean(BooleanVariable::read(&t)?),
        "String" => VariableValue::String(StringVariable::read(&t)?),
        _ => VariableValue::Enumeration(EnumerationVariable::read(&t)?),
    };
    Ok(ScalarVariable {
        value,
        ..ScalarVariable::read(&e)?
    })
}

fn read_unknowns(structure: &Element<'_>, list: &'static str) -> Result<Vec<Unknown>, Error> {
    read_list(structure, list, "Unknown", |u| {
        let (dependencies, dependencies_kind) =
            (u.opt("dependencies")?, u.opt("dependenciesKind")?);
        Ok(Unknown {
            index: u.req("index")?,
            dependencies,
            dependencies_kind,
        })
    })
}
