//! The crate's one error type. Every message is a single line that names the file, component or
//! variable at fault, so the CLI can print it as is.

use std::fmt;
use std::path::{Path, PathBuf};

/// Errors of the `cosim` crate.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },

    /// A system structure (.ssd / .ssp) that cannot be read or is inconsistent.
    #[error("{}: {message}", path.display())]
    System { path: PathBuf, message: String },

    /// An FMU archive that cannot be loaded (unsafe entry, missing binary, bad XML, missing
    /// symbol, failed instantiation, ...).
    #[error("{}: {message}", path.display())]
    Fmu { path: PathBuf, message: String },

    /// An FMU function returned fmi2Error or fmi2Fatal (or fmi2Discard/fmi2Pending where the
    /// master cannot go on); carries the FMU's last log lines.
    #[error(
        "{component}: {function} returned {status} at t = {time}{}",
        LastLog(last_log)
    )]
    Status {
        component: String,
        function: &'static str,
        status: &'static str,
        time: f64,
        last_log: Vec<String>,
    },

    /// An FMU function returned an integer that is not a status of its FMI version.
    #[error("{component} ({}): {function} returned {value}, which is not an FMI status", fmu.display())]
    InvalidStatus {
        component: String,
        fmu: PathBuf,
        function: &'static str,
        value: i32,
    },

    /// A call that the FMU's state table does not allow in the instance's state (after an
    /// earlier error, for example): the importer did not make it.
    #[error("{component}: {function} is not allowed in state {state}, so it was not called")]
    NotAllowed {
        component: String,
        function: &'static str,
        state: String,
    },

    /// A component name that the system does not contain.
    #[error("unknown component '{component}' in {context} (the system has: {known})")]
    UnknownComponent {
        component: String,
        context: String,
        known: String,
    },

    /// A variable name that the component's modelDescription does not contain, or one that
    /// cannot be used the way it was asked for.
    #[error("{component}.{variable}: {message}")]
    Variable {
        component: String,
        variable: String,
        message: String,
    },

    /// A malformed or out-of-range simulation option (parameter, input, step, stop time, ...).
    #[error("invalid {option}: {message}")]
    InvalidOption { option: String, message: String },

    /// A signal that cannot be parsed or evaluated.
    #[error("signal '{spec}': {message}")]
    Signal { spec: String, message: String },
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Declares the constructors of the errors that name a file: `$name(path, message)`.
macro_rules! path_errors {
    ($($name:ident => $variant:ident),*) => {
        $(pub(crate) fn $name(path: &Path, message: impl fmt::Display) -> Self {
            Error::$variant {
                path: path.to_path_buf(),
                message: message.to_string(),
            }
        })*
    };
}

impl Error {
    path_errors!(io => Io, system => System, fmu => Fmu);

    pub(crate) fn option(option: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidOption {
            option: option.into(),
            message: message.into(),
        }
    }

    pub(crate) fn variable(
        component: impl Into<String>,
        variable: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Variable {
            component: component.into(),
            variable: variable.into(),
            message: message.into(),
        }
    }
}

/// `Error::$kind(args, format!(message))`: a constructor above with its message formatted in
/// place, e.g. `error!(system(path), "no component '{name}'")`.
macro_rules! error {
    ($kind:ident($($arg:expr),+), $($message:tt)+) => {
        $crate::Error::$kind($($arg),+, format!($($message)+))
    };
}
pub(crate) use error;

/// Renders the FMU's last log lines on the same line as the error.
struct LastLog<'a>(&'a [String]);

impl fmt::Display for LastLog<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, line) in self.0.iter().enumerate() {
            let separator = if i == 0 { "; FMU log: " } else { " | " };
            // Keep the error one line even if the FMU logged line breaks.
            write!(f, "{separator}{}", line.replace(['\n', '\r'], " "))?;
        }
        Ok(())
    }
}
