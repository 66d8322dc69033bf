//! `fmi-test-kit`: test hosts for FMUs of both FMI versions, through their C functions only.
//!
//! Nothing here knows how an FMU is implemented: a model crate's test builds an [`Fmu`] from the
//! symbols its crate exports ([`fmu2!`], [`fmu3!`]: the function table of `fmi_abi`'s types and
//! the description text the FMU reports about itself), and hands it to
//! * [`life_cycle`] under [`assert_lives_leak_nothing`] with a [`CountingAllocator`]: one
//!   instance's whole life, 1,000 times, must leave no byte behind;
//! * [`run_api_sequence`] and [`run_fmu_state`], the hostile host (module [`session`]): bytes
//!   decoded into FMI calls with hostile arguments, or into a serialized FMU state (raw, wrapped
//!   in a valid envelope, or a real state of the FMU mutated and re-signed, [`state`]);
//! * [`replay`], which runs every committed fuzz corpus file and crash input as a test, and
//!   [`fuzz_replay_tests!`], every test of an FMU's fuzz targets over it ([`corpora`]).
//!
//! [`Host`] drives one instance as an ordinary host does, for a model crate's own tests.
//!
//! [`LogRecorder`] records what an FMU logs, through `fmi_abi::fmi2::host::host_logger` (FMI 2.0)
//! or the plain FMI 3.0 callback. What differs between the versions (argument decoding of the
//! C signatures, FMI 3.0's `nValues` and its 53 further functions) is in [`Fmi`]'s two
//! implementations, [`Fmi2`] and [`Fmi3`]; everything else is written once over it.

use std::ffi::{c_char, c_int, CString};
use std::sync::OnceLock;

pub use fmi_abi;

mod alloc;
pub mod corpora;
mod host;
mod life;
mod log;
pub mod reader;
pub mod seeds;
pub mod session;
pub mod state;
mod table;
mod version;

pub use alloc::{assert_lives_leak_nothing, live_bytes_after, one_at_a_time, CountingAllocator};
pub use host::Host;
pub use life::life_cycle;
pub use log::{LogRecord, LogRecorder};
pub use seeds::write_seed_corpus;
pub use session::{replay, run_api_sequence};
pub use state::run_fmu_state;
pub use table::{Fmi2Functions, Fmi3Functions};
pub use version::{Experiment, Fmi, Fmi2, Fmi3, Instance};

/// A status as the raw integer an FMU returned (both versions number them alike).
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// A value to set, whatever the version calls its type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// The base type of a variable (FMI 2.0's names; FMI 3.0's Float64 and Int32 map to Real and
/// Integer, its other types to `Other`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
    Other,
}

/// One variable of the description.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub kind: Kind,
    pub causality: String,
}

/// One FMU under test: its functions and what its description says.
pub struct Fmu<V: Fmi> {
    /// `modelName`.
    pub name: String,
    pub functions: V::Functions,
    /// The GUID (FMI 2.0) or instantiationToken (FMI 3.0).
    pub token: String,
    pub variables: Vec<Variable>,
    /// The log categories the description lists.
    pub categories: Vec<String>,
    pub(crate) token_c: CString,
    pub(crate) categories_c: Vec<CString>,
    /// Whether every variable is a scalar (no `<Dimension>`): then `nValues` must equal the
    /// number of value references.
    pub(crate) scalars_only: bool,
    /// Real serialized states of this FMU, built on first use (see [`state`]).
    templates: OnceLock<Vec<Vec<u8>>>,
}

impl<V: Fmi> Fmu<V> {
    /// The FMU with `functions` whose description text is `description`.
    pub fn new(functions: V::Functions, description: &str) -> Fmu<V> {
        let token = attribute(description, V::TOKEN_ATTRIBUTE).unwrap_or_default();
        let categories: Vec<String> = start_tags(description)
            .filter(|(tag, _)| *tag == "Category")
            .filter_map(|(_, attrs)| attribute(attrs, "name"))
            .collect();
        Fmu {
            name: attribute(description, "modelName").unwrap_or_default(),
            functions,
            token_c: CString::new(token.clone()).unwrap_or_default(),
            token,
            variables: variables(description),
            categories_c: categories
                .iter()
                .filter_map(|c| CString::new(c.as_str()).ok())
                .collect(),
            categories,
            scalars_only: !description.contains("<Dimension"),
            templates: OnceLock::new(),
        }
    }

    /// The value references of the variables of `kind` and `causality`.
    pub fn references(&self, kind: Kind, causality: &str) -> Vec<u32> {
        self.variables
            .iter()
            .filter(|v| v.kind == kind && v.causality == causality)
            .map(|v| v.value_reference)
            .collect()
    }

    /// The value references of the Real (Float64) outputs.
    pub fn real_outputs(&self) -> Vec<u32> {
        self.references(Kind::Real, "output")
    }

