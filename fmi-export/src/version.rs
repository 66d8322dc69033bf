//! What differs between FMI 2.0 and FMI 3.0 as far as the shared instance, barrier, FMU-state
//! store and description skeleton are concerned: one trait, [`FmiVersion`], implemented by
//! `fmi_abi`'s [`crate::fmi2::Fmi2`] and [`crate::fmi3::Fmi3`] over their [`Version`].
//! Everything generic over it is written once.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

use std::ffi::{c_void, CStr};

use fmi_abi::{KnownStatus, Version};

use crate::VarType;

/// One FMI version's differences, as constants and small functions (no state), over its ABI's
/// names, status type and state table ([`Version`]).
pub trait FmiVersion: Version + Sized {
    /// How the version's get/set functions name their array arguments (value references,
    /// values), for messages.
    const ARRAY_NAMES: (&'static str, &'static str);
    /// Whether the version declares the independent variable `time` after the model's
    /// variables (value reference = their count).
    const TIME_VARIABLE: bool;

    /// The status of the standard's meaning `status`.
    fn status(status: KnownStatus) -> Self::Status {
        status.into()
    }
    /// The state a discarded step leaves the instance in.
    fn after_discarded_step(state: Self::State) -> Self::State;
    /// Whether a saved FMU state may hold `state`: only the states this layer enters, those of
    /// the calling sequence and where an error and a discarded step lead.
    fn restorable(state: Self::State) -> bool {
        [
            Self::INSTANTIATED,
            Self::INITIALIZATION,
            Self::STEPPING,
            Self::TERMINATED,
            Self::after_error(Self::STEPPING),
            Self::after_discarded_step(Self::STEPPING),
        ]
        .contains(&state)
    }

    /// Why this FMU does not provide `func` (the one table behind every function it declines,
    /// see [`crate::api::decline`]), or `None` for a function it provides.
    fn not_provided(func: Self::Func) -> Option<&'static str>;

    /// The version's element name of a variable type ("Real", "Float64", ...).
    fn type_name(var_type: VarType) -> &'static str;

    /// The host's logger (`fmi2CallbackLogger`, `fmi3LogMessageCallback`).
    type Logger: Copy;
    /// Calls `logger` with a finished message (for FMI 2.0 through the format "%s").
    ///
    /// # Safety
    /// `logger` is the host's valid callback for `environment`.
    unsafe fn call_logger(
        logger: Self::Logger,
        environment: *mut c_void,
        status: Self::Status,
        text: LogText<'_>,
    );

    /// The function that gives the stop time (for messages).
    const SET_EXPERIMENT: Self::Func;
    /// FreeInstance, whose checks and log line the barrier writes itself.
    const FREE_INSTANCE: Self::Func;
    /// The function that gives a serialized FMU state's size (for messages).
    const STATE_SIZE: Self::Func;
}

/// What the host's logger receives besides the status.
#[derive(Debug, Clone, Copy)]
pub struct LogText<'a> {
    /// The instance's name.
    pub instance: &'a CStr,
    pub category: &'a CStr,
    /// The finished message.
    pub message: &'a CStr,
}

/// The name of `state` as saved in FMU states (its `Debug` name).
pub(crate) fn state_name<V: FmiVersion>(state: V::State) -> String {
    format!("{state:?}")
}

/// The state named `name`, if it is one of the version's.
pub(crate) fn state_named<V: FmiVersion>(name: &str) -> Option<V::State> {
    V::STATES
        .iter()
        .copied()
        .find(|&s| state_name::<V>(s) == name)
}

#[cfg(test)]
mod tests {
    use super::FmiVersion;
    use crate::fmi2::Fmi2;
    use crate::fmi3::Fmi3;
    use fmi_abi::fmi2::state_machine::Mode;
    use fmi_abi::fmi3::state_machine::State;

    #[test]
    fn saved_states_hold_only_the_states_the_layer_enters() {
        let fmi2: Vec<Mode> = (Mode::ALL.into_iter())
            .filter(|&s| Fmi2::restorable(s))
            .collect();
        use Mode::*;
        assert_eq!(
            fmi2,
            [
                Instantiated,
                InitializationMode,
                StepComplete,
                StepFailed,
                Terminated,
                Error
            ]
        );
        let fmi3: Vec<State> = (State::ALL.into_iter())
            .filter(|&s| Fmi3::restorable(s))
            .collect();
        assert_eq!(
            fmi3,
            [
                State::Instantiated,
                State::InitializationMode,
                State::StepMode,
                State::Terminated
            ]
        );
    }
}
