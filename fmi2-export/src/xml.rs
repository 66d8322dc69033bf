//! modelDescription.xml generated from the model's variable table, and the GUID derived from it.

use std::fmt::Write;

use sha2::{Digest, Sha256};

use crate::instance::LOG_CATEGORIES;
use crate::variable::{Dependencies, Start, VarType, Variable};
use crate::{units, CoSimModel};

/// Escapes text for an XML attribute value.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(ch),
        }
    }
    out
}

/// Shortest text that parses back to exactly `x` (`1`, `0.0001`, `1e-300`).
pub fn real_text(x: f64) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(integral) => integral.to_string(),
        None => text,
    }
}

fn index_of(variables: &[Variable], name: &str) -> usize {
    variables
        .iter()
        .position(|v| v.name == name)
        .map(|i| i + 1)
        .unwrap_or(0)
}

fn dependency_attribute(variables: &[Variable], deps: Dependencies) -> String {
    match deps {
        Dependencies::AllKnowns => String::new(),
        Dependencies::On(names) => {
            let mut indices: Vec<usize> = names.iter().map(|n| index_of(variables, n)).collect();
            indices.sort_unstable();
            let list: Vec<String> = indices.iter().map(|i| i.to_string()).collect();
            format!(" dependencies=\"{}\"", list.join(" "))
        }
    }
}

fn lower_first(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_ascii_lowercase().to_string() + chars.as_str(),
        None => String::new(),
    }
}

/// The GUID placeholder's value while hashing.
const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

fn render<M: CoSimModel>(guid: &str) -> String {
    let variables = M::variables();
    let info = M::info();
    let id = M::MODEL_IDENTIFIER;
    let mut x = String::new();
    // Writing into a String cannot fail; the results are ignored deliberately.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{}" generationTool="fopid-fmu fmi2-export {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        escape(info.description),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    let mut used: Vec<&str> = Vec::new();
    for v in variables {
        if let Some(unit) = v.unit {
            if !used.contains(&unit) {
                used.push(unit);
            }
        }
    }
    if !used.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for name in used {
            if let Some(u) = units::find(name) {
                let mut attrs = String::new();
                for (key, exp) in [
                    ("kg", u.kg),
                    ("m", u.m),
                    ("s", u.s),
                    ("A", u.a),
                    ("rad", u.rad),
                ] {
                    if exp != 0 {
                        let _ = write!(attrs, r#" {key}="{exp}""#);
                    }
                }
                if u.factor != 1.0 {
                    let _ = write!(attrs, r#" factor="{}""#, real_text(u.factor));
                }
                let _ = writeln!(
                    x,
                    r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#,
                    escape(u.name)
                );
            }
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(description)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let e = info.default_experiment;
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        real_text(e.start_time),
        real_text(e.stop_time),
        real_text(e.step_size)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in variables.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let mut attrs = format!(
            r#"name="{}" valueReference="{}""#,
            escape(v.name),
            v.value_reference
        );
        if !v.description.is_empty() {
            let _ = write!(attrs, r#" description="{}""#, escape(v.description));
        }
        let _ = write!(
            attrs,
            r#" causality="{}" variability="{}""#,
            lower_first(&format!("{:?}", v.causality)),
            lower_first(&format!("{:?}", v.variability))
        );
        if let Some(initial) = v.initial {
            let _ = write!(
                attrs,
                r#" initial="{}""#,
                lower_first(&format!("{initial:?}"))
            );
        }
        let mut type_attrs = String::new();
        let integer = v.var_type == VarType::Integer;
        let number = |value: f64| {
            if integer {
                format!("{}", value as i64)
            } else {
                real_text(value)
            }
        };
        if let Some(unit) = v.unit {
            let _ = write!(type_attrs, r#" unit="{}""#, escape(unit));
        }
        if let Some(min) = v.min {
            let _ = write!(type_attrs, r#" min="{}""#, number(min));
        }
        if let Some(max) = v.max {
            let _ = write!(type_attrs, r#" max="{}""#, number(max));
        }
        match v.start {
            Some(Start::Real(s)) => {
                let _ = write!(type_attrs, r#" start="{}""#, real_text(s));
            }
            Some(Start::Integer(s)) => {
                let _ = write!(type_attrs, r#" start="{s}""#);
            }
            Some(Start::Boolean(s)) => {
                let _ = write!(type_attrs, r#" start="{s}""#);
            }
            None => {}
        }
        let element = match v.var_type {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        };
        let _ = writeln!(
            x,
            "    <ScalarVariable {attrs}>\n      <{element}{type_attrs}/>\n    </ScalarVariable>"
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<(usize, &Variable)> = variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == crate::Causality::Output)
        .collect();
    if !outputs.is_empty() {
        let _ = writeln!(x, "    <Outputs>");
        for (i, v) in &outputs {
            let _ = writeln!(
                x,
                r#"      <Unknown index="{}"{}/>"#,
                i + 1,
                dependency_attribute(variables, v.dependencies)
            );
        }
        let _ = writeln!(x, "    </Outputs>");
    }
    let initial: Vec<(usize, &Variable)> = variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_initial_unknown())
        .collect();
    if !initial.is_empty() {
        let _ = writeln!(x, "    <InitialUnknowns>");
        for (i, v) in &initial {
            let _ = writeln!(
                x,
                r#"      <Unknown index="{}"{}/>"#,
                i + 1,
                dependency_attribute(variables, v.initial_dependencies)
            );
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// The GUID: the first 128 bits of SHA-256 over the modelDescription rendered with a zero
/// GUID, as `{8-4-4-4-12}` hex. Any change of the table, the capabilities or the layer's
/// version changes it.
pub fn guid<M: CoSimModel>() -> String {
    let digest = Sha256::digest(render::<M>(GUID_PLACEHOLDER).as_bytes());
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
pub fn model_description<M: CoSimModel>() -> String {
    render::<M>(&guid::<M>())
}
