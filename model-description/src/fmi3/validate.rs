//! Static checks of the FMI 3.0 rules that the XML schema cannot express (sections 2.4.3 to
//! 2.4.8 of the standard: causality/variability table, definition of `initial`, start values,
//! the independent variable, units, ModelStructure). They include everything FMPy 0.3.32's
//! validator checks for FMI 3.0, so that a description passing here passes there. Every
//! [`Problem`] names its [`Rule`] and the variable or element concerned.

use super::types::*;
use crate::rules::{
    case_of, dependencies_kind_problem, initial_unknowns, known_at_initialization, spellings,
    InitialCase,
};
use std::collections::{BTreeSet, HashMap, HashSet};

pub use crate::rules::{Problem, Rule};

/// The `initial` values FMI 3.0 allows for a causality/variability combination, the default
/// first; `Some(&[])` where no `initial` may be given (independent), `None` where the
/// combination itself is not allowed. The combinations are FMI 2.0's
/// ([`crate::validate::initial_case`]) plus structural parameters, which are in the parameters'
/// case; what each case allows is [`InitialCase::allowed_in_fmi3`].
pub fn allowed_initials(
    causality: Causality,
    variability: Variability,
) -> Option<&'static [Initial]> {
    case_of(causality, variability).map(InitialCase::allowed_in_fmi3)
}

type Checker<'m> = crate::rules::Checker<'m, ModelDescription>;

impl ModelDescription {
    /// Checks the standard's static rules; `Err` lists every problem found.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        Checker::run(self, |c| {
            check_header(c);
            check_variables(c);
            check_structure(c);
        })
    }
}

fn check_header(c: &mut Checker<'_>) {
    let md = c.md;
    if !md.fmi_version.starts_with("3.") {
        c.report(
            Rule::FmiVersion,
            "fmiModelDescription",
            format!("fmiVersion is \"{}\", expected 3.0", md.fmi_version),
        );
    }
    for (name, value) in [
        ("modelName", &md.model_name),
        ("instantiationToken", &md.instantiation_token),
    ] {
        if value.trim().is_empty() {
            c.report(
                Rule::EmptyRequiredAttribute,
                name,
                format!("{name} is empty"),
            );
        }
    }
    match &md.co_simulation {
        Some(cs) if cs.model_identifier.trim().is_empty() => c.report(
            Rule::EmptyRequiredAttribute,
            "CoSimulation",
            "modelIdentifier is empty",
        ),
        None if md.model_exchange_identifier.is_none()
            && md.scheduled_execution_identifier.is_none() =>
        {
            c.report(
                Rule::NoInterface,
                "fmiModelDescription",
                "no ModelExchange, CoSimulation or ScheduledExecution element",
            )
        }
        _ => {}
    }
    if let Some(de) = &md.default_experiment {
        let times = de.start_time.zip(de.stop_time);
        if let Some((start, stop)) = times.filter(|(start, stop)| !(start < stop)) {
            c.report(
                Rule::DefaultExperiment,
                "DefaultExperiment",
                format!("startTime {start} is not before stopTime {stop}"),
            );
        }
        for (name, value) in [("stepSize", de.step_size), ("tolerance", de.tolerance)] {
            if let Some(v) = value.filter(|v| !(*v > 0.0 && v.is_finite())) {
                c.report(
                    Rule::DefaultExperiment,
                    "DefaultExperiment",
                    format!("{name} = {v} must be positive and finite"),
                );
            }
        }
    }
    let mut seen = HashSet::new();
    for cat in &md.log_categories {
        if cat.name.trim().is_empty() || !seen.insert(cat.name.as_str()) {
            c.report(
                Rule::LogCategories,
                &cat.name,
                "log category names must be unique and not empty",
            );
        }
    }
}

