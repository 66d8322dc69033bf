//! What both validators share: the one list of rules ([`Rule`]), the [`Problem`] they report,
//! the [`Checker`] that collects them, the table of `initial` by causality and variability
//! ([`initial_case`]) and the rules written once for both versions.

use std::collections::BTreeSet;
use std::fmt;

use crate::vocabulary::{Causality, DependencyKind, Initial, Variability};

/// Which `initial` values a causality/variability combination allows, named by the cases A to
/// E of FMI 2.0's table (section 2.2.7). FMI 3.0 has the same combinations and cases and
/// differs in two: parameters (B) take only `exact`, and inputs (D) take `exact` where FMI
/// 2.0 takes none ([`InitialCase::allowed_in_fmi3`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialCase {
    /// A: only `exact` (default `exact`).
    A,
    /// B: `exact` (default) or `approx`.
    B,
    /// C: `calculated` (default) or `approx`.
    C,
    /// D: no `initial` attribute (inputs).
    D,
    /// E: `calculated` (default), `exact` or `approx`.
    E,
    /// The independent variable: no `initial` attribute.
    Independent,
}

impl InitialCase {
    /// The `initial` values FMI 2.0 allows in this case, the default first.
    pub fn allowed(self) -> &'static [Initial] {
        match self {
            InitialCase::A => &[Initial::Exact],
            InitialCase::B => &[Initial::Exact, Initial::Approx],
            InitialCase::C => &[Initial::Calculated, Initial::Approx],
            InitialCase::D | InitialCase::Independent => &[],
            InitialCase::E => &[Initial::Calculated, Initial::Exact, Initial::Approx],
        }
    }

    /// The `initial` value in force in FMI 2.0 when the attribute is absent.
    pub fn default_initial(self) -> Option<Initial> {
        self.allowed().first().copied()
    }

    /// The `initial` values FMI 3.0 allows in this case, the default first: FMI 2.0's, except
    /// that parameters (B) and inputs (D) take only `exact`.
    pub fn allowed_in_fmi3(self) -> &'static [Initial] {
        match self {
            InitialCase::B | InitialCase::D => &[Initial::Exact],
            case => case.allowed(),
        }
    }
}

/// The case of a causality/variability combination in FMI 2.0, or `None` if the standard
/// forbids it (and for `structuralParameter`, which FMI 2.0 does not have).
pub fn initial_case(causality: Causality, variability: Variability) -> Option<InitialCase> {
    case_of(causality, variability).filter(|_| causality != Causality::StructuralParameter)
}

/// The case of a combination in either version; a structural parameter (FMI 3.0) is in the
/// parameters' case.
pub(crate) fn case_of(causality: Causality, variability: Variability) -> Option<InitialCase> {
    use Causality as C;
    use Variability as V;
    match (variability, causality) {
        (V::Constant, C::Output | C::Local) => Some(InitialCase::A),
        (V::Fixed | V::Tunable, C::Parameter | C::StructuralParameter) => Some(InitialCase::B),
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => Some(InitialCase::C),
        (V::Discrete | V::Continuous, C::Input) => Some(InitialCase::D),
        (V::Discrete | V::Continuous, C::Output | C::Local) => Some(InitialCase::E),
        (V::Continuous, C::Independent) => Some(InitialCase::Independent),
        _ => None,
    }
}

/// The InitialUnknowns both versions prescribe, in the order of their keys (FMI 2.0: indices,
/// FMI 3.0: value references): of `variables` (key, causality, `initial` in force) the outputs
/// with initial approx or calculated and the calculated parameters, and those of the states and
/// state derivatives (`states`) whose `initial` (`initial_of`) is approx or calculated.
pub(crate) fn initial_unknowns(
    variables: impl Iterator<Item = (u32, Causality, Option<Initial>)>,
    states: impl Iterator<Item = u32>,
    initial_of: impl Fn(u32) -> Option<Initial>,
) -> BTreeSet<u32> {
    let unknown = |initial| matches!(initial, Some(Initial::Approx | Initial::Calculated));
    let mut expected: BTreeSet<u32> = variables
        .filter(|&(_, causality, initial)| match causality {
            Causality::Output => unknown(initial),
            Causality::CalculatedParameter => true,
            _ => false,
        })
        .map(|(key, ..)| key)
        .collect();
    expected.extend(states.filter(|key| unknown(initial_of(*key))));
    expected
}

