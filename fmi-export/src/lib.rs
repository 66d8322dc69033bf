//! `fmi-export`: an FMU export layer. A Rust struct becomes an FMI 2.0 and an FMI 3.0
//! co-simulation FMU; the model code never sees a C pointer.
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
//! and calls [`export_fmu!`] once at its crate root, which emits both versions' C functions
//! (FMI 2.0's 34, FMI 3.0's 75) in the model's `cdylib`.
//!
//! Beneath the model API is one core for both versions, generic over [`FmiVersion`] (whose
//! two implementations, [`fmi2::Fmi2`] and [`fmi3::Fmi3`], hold every difference: statuses,
//! state tables, the logger's signature, type names, FMI 3.0's `time`): one [`Instance`] with
//! the get/set fast paths and the step checks, one barrier (registry look-up before any
//! dereference, re-entrancy guard, state-table check, panic barrier and hook), one FMU-state
//! store with every check on restore, one description skeleton with the GUID/token hash, one
//! documentation page. Per version there is only the decoding of the C arguments (`fmi2::entry`,
//! `fmi3::entry`), the mapping to the version's description types, and the export macro.
//!
//! What every exported function guarantees:
//! * the standard's state machine as a table (`fmi_abi`'s); every failure is logged (Error and
//!   Fatal under `logStatusError`, always on), and a model's [`ModelError`] returns the status
//!   it carries;
//! * no panic crosses the C boundary; NULL pointers, unknown value references, wrong types,
//!   non-finite Reals, h ≤ 0 and a communication point that does not continue the previous
//!   step are rejected with a log line;
//! * instances and FMU states are known by address, per model and version: another FMU's, a
//!   freed or a made-up pointer is an error and never read; a callback calling back into its
//!   instance is refused, and a free from inside a callback is deferred (no use after free);
//! * a function of a capability the FMU does not have answers Discard and changes nothing;
//! * FMU states serialize to [`snapshot`]'s versioned, checksummed format bound to the GUID
//!   or token, and are checked like sets, then by [`Model::check_restored`], when read back.

#![deny(unsafe_code)]

// The derive's generated code names `::fmi_export`, also inside this crate's own tests.
extern crate self as fmi_export;

pub use fmi_abi as abi;

pub mod api;
pub mod barrier;
pub mod description;
pub mod docs;
mod export;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod log_categories;
pub mod model;
pub mod ode;
pub mod registry;
pub mod snapshot;
mod states;
pub mod units;
pub mod variable;
pub mod version;

pub use fmi_export_derive::Variables;
pub use instance::Instance;
pub use model::{DefaultExperiment, Model, ModelError, ModelInfo, Status};
pub use model_description::{Causality, Initial, Variability};
pub use units::{DisplayUnitDecl, UnitDecl};
pub use variable::{Dependencies, Phase, Value, VarType, Variable, Variables};
pub use version::FmiVersion;

/// Emits both versions' C functions for a model type: [`export_fmi2!`] and [`export_fmi3!`].
/// Use once per cdylib, at the crate root: `fmi_export::export_fmu!(MyModel);` for a
/// [`Model`], `fmi_export::export_fmu!(ode: MyModel);` for a continuous model ([`ode::OdeModel`],
/// served as [`ode::Ode`]).
#[macro_export]
macro_rules! export_fmu {
    (ode: $model:ty) => {
        $crate::export_fmu!($crate::ode::Ode<$model>);
    };
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}
