//! The part of the FMUs' `documentation/index.html` that knows no FMI version: the table of a
//! model's variables, written by both front ends into their pages.

use std::fmt::Write;

use model_description::escape_attribute as escape;

use crate::{VarType, Variable};

/// Appends the "Variables" heading and table, one row per variable with its type named by
/// `type_name` (the version's element names), and leaves the table open for rows a front end
/// adds (FMI 3.0's `time`).
pub fn open_variable_table(
    html: &mut String,
    variables: &[Variable],
    type_name: fn(VarType) -> &'static str,
) {
    let _ = writeln!(
        html,
        "<h2>Variables</h2>\n<table border=\"1\">\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>description</th></tr>"
    );
    for v in variables {
        let start = v.start_value().map_or("–".into(), |x| x.to_string());
        let _ = writeln!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{start}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name),
            v.value_reference,
            type_name(v.var_type),
            v.causality,
            v.variability,
            escape(v.unit.unwrap_or("–")),
            escape(v.description)
        );
    }
}
