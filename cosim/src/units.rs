//! Converting an SSP parameter value to the unit of the FMU variable it is bound to.
//!
//! An `ssv:Real` may state its `unit`. A value in the variable's own unit (the same name) is
//! taken as it is. Otherwise it is converted through the SI base units: the parameter's unit is
//! defined by the SSP (the parameter set's `ssv:Units`, else the document's `ssd:Units`), else
//! by the FMU's `UnitDefinitions`; the variable's unit by the FMU's. Both must have the same SI
//! exponents; value in SI = factor·value + offset (offsets left out for a `relativeQuantity`).
//! A display unit of the variable's unit is accepted too (display = factor·value + offset).
//! Anything else (an unknown unit, another quantity, a variable without a unit, a result that is
//! not finite) is refused: a value applied in the wrong unit would run a wrong simulation.

use crate::model::{BaseUnit, ModelInfo, VariableInfo};
use crate::ssp::ParameterUnit;

/// `value` in `unit` expressed in `variable`'s unit (see the module documentation); the error
/// says why it cannot be.
pub(crate) fn convert(
    value: f64,
    unit: &ParameterUnit,
    model: &ModelInfo,
    variable: &VariableInfo,
) -> Result<f64, String> {
    let given = format!("value {value} is given in '{}'", unit.name);
    let Some(target) = variable.unit.as_deref() else {
        return Err(format!(
            "{given}, but the FMU's variable declares no unit to convert it to"
        ));
    };
    if unit.name == target {
        return Ok(value);
    }
    let target_unit = model.unit(target);
    let source_base = unit
        .definition
        .as_ref()
        .or_else(|| model.unit(&unit.name).and_then(|u| u.base_unit.as_ref()));
    let target_base = target_unit.and_then(|u| u.base_unit.as_ref());
    // A relative quantity (a difference) takes no offsets.
    let absolute = !variable.relative_quantity;
    let offset = |offset: f64| if absolute { offset } else { 0.0 };
    let converted = match (source_base, target_base) {
        (Some(from), Some(to)) => {
            check_scale(&given, &unit.name, from.factor, from.offset)?;
            check_scale(&given, target, to.factor, to.offset)?;
            if exponents(from) != exponents(to) {
                return Err(format!(
                    "{given} ({}), which is not convertible to the variable's unit '{target}' \
                     ({})",
                    dimension(from),
                    dimension(to)
                ));
            }
            (from.factor * value + offset(from.offset) - offset(to.offset)) / to.factor
        }
        _ => {
            let display = target_unit.and_then(|u| {
                u.display_units
                    .iter()
                    .find(|d| d.name == unit.name && !d.inverse)
            });
            let Some(display) = display else {
                let missing = if source_base.is_none() {
                    format!(
                        "'{}' is defined neither by the SSP's Units nor by the FMU's \
                         UnitDefinitions",
                        unit.name
                    )
                } else {
                    format!("the variable's unit '{target}' has no BaseUnit in the FMU")
                };
                return Err(format!(
                    "{given}, the variable's unit is '{target}': cannot convert ({missing})"
                ));
            };
            check_scale(&given, &unit.name, display.factor, display.offset)?;
            (value - offset(display.offset)) / display.factor
        }
    };
    if !converted.is_finite() {
        return Err(format!(
            "{given}: in the variable's unit '{target}' that is {converted}, not a finite number"
        ));
    }
    Ok(converted)
}

fn check_scale(given: &str, name: &str, factor: f64, offset: f64) -> Result<(), String> {
    if factor.is_finite() && factor != 0.0 && offset.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "{given}: unit '{name}' has factor {factor} and offset {offset}, and a conversion \
             needs a finite non-zero factor and a finite offset"
        ))
    }
}

fn exponents(b: &BaseUnit) -> [i32; 8] {
    [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad]
}

