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
//! The rules every front end applies the same way live here too: which variables may be set in
//! which phase ([`Variable::settable_in`]) and the versioned, checksummed byte format of saved
//! states ([`snapshot`]).

#![forbid(unsafe_code)]

pub mod model;
pub mod snapshot;
pub mod units;
pub mod variable;

pub use fmi_export_derive::Variables;
pub use model::{DefaultExperiment, Model, ModelError, ModelInfo, Status};
pub use model_description::{Causality, Initial, Variability};
pub use units::{DisplayUnitDecl, UnitDecl};
pub use variable::{Dependencies, Phase, Value, VarType, Variable, Variables};
