//! The crate's error type: every variant says which step of the study failed and why.

use std::path::PathBuf;

/// Errors of the `report` crate.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The numerical core refused an input or a computation (tuning, reference, metrics, loop).
    #[error("{context}: {source}")]
    Core {
        context: String,
        #[source]
        source: fopid::Error,
    },
    /// Reading or writing a file of the report failed.
    #[error("cannot write or read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A figure could not be drawn (bad data or a plotting backend failure).
    #[error("figure '{figure}': {message}")]
    Plot { figure: String, message: String },
    /// Inconsistent or unusable input data (lengths, empty series, NaN where numbers are needed).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The estimation crate failed (sweep, model).
    #[error("estimation: {0}")]
    Estimation(String),
    /// The co-simulation master failed.
    #[error("co-simulation: {0}")]
    Cosim(String),
}

/// `Result` with the crate's [`ReportError`].
pub type Result<T> = std::result::Result<T, ReportError>;

/// Adds context to a core error: `core(context)(err)`.
pub(crate) fn core(context: impl Into<String>) -> impl FnOnce(fopid::Error) -> ReportError {
    let context = context.into();
    move |source| ReportError::Core { context, source }
}

/// Wraps an I/O error with the path it concerns.
pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> ReportError {
    let path = path.into();
    move |source| ReportError::Io { path, source }
}
