//! modelDescription.xml, written once for both versions: the identity hash (GUID or
//! instantiationToken), the co-simulation capabilities, the units the variables use, the log
//! categories, the default experiment, the variables (with FMI 3.0's independent variable
//! `time`), the ModelStructure's unknowns and dependencies, and the checks every model gets as
//! a test. The two versions' `model-description` types name these elements alike, so one macro
//! (`typed!`) maps them for both ([`Typed`]); what the standards make different are the
//! functions of [`Describe`].

use sha2::{Digest, Sha256};

use model_description::{BaseUnit, DefaultExperiment, LogCategory, Problem};

use crate::version::FmiVersion;
use crate::{Causality, Dependencies, DisplayUnitDecl, Initial, Model, Value, VarType};
use crate::{Variability, Variable};

/// The token's value while hashing.
const TOKEN_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// A version's description writer, over the shared skeleton.
pub trait Describe: FmiVersion {
    /// The error statuses the description of `logStatusError` names. Like every text of the
    /// description it is part of the GUID or token: a byte changed re-keys every FMU.
    const ERROR_STATUSES: &'static str;
    /// The conventions of this version's front end, as HTML list items for the documentation
    /// page (after those both versions share).
    const CONVENTIONS_HTML: &'static str;

    /// The version's typed description (`model-description`'s types).
    type Description: Typed;
    /// The `initial` attribute the version writes for `var`.
    fn initial(var: &Variable) -> Option<Initial>;
    /// How the ModelStructure names the variable at `position`.
    fn unknown_key(variables: &[Variable], position: usize) -> u32;
    /// What only this version writes, after the shared elements.
    fn finish(_description: &mut Self::Description) {}
}

/// A version's typed description as the skeleton writes and checks it; implemented by
/// `typed!`.
pub trait Typed: PartialEq + Sized {
    fn assemble(parts: Parts<'_>) -> Self;
    fn to_xml(&self) -> String;
    fn from_xml(xml: &str) -> Result<Self, model_description::Error>;
    fn validate(&self) -> Result<(), Vec<Problem>>;
}

/// A unit as written: name, base unit and display units.
pub type UnitParts = (&'static str, BaseUnit, &'static [DisplayUnitDecl]);

/// An unknown of the ModelStructure as written: its key and its dependencies' keys (`None`:
/// may depend on every known).
pub type UnknownParts = (u32, Option<Vec<u32>>);

/// What both versions write, before the version's types.
pub struct Parts<'a> {
    pub model_identifier: &'static str,
    pub token: &'a str,
    pub description: &'static str,
    pub generation_tool: String,
    pub units: Vec<UnitParts>,
    pub log_categories: Vec<LogCategory>,
    pub default_experiment: DefaultExperiment,
    /// Each variable with its `initial` attribute and, for a state derivative, the key of its
    /// state.
    pub variables: Vec<(Variable, Option<Initial>, Option<u32>)>,
    pub outputs: Vec<UnknownParts>,
    /// The state derivatives (FMI 2.0 Derivatives, FMI 3.0 ContinuousStateDerivative).
    pub derivatives: Vec<UnknownParts>,
    pub initial_unknowns: Vec<UnknownParts>,
}

/// The GUID (FMI 2.0) or instantiationToken (FMI 3.0) of `M`: the first 128 bits of SHA-256
/// over the version's description written with a zero token, as `{8-4-4-4-12}` hex. Any
/// change of the declarations, the capabilities or the layer's version changes it.
pub fn token<M: Model, V: Describe>() -> String {
    let digest = Sha256::digest(description::<M, V>(TOKEN_PLACEHOLDER).to_xml().as_bytes());
    let mut hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    for at in [20, 16, 12, 8] {
        hex.insert(at, '-');
    }
    format!("{{{hex}}}")
}

/// The complete modelDescription.xml of `M` in version `V`.
pub fn model_description_xml<M: Model, V: Describe>() -> String {
    description::<M, V>(&token::<M, V>()).to_xml()
}

