//! The words both versions use: the enumerations spelled in the XML (causality, variability,
//! initial, dependency kinds, naming convention, the FMI 2.0 base types and the FMI 3.0 variable
//! types), all made by one macro, and the error for a spelling none of them has.

use std::fmt;
use std::str::FromStr;

/// An enumeration spelled in the XML: `ALL`, `as_str`, `Display`, `FromStr` (exact spelling),
/// the reader's attribute parsing (trimmed) and, when named, the `Default`.
macro_rules! xml_enum {
    ($(#[$meta:meta])* $name:ident $(= $default:ident)? {
        $($(#[$vmeta:meta])* $variant:ident => $text:literal),+ $(,)?
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $name {
            $($(#[$vmeta])* $variant),+
        }

        impl $name {
            /// Every value, in the standard's order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The spelling used in the XML file.
            pub fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        $(impl Default for $name {
            fn default() -> Self {
                $name::$default
            }
        })?

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl FromStr for $name {
            type Err = UnknownEnumValue;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($text => Ok($name::$variant),)+
                    _ => Err(UnknownEnumValue {
                        type_name: stringify!($name),
                        value: s.to_string(),
                        allowed: &[$($text),+],
                    }),
                }
            }
        }

        crate::attributes::display_attribute!(
            $name => format!("one of {}", crate::rules::spellings($name::ALL)),
                |text: &str| text.trim().parse().ok();
        );
    };
}

xml_enum!(
    /// `causality` of a variable (default `local`). `structuralParameter` is FMI 3.0 only: the
    /// FMI 2.0 reader refuses it and the FMI 2.0 checks report it ([`Causality::FMI2`] are the
    /// six FMI 2.0 has).
    Causality = Local {
        StructuralParameter => "structuralParameter",
        Parameter => "parameter",
        CalculatedParameter => "calculatedParameter",
        Input => "input",
        Output => "output",
        Local => "local",
        Independent => "independent",
    }
);

impl Causality {
    /// The causalities of FMI 2.0, in its standard's order: all but `structuralParameter`,
    /// which comes first.
    pub const FMI2: &'static [Causality] = Causality::ALL.split_at(1).1;
}

xml_enum!(
    /// `variability` of a variable. The default is FMI 2.0's, `continuous`; in FMI 3.0 it
    /// depends on the type and causality
    /// ([`crate::fmi3::Variable::effective_variability`]).
    Variability = Continuous {
        Constant => "constant",
        Fixed => "fixed",
        Tunable => "tunable",
        Discrete => "discrete",
        Continuous => "continuous",
    }
);

xml_enum!(
    /// `initial` of a variable.
    Initial {
        Exact => "exact",
        Approx => "approx",
        Calculated => "calculated",
    }
);

xml_enum!(
    /// An entry of `dependenciesKind` in ModelStructure.
    DependencyKind {
        Dependent => "dependent",
        Constant => "constant",
        Fixed => "fixed",
        Tunable => "tunable",
        Discrete => "discrete",
    }
);

xml_enum!(
    /// `variableNamingConvention` (default `flat`).
    VariableNamingConvention = Flat {
        Flat => "flat",
        Structured => "structured",
    }
);

xml_enum!(
    /// The base types of FMI 2.0 variables (the type element's name).
    BaseType {
        Real => "Real",
        Integer => "Integer",
        Boolean => "Boolean",
        String => "String",
        Enumeration => "Enumeration",
    }
);

xml_enum!(
    /// The variable types of FMI 3.0 that this crate represents (the element's name). The
    /// default, `Int32`, is that of an empty [`crate::fmi3::IntegerVariable`].
    ValueType = Int32 {
        Float32 => "Float32",
        Float64 => "Float64",
        Int8 => "Int8",
        UInt8 => "UInt8",
        Int16 => "Int16",
        UInt16 => "UInt16",
        Int32 => "Int32",
        UInt32 => "UInt32",
        Int64 => "Int64",
        UInt64 => "UInt64",
        Boolean => "Boolean",
        String => "String",
    }
);

impl ValueType {
    pub fn is_float(self) -> bool {
        matches!(self, ValueType::Float32 | ValueType::Float64)
    }

    /// The value range of an integer type, `None` for the others.
    pub fn integer_range(self) -> Option<(i128, i128)> {
        Some(match self {
            ValueType::Int8 => (i8::MIN as i128, i8::MAX as i128),
            ValueType::UInt8 => (0, u8::MAX as i128),
            ValueType::Int16 => (i16::MIN as i128, i16::MAX as i128),
            ValueType::UInt16 => (0, u16::MAX as i128),
            ValueType::Int32 => (i32::MIN as i128, i32::MAX as i128),
            ValueType::UInt32 => (0, u32::MAX as i128),
            ValueType::Int64 => (i64::MIN as i128, i64::MAX as i128),
            ValueType::UInt64 => (0, u64::MAX as i128),
            _ => return None,
        })
    }
}

/// A string that is not one of an enumeration's spellings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownEnumValue {
    pub type_name: &'static str,
    pub value: String,
    pub allowed: &'static [&'static str],
}

impl fmt::Display for UnknownEnumValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "\"{}\" is not a valid {} (allowed: {})",
            self.value,
            self.type_name,
            self.allowed.join(", ")
        )
    }
}

impl std::error::Error for UnknownEnumValue {}
