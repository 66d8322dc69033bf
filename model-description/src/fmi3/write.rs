//! The FMI 3.0 writer: a pretty-printed UTF-8 `modelDescription.xml`, elements in schema order,
//! every number in a form that reads back bit-exact.

use super::types::*;
use crate::common::{write_log_categories, write_unit_definitions, Attributes};
use crate::emit::{Attrs, Out};

impl ModelDescription {
    /// Serialises the description as a complete FMI 3.0 `modelDescription.xml`.
    pub fn to_xml(&self) -> String {
        let mut out = Out::document();
        out.open("fmiModelDescription", self.write(Attrs::default()));
        // Of ModelExchange and ScheduledExecution only the modelIdentifier is kept.
        let identifier = |id: &String| Attrs::default().attr("modelIdentifier", id);
        if let Some(id) = &self.model_exchange_identifier {
            out.empty("ModelExchange", identifier(id));
        }
        out.element("CoSimulation", self.co_simulation.as_ref());
        if let Some(id) = &self.scheduled_execution_identifier {
            out.empty("ScheduledExecution", identifier(id));
        }
        write_unit_definitions(&mut out, &self.unit_definitions);
        write_log_categories(&mut out, &self.log_categories);
        out.element("DefaultExperiment", self.default_experiment.as_ref());
        out.open("ModelVariables", Attrs::default());
        for v in &self.model_variables {
            write_variable(&mut out, v);
        }
        out.close("ModelVariables");
        let ms = &self.model_structure;
        out.parent("ModelStructure", Attrs::default(), |out| {
            for (name, list) in [
                ("Output", &ms.outputs),
                (
                    "ContinuousStateDerivative",
                    &ms.continuous_state_derivatives,
                ),
                ("InitialUnknown", &ms.initial_unknowns),
                ("EventIndicator", &ms.event_indicators),
            ] {
                for u in list {
                    out.empty(name, u.write(Attrs::default()));
                }
            }
        });
        out.close("fmiModelDescription");
        out.into_text()
    }
}

fn write_variable(out: &mut Out, v: &Variable) {
    let element = match &v.value {
        VariableValue::Float(f) => f.write(Attrs::default()),
        VariableValue::Integer(i) => i.write(Attrs::default()),
        VariableValue::Boolean(b) => b.write(Attrs::default()),
        // The start value is a child element.
        VariableValue::String(s) => Attrs::default().opt("declaredType", &s.declared_type),
    };
    let attrs = v.write(Attrs::default()).then_type(element);
    out.parent(v.value_type().as_str(), attrs, |out| {
        if let VariableValue::String(StringVariable {
            start: Some(start), ..
        }) = &v.value
        {
            out.empty("Start", Attrs::default().attr("value", start));
        }
    });
}