/// The checks every model gets as a test from the export macros: value references are the
/// declaration positions, every dependency name resolves, start values have their variable's
/// type and are finite, units are declared once, and the version's description passes its
/// validator and reads back to the same description.
pub fn check<M: Model, V: Describe>() -> Result<(), String> {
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
    let md = description::<M, V>(&token::<M, V>());
    if let Err(found) = md.validate() {
        problems.extend(found.iter().map(Problem::to_string));
    }
    match V::Description::from_xml(&md.to_xml()) {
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

/// The typed description of `M` in version `V` with `token` as its GUID or
/// instantiationToken.
fn description<M: Model, V: Describe>(token: &str) -> V::Description {
    let variables = M::VARIABLES;
    let info = M::info();
    let e = info.default_experiment;
    let unknown = |position: usize, deps: Dependencies| {
        let key = |i: usize| V::unknown_key(variables, i);
        (key(position), dependencies(variables, deps, key))
    };
    let time = time_variable::<M, V>();
    let mut md = V::Description::assemble(Parts {
        model_identifier: M::MODEL_IDENTIFIER,
        token,
        description: info.description,
        // Names the front end as every description has since the first release.
        generation_tool: format!(
            "fopid-fmu {}-export {}",
            V::PREFIX,
            env!("CARGO_PKG_VERSION")
        ),
        units: used_units::<M>(time.and_then(|t| t.unit)),
        log_categories: crate::log_categories::NAMES
            .iter()
            .zip(log_category_descriptions::<V>())
            .map(|(name, description)| LogCategory {
                name: name.to_string(),
                description: Some(description),
            })
            .collect(),
        default_experiment: DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            tolerance: None,
            step_size: Some(e.step_size),
        },
        variables: variables
            .iter()
            .chain(&time)
            .map(|v| {
                let state = v.derivative.map(|s| V::unknown_key(variables, s as usize));
                (*v, V::initial(v), state)
            })
            .collect(),
        outputs: (variables.iter().enumerate())
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, v)| unknown(i, v.dependencies))
            .collect(),
        derivatives: (variables.iter().enumerate())
            .filter(|(_, v)| v.derivative.is_some())
            .map(|(i, v)| unknown(i, v.dependencies))
            .collect(),
        initial_unknowns: (variables.iter().enumerate())
            .filter(|(i, v)| is_initial_unknown(variables, *i, v))
            .map(|(i, v)| unknown(i, v.initial_dependencies))
            .collect(),
    });
    V::finish(&mut md);
    md
}

/// What the log categories log, in the order of [`crate::log_categories::NAMES`].
fn log_category_descriptions<V: Describe>() -> [String; 3] {
    let p = V::PREFIX;
    [
        format!(
            "Calls that return {}, with the reason (always logged)",
            V::ERROR_STATUSES
        ),
        format!("Calls that return {p}Warning or {p}Discard, with the reason"),
        "Every FMI function call with its arguments".to_string(),
    ]
}

/// The independent variable `time`, which FMI 3.0 declares after the model's variables.
pub(crate) fn time_variable<M: Model, V: FmiVersion>() -> Option<Variable> {
    V::TIME_VARIABLE.then_some(Variable {
        name: "time",
        value_reference: M::VARIABLES.len() as u32,
        var_type: VarType::Real,
        causality: Causality::Independent,
        variability: Variability::Continuous,
        initial: None,
        start: None,
        min: None,
        max: None,
        unit: Some("s"),
        display_unit: None,
        quantity: None,
        description: "Simulation time",
        dependencies: Dependencies::AllKnowns,
        initial_dependencies: Dependencies::AllKnowns,
        derivative: None,
    })
}

/// The declared units the variables name, in order of first use, with `extra` (the unit of
/// `time`) last and declared as the second when the model does not declare it (the derive
/// checks the variables' units against nothing, the validator does).
fn used_units<M: Model>(extra: Option<&'static str>) -> Vec<UnitParts> {
    let mut used: Vec<&str> = Vec::new();
    for unit in M::VARIABLES.iter().filter_map(|v| v.unit).chain(extra) {
        if !used.contains(&unit) {
            used.push(unit);
        }
    }
    let second = BaseUnit {
        s: 1,
        ..crate::units::SI_ONE
    };
    used.into_iter()
        .filter_map(|name| match M::UNITS.iter().find(|u| u.name == name) {
            Some(u) => Some((u.name, u.base_unit.clone(), u.display_units)),
            None if Some(name) == extra => Some((name, second.clone(), &[][..])),
            None => None,
        })
        .collect()
}

/// Whether the variable at `position` is an initial unknown of the ModelStructure (both
/// versions: outputs, continuous states and state derivatives with initial approx or
/// calculated, and calculated parameters).
fn is_initial_unknown(variables: &[Variable], position: usize, var: &Variable) -> bool {
    let calculated = matches!(
        var.effective_initial(),
        Some(Initial::Approx | Initial::Calculated)
    );
    let state = (variables.iter()).any(|v| v.derivative == Some(position as u32));
    match var.causality {
        Causality::CalculatedParameter => true,
        _ if var.derivative.is_some() || state => calculated,
        Causality::Output => calculated,
        _ => false,
    }
}

/// The dependencies of an unknown as sorted keys (`key` turns a variable's position into the
/// version's reference); `None` for "may depend on every known". The names were checked when
/// the model was compiled; one not found is left out and then reported by [`check`] through
/// the validator.
fn dependencies(
    variables: &[Variable],
    deps: Dependencies,
    key: impl Fn(usize) -> u32,
) -> Option<Vec<u32>> {
    match deps {
        Dependencies::AllKnowns => None,
        Dependencies::On(names) => {
            let mut keys: Vec<u32> = names
                .iter()
                .filter_map(|n| variables.iter().position(|v| v.name == *n))
                .map(key)
                .collect();
            keys.sort_unstable();
            Some(keys)
        }
    }
}

