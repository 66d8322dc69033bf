//! `fmi-export`: the model-facing half of the FMU export layer, free of any FMI version's C API
//! (an FMI front end such as `fmi2-export` turns C calls into calls of this crate's types).
//!
//! A model is a struct that
//! * declares each variable once, as a field with `#[variable(...)]` and `#[derive(Variables)]`
//!   ([`Variables`]; the keys and the compile-time checks are documented in
//!   [`fmi_export_derive`]): the value reference, the static table ([`Variable`]), get/set by
//!   value reference and the `vr` constants all follow from that one declaration;
//! * implements [`Model`]: identity, documentation text, units, the start of the simulation and
//!   a step, with errors that carry their status ([`ModelError`]), and optional hooks to validate
//!   a value before it is set and a state after it is restored.
//!
//! A valid declaration (the same struct with one mistake each is shown below not to compile):
//!
//! ```
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     /// input signal
//!     #[variable(causality = input, start = 0.0)]
//!     u: f64,
//!     #[variable(causality = output, depends_on = ["u"])]
//!     y: f64,
//!     #[variable(causality = parameter, min = 1, max = 8, start = 2)]
//!     k: i32,
//! }
//! use fmi_export::Variables;
//! assert_eq!(Gain::VARIABLES[vr::Y as usize].name, "y");
//! ```
//!
//! A dependency on a variable that is not declared:
//! ```compile_fail
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     #[variable(causality = input, start = 0.0)]
//!     u: f64,
//!     #[variable(causality = output, depends_on = ["v"])]
//!     y: f64,
//! }
//! ```
//! A parameter without a start value, and a calculated output with one:
//! ```compile_fail
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     #[variable(causality = parameter)]
//!     k: f64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     #[variable(causality = output, start = 1.0)]
//!     y: f64,
//! }
//! ```
//! A combination the standard forbids (a continuous parameter), and a continuous Integer:
//! ```compile_fail
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     #[variable(causality = parameter, variability = continuous, start = 1.0)]
//!     k: f64,
//! }
//! ```
//! ```compile_fail
//! #[derive(fmi_export::Variables)]
//! struct Gain {
//!     #[variable(causality = input, start = 1)]
//!     n: i32,
//! }
//! ```
//!
//! The rules every front end applies the same way live here too: which variables may be set in
//! which phase ([`Variable::settable_in`]) and the versioned, checksummed byte format of saved
//! states ([`snapshot`]).

#![forbid(unsafe_code)]

pub mod docs;
pub mod log_categories;
pub mod model;
pub mod registry;
pub mod snapshot;
pub mod units;
pub mod variable;

pub use fmi_export_derive::Variables;
pub use model::{DefaultExperiment, Model, ModelError, ModelInfo, Status};
pub use model_description::{Causality, Initial, Variability};
pub use units::{DisplayUnitDecl, UnitDecl};
pub use variable::{Dependencies, Phase, Value, VarType, Variable, Variables};
