//! The unit definitions a variable table may refer to by name, written into
//! `<UnitDefinitions>` when used.

/// A unit: exponents of the SI base units (kg, m, s, A, K, mol, cd, rad) and a factor, as in
/// `<BaseUnit>` (value in base units = factor · value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub rad: i32,
    pub factor: f64,
}

const fn unit(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    a: i32,
    rad: i32,
    factor: f64,
) -> UnitDef {
    UnitDef {
        name,
        kg,
        m,
        s,
        a,
        rad,
        factor,
    }
}

/// Every unit known to the layer.
pub const UNITS: &[UnitDef] = &[
    // rpm = rad/s · π/30
    unit("rpm", 0, 0, -1, 0, 1, std::f64::consts::PI / 30.0),
    unit("A", 0, 0, 0, 1, 0, 1.0),
    unit("N.m", 1, 2, -2, 0, 0, 1.0),
    unit("N.m/A", 1, 2, -2, -1, 0, 1.0),
    unit("s", 0, 0, 1, 0, 0, 1.0),
    unit("rad/s", 0, 0, -1, 0, 1, 1.0),
    unit("deg", 0, 0, 0, 0, 1, std::f64::consts::PI / 180.0),
    unit("1/s", 0, 0, -1, 0, 0, 1.0),
    unit("1/s2", 0, 0, -2, 0, 0, 1.0),
];

/// Looks a unit up by name.
pub fn find(name: &str) -> Option<&'static UnitDef> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpm_factor_is_pi_over_30() {
        // 30 rpm is π rad/s.
        let rpm = find("rpm").unwrap();
        assert_eq!(rpm.factor, 0.10471975511965977);
        assert!((30.0 * rpm.factor - std::f64::consts::PI).abs() < 1e-15);
        assert!(find("furlong").is_none());
    }
}
