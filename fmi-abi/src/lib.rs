//! `fmi-abi`: the C ABIs of FMI 2.0 ([`fmi2`]) and FMI 3.0 ([`fmi3`]) as Rust types, and each
//! version's co-simulation state machine as a table (`fmi2::state_machine`,
//! `fmi3::state_machine`). [`Version`] gathers one version's names, status type and state
//! table for code generic over the version; [`fmi2::Fmi2`] and [`fmi3::Fmi3`] implement it.
//!
//! Written once here and shared: the export layer (`fmi-export`) implements these signatures,
//! the importer (`cosim`) and the test hosts (`fmi-test-kit`) call them. Nothing else in the
//! workspace spells out a C ABI. `tests/headers.rs` checks every type, enumerator, function
//! signature and function name of both versions against the official headers in FMPy's wheel.
//!
//! Statuses and enumeration arguments are transparent wrappers around the C `int` rather than
//! Rust `enum`s, in both versions: a foreign binary or host may pass any integer, and an
//! undefined discriminant in a Rust enum would be undefined behaviour. [`KnownStatus`]
//! classifies a raw status of either version.

#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

pub mod fmi2;
pub mod fmi3;

/// The statuses the standards define, with the values of both C enums (FMI 3.0 has no
/// `Pending`): a status type's raw value is its index in [`KnownStatus::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum KnownStatus {
    OK,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
}

impl KnownStatus {
    /// Every status, in the order of its C value.
    pub const ALL: [KnownStatus; 6] = [
        KnownStatus::OK,
        KnownStatus::Warning,
        KnownStatus::Discard,
        KnownStatus::Error,
        KnownStatus::Fatal,
        KnownStatus::Pending,
    ];
}

