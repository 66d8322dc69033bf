//! cosim (being written).
mod archive;
pub mod error;
pub mod signal;
pub mod ssp;
pub use error::{Error, Result};
