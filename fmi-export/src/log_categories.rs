//! The log categories both FMI front ends declare (`<LogCategories>`), and which of them a host
//! switched on with fmi2SetDebugLogging / fmi3SetDebugLogging.

/// Calls that return an error status, with the reason: always logged.
pub const ERROR: usize = 0;
/// Calls that return a warning or discard, with the reason.
pub const WARNING: usize = 1;
/// Every FMI call with its arguments.
pub const CALLS: usize = 2;

/// The categories' names, indexed by [`ERROR`], [`WARNING`], [`CALLS`].
pub const NAMES: [&str; 3] = ["logStatusError", "logStatusWarning", "logCalls"];
/// The same names as C strings, for the host's logger.
pub const C_NAMES: [&std::ffi::CStr; 3] = [c"logStatusError", c"logStatusWarning", c"logCalls"];

/// Which categories are on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogSwitches([bool; NAMES.len()]);

impl LogSwitches {
    /// Every category on, or every one off (what loggingOn at instantiation asks for).
    pub const fn all(on: bool) -> LogSwitches {
        LogSwitches([on; NAMES.len()])
    }

    pub fn is_on(self, category: usize) -> bool {
        self.0.get(category).copied().unwrap_or(false)
    }

    /// The standard's SetDebugLogging: no names switches every category, otherwise only the
    /// named ones. An unknown name changes nothing and is an error naming the known ones.
    pub fn set(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        let mut indices = Vec::with_capacity(names.len());
        for name in names {
            let index = NAMES.iter().position(|n| n == name).ok_or_else(|| {
                format!(
                    "unknown log category `{name}` (known: {})",
                    NAMES.join(", ")
                )
            })?;
            indices.push(index);
        }
        if indices.is_empty() {
            *self = LogSwitches::all(on);
        }
        for i in indices {
            self.0[i] = on;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_switch_their_categories_and_unknown_names_change_nothing() {
        let mut switches = LogSwitches::all(false);
        assert!((0..NAMES.len()).all(|c| !switches.is_on(c)));
        switches.set(true, &["logCalls".into()]).unwrap();
        assert!(switches.is_on(CALLS) && !switches.is_on(WARNING) && !switches.is_on(ERROR));
        let before = switches;
        let error = switches
            .set(false, &["logCalls".into(), "logNothing".into()])
            .unwrap_err();
        assert!(error.contains("`logNothing`") && error.contains("logStatusWarning"));
        assert_eq!(switches, before);
        switches.set(true, &[]).unwrap();
        assert_eq!(switches, LogSwitches::all(true));
        assert!(!switches.is_on(NAMES.len()));
        for (name, c_name) in NAMES.iter().zip(C_NAMES) {
            assert_eq!(c_name.to_str(), Ok(*name));
        }
    }
}