fn check_variables(c: &mut Checker<'_>) {
    let md = c.md;
    let mut names = HashSet::new();
    let mut references: HashMap<u32, &str> = HashMap::new();
    let mut independents = 0;
    for v in &md.model_variables {
        let (name, causality, vr) = (v.name.as_str(), v.causality, v.value_reference);
        let (value_type, float) = (v.value_type(), v.value_type().is_float());
        if !names.insert(name) {
            c.report(
                Rule::DuplicateName,
                name,
                "the name is used by another variable",
            );
        }
        if let Some(other) = references.insert(vr, name) {
            c.report(
                Rule::DuplicateValueReference,
                name,
                format!("value reference {vr} is also used by \"{other}\""),
            );
        }
        let variability = v.effective_variability();
        let independent = causality == Causality::Independent;
        if independent {
            independents += 1;
            if !float {
                c.report(
                    Rule::IndependentVariable,
                    name,
                    "the independent variable must be Float32 or Float64",
                );
            }
        }
        if variability == Variability::Continuous && !float {
            c.report(
                Rule::ContinuousNonReal,
                name,
                format!("a {value_type} variable cannot be continuous"),
            );
        }
        let initial = match allowed_initials(causality, variability) {
            None => {
                c.report(
                    Rule::CausalityVariability,
                    name,
                    format!(
                        "causality=\"{causality}\" with variability=\"{variability}\" is not allowed"
                    ),
                );
                None
            }
            Some(allowed) => {
                if let Some(i) = v.initial.filter(|i| !allowed.contains(i)) {
                    c.report(
                        Rule::Initial,
                        name,
                        format!(
                            "initial=\"{i}\" is not allowed for causality=\"{causality}\", variability=\"{variability}\" (allowed: {})",
                            if allowed.is_empty() {
                                "no initial attribute".to_string()
                            } else {
                                spellings(allowed)
                            }
                        ),
                    );
                }
                v.initial.or(allowed.first().copied())
            }
        };
        let needs_start = matches!(initial, Some(Initial::Exact | Initial::Approx))
            || matches!(
                causality,
                Causality::Input | Causality::Parameter | Causality::StructuralParameter
            )
            || variability == Variability::Constant;
        let forbids_start = initial == Some(Initial::Calculated) || independent;
        if needs_start && !forbids_start && !v.has_start() {
            c.report(Rule::StartMissing, name, "a start value is required");
        }
        if forbids_start && v.has_start() {
            c.report(
                Rule::StartForbidden,
                name,
                if independent {
                    "the independent variable must not have a start value"
                } else {
                    "a variable with initial=\"calculated\" must not have a start value"
                },
            );
        }
        check_value(c, v);
    }
    if independents != 1 {
        c.report(
            Rule::IndependentVariable,
            "ModelVariables",
            format!("exactly one independent variable must be defined, found {independents}"),
        );
    }
}

/// The rules of a variable's type element: bounds, units, derivative.
fn check_value(c: &mut Checker<'_>, v: &Variable) {
    let (md, name) = (c.md, v.name.as_str());
    match &v.value {
        VariableValue::Float(f) => {
            check_range(c, name, [f.min, f.max, f.start]);
            let overflows = |start: &f64| start.is_finite() && (*start as f32).is_infinite();
            if let Some(start) = f.start.filter(|s| f.single && overflows(s)) {
                let message = format!("start {start} overflows Float32");
                c.report(Rule::StartOutOfRange, name, message);
            }
            if let Some(nominal) = f.nominal.filter(|n| !(*n > 0.0 && n.is_finite())) {
                let message = format!("nominal {nominal} must be positive");
                c.report(Rule::Nominal, name, message);
            }
            let (unit, display) = (f.unit.as_deref(), f.display_unit.as_deref());
            if let Some(rule) = md.unit_rule(unit, display) {
                let (u, d) = (unit.unwrap_or_default(), display.unwrap_or_default());
                let message = match (rule, unit) {
                    (Rule::UndefinedUnit, _) => format!("unit \"{u}\" is not in UnitDefinitions"),
                    (_, None) => "displayUnit given without unit".to_string(),
                    _ => format!("display unit \"{d}\" is not defined under unit \"{u}\""),
                };
                c.report(rule, name, message);
            }
            let float_state = |s| {
                md.variable_by_reference(s)
                    .is_some_and(|s| s.value_type().is_float())
            };
            if let Some(state) = f.derivative.filter(|s| !float_state(*s)) {
                c.report(
                    Rule::Derivative,
                    name,
                    format!("derivative=\"{state}\" does not reference a Float variable"),
                );
            }
        }
        VariableValue::Integer(i) => check_range(c, name, [i.min, i.max, i.start]),
        VariableValue::Boolean(_) | VariableValue::String(_) => {}
    }
}

/// `min <= max` (false for a NaN bound) and `min <= start <= max` (a NaN start passes).
fn check_range<T: PartialOrd + std::fmt::Display + Copy>(
    c: &mut Checker<'_>,
    name: &str,
    range: [Option<T>; 3],
) {
    let min_max = |min: T, max: T| format!("min {min} > max {max}");
    let outside = |start: T| format!("start {start} is outside [min, max]");
    c.range_rules(name, range, false, min_max, outside);
}

