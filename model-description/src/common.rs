//! What FMI 2.0 and FMI 3.0 have in common, written once: the root element's shared attributes
//! and elements ([`model_description!`]), the form of every attribute element ([`element!`]),
//! the unit definitions, log categories, default experiment and the Boolean and String variable
//! elements, with their reading and writing.

use crate::attributes::{AttributeValue, Element};
use crate::emit::{Attrs, Out};
use crate::error::Error;

/// Declares a version's root element `ModelDescription` as an [`element!`]: the attributes and
/// elements both versions have, listed here once, then the version's own fields (`own`, each
/// starting out empty; an attribute where it has a spelling). A macro rather than a shared
/// struct inside each root, because the fields stay flat and public (`md.model_name`), as the
/// exporter and importer crates use them.
macro_rules! model_description {
    (
        $(#[$meta:meta])*
        fmi_version: $fmi_version:literal,
        token: $token:ident = $token_attribute:literal,
        variable: $variable:ty,
        read: $read:path,
        own: { $($(#[$own_meta:meta])* $own:ident: $own_type:ty $(= $own_attribute:literal)?,)* }
    ) => {
        crate::common::element! {
            $(#[$meta])*
            ModelDescription {
                #[doc = concat!("`fmiVersion`, `\"", $fmi_version, "\"` for this standard.")]
                fmi_version: String = "fmiVersion",
                model_name: String = "modelName",
                #[doc = concat!("`", $token_attribute, "`.")]
                $token: String = $token_attribute,
                description: Option<String> = "description",
                author: Option<String> = "author",
                version: Option<String> = "version",
                copyright: Option<String> = "copyright",
                license: Option<String> = "license",
                generation_tool: Option<String> = "generationTool",
                generation_date_and_time: Option<String> = "generationDateAndTime",
                variable_naming_convention: crate::vocabulary::VariableNamingConvention =
                    "variableNamingConvention" default Default::default(),
                co_simulation: Option<CoSimulation>,
                $($(#[$own_meta])* $own: $own_type $(= $own_attribute)?,)*
                unit_definitions: Vec<Unit>,
                log_categories: Vec<LogCategory>,
                default_experiment: Option<DefaultExperiment>,
                model_variables: Vec<$variable>,
                model_structure: ModelStructure,
            }
        }

        impl ModelDescription {
            #[doc = concat!(
                "An empty description with `fmiVersion=\"", $fmi_version,
                "\"` and the given name and ", $token_attribute, "; everything else empty or absent."
            )]
            pub fn new(model_name: impl Into<String>, $token: impl Into<String>) -> Self {
                ModelDescription {
                    fmi_version: $fmi_version.to_string(),
                    model_name: model_name.into(),
                    $token: $token.into(),
                    ..Default::default()
                }
            }

            /// Reads a `modelDescription.xml` from text, tolerating elements and attributes it
            /// does not know. Neither the version nor the rules are checked here
            /// ([`ModelDescription::validate`]).
            pub fn from_xml(text: &str) -> Result<Self, crate::Error> {
                crate::attributes::read_document(text, $read)
            }

            /// Reads a `modelDescription.xml` from raw bytes (as stored in an FMU archive):
            /// UTF-8, with or without a byte-order mark.
            pub fn from_xml_bytes(bytes: &[u8]) -> Result<Self, crate::Error> {
                Self::from_xml(crate::attributes::document_text(bytes)?)
            }

            /// The variable with this name, if any.
            pub fn variable(&self, name: &str) -> Option<&$variable> {
                self.model_variables.iter().find(|v| v.name == name)
            }

            /// The unit definition with this name, if any.
            pub fn unit(&self, name: &str) -> Option<&Unit> {
                self.unit_definitions.iter().find(|u| u.name == name)
            }

            /// The unit rule both versions check on a unit and display unit named together:
            /// `UndefinedDisplayUnit` for a display unit without a unit (`unit` is `None`) or
            /// one not defined under its unit, `UndefinedUnit` for a unit not in
            /// UnitDefinitions.
            pub(crate) fn unit_rule(
                &self,
                unit: Option<&str>,
                display: Option<&str>,
            ) -> Option<crate::rules::Rule> {
                use crate::rules::Rule;
                match (unit.map(|u| self.unit(u)), display) {
                    (None, Some(_)) => Some(Rule::UndefinedDisplayUnit),
                    (Some(None), _) => Some(Rule::UndefinedUnit),
                    (Some(Some(u)), Some(d)) if !u.display_units.iter().any(|x| x.name == d) => {
                        Some(Rule::UndefinedDisplayUnit)
                    }
                    _ => None,
                }
            }
        }
    };
}
pub(crate) use model_description;

/// Declares an element whose fields are its attributes, each with its spelling, and reads and
/// writes them in field order ([`Attributes`]). A field `= "name"` of type `Option<T>` is
/// optional, of another type required; `= "name" or value` takes `value` when absent and is
/// written only when it differs from it, `= "name" default value` likewise but is always
/// written, `= "name" via Wrapper(value)` likewise but parsed as `Wrapper` (a reader's narrower
/// spelling) and kept as its `.0`; a field without a spelling is no attribute (read as its
/// default, not written). The `Default` is every field's default; `new(field: type, ...)` after the fields declares the
/// constructor that sets those fields and leaves the others at their default.
macro_rules! element {
    (
        $(#[$meta:meta])*
        $name:ident {
            $(
                $(#[$field_meta:meta])*
                $field:ident: $type:ty $(= $attribute:literal $($kind:ident $default:expr)?)?,
            )*
        }
        $($(#[$new_meta:meta])* new($($arg:ident: $arg_type:ty),*);)?
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $type,)*
        }

        impl Default for $name {
            fn default() -> Self {
                $name {
                    $($field: crate::common::element!(@default $($($kind $default)?)?),)*
                }
            }
        }

        impl crate::common::Attributes for $name {
            fn read(e: &crate::attributes::Element<'_>) -> Result<Self, crate::Error> {
                Ok($name {
                    $($field: crate::common::element!(@read e $(, $attribute $(, $kind $default)?)?),)*
                })
            }

            fn write(&self, attrs: crate::emit::Attrs) -> crate::emit::Attrs {
                $(let attrs = crate::common::element!(
                    @write attrs, &self.$field $(, $attribute $(, $kind $default)?)?
                );)*
                attrs
            }
        }

        $(impl $name {
            $(#[$new_meta])*
            pub fn new($($arg: $arg_type),*) -> Self {
                $name {
                    $($arg: $arg.into(),)*
                    ..Default::default()
                }
            }
        })?
    };
    (@default) => { Default::default() };
    (@default via $default:expr) => { $default.0 };
    (@default $kind:ident $default:expr) => { $default };
    (@read $e:ident) => { Default::default() };
    (@read $e:ident, $attribute:literal) => { crate::common::Field::read($e, $attribute)? };
    (@read $e:ident, $attribute:literal, via $default:expr) => {
        $e.or($attribute, $default)?.0
    };
    (@read $e:ident, $attribute:literal, $kind:ident $default:expr) => {
        $e.or($attribute, $default)?
    };
    (@write $attrs:ident, $value:expr) => { $attrs };
    (@write $attrs:ident, $value:expr, $attribute:literal) => {
        crate::common::Field::write($value, $attrs, $attribute)
    };
    (@write $attrs:ident, $value:expr, $attribute:literal, or $default:expr) => {
        $attrs.unless($attribute, $value, &$default)
    };
    (@write $attrs:ident, $value:expr, $attribute:literal, $kind:ident $default:expr) => {
        $attrs.attr($attribute, $value)
    };
}
pub(crate) use element;

/// An element read from and written to its attributes ([`element!`]).
pub(crate) trait Attributes: Sized {
    fn read(e: &Element<'_>) -> Result<Self, Error>;
    /// Appends the element's attributes to `attrs`.
    fn write(&self, attrs: Attrs) -> Attrs;
}

/// A field of an [`element!`]: required, or optional as an `Option`.
pub(crate) trait Field: Sized {
    fn read(e: &Element<'_>, name: &'static str) -> Result<Self, Error>;
    fn write(&self, attrs: Attrs, name: &'static str) -> Attrs;
}

impl<T: AttributeValue> Field for T {
    fn read(e: &Element<'_>, name: &'static str) -> Result<Self, Error> {
        e.req(name)
    }
    fn write(&self, attrs: Attrs, name: &'static str) -> Attrs {
        attrs.attr(name, self)
    }
}

impl<T: AttributeValue> Field for Option<T> {
    fn read(e: &Element<'_>, name: &'static str) -> Result<Self, Error> {
        e.opt(name)
    }
    fn write(&self, attrs: Attrs, name: &'static str) -> Attrs {
        attrs.opt(name, self)
    }
}

/// `UnitDefinitions/Unit`, generic over the display unit, the one part the versions differ in
/// (FMI 3.0 adds `inverse`); each version names its own as `Unit`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UnitDefinition<D> {
    pub name: String,
    pub base_unit: Option<BaseUnit>,
    pub display_units: Vec<D>,
}

element! {
    /// `Unit/DisplayUnit` with the attributes both versions have (FMI 3.0's adds `inverse`):
    /// display value = factor * unit value + offset.
    DisplayUnit {
        name: String = "name",
        factor: f64 = "factor" or 1.0,
        offset: f64 = "offset" or 0.0,
    }
}

element! {
    /// `Unit/BaseUnit`: SI exponents plus `factor` (default 1) and `offset` (default 0):
    /// value in SI = factor * value + offset. Written without its defaults, as other tools do.
    BaseUnit {
        kg: i32 = "kg" or 0,
        m: i32 = "m" or 0,
        s: i32 = "s" or 0,
        a: i32 = "A" or 0,
        k: i32 = "K" or 0,
        mol: i32 = "mol" or 0,
        cd: i32 = "cd" or 0,
        rad: i32 = "rad" or 0,
        factor: f64 = "factor" or 1.0,
        offset: f64 = "offset" or 0.0,
    }
}

element! {
    /// `LogCategories/Category`.
    LogCategory {
        name: String = "name",
        description: Option<String> = "description",
    }
}

element! {
    /// `DefaultExperiment`.
    DefaultExperiment {
        start_time: Option<f64> = "startTime",
        stop_time: Option<f64> = "stopTime",
        tolerance: Option<f64> = "tolerance",
        step_size: Option<f64> = "stepSize",
    }
}

element! {
    /// A Boolean variable's type element (`ScalarVariable/Boolean`, FMI 3.0 `<Boolean>`).
    BooleanVariable {
        declared_type: Option<String> = "declaredType",
        start: Option<bool> = "start",
    }
}

element! {
    /// A String variable's type element (`ScalarVariable/String`, FMI 3.0 `<String>`, whose
    /// start value is a `<Start value="..."/>` child, read and written by the FMI 3.0 code).
    StringVariable {
        declared_type: Option<String> = "declaredType",
        start: Option<String> = "start",
    }
}

/// The elements `item` of the root's child `list` (none when it is absent), read by `read`.
pub(crate) fn read_list<T>(
    root: &Element<'_>,
    list: &'static str,
    item: &'static str,
    read: impl Fn(&Element<'_>) -> Result<T, Error>,
) -> Result<Vec<T>, Error> {
    let Some(node) = root.child(list) else {
        return Ok(Vec::new());
    };
    let list = root.sub(node);
    list.node
        .children_named(item)
        .map(|node| read(&list.sub(node)))
        .collect()
}

/// `<UnitDefinitions>` of the root (empty when absent).
pub(crate) fn read_unit_definitions<D: Attributes + Default>(
    root: &Element<'_>,
) -> Result<Vec<UnitDefinition<D>>, Error> {
    read_list(root, "UnitDefinitions", "Unit", |e| {
        let mut unit = UnitDefinition {
            name: e.req("name")?,
            ..Default::default()
        };
        let e = e.labelled(e.node, format!("<Unit> \"{}\"", unit.name));
        unit.base_unit = e.read_child("BaseUnit")?;
        for node in e.node.children_named("DisplayUnit") {
            unit.display_units.push(D::read(&e.sub(node))?);
        }
        Ok(unit)
    })
}

/// `<UnitDefinitions>` (nothing when there are none).
pub(crate) fn write_unit_definitions<D: Attributes>(out: &mut Out, units: &[UnitDefinition<D>]) {
    write_list(out, "UnitDefinitions", units, |out, unit| {
        out.parent("Unit", Attrs::default().attr("name", &unit.name), |out| {
            out.element("BaseUnit", unit.base_unit.as_ref());
            for d in &unit.display_units {
                out.empty("DisplayUnit", d.write(Attrs::default()));
            }
        });
    });
}

/// `<LogCategories>` (nothing when empty).
pub(crate) fn write_log_categories(out: &mut Out, categories: &[LogCategory]) {
    write_list(out, "LogCategories", categories, |out, category| {
        out.empty("Category", category.write(Attrs::default()))
    });
}

/// The element `list` with an element for each of `items` (nothing when there are none).
pub(crate) fn write_list<T>(out: &mut Out, list: &str, items: &[T], write: impl Fn(&mut Out, &T)) {
    if items.is_empty() {
        return;
    }
    out.open(list, Attrs::default());
    for item in items {
        write(out, item);
    }
    out.close(list);
}