/// Whether a variable is a known in Initialization Mode (both versions): an input, the
/// independent variable, or a variable with initial exact.
pub(crate) fn known_at_initialization(causality: Causality, initial: Option<Initial>) -> bool {
    matches!(causality, Causality::Input | Causality::Independent)
        || initial == Some(Initial::Exact)
}

/// What is wrong with an unknown's `dependenciesKind` (both versions), if anything: it is given
/// without `dependencies`, or with another number of entries.
pub(crate) fn dependencies_kind_problem(
    dependencies: Option<&[u32]>,
    kinds: &Option<Vec<DependencyKind>>,
) -> Option<String> {
    match (dependencies.map(<[u32]>::len), kinds.as_ref().map(Vec::len)) {
        (None, Some(_)) => Some("dependenciesKind without dependencies".to_string()),
        (Some(d), Some(k)) if d != k => {
            Some(format!("{d} dependencies but {k} dependenciesKind entries"))
        }
        _ => None,
    }
}

/// Names as a readable list, each in quotes: `"a", "b"`.
pub(crate) fn quoted<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<String> = names.map(|n| format!("\"{n}\"")).collect();
    names.join(", ")
}

/// Values of an enumeration as a readable list, e.g. `exact, approx`.
pub(crate) fn spellings<T: std::fmt::Display>(values: &[T]) -> String {
    let spellings: Vec<String> = values.iter().map(T::to_string).collect();
    spellings.join(", ")
}

/// The rule a [`Problem`] breaks, one list for both versions: a rule of one version only says
/// so. The FMI 2.0 checks are those of the FMI 2.0.x standard, sections 2.2.1 to 2.2.8; the
/// FMI 3.0 checks those of sections 2.4.3 to 2.4.8 of FMI 3.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    /// `fmiVersion` must be `"2.0"` (FMI 2.0) or start with `3.` (FMI 3.0).
    FmiVersion,
    /// modelName and guid (FMI 2.0), modelName, instantiationToken and the CoSimulation
    /// modelIdentifier (FMI 3.0) must not be empty.
    EmptyRequiredAttribute,
    /// At least one interface element: ModelExchange or CoSimulation (FMI 2.0; FMI 3.0 also
    /// ScheduledExecution).
    NoInterface,
    /// FMI 2.0: `modelIdentifier` must be a valid C identifier (it prefixes the exported
    /// functions and names the binary).
    ModelIdentifier,
    /// FMI 2.0: a variable name must be non-empty and, for `variableNamingConvention="flat"`,
    /// free of carriage return, line feed and tab.
    VariableName,
    /// Variable names must be unique.
    DuplicateName,
    /// FMI 2.0: variables of one base type that share a value reference are aliases; an alias
    /// set may hold at most one `start` value and at most one variable the environment sets
    /// (input or parameter). FMI 3.0: value references are unique.
    DuplicateValueReference,
    /// The causality/variability combination is one the standard forbids (in FMI 2.0 also
    /// causality `structuralParameter`, which only FMI 3.0 has).
    CausalityVariability,
    /// The `initial` value is not allowed for the causality/variability combination.
    Initial,
    /// A `start` value is required (initial exact or approx, inputs; in FMI 3.0 also
    /// parameters and constants).
    StartMissing,
    /// A `start` value is forbidden (initial calculated, causality independent).
    StartForbidden,
    /// Only Real (FMI 2.0) or Float32/Float64 (FMI 3.0) variables may be continuous.
    ContinuousNonReal,
    /// The independent variable must be Real (Float32/Float64); FMI 2.0 allows at most one,
    /// FMI 3.0 requires exactly one.
    IndependentVariable,
    /// A unit named by a variable or type is not defined in UnitDefinitions.
    UndefinedUnit,
    /// A displayUnit is given without a unit or is not defined in its unit's definition.
    UndefinedDisplayUnit,
    /// FMI 2.0: a declaredType is not defined in TypeDefinitions.
    UndefinedDeclaredType,
    /// FMI 2.0: a declaredType is of another base type than the variable.
    DeclaredTypeMismatch,
    /// `min` must not exceed `max`.
    MinMax,
    /// `start` must lie within `[min, max]` (FMI 3.0: and within the range of Float32).
    StartOutOfRange,
    /// FMI 3.0: `nominal` must be positive and finite.
    Nominal,
    /// A `derivative` attribute must point to an existing Real (Float) variable.
    Derivative,
    /// ModelStructure's outputs must be exactly the outputs (FMI 2.0: in ModelVariables
    /// order; FMI 3.0: each once).
    Outputs,
    /// ModelStructure's state derivatives (`Derivatives`, `ContinuousStateDerivative`) may
    /// only be variables with a `derivative` attribute, each once (FMI 2.0).
    StateDerivatives,
    /// ModelStructure's InitialUnknowns must be exactly the variables the standard prescribes
    /// (FMI 2.0: in ModelVariables order; FMI 3.0: each once).
    InitialUnknowns,
    /// ModelStructure names a variable that does not exist: an index outside `1..=number of
    /// variables` (FMI 2.0), a value reference of no variable (FMI 3.0).
    UnknownIndex,
    /// A dependency names a variable that is not a known of its list.
    Dependencies,
    /// `dependenciesKind` needs `dependencies` and must have as many entries.
    DependenciesKind,
    /// FMI 3.0: DefaultExperiment's startTime < stopTime, stepSize and tolerance > 0.
    DefaultExperiment,
    /// FMI 3.0: log category names are unique and not empty.
    LogCategories,
}

