//! The writer: a pretty-printed, UTF-8 `modelDescription.xml` whose numbers read back bit-exact.

use crate::common::{write_list, write_log_categories, write_unit_definitions, Attributes};
use crate::emit::{Attrs, Out};
use crate::types::*;

impl ModelDescription {
    /// Serialises the description as a complete `modelDescription.xml` (UTF-8, with the XML
    /// declaration, two-space indentation, elements in schema order).
    ///
    /// The description is written as it is, valid or not, and so is a causality FMI 2.0 does
    /// not have (FMI 3.0's `structuralParameter`): [`ModelDescription::validate`] reports it and
    /// the reader refuses it.
    pub fn to_xml(&self) -> String {
        let mut out = Out::document();
        out.open("fmiModelDescription", self.write(Attrs::default()));

        out.element("ModelExchange", self.model_exchange.as_ref());
        out.element("CoSimulation", self.co_simulation.as_ref());
        write_unit_definitions(&mut out, &self.unit_definitions);
        write_list(
            &mut out,
            "TypeDefinitions",
            &self.type_definitions,
            write_simple_type,
        );
        write_log_categories(&mut out, &self.log_categories);
        out.element("DefaultExperiment", self.default_experiment.as_ref());
        out.parent("ModelVariables", Attrs::default(), |out| {
            for variable in &self.model_variables {
                write_variable(out, variable);
            }
        });
        write_model_structure(&mut out, &self.model_structure);
        out.close("fmiModelDescription");
        out.into_text()
    }
}

fn write_simple_type(out: &mut Out, t: &SimpleType) {
    let attrs = Attrs::default().attr("name", &t.name);
    out.open("SimpleType", attrs.opt("description", &t.description));
    match &t.kind {
        SimpleTypeKind::Real(r) => out.empty("Real", r.write(Attrs::default())),
        SimpleTypeKind::Integer(i) => out.empty("Integer", i.write(Attrs::default())),
        SimpleTypeKind::Boolean => out.empty("Boolean", Attrs::default()),
        SimpleTypeKind::String => out.empty("String", Attrs::default()),
        SimpleTypeKind::Enumeration(e) => {
            out.open("Enumeration", e.write(Attrs::default()));
            for item in &e.items {
                out.empty("Item", item.write(Attrs::default()));
            }
            out.close("Enumeration");
        }
    }
    out.close("SimpleType");
}

fn write_variable(out: &mut Out, v: &ScalarVariable) {
    out.open("ScalarVariable", v.write(Attrs::default()));
    let (element, attrs) = match &v.value {
        VariableValue::Real(r) => ("Real", r.write(Attrs::default())),
        VariableValue::Integer(i) => ("Integer", i.write(Attrs::default())),
        VariableValue::Boolean(b) => ("Boolean", b.write(Attrs::default())),
        VariableValue::String(s) => ("String", s.write(Attrs::default())),
        VariableValue::Enumeration(e) => ("Enumeration", e.write(Attrs::default())),
    };
    out.empty(element, attrs);
    out.close("ScalarVariable");
}

fn write_unknowns(out: &mut Out, list_name: &str, unknowns: &[Unknown]) {
    write_list(out, list_name, unknowns, |out, u| {
        out.empty("Unknown", u.write(Attrs::default()))
    });
}

fn write_model_structure(out: &mut Out, ms: &ModelStructure) {
    out.parent("ModelStructure", Attrs::default(), |out| {
        write_unknowns(out, "Outputs", &ms.outputs);
        write_unknowns(out, "Derivatives", &ms.derivatives);
        write_unknowns(out, "InitialUnknowns", &ms.initial_unknowns);
    });
}
