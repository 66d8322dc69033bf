//! Static checks of the FMI 2.0 standard's rules that the XML schema cannot express.
//!
//! The rules follow the FMI 2.0.x standard, sections 2.2.1 to 2.2.8, and match what FMPy's
//! validator checks, so that a description passing here also passes
//! there. Every [`Problem`] carries the [`Rule`] it breaks and names the variable (or element)
//! concerned.

use crate::rules::{
    self, dependencies_kind_problem, initial_unknowns, known_at_initialization, quoted, spellings,
};
use crate::types::*;
use std::collections::{BTreeMap, HashSet};

pub use crate::rules::{initial_case, InitialCase, Problem, Rule};

/// Whether `name` is a valid C identifier (letters, digits, underscore; not starting with a
/// digit).
pub fn is_c_identifier(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with(|c: char| c.is_ascii_digit())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

type Checker<'m> = rules::Checker<'m, ModelDescription>;

impl Checker<'_> {
    fn name_at(&self, index: u32) -> String {
        let named = |v: &ScalarVariable| format!("\"{}\" (index {index})", v.name);
        let v = self.md.variable_at(index);
        v.map_or_else(|| format!("index {index}"), named)
    }

    fn check_root(&mut self) {
        let (md, version) = (self.md, &self.md.fmi_version);
        if version != "2.0" {
            self.report(
                Rule::FmiVersion,
                "fmiModelDescription",
                format!("fmiModelDescription: fmiVersion is \"{version}\", expected \"2.0\""),
            );
        }
        for (attribute, value) in [("guid", &md.guid), ("modelName", &md.model_name)] {
            if value.trim().is_empty() {
                self.report(
                    Rule::EmptyRequiredAttribute,
                    "fmiModelDescription",
                    format!("fmiModelDescription: the {attribute} attribute is empty"),
                );
            }
        }
        if md.model_exchange.is_none() && md.co_simulation.is_none() {
            self.report(
                Rule::NoInterface,
                "fmiModelDescription",
                "fmiModelDescription: neither ModelExchange nor CoSimulation is present",
            );
        }
        let me = md.model_exchange.as_ref().map(|me| &me.model_identifier);
        let cs = md.co_simulation.as_ref().map(|cs| &cs.model_identifier);
        for (element, id) in [("ModelExchange", me), ("CoSimulation", cs)] {
            if let Some(id) = id.filter(|id| !is_c_identifier(id)) {
                self.report(
                    Rule::ModelIdentifier,
                    element,
                    format!("{element} modelIdentifier \"{id}\" is not a valid C identifier"),
                );
            }
        }
    }

    fn check_names_and_references(&mut self) {
        let md = self.md;
        let mut seen = HashSet::new();
        for v in &md.model_variables {
            let (name, vr) = (v.name.as_str(), v.value_reference);
            if name.is_empty() {
                self.report(
                    Rule::VariableName,
                    "",
                    format!("the variable with valueReference {vr} has an empty name"),
                );
            }
            if md.variable_naming_convention == VariableNamingConvention::Flat
                && name.contains(['\r', '\n', '\t'])
            {
                self.report(
                    Rule::VariableName,
                    name,
                    format!("variable {name:?} contains a carriage return, line feed or tab, not allowed in a flat name"),
                );
            }
            if !seen.insert(name) {
                self.report(
                    Rule::DuplicateName,
                    name,
                    format!("variable name \"{name}\" is not unique"),
                );
            }
        }

        // In order of base type and value reference.
        let mut alias_sets: BTreeMap<(BaseType, u32), Vec<&ScalarVariable>> = BTreeMap::new();
        for v in &md.model_variables {
            let key = (v.base_type(), v.value_reference);
            alias_sets.entry(key).or_default().push(v);
        }
        for ((base_type, vr), set) in alias_sets.into_iter().filter(|(_, s)| s.len() > 1) {
            let names = quoted(set.iter().map(|v| v.name.as_str()));
            let with_start = set.iter().filter(|v| v.has_start()).count();
            let settable = set
                .iter()
                .filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter))
                .count();
            if with_start > 1 || settable > 1 {
                self.report(
                    Rule::DuplicateValueReference,
                    &set[1].name,
                    format!(
                        "{base_type} variables {names} share valueReference {vr}; as aliases at most one may have a start value and at most one may be an input or parameter"
                    ),
                );
            }
        }
    }

    fn check_variable(&mut self, v: &ScalarVariable) {
        let md = self.md;
        let name = v.name.as_str();
        let (causality, variability, base_type) = (v.causality, v.variability, v.base_type());
        match initial_case(causality, variability) {
            None if causality == Causality::StructuralParameter => self.report(
                Rule::CausalityVariability,
                name,
                format!("variable \"{name}\": causality=\"structuralParameter\" is FMI 3.0 only"),
            ),
            None => self.report(
                Rule::CausalityVariability,
                name,
                format!("variable \"{name}\": causality=\"{causality}\" with variability=\"{variability}\" is not allowed"),
            ),
            Some(case) => {
                let allowed = case.allowed();
                if let Some(initial) = v.initial.filter(|i| !allowed.contains(i)) {
                    let hint = if allowed.is_empty() {
                        "no initial attribute is allowed".to_string()
                    } else {
                        format!("allowed: {}", spellings(allowed))
                    };
                    self.report(
                        Rule::Initial,
                        name,
                        format!("variable \"{name}\": initial=\"{initial}\" is not allowed for causality=\"{causality}\", variability=\"{variability}\" ({hint})"),
                    );
                }
            }
        }

        let initial = v.effective_initial();
        let needs_start = matches!(initial, Some(Initial::Exact | Initial::Approx))
            || causality == Causality::Input;
        let independent = causality == Causality::Independent;
        let forbids_start = initial == Some(Initial::Calculated) || independent;
        if needs_start && !v.has_start() {
            self.report(
                Rule::StartMissing,
                name,
                format!(
                    "variable \"{name}\" needs a start value (causality=\"{causality}\", initial=\"{}\")",
                    initial.map_or("none", |i| i.as_str())
                ),
            );
        }
        if forbids_start && v.has_start() {
            let why = if independent {
                "causality=\"independent\""
            } else {
                "initial=\"calculated\""
            };
            self.report(
                Rule::StartForbidden,
                name,
                format!("variable \"{name}\" must not have a start value ({why})"),
            );
        }

        if variability == Variability::Continuous && base_type != BaseType::Real {
            self.report(
                Rule::ContinuousNonReal,
                name,
                format!(
                    "variable \"{name}\" is {base_type} and cannot have variability=\"continuous\""
                ),
            );
        }
        if independent && base_type != BaseType::Real {
            self.report(
                Rule::IndependentVariable,
                name,
                format!("the independent variable \"{name}\" must be Real, not {base_type}"),
            );
        }

        // Declared type: must exist and have the same base type; its attributes are inherited.
        let declared = match v.value.declared_type() {
            Some(type_name) => match md.simple_type(type_name) {
                None => {
                    self.report(
                        Rule::UndefinedDeclaredType,
                        name,
                        format!("variable \"{name}\": declaredType \"{type_name}\" is not defined in TypeDefinitions"),
                    );
                    None
                }
                Some(t) if t.kind.base_type() != base_type => {
                    self.report(
                        Rule::DeclaredTypeMismatch,
                        name,
                        format!(
                            "variable \"{name}\" is {base_type} but its declaredType \"{type_name}\" is {}",
                            t.kind.base_type()
                        ),
                    );
                    None
                }
                Some(t) => Some(&t.kind),
            },
            None => None,
        };

        match &v.value {
            VariableValue::Real(r) => {
                let t = match declared {
                    Some(SimpleTypeKind::Real(t)) => t,
                    _ => &RealType::default(),
                };
                let unit = r.unit.as_deref().or(t.unit.as_deref());
                let display_unit = r.display_unit.as_deref().or(t.display_unit.as_deref());
                self.check_units(name, unit, display_unit);
                self.check_range(name, [r.min.or(t.min), r.max.or(t.max), r.start]);
                let problem = match r.derivative.map(|i| (i, md.variable_at(i))) {
                    Some((i, None)) => format!("derivative=\"{i}\" is not a ModelVariables index"),
                    Some((i, Some(s))) if s.base_type() != BaseType::Real => {
                        format!(
                            "derivative=\"{i}\" points to \"{}\", which is not Real",
                            s.name
                        )
                    }
                    _ => String::new(),
                };
                if !problem.is_empty() {
                    let message = format!("variable \"{name}\": {problem}");
                    self.report(Rule::Derivative, name, message);
                }
            }
            VariableValue::Integer(i) => {
                let t = match declared {
                    Some(SimpleTypeKind::Integer(t)) => t,
                    _ => &IntegerType::default(),
                };
                self.check_range(name, [i.min.or(t.min), i.max.or(t.max), i.start]);
            }
            VariableValue::Enumeration(e) => {
                let items = match declared {
                    Some(SimpleTypeKind::Enumeration(t)) => {
                        t.items.iter().map(|i| i.value).collect()
                    }
                    _ => Vec::new(),
                };
                // Without min/max the range of an enumeration is that of its items.
                let min = e.min.or(items.iter().copied().min());
                let max = e.max.or(items.iter().copied().max());
                self.check_range(name, [min, max, e.start]);
            }
            VariableValue::Boolean(_) | VariableValue::String(_) => {}
        }
    }

    fn check_units(&mut self, name: &str, unit: Option<&str>, display_unit: Option<&str>) {
        let Some(rule) = self.md.unit_rule(unit, display_unit) else {
            return;
        };
        let (u, d) = (unit.unwrap_or_default(), display_unit.unwrap_or_default());
        let message = match (rule, unit) {
            (Rule::UndefinedUnit, _) => format!("unit \"{u}\" is not defined in UnitDefinitions"),
            (_, None) => format!("displayUnit \"{d}\" is given without a unit"),
            _ => format!("displayUnit \"{d}\" is not defined for unit \"{u}\""),
        };
        self.report(rule, name, format!("variable \"{name}\": {message}"));
    }

    /// The range rules ([`rules::Checker::range_rules`]) of `[min, max, start]`.
    fn check_range<T: PartialOrd + std::fmt::Display + Copy>(
        &mut self,
        name: &str,
        range: [Option<T>; 3],
    ) {
        let bound = |b: Option<T>| b.map_or_else(|| "-".to_string(), |b| b.to_string());
        let (lo, hi) = (bound(range[0]), bound(range[1]));
        self.range_rules(
            name,
            range,
            true,
            |min, max| format!("variable \"{name}\": min={min} is greater than max={max}"),
            |s| format!("variable \"{name}\": start={s} is outside [min, max] = [{lo}, {hi}]"),
        );
    }

    fn check_type_definitions(&mut self) {
        for t in &self.md.type_definitions {
            let subject = format!("SimpleType {}", t.name);
            match &t.kind {
                SimpleTypeKind::Real(r) => {
                    self.check_units(&subject, r.unit.as_deref(), r.display_unit.as_deref());
                    self.check_range(&subject, [r.min, r.max, None]);
                }
                SimpleTypeKind::Integer(i) => self.check_range(&subject, [i.min, i.max, None]),
                _ => {}
            }
        }
    }

    fn check_indices(&mut self, list: &str, unknowns: &[Unknown]) -> bool {
        let n = self.md.model_variables.len() as u32;
        let mut ok = true;
        for u in unknowns {
            let index = u.index;
            if !(1..=n).contains(&index) {
                ok = false;
                self.report(
                    Rule::UnknownIndex,
                    list,
                    format!("ModelStructure/{list}: index {index} is outside 1..={n}"),
                );
            }
            for &d in u.dependencies.iter().flatten() {
                if !(1..=n).contains(&d) {
                    ok = false;
                    let unknown = self.name_at(index);
                    self.report(
                        Rule::UnknownIndex,
                        list,
                        format!("ModelStructure/{list}: unknown {unknown} depends on index {d}, outside 1..={n}"),
                    );
                }
            }
            if let Some(problem) =
                dependencies_kind_problem(u.dependencies.as_deref(), &u.dependencies_kind)
            {
                self.report_at(Rule::DependenciesKind, index, |v| {
                    format!("ModelStructure/{list}: unknown {v} has {problem}")
                });
            }
        }
        ok
    }

    /// Reports a problem of the variable at `index`: its name is the subject, and `message`
    /// gets it as by [`Checker::name_at`].
    fn report_at(&mut self, rule: Rule, index: u32, message: impl FnOnce(String) -> String) {
        let message = message(self.name_at(index));
        let subject = self.md.variable_at(index).map(|v| v.name.clone());
        self.report(
            rule,
            &subject.unwrap_or_else(|| format!("index {index}")),
            message,
        );
    }

    /// Compares a list with the expected indices (in ModelVariables order).
    fn check_exact_list(
        &mut self,
        rule: Rule,
        list: &str,
        unknowns: &[Unknown],
        expected: &[u32],
        why: &str,
    ) {
        let listed: Vec<u32> = unknowns.iter().map(|u| u.index).collect();
        let listed_set: HashSet<u32> = listed.iter().copied().collect();
        let expected_set: HashSet<u32> = expected.iter().copied().collect();
        for &i in expected {
            if !listed_set.contains(&i) {
                self.report_at(rule, i, |v| {
                    format!("variable {v} {why} but is not listed in ModelStructure/{list}")
                });
            }
        }
        let mut seen = HashSet::new();
        for &i in &listed {
            if !expected_set.contains(&i) {
                self.report_at(rule, i, |v| {
                    format!("ModelStructure/{list} lists variable {v}, which does not belong there (only variables that {why})")
                });
            } else if !seen.insert(i) {
                self.report_at(rule, i, |v| {
                    format!("ModelStructure/{list} lists variable {v} more than once")
                });
            }
        }
        // The right variables, each once, in another order.
        let permuted = listed_set == expected_set && listed.len() == expected.len();
        let first = listed.iter().zip(expected).find(|(a, b)| a != b);
        if let Some((&first, _)) = first.filter(|_| permuted) {
            self.report_at(rule, first, |v| {
                format!("ModelStructure/{list} is not in ModelVariables order: variable {v} is out of place")
            });
        }
    }

    fn check_model_structure(&mut self) {
        let md = self.md;
        let ms = &md.model_structure;
        let in_range = self.check_indices("Outputs", &ms.outputs)
            & self.check_indices("Derivatives", &ms.derivatives)
            & self.check_indices("InitialUnknowns", &ms.initial_unknowns);
        // The variables with their 1-based indices.
        let indexed = || (1..).zip(&md.model_variables);

        let outputs: Vec<u32> = indexed()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, _)| i)
            .collect();
        self.check_exact_list(
            Rule::Outputs,
            "Outputs",
            &ms.outputs,
            &outputs,
            "has causality=\"output\"",
        );

        // Derivatives: each listed variable must be a state derivative, listed once.
        let mut states = Vec::new();
        let mut seen = HashSet::new();
        for u in &ms.derivatives {
            let Some(v) = md.variable_at(u.index) else {
                continue;
            };
            match &v.value {
                VariableValue::Real(RealVariable { derivative: Some(state), .. }) => states.push(*state),
                _ => self.report_at(Rule::StateDerivatives, u.index, |v| {
                    format!("ModelStructure/Derivatives lists variable {v}, which has no derivative attribute")
                }),
            }
            if !seen.insert(u.index) {
                self.report_at(Rule::StateDerivatives, u.index, |v| {
                    format!("ModelStructure/Derivatives lists variable {v} more than once")
                });
            }
        }

        // InitialUnknowns (section 2.2.8): outputs with initial approx/calculated, calculated
        // parameters, and the states and state derivatives with initial approx/calculated.
        let expected: Vec<u32> = initial_unknowns(
            indexed().map(|(i, v)| (i, v.causality, v.effective_initial())),
            ms.derivatives
                .iter()
                .map(|u| u.index)
                .chain(states.iter().copied()),
            |index| md.variable_at(index).and_then(|v| v.effective_initial()),
        )
        .into_iter()
        .collect();
        self.check_exact_list(
            Rule::InitialUnknowns,
            "InitialUnknowns",
            &ms.initial_unknowns,
            &expected,
            "is an output with initial approx/calculated, a calculatedParameter, or a state or state derivative with initial approx/calculated,",
        );

        if !in_range {
            return;
        }
        // Dependencies may only name the knowns of each list.
        let state_set: HashSet<u32> = states.iter().copied().collect();
        let runtime = "an input, a continuous state or the independent variable";
        let init = "an input, the independent variable or a variable with initial=\"exact\"";
        let lists = [
            ("Outputs", &ms.outputs, runtime),
            ("Derivatives", &ms.derivatives, runtime),
            ("InitialUnknowns", &ms.initial_unknowns, init),
        ];
        for (list, unknowns, knowns) in lists {
            for u in unknowns {
                for &d in u.dependencies.iter().flatten() {
                    let v = md.variable_at(d).expect("index checked");
                    let is_known = if knowns == runtime {
                        matches!(v.causality, Causality::Input | Causality::Independent)
                            || state_set.contains(&d)
                    } else {
                        known_at_initialization(v.causality, v.effective_initial())
                    };
                    if !is_known {
                        let known = self.name_at(d);
                        self.report_at(Rule::Dependencies, u.index, |v| {
                            format!("ModelStructure/{list}: variable {v} depends on {known}, which is not {knowns}")
                        });
                    }
                }
            }
        }
    }
}

impl ModelDescription {
    /// Checks the standard's static rules; all problems are reported, not just the first.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        Checker::run(self, |checker| {
            checker.check_root();
            checker.check_names_and_references();
            for v in &self.model_variables {
                checker.check_variable(v);
            }
            let independents: Vec<&str> = self
                .model_variables
                .iter()
                .filter(|v| v.causality == Causality::Independent)
                .map(|v| v.name.as_str())
                .collect();
            if let [_, second, ..] = independents[..] {
                let names = quoted(independents.iter().copied());
                checker.report(
                    Rule::IndependentVariable,
                    second,
                    format!("variables {names} are all independent; at most one may be"),
                );
            }
            checker.check_type_definitions();
            checker.check_model_structure();
        })
    }
}