/// A co-simulation state table: the states (a fieldless enum of at most 16 states, with `ALL`
/// and each state's `bit` in the state masks), the `const fn mask` of a list of states, and the
/// functions (an enum with `ALL`, `NAMES`, `c_name` and `allowed_in`), one row per function
/// giving its C name and type and the mask of the states in which the standard allows the call.
/// Written once for both versions' tables; each version's function list gives the rows
/// (`fmi2_function_list!`, `fmi3_function_list!`).
macro_rules! state_table {
    (
        $(#[$state_doc:meta])*
        $state:ident { $($(#[$s_doc:meta])* $s:ident),+ $(,)? }
        $(#[$func_doc:meta])*
        $func:ident [$($f:ident $c_name:ident: $type:ident $(as $_by:ident)? => $allowed:expr),+ $(,)?]
    ) => {
        $(#[$state_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $state {
            $($(#[$s_doc])* $s),+
        }

        impl $state {
            /// Every state, in declaration order.
            pub const ALL: [$state; [$($state::$s),+].len()] = [$($state::$s),+];

            /// This state's bit in the state masks.
            pub const fn bit(self) -> u16 {
                1 << (self as u16)
            }
        }

        /// The mask of every state in `states`.
        const fn mask(states: &[$state]) -> u16 {
            let mut m = 0;
            let mut i = 0;
            while i < states.len() {
                m |= states[i].bit();
                i += 1;
            }
            m
        }

        $(#[$func_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $func {
            $($f),+
        }

        impl $func {
            /// Every function, in declaration order.
            pub const ALL: [$func; [$($func::$f),+].len()] = [$($func::$f),+];
            /// The C names, in declaration order.
            pub const NAMES: [&'static str; [$($func::$f),+].len()] = [$(stringify!($c_name)),+];
            /// `ALLOWED[f as usize]`: the set of states in which `f` may be called.
            const ALLOWED: [u16; [$($func::$f),+].len()] = [$($allowed),+];

            /// Whether the standard allows calling this function in `state`.
            pub const fn allowed_in(self, state: $state) -> bool {
                Self::ALLOWED[self as usize] & state.bit() != 0
            }

            /// The C name, e.g. `"fmi3DoStep"`.
            pub fn c_name(self) -> &'static str {
                Self::NAMES[self as usize]
            }
        }
    };
}
pub(crate) use state_table;

/// The function-pointer types of the functions that take the instance first and return the
/// status (most of `fmiNFunctionTypes.h`): `$name(args)` (optionally generic over one type)
/// is `unsafe extern "C" fn($instance: $handle, args) -> $status`, and `$name[vrs](args)` the
/// same with the version's value references and their number (`vrs`) before `args`.
macro_rules! instance_functions {
    (
        $instance:ident: $handle:ty => $status:ty;
        vrs: $vrs:tt;
        $($(#[$doc:meta])* $name:ident $(<$t:ident>)? $([$by:ident])? ($($arg:tt)*);)*
    ) => {
        $(
            $crate::instance_functions!(@ [$($by)?] $vrs $(#[$doc])* $name [$($t)?]
                ($instance: $handle,) ($($arg)*) -> $status);
        )*
    };
    (@ [] $vrs:tt $(#[$doc:meta])* $name:ident [$($t:ident)?]
        ($($head:tt)*) ($($arg:tt)*) -> $status:ty) => {
        $(#[$doc])*
        pub type $name $(<$t>)? = unsafe extern "C" fn($($head)* $($arg)*) -> $status;
    };
    // The value references go after the instance.
    (@ [vrs] [$($vrs:tt)*] $(#[$doc:meta])* $name:ident $t:tt ($($head:tt)*) $($rest:tt)*) => {
        $crate::instance_functions!(@ [] [] $(#[$doc])* $name $t ($($head)* $($vrs)*) $($rest)*);
    };
}
pub(crate) use instance_functions;

/// A C enum as a transparent `c_int` (see the crate docs) whose values are 0, 1, ... in the
/// order of the standard's names given, each a constant of that name; `name()` gives it back.
macro_rules! c_enum {
    ($(#[$doc:meta])* $name:ident: $($constant:ident),+ $(,)?) => {
        $(#[$doc])*
        #[repr(transparent)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub std::os::raw::c_int);

        impl $name {
            $crate::c_enum!(@values $name, 0, $($constant),+);
            const NAMES: &'static [&'static str] = &[$(stringify!($constant)),+];

            /// The standard's name of the value; `None` for a value the standard does not
            /// define.
            pub fn name(self) -> Option<&'static str> {
                usize::try_from(self.0).ok().and_then(|i| Self::NAMES.get(i).copied())
            }
        }
    };
    (@values $name:ident, $raw:expr, $constant:ident $(, $rest:ident)*) => {
        pub const $constant: $name = $name($raw);
        $crate::c_enum!(@values $name, $raw + 1, $($rest),*);
    };
    (@values $name:ident, $raw:expr,) => {};
}
pub(crate) use c_enum;

/// A version's status type: a [`c_enum!`] of the standard's statuses in [`KnownStatus`]'s
/// order, with their classification. Defined by one macro so that both versions' statuses
/// behave alike.
macro_rules! status_type {
    ($name:ident: $($constant:ident),+ $(,)?) => {
        $crate::c_enum!(
            #[doc = concat!("`", stringify!($name), "`: a C enum, i.e. an `int`, returned by every function.")]
            $name: $($constant),+
        );

        impl $name {
            /// The largest raw value the standard defines.
            pub const MAX: std::os::raw::c_int = Self::NAMES.len() as std::os::raw::c_int - 1;

            /// The standard's meaning of the raw value; `None` for values it does not define.
            pub fn known(self) -> Option<$crate::KnownStatus> {
                self.name().map(|_| $crate::KnownStatus::ALL[self.0 as usize])
            }

            /// OK or Warning: the call succeeded and its output arguments are defined.
            pub fn is_success(self) -> bool {
                self.0 == 0 || self.0 == 1
            }
        }

        impl From<$crate::KnownStatus> for $name {
            fn from(status: $crate::KnownStatus) -> $name {
                $name(status as std::os::raw::c_int)
            }
        }
    };
}
pub(crate) use status_type;

/// One FMI version's ABI as code generic over the version uses it (the export layer's and the
/// importer's version traits build on it): its names, its status type and its co-simulation
/// state table. Implemented by [`fmi2::Fmi2`] and [`fmi3::Fmi3`].
pub trait Version: Copy + std::fmt::Debug + 'static {
    /// The C names' prefix: "fmi2", "fmi3".
    const PREFIX: &'static str;
    /// What `fmiNGetVersion` returns: "2.0", "3.0".
    const VERSION: &'static str;
    /// The standard's name of what the binary checks at instantiation: "GUID",
    /// "instantiationToken".
    const TOKEN_NAME: &'static str;
    type Status: Copy + Eq + std::fmt::Debug + From<KnownStatus>;
    /// The standard's meaning and name of a raw status; `None` for a value it does not define.
    fn classify(raw: std::os::raw::c_int) -> (Option<KnownStatus>, Option<&'static str>);
    /// The state table's states and functions (`fmiN::state_machine`).
    type State: Copy + Eq + std::fmt::Debug + 'static;
    type Func: Copy + Eq + std::fmt::Debug + 'static;
    /// Every state, in declaration order.
    const STATES: &'static [Self::State];
    /// No instance: before instantiation and after freeing.
    const START: Self::State;
    const INSTANTIATED: Self::State;
    const INITIALIZATION: Self::State;
    /// Between steps: FMI 2.0's Step Complete, FMI 3.0's Step Mode.
    const STEPPING: Self::State;
    const TERMINATED: Self::State;
    /// Whether the standard allows calling `func` in `state`.
    fn allowed(func: Self::Func, state: Self::State) -> bool;
    /// The C name of `func`, e.g. `"fmi2DoStep"`.
    fn c_name(func: Self::Func) -> &'static str;
    /// `state`'s bit in the state masks.
    fn bit(state: Self::State) -> u16;
    /// The state a call that returned Error leaves the instance in.
    fn after_error(state: Self::State) -> Self::State;
}

/// Declares a version's marker type and implements [`Version`] for it. The states other than
/// the one between steps are named alike in both versions.
macro_rules! version {
    ($(#[$doc:meta])* $version:ident {
        prefix: $prefix:literal,
        version: $number:expr,
        token: $token:literal,
        status: $status:ident,
        states: $state:ty,
        functions: $func:ty,
        stepping: $stepping:ident $(,)?
    }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $version;

        impl $crate::Version for $version {
            const PREFIX: &'static str = $prefix;
            const VERSION: &'static str = $number;
            const TOKEN_NAME: &'static str = $token;
            type Status = $status;
            fn classify(
                raw: std::os::raw::c_int,
            ) -> (Option<$crate::KnownStatus>, Option<&'static str>) {
                ($status(raw).known(), $status(raw).name())
            }
            type State = $state;
            type Func = $func;
            const STATES: &'static [$state] = &<$state>::ALL;
            const START: $state = <$state>::StartAndEnd;
            const INSTANTIATED: $state = <$state>::Instantiated;
            const INITIALIZATION: $state = <$state>::InitializationMode;
            const STEPPING: $state = <$state>::$stepping;
            const TERMINATED: $state = <$state>::Terminated;
            fn allowed(func: $func, state: $state) -> bool {
                func.allowed_in(state)
            }
            fn c_name(func: $func) -> &'static str {
                func.c_name()
            }
            fn bit(state: $state) -> u16 {
                state.bit()
            }
            fn after_error(state: $state) -> $state {
                state.after_error()
            }
        }
    };
}
pub(crate) use version;

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::state_machine::Func as F2;
    use fmi3::state_machine::Func as F3;

    #[test]
    fn both_versions_answer_alike() {
        use fmi2::{state_machine::Mode, Fmi2};
        use fmi3::{state_machine::State, Fmi3};
        assert_eq!(Fmi2::STEPPING, Mode::StepComplete);
        assert_eq!(Fmi3::STEPPING, State::StepMode);
        assert_eq!(Fmi2::STATES.len(), 10);
        assert_eq!(Fmi3::STATES[0], Fmi3::START);
        assert_eq!(Fmi2::after_error(Mode::StepComplete), Mode::Error);
        assert_eq!(Fmi3::after_error(State::StepMode), State::Terminated);
        assert!(Fmi2::allowed(F2::DoStep, Fmi2::STEPPING));
        assert!(!Fmi3::allowed(F3::DoStep, Fmi3::INITIALIZATION));
        assert_eq!(Fmi3::c_name(F3::DoStep), "fmi3DoStep");
        assert_eq!(Fmi2::bit(Mode::Instantiated), 2);
        assert_eq!((Fmi2::PREFIX, Fmi2::VERSION), ("fmi2", "2.0"));
        assert_eq!(
            (Fmi3::TOKEN_NAME, Fmi3::VERSION),
            ("instantiationToken", "3.0")
        );
    }

    #[test]
    fn statuses_come_from_their_meaning() {
        for (raw, known) in KnownStatus::ALL.into_iter().enumerate() {
            let status = fmi2::fmi2Status::from(known);
            assert_eq!(status.0 as usize, raw);
            assert_eq!(fmi2::Fmi2::classify(status.0).0, Some(known));
        }
        assert_eq!(fmi3::Fmi3::classify(5), (None, None));
        assert_eq!(
            fmi3::Fmi3::classify(2),
            (Some(KnownStatus::Discard), Some("fmi3Discard"))
        );
    }
}