/// One violation found by a validator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub rule: Rule,
    /// The variable (or element) concerned.
    pub subject: String,
    /// A readable sentence about the violation.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?} ({}): {}", self.rule, self.subject, self.message)
    }
}

/// A validator at work, the same for both versions: the description it checks and the problems
/// found so far, in the order found.
pub(crate) struct Checker<'m, M> {
    pub(crate) md: &'m M,
    problems: Vec<Problem>,
}

impl<'m, M> Checker<'m, M> {
    /// Runs `checks` over `md`: `Ok` when they find nothing, else every problem in the order
    /// found.
    pub(crate) fn run(md: &'m M, checks: impl FnOnce(&mut Self)) -> Result<(), Vec<Problem>> {
        let mut checker = Checker {
            md,
            problems: Vec::new(),
        };
        checks(&mut checker);
        if checker.problems.is_empty() {
            Ok(())
        } else {
            Err(checker.problems)
        }
    }

    pub(crate) fn report(&mut self, rule: Rule, subject: &str, message: impl Into<String>) {
        self.problems.push(Problem {
            rule,
            subject: subject.to_string(),
            message: message.into(),
        });
    }

    /// The range rules, one for both versions: `min <= max`, which a NaN bound breaks, and
    /// `min <= start <= max`, which a NaN start or bound breaks in FMI 2.0 (`nan_outside`) but
    /// not in FMI 3.0. The messages are the version's: `min_max(min, max)`, `outside(start)`.
    pub(crate) fn range_rules<T: PartialOrd + Copy>(
        &mut self,
        subject: &str,
        [min, max, start]: [Option<T>; 3],
        nan_outside: bool,
        min_max: impl FnOnce(T, T) -> String,
        outside: impl FnOnce(T) -> String,
    ) {
        if let (Some(lo), Some(hi)) = (min, max) {
            if !(lo <= hi) {
                self.report(Rule::MinMax, subject, min_max(lo, hi));
            }
        }
        let beyond = |a: T, b: T| if nan_outside { !(a <= b) } else { a > b };
        if let Some(s) = start {
            if min.is_some_and(|lo| beyond(lo, s)) || max.is_some_and(|hi| beyond(s, hi)) {
                self.report(Rule::StartOutOfRange, subject, outside(s));
            }
        }
    }
}
