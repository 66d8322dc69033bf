//! Unit declarations of a model (its [`crate::Model::UNITS`]): static data that the front end
//! turns into `<UnitDefinitions>`.

pub use model_description::BaseUnit;

/// A display unit of a [`UnitDecl`]: display value = factor · value + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnitDecl {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// A unit: its name, SI exponents with factor and offset, and display units.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitDecl {
    pub name: &'static str,
    pub base_unit: BaseUnit,
    pub display_units: &'static [DisplayUnitDecl],
}

/// The SI base unit "1" (all exponents 0, factor 1, offset 0), for struct-update syntax:
/// `BaseUnit { a: 1, ..SI_ONE }`.
pub const SI_ONE: BaseUnit = BaseUnit {
    kg: 0,
    m: 0,
    s: 0,
    a: 0,
    k: 0,
    mol: 0,
    cd: 0,
    rad: 0,
    factor: 1.0,
    offset: 0.0,
};

impl UnitDecl {
    /// A unit without display units.
    pub const fn new(name: &'static str, base_unit: BaseUnit) -> Self {
        UnitDecl {
            name,
            base_unit,
            display_units: &[],
        }
    }
}
