//! The variable table: one [`Variable`] per scalar variable. The C layer, the generated
//! modelDescription.xml and the documentation page are all derived from this one table.

/// `causality` of a scalar variable (FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// `variability` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` of a scalar variable (`None` in [`Variable::initial`] means "not given").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

/// A start value; its type must match the variable's [`VarType`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// Which knowns an unknown of the ModelStructure depends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dependencies {
    /// The `dependencies` attribute is omitted: the unknown may depend on every known.
    AllKnowns,
    /// An explicit list of variable names (an empty list writes `dependencies=""`).
    On(&'static [&'static str]),
}

/// One scalar variable of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<Start>,
    /// Name of a unit of [`crate::units`] (`None`: dimensionless, no `unit` attribute).
    pub unit: Option<&'static str>,
    pub description: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// For outputs: what they depend on during step mode (ModelStructure/Outputs).
    pub dependencies: Dependencies,
    /// For initial unknowns: what they depend on in initialization mode.
    pub initial_dependencies: Dependencies,
}

impl Variable {
    fn base(
        value_reference: u32,
        name: &'static str,
        var_type: VarType,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        Variable {
            name,
            value_reference,
            var_type,
            causality,
            variability,
            initial: None,
            start: None,
            unit: None,
            description: "",
            min: None,
            max: None,
            dependencies: Dependencies::AllKnowns,
            initial_dependencies: Dependencies::AllKnowns,
        }
    }

    /// A continuous Real input with a start value.
    pub fn real_input(vr: u32, name: &'static str, unit: Option<&'static str>, start: f64) -> Self {
        Variable {
            start: Some(Start::Real(start)),
            unit,
            ..Self::base(
                vr,
                name,
                VarType::Real,
                Causality::Input,
                Variability::Continuous,
            )
        }
    }

    /// A Real output (initial calculated) of the given variability.
    pub fn real_output(
        vr: u32,
        name: &'static str,
        unit: Option<&'static str>,
        variability: Variability,
    ) -> Self {
        Variable {
            initial: Some(Initial::Calculated),
            unit,
            ..Self::base(vr, name, VarType::Real, Causality::Output, variability)
        }
    }

    /// A fixed Real parameter with initial exact.
    pub fn real_parameter(
        vr: u32,
        name: &'static str,
        unit: Option<&'static str>,
        start: f64,
    ) -> Self {
        Variable {
            initial: Some(Initial::Exact),
            start: Some(Start::Real(start)),
            unit,
            ..Self::base(
                vr,
                name,
                VarType::Real,
                Causality::Parameter,
                Variability::Fixed,
            )
        }
    }

    /// A fixed Real calculated parameter (initial calculated).
    pub fn real_calculated_parameter(
        vr: u32,
        name: &'static str,
        unit: Option<&'static str>,
    ) -> Self {
        Variable {
            initial: Some(Initial::Calculated),
            unit,
            ..Self::base(
                vr,
                name,
                VarType::Real,
                Causality::CalculatedParameter,
                Variability::Fixed,
            )
        }
    }

    /// A fixed Integer parameter with initial exact.
    pub fn integer_parameter(vr: u32, name: &'static str, start: i32) -> Self {
        Variable {
            initial: Some(Initial::Exact),
            start: Some(Start::Integer(start)),
            ..Self::base(
                vr,
                name,
                VarType::Integer,
                Causality::Parameter,
                Variability::Fixed,
            )
        }
    }

    /// A fixed Boolean parameter with initial exact.
    pub fn boolean_parameter(vr: u32, name: &'static str, start: bool) -> Self {
        Variable {
            initial: Some(Initial::Exact),
            start: Some(Start::Boolean(start)),
            ..Self::base(
                vr,
                name,
                VarType::Boolean,
                Causality::Parameter,
                Variability::Fixed,
            )
        }
    }

    pub fn describe(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    pub fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }

    pub fn depends_on(mut self, names: &'static [&'static str]) -> Self {
        self.dependencies = Dependencies::On(names);
        self
    }

    pub fn initially_depends_on(mut self, names: &'static [&'static str]) -> Self {
        self.initial_dependencies = Dependencies::On(names);
        self
    }

    /// `initial` as the standard defines it when the attribute is absent (table of 2.2.7):
    /// inputs have no `initial`, parameters default to exact, outputs to calculated.
    #[inline]
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        match self.causality {
            Causality::Input => None,
            Causality::Parameter => Some(Initial::Exact),
            Causality::CalculatedParameter | Causality::Output => Some(Initial::Calculated),
            Causality::Local => match self.variability {
                Variability::Constant => Some(Initial::Exact),
                _ => Some(Initial::Calculated),
            },
        }
    }

    /// Whether the variable is a ModelStructure/InitialUnknown (FMI 2.0 section 2.2.8).
    pub fn is_initial_unknown(&self) -> bool {
        match self.causality {
            Causality::Output => matches!(
                self.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            ),
            Causality::CalculatedParameter => true,
            _ => false,
        }
    }
}

/// Checks the table's internal consistency: unique names and value references, start values of
/// the right type where the standard requires them and none where it forbids them, known
/// dependency names and units.
pub fn validate_table(variables: &[Variable]) -> Result<(), String> {
    for (i, v) in variables.iter().enumerate() {
        if v.name.is_empty() {
            return Err(format!("variable {i} has an empty name"));
        }
        if variables[..i].iter().any(|w| w.name == v.name) {
            return Err(format!("variable name `{}` is used twice", v.name));
        }
        if variables[..i]
            .iter()
            .any(|w| w.value_reference == v.value_reference)
        {
            return Err(format!(
                "value reference {} is used twice (second time by `{}`)",
                v.value_reference, v.name
            ));
        }
        let needs_start = v.causality == Causality::Input
            || matches!(
                v.effective_initial(),
                Some(Initial::Exact | Initial::Approx)
            );
        match (v.start, needs_start) {
            (None, true) => return Err(format!("`{}` needs a start value", v.name)),
            (Some(_), false) => {
                return Err(format!(
                    "`{}` has initial=calculated and must not have a start value",
                    v.name
                ))
            }
            _ => {}
        }
        let type_ok = match v.start {
            None => true,
            Some(Start::Real(x)) => v.var_type == VarType::Real && x.is_finite(),
            Some(Start::Integer(_)) => v.var_type == VarType::Integer,
            Some(Start::Boolean(_)) => v.var_type == VarType::Boolean,
        };
        if !type_ok {
            return Err(format!(
                "start value of `{}` does not match its type {:?} (or is not finite)",
                v.name, v.var_type
            ));
        }
        if let Some(unit) = v.unit {
            if crate::units::find(unit).is_none() {
                return Err(format!("`{}` uses the unknown unit `{unit}`", v.name));
            }
        }
        for deps in [v.dependencies, v.initial_dependencies] {
            if let Dependencies::On(names) = deps {
                for name in names {
                    if !variables.iter().any(|w| w.name == *name) {
                        return Err(format!(
                            "`{}` depends on `{name}`, which is not a variable",
                            v.name
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}