    /// The value reference of the variable called `name`.
    pub fn reference(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
    }
}

/// The text a description symbol (`fopid_fmu_model_description`,
/// `fopid_fmu3_model_description`: copies the text and a NUL into a buffer of the given size
/// if it fits, returns the size needed) reports.
pub fn description_text(symbol: unsafe extern "C" fn(*mut c_char, usize) -> usize) -> String {
    // SAFETY: NULL asks for the size only; then the buffer has exactly that size.
    let needed = unsafe { symbol(std::ptr::null_mut(), 0) };
    let mut buffer = vec![0u8; needed];
    unsafe { symbol(buffer.as_mut_ptr() as *mut c_char, needed) };
    buffer.pop();
    String::from_utf8_lossy(&buffer).into_owned()
}

/// The FMI 2.0 [`Fmu`] exported by the FMU crate `$fmu`.
#[macro_export]
macro_rules! fmu2 {
    ($fmu:ident) => {
        $crate::Fmu::<$crate::Fmi2>::new(
            $crate::fmi2_functions!($fmu),
            &$crate::description_text($fmu::fopid_fmu_model_description),
        )
    };
}

/// The FMI 3.0 [`Fmu`] exported by the FMU crate `$fmu`.
#[macro_export]
macro_rules! fmu3 {
    ($fmu:ident) => {
        $crate::Fmu::<$crate::Fmi3>::new(
            $crate::fmi3_functions!($fmu),
            &$crate::description_text($fmu::fopid_fmu3_model_description),
        )
    };
}

/// The value of the first ` name="…"` attribute in `xml`.
fn attribute(xml: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = xml.find(&key)? + key.len();
    let end = xml[start..].find('"')? + start;
    Some(xml[start..end].to_string())
}

/// Every start tag of `xml` as (name, text of its attributes).
fn start_tags(xml: &str) -> impl Iterator<Item = (&str, &str)> {
    xml.split('<').skip(1).filter_map(|chunk| {
        let tag = &chunk[..chunk.find('>')?];
        let name_end = tag.find(|c: char| c.is_whitespace() || c == '/')?;
        let name = &tag[..name_end];
        (!name.starts_with(['/', '?', '!'])).then_some((name, &tag[name_end..]))
    })
}

/// The model variables of a description of either version: FMI 2.0's `<ScalarVariable>` with
/// its type element, or FMI 3.0's typed elements (those with a value reference).
fn variables(xml: &str) -> Vec<Variable> {
    let mut out = Vec::new();
    let mut scalar: Option<&str> = None;
    for (tag, attrs) in start_tags(xml) {
        let kind = match tag {
            "ScalarVariable" => {
                scalar = Some(attrs);
                continue;
            }
            "Real" | "Float64" => Kind::Real,
            "Integer" | "Int32" => Kind::Integer,
            "Boolean" => Kind::Boolean,
            "String" => Kind::String,
            "Float32" | "Int8" | "UInt8" | "Int16" | "UInt16" | "UInt32" | "Int64" | "UInt64"
            | "Binary" | "Clock" | "Enumeration" => Kind::Other,
            _ => continue,
        };
        let attrs = scalar.take().unwrap_or(attrs);
        let Some(vr) = attribute(attrs, "valueReference").and_then(|v| v.parse().ok()) else {
            continue;
        };
        out.push(Variable {
            name: attribute(attrs, "name").unwrap_or_default(),
            value_reference: vr,
            kind,
            causality: attribute(attrs, "causality").unwrap_or_else(|| "local".into()),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_of_both_versions_are_read() {
        let fmi2 = r#"<fmiModelDescription guid="{g}"><ModelVariables>
            <ScalarVariable name="u" valueReference="2" causality="output"><Real/></ScalarVariable>
            <ScalarVariable name="on" valueReference="3" causality="parameter">
              <Boolean start="false"/></ScalarVariable></ModelVariables></fmiModelDescription>"#;
        let fmi3 = r#"<fmiModelDescription instantiationToken="{t}"><TypeDefinitions>
            <Float64Type name="T"/></TypeDefinitions><ModelVariables>
            <Float64 name="u" valueReference="2" causality="output"/>
            <Float64 name="time" valueReference="9" causality="independent"/>
            </ModelVariables><ModelStructure><Output valueReference="2"/></ModelStructure>"#;
        let v2 = variables(fmi2);
        assert_eq!(v2.len(), 2);
        assert_eq!((v2[0].value_reference, v2[0].kind), (2, Kind::Real));
        assert_eq!((v2[1].name.as_str(), v2[1].kind), ("on", Kind::Boolean));
        assert_eq!(v2[1].causality, "parameter");
        let v3 = variables(fmi3);
        assert_eq!(v3.len(), 2, "{v3:?}");
        assert_eq!(v3[1].causality, "independent");
        assert_eq!(
            attribute(fmi3, "instantiationToken").as_deref(),
            Some("{t}")
        );
    }
}