fn check_structure(c: &mut Checker<'_>) {
    let md = c.md;
    let ms = &md.model_structure;
    let by_reference: HashMap<u32, &Variable> = md
        .model_variables
        .iter()
        .map(|v| (v.value_reference, v))
        .collect();

    // Outputs: exactly the variables with causality output, each once.
    let expected: BTreeSet<u32> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    check_list(c, "Output", &ms.outputs, &expected, Rule::Outputs);

    // State derivatives and the states they belong to.
    let mut derivatives = Vec::new();
    let mut continuous_states = HashSet::new();
    for u in &ms.continuous_state_derivatives {
        match by_reference.get(&u.value_reference) {
            Some(v) => match &v.value {
                VariableValue::Float(FloatVariable {
                    derivative: Some(state),
                    ..
                }) => {
                    continuous_states.insert(*state);
                    derivatives.push(v.value_reference);
                }
                _ => c.report(
                    Rule::StateDerivatives,
                    &v.name,
                    "listed as ContinuousStateDerivative but has no derivative attribute",
                ),
            },
            None => c.report(
                Rule::UnknownIndex,
                "ContinuousStateDerivative",
                format!("value reference {} is not a variable", u.value_reference),
            ),
        }
    }

    // InitialUnknowns: outputs with initial approx/calculated, calculated parameters, and states
    // and state derivatives with initial approx/calculated.
    let expected = initial_unknowns(
        md.model_variables
            .iter()
            .map(|v| (v.value_reference, v.causality, v.effective_initial())),
        continuous_states.iter().chain(&derivatives).copied(),
        |vr| by_reference.get(&vr).and_then(|v| v.effective_initial()),
    );
    check_list(
        c,
        "InitialUnknown",
        &ms.initial_unknowns,
        &expected,
        Rule::InitialUnknowns,
    );

    // Dependencies: references to knowns, kinds matching in number.
    let runtime = "after initialization";
    for (list_name, list, when) in [
        ("Output", &ms.outputs, runtime),
        (
            "ContinuousStateDerivative",
            &ms.continuous_state_derivatives,
            runtime,
        ),
        (
            "InitialUnknown",
            &ms.initial_unknowns,
            "in Initialization Mode",
        ),
    ] {
        for u in list {
            let subject = by_reference
                .get(&u.value_reference)
                .map_or(list_name, |v| v.name.as_str());
            if let Some(problem) =
                dependencies_kind_problem(u.dependencies.as_deref(), &u.dependencies_kind)
            {
                c.report(
                    Rule::DependenciesKind,
                    subject,
                    format!("{list_name}: {problem}"),
                );
            }
            for dep in u.dependencies.iter().flatten() {
                let Some(known) = by_reference.get(dep) else {
                    c.report(
                        Rule::UnknownIndex,
                        subject,
                        format!("{list_name}: dependency {dep} is not a variable"),
                    );
                    continue;
                };
                let is_known = if when == runtime {
                    use Causality::*;
                    matches!(
                        known.causality,
                        Input | Independent | Parameter | StructuralParameter
                    ) || continuous_states.contains(dep)
                } else {
                    known_at_initialization(known.causality, known.effective_initial())
                };
                if !is_known {
                    c.report(
                        Rule::Dependencies,
                        subject,
                        format!(
                            "{list_name}: dependency \"{}\" is not a known {when}",
                            known.name
                        ),
                    );
                }
            }
        }
    }
}

fn check_list(
    c: &mut Checker<'_>,
    list_name: &str,
    list: &[Unknown],
    expected: &BTreeSet<u32>,
    rule: Rule,
) {
    let md = c.md;
    let name_of = |vr: u32| {
        md.variable_by_reference(vr)
            .map_or(format!("value reference {vr}"), |v| {
                format!("\"{}\"", v.name)
            })
    };
    let mut seen = HashSet::new();
    for u in list {
        let name = name_of(u.value_reference);
        if !seen.insert(u.value_reference) {
            c.report(rule, list_name, format!("{name} is listed twice"));
        } else if !expected.contains(&u.value_reference) {
            c.report(rule, list_name, format!("{name} must not be listed"));
        }
    }
    for &vr in expected.iter().filter(|vr| !seen.contains(*vr)) {
        c.report(rule, list_name, format!("{} is missing", name_of(vr)));
    }
}