/// A Real (or an Integer widened) of an optional declared value.
pub(crate) fn real(value: Option<Value>) -> Option<f64> {
    match value {
        Some(Value::Real(x)) => Some(x),
        Some(Value::Integer(x)) => Some(f64::from(x)),
        _ => None,
    }
}

/// An Integer of an optional declared value.
pub(crate) fn integer(value: Option<Value>) -> Option<i32> {
    match value {
        Some(Value::Integer(x)) => Some(x),
        _ => None,
    }
}

/// A Boolean of an optional declared value.
pub(crate) fn boolean(value: Option<Value>) -> Option<bool> {
    match value {
        Some(Value::Boolean(b)) => Some(b),
        _ => None,
    }
}

/// Implements [`Typed`] for the `model-description` types of the module `$m`. The two
/// versions' elements have the same names and fields but for what is given: the variable
/// element, the Real type element, the Integer element's other fields, the DisplayUnit's other
/// fields, the field an Unknown names its variable by and the list of state derivatives.
macro_rules! typed {
    ($($m:ident)::+ {
        variable: $var:ident,
        real: $real:ident($real_ty:ident),
        integer: $integer:expr,
        display_unit: { $($display:tt)* },
        unknown: $key:ident,
        derivatives: $derivatives:ident $(,)?
    }) => {
        const _: () = {
            use $($m::)+{
                BooleanVariable, CoSimulation, DisplayUnit, IntegerVariable, ModelDescription,
                Unit, Unknown, VariableValue,
            };
            use $crate::description::{boolean, integer, real, Parts, Typed, UnknownParts};
            use $crate::{VarType, Variable};

            // FMI 2.0's fields take the declared types as they are.
            #[allow(clippy::useless_conversion)]
            fn variable(
                (v, initial, derivative): &(Variable, Option<$crate::Initial>, Option<u32>),
            ) -> $($m::)+$var {
                let text = |s: Option<&str>| s.map(str::to_string);
                let value = match v.var_type {
                    VarType::Real => VariableValue::$real($($m::)+$real_ty {
                        quantity: text(v.quantity),
                        unit: text(v.unit),
                        display_unit: text(v.display_unit),
                        min: real(v.min),
                        max: real(v.max),
                        start: real(v.start_value()),
                        derivative: *derivative,
                        ..Default::default()
                    }),
                    VarType::Integer => VariableValue::Integer(IntegerVariable {
                        quantity: text(v.quantity),
                        min: integer(v.min).map(Into::into),
                        max: integer(v.max).map(Into::into),
                        start: integer(v.start_value()).map(Into::into),
                        ..$integer
                    }),
                    VarType::Boolean => VariableValue::Boolean(BooleanVariable {
                        start: boolean(v.start_value()),
                        ..Default::default()
                    }),
                };
                let mut out = $($m::)+$var::new(v.name, v.value_reference, value);
                out.description = (!v.description.is_empty()).then(|| v.description.to_string());
                out.causality = v.causality;
                out.variability = v.variability.into();
                out.initial = *initial;
                out
            }

            fn unknown((key, dependencies): UnknownParts) -> Unknown {
                Unknown {
                    $key: key,
                    dependencies,
                    dependencies_kind: None,
                }
            }

            impl Typed for ModelDescription {
                fn assemble(p: Parts<'_>) -> Self {
                    let mut md = ModelDescription::new(p.model_identifier, p.token);
                    md.description = Some(p.description.to_string());
                    md.generation_tool = Some(p.generation_tool);
                    md.co_simulation = Some(CoSimulation {
                        can_handle_variable_communication_step_size: true,
                        can_get_and_set_fmu_state: true,
                        can_serialize_fmu_state: true,
                        ..CoSimulation::new(p.model_identifier)
                    });
                    md.unit_definitions = (p.units.into_iter())
                        .map(|(name, base_unit, display_units)| Unit {
                            name: name.to_string(),
                            base_unit: Some(base_unit),
                            display_units: (display_units.iter())
                                .map(|d| DisplayUnit {
                                    name: d.name.to_string(),
                                    factor: d.factor,
                                    offset: d.offset,
                                    $($display)*
                                })
                                .collect(),
                        })
                        .collect();
                    md.log_categories = p.log_categories;
                    md.default_experiment = Some(p.default_experiment);
                    md.model_variables = p.variables.iter().map(variable).collect();
                    md.model_structure.outputs = p.outputs.into_iter().map(unknown).collect();
                    md.model_structure.$derivatives =
                        p.derivatives.into_iter().map(unknown).collect();
                    md.model_structure.initial_unknowns =
                        p.initial_unknowns.into_iter().map(unknown).collect();
                    md
                }

                fn to_xml(&self) -> String {
                    ModelDescription::to_xml(self)
                }

                fn from_xml(xml: &str) -> Result<Self, model_description::Error> {
                    ModelDescription::from_xml(xml)
                }

                fn validate(&self) -> Result<(), Vec<model_description::Problem>> {
                    ModelDescription::validate(self)
                }
            }
        };
    };
}
pub(crate) use typed;
