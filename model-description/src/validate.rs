//! Static checks of the rules of the FMI 2.0 standard (placeholder: being written).

use crate::types::*;

/// Which `initial` values a causality/variability combination allows (FMI 2.0 section 2.2.7,
/// cases A to E of the combination table).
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
    /// The `initial` values this case allows.
    pub fn allowed(self) -> &'static [Initial] {
        match self {
            InitialCase::A => &[Initial::Exact],
            InitialCase::B => &[Initial::Exact, Initial::Approx],
            InitialCase::C => &[Initial::Calculated, Initial::Approx],
            InitialCase::D | InitialCase::Independent => &[],
            InitialCase::E => &[Initial::Calculated, Initial::Exact, Initial::Approx],
        }
    }

    /// The `initial` value in force when the attribute is absent.
    pub fn default_initial(self) -> Option<Initial> {
        self.allowed().first().copied()
    }
}

/// The case of a causality/variability combination, or `None` if the standard forbids it.
pub fn initial_case(causality: Causality, variability: Variability) -> Option<InitialCase> {
    use Causality as C;
    use Variability as V;
    match (variability, causality) {
        (V::Constant, C::Output | C::Local) => Some(InitialCase::A),
        (V::Fixed | V::Tunable, C::Parameter) => Some(InitialCase::B),
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => Some(InitialCase::C),
        (V::Discrete | V::Continuous, C::Input) => Some(InitialCase::D),
        (V::Discrete | V::Continuous, C::Output | C::Local) => Some(InitialCase::E),
        (V::Continuous, C::Independent) => Some(InitialCase::Independent),
        _ => None,
    }
}

/// The rule a [`Problem`] breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    FmiVersion,
}

/// One violation found by [`ModelDescription::validate`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub rule: Rule,
    /// The variable (or element) concerned.
    pub subject: String,
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl ModelDescription {
    /// Checks the standard's static rules; all problems are reported, not just the first.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        let problems: Vec<Problem> = Vec::new();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }
}