/// The SI dimension for messages, e.g. `rad·s^-1`; `1` when dimensionless.
fn dimension(b: &BaseUnit) -> String {
    let names = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
    let parts: Vec<String> = names
        .iter()
        .zip(exponents(b))
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| {
            if e == 1 {
                n.to_string()
            } else {
                format!("{n}^{e}")
            }
        })
        .collect();
    if parts.is_empty() {
        "1".to_string()
    } else {
        parts.join("·")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Causality, DisplayUnitInfo, UnitInfo, ValueKind, Variability};

    const RPM: f64 = 0.10471975511965977;

    /// The default base unit (dimensionless, factor 1, offset 0) as `set` changes it.
    fn si(set: impl FnOnce(&mut BaseUnit)) -> Option<BaseUnit> {
        let mut unit = BaseUnit::default();
        set(&mut unit);
        Some(unit)
    }

    /// An angular speed of `factor` rad/s.
    fn angular_speed(factor: f64) -> Option<BaseUnit> {
        si(|u| (u.s, u.rad, u.factor) = (-1, 1, factor))
    }

    /// The controller's units: rpm (with its rad/s display unit), rad/s, A, degC and K.
    fn model() -> ModelInfo {
        let mut m = ModelInfo::new("m", "2.0", Vec::new());
        let unit = |name: &str, base_unit: Option<BaseUnit>| UnitInfo {
            name: name.into(),
            base_unit,
            display_units: Vec::new(),
        };
        let mut rpm = unit("rpm", angular_speed(RPM));
        rpm.display_units = [("rad/s", RPM), ("rev/min", 1.0)]
            .map(|(name, factor)| DisplayUnitInfo {
                name: name.into(),
                factor,
                offset: 0.0,
                inverse: false,
            })
            .to_vec();
        m.units = vec![
            rpm,
            unit("rad/s", angular_speed(1.0)),
            unit("A", si(|u| u.a = 1)),
            unit("K", si(|u| u.k = 1)),
            unit("degC", si(|u| (u.k, u.offset) = (1, 273.15))),
            unit("bare", None),
            unit("zero", angular_speed(0.0)),
        ];
        m
    }

    fn variable(unit: Option<&str>, relative_quantity: bool) -> VariableInfo {
        VariableInfo {
            name: "v".into(),
            value_reference: 0,
            causality: Causality::Input,
            variability: Variability::Continuous,
            kind: ValueKind::Real,
            settable_at_start: true,
            unit: unit.map(str::to_string),
            relative_quantity,
        }
    }

    fn given(name: &str) -> ParameterUnit {
        ParameterUnit {
            name: name.into(),
            definition: None,
        }
    }

    #[test]
    fn values_in_another_unit_of_the_same_quantity_are_converted() {
        let m = model();
        let speed = variable(Some("rpm"), false);
        // The same unit: the value as it is, no arithmetic.
        assert_eq!(convert(104.72, &given("rpm"), &m, &speed), Ok(104.72));
        // rad/s by the FMU's UnitDefinitions.
        let v = convert(104.72, &given("rad/s"), &m, &speed).unwrap();
        assert_eq!(v, 104.72 / RPM);
        assert!((v - 1000.0).abs() < 0.01, "{v}");
        // A unit the SSP defines, unknown to the FMU: 1 rev/s = 60 rpm.
        let rev_per_s = ParameterUnit {
            name: "rev/s".into(),
            definition: angular_speed(std::f64::consts::TAU),
        };
        let v = convert(1.0, &rev_per_s, &m, &speed).unwrap();
        assert!((v - 60.0).abs() < 1e-12, "{v}");
        // A display unit of the variable's unit.
        assert_eq!(convert(7.0, &given("rev/min"), &m, &speed), Ok(7.0));
        // Offsets: 20 degC = 293.15 K, unless the variable is a relative quantity.
        assert_eq!(
            convert(20.0, &given("degC"), &m, &variable(Some("K"), false)),
            Ok(20.0 + 273.15)
        );
        assert_eq!(
            convert(20.0, &given("degC"), &m, &variable(Some("K"), true)),
            Ok(20.0)
        );
    }

    #[test]
    fn units_that_cannot_be_converted_are_refused_saying_why() {
        let m = model();
        let speed = variable(Some("rpm"), false);
        for (unit, target, needle) in [
            (
                given("A"),
                &speed,
                "(A), which is not convertible to the variable's unit 'rpm' (s^-1·rad)",
            ),
            (
                given("furlong"),
                &speed,
                "'furlong' is defined neither by the SSP's Units nor by the FMU's UnitDefinitions",
            ),
            (
                given("rad/s"),
                &variable(None, false),
                "the FMU's variable declares no unit",
            ),
            (
                given("rad/s"),
                &variable(Some("bare"), false),
                "the variable's unit 'bare' has no BaseUnit",
            ),
            (given("zero"), &speed, "unit 'zero' has factor 0"),
        ] {
            let err = convert(1.0, &unit, &m, target).unwrap_err();
            assert!(err.contains(needle), "{err}");
            assert!(
                err.starts_with(&format!("value 1 is given in '{}'", unit.name))
                    || err.starts_with("unit 'zero'"),
                "{err}"
            );
        }
        // A result beyond f64: refused, not applied as infinity.
        let huge = ParameterUnit {
            name: "fast".into(),
            definition: angular_speed(1e300),
        };
        let err = convert(1e300, &huge, &m, &speed).unwrap_err();
        assert!(err.contains("not a finite number"), "{err}");
    }
}
