//! Log levels for the FMUs' messages (error, warning, info, debug), and what both importers'
//! log callbacks do with a message ([`FmuLog`]).

use std::collections::VecDeque;
use std::io::Write;
use std::os::raw::c_char;
use std::str::FromStr;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Mutex;

use fmi_abi::fmi2::host::lossy_string;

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
        [Self::Error, Self::Warning, Self::Info, Self::Debug]
            .into_iter()
            .find(|level| level.as_str() == text)
            .ok_or_else(|| {
                let message = format!("'{text}' is not one of error, warning, info, debug");
                Error::option("log level", message)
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

    /// The name a user gives the level.
    pub fn as_str(self) -> &'static str {
        ["error", "warning", "info", "debug"][self as usize]
    }
}

/// How many of an FMU's latest log lines are kept for the next error message.
const KEPT_LOG_LINES: usize = 4;

/// One instance's log, as its importer's callback fills it: messages at or above the chosen
/// level go to stderr prefixed with the component's name, and the last few are kept so that an
/// error can quote what the FMU said.
pub struct FmuLog {
    component: String,
    level: AtomicU8,
    recent: Mutex<VecDeque<String>>,
}

impl FmuLog {
    pub(crate) fn new(component: &str, level: LogLevel) -> FmuLog {
        FmuLog {
            component: component.to_string(),
            level: AtomicU8::new(level as u8),
            recent: Mutex::new(VecDeque::new()),
        }
    }

    pub(crate) fn set_level(&self, level: LogLevel) {
        self.level.store(level as u8, Ordering::Relaxed);
    }

    /// One message with its FMI status (raw value, the same in FMI 2.0 and 3.0).
    pub(crate) fn record(&self, status: i32, category: &str, message: &str) {
        let level = LogLevel::of_message(status, category);
        if level as u8 <= self.level.load(Ordering::Relaxed) {
            let _ = writeln!(
                std::io::stderr(),
                "[{}] {}: {}: {}",
                self.component,
                level.as_str(),
                category,
                message
            );
        }
        if let Ok(mut recent) = self.recent.lock() {
            if recent.len() == KEPT_LOG_LINES {
                recent.pop_front();
            }
            recent.push_back(format!("{category}: {message}"));
        }
    }

    /// What both importers' log callbacks do with a message.
    ///
    /// # Safety
    /// `log` is NULL or a live log; the strings are NULL or NUL-terminated and valid during the
    /// call (FMI contract).
    pub(crate) unsafe fn record_c(
        log: *const FmuLog,
        status: i32,
        category: *const c_char,
        message: *const c_char,
    ) {
        // A panic must not unwind into the FMU's C frames.
        let _ = std::panic::catch_unwind(|| {
            // SAFETY: see the function's contract.
            let Some(log) = (unsafe { log.as_ref() }) else {
                return;
            };
            let (category, message) = unsafe { (lossy_string(category), lossy_string(message)) };
            log.record(status, &category, &message);
        });
    }

    /// The kept lines, oldest first; the log keeps none after this.
    pub(crate) fn take(&self) -> Vec<String> {
        self.recent
            .lock()
            .map(|mut r| r.drain(..).collect())
            .unwrap_or_default()
    }
}

/// Whether a level enables an FMU's declared log category, chosen by its name.
pub(crate) fn enables_category(level: LogLevel, name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    match level {
        LogLevel::Error => lower.contains("error"),
        LogLevel::Warning => {
            lower.contains("error") || lower.contains("warning") || lower.contains("discard")
        }
        LogLevel::Info => !lower.contains("call") && !lower.contains("debug"),
        LogLevel::Debug => true,
    }
}
