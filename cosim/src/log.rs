//! Log levels for the FMUs' messages (`--log error|warning|info|debug`).

use std::str::FromStr;

use crate::Error;

/// How much of the FMUs' logging reaches the user (on stderr, prefixed with the component).
/// Each level includes the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum LogLevel {
    /// Messages logged with status fmi2Error or fmi2Fatal.
    Error,
    /// Also fmi2Warning and fmi2Discard.
    #[default]
    Warning,
    /// Also fmi2OK messages.
    Info,
    /// Also fmi2OK messages whose category mentions "debug"; the FMUs' debug logging is on.
    Debug,
}

impl FromStr for LogLevel {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self, Error> {
        Ok(match text {
            "error" => LogLevel::Error,
            "warning" => LogLevel::Warning,
            "info" => LogLevel::Info,
            "debug" => LogLevel::Debug,
            other => {
                return Err(Error::option(
                    "log level",
                    format!("'{other}' is not one of error, warning, info, debug"),
                ))
            }
        })
    }
}

impl LogLevel {
    /// The level at which a message with this FMI status (raw value) and category is shown.
    pub fn of_message(status: i32, category: &str) -> LogLevel {
        match status {
            0 if category.to_ascii_lowercase().contains("debug") => LogLevel::Debug,
            0 => LogLevel::Info,
            1 | 2 => LogLevel::Warning,
            _ => LogLevel::Error,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            LogLevel::Error => "error",
            LogLevel::Warning => "warning",
            LogLevel::Info => "info",
            LogLevel::Debug => "debug",
        }
    }
}
