//! The crate's error type: every variant names what was wrong.

/// Errors of the `estimation` crate.
#[derive(Debug, thiserror::Error)]
pub enum EstimationError {
    /// A numeric argument was NaN, infinite or out of its allowed range.
    #[error("{name} = {value} is invalid: must be {expected}")]
    InvalidValue {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// A grid list such as `90:180:10` could not be parsed.
    #[error("cannot parse {name} list {text:?}: {reason}")]
    BadList {
        name: &'static str,
        text: String,
        reason: String,
    },
    /// A shard specification such as `2/8` was malformed.
    #[error("invalid shard {text:?}: {reason}")]
    BadShard { text: String, reason: String },
    /// A sweep CSV was malformed, inconsistent or incomplete.
    #[error("{path}: {reason}")]
    BadCsv { path: String, reason: String },
    /// The model could not be fitted.
    #[error("fit failed: {0}")]
    Fit(String),
    /// A model JSON file was malformed.
    #[error("bad estimation model {path}: {reason}")]
    BadModel { path: String, reason: String },
    /// The worker thread pool could not be built.
    #[error("cannot start {threads} worker threads: {reason}")]
    Threads { threads: usize, reason: String },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// `Result` with [`EstimationError`].
pub type Result<T> = std::result::Result<T, EstimationError>;

pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EstimationError::InvalidValue {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

pub(crate) fn io_error(path: &std::path::Path, source: std::io::Error) -> EstimationError {
    EstimationError::Io {
        path: path.display().to_string(),
        source,
    }
}
