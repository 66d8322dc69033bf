//! `report`: the paper's PMSM simulation study (Zheng et al., Entropy 2021, section 4)
//! regenerated as SVG figures and Markdown/HTML tables, each number side by side with the
//! paper's printed value.
//!
//! * [`plot`]: figure descriptions (line charts, stacked panels, region maps) rendered to SVG.
//! * [`table`]: tables rendered as Markdown and HTML from the same cells.
//! * [`error`]: the crate's typed error.

#![forbid(unsafe_code)]

pub mod error;
pub mod plot;
pub mod table;

pub use error::{ReportError, Result};
pub mod coefficient;
pub mod document;
pub mod estimation_figs;
pub mod generate;
pub mod loops;
pub mod paper;
pub mod study;
