//! The version trait [`FmiApi`]: everything the importer does differently for FMI 2.0
//! ([`crate::fmi2::Fmi2`]) and FMI 3.0 ([`crate::fmi3::Fmi3`]), so that one load path and one
//! slave ([`super::FmuSlave`]) serve both. Both implementations take their types, function
//! types, function names and state tables from `fmi_abi`; nothing in `cosim` declares a C
//! signature.
//!
//! The slave speaks in [`Op`]s (what the master asks of a component); each version names the
//! function of its state table that performs an op (`OpFunc::func`), answers whether its
//! table allows it in a state, and which state a call leads to.

use std::ffi::CStr;
use std::os::raw::{c_char, c_int, c_void};
use std::path::Path;

use fmi_abi::fmi2::state_machine::Func as Func2;
use fmi_abi::fmi3::state_machine::Func as Func3;
use fmi_abi::{KnownStatus, Version};
use model_description::{Initial, Problem, Rule};

use crate::log::FmuLog;
use crate::model::{
    Causality, DisplayUnitInfo, ModelInfo, UnitInfo, ValueKind, Variability, VariableInfo,
};

/// An instance of either version (`fmi2Component`, `fmi3Instance`).
pub type Instance = *mut c_void;

/// Declares [`Op`] with the list of all its variants, [`Call`]: one variant per op with the
/// op's arguments, and the function of each version's state table that performs an op.
macro_rules! ops {
    ($($(#[$doc:meta])* $op:ident $(($($arg:ty),*))? => $f2:expr, $f3:expr),* $(,)?) => {
        /// What the slave asks of an FMU, in version-neutral terms.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Op {
            $($op),*
        }

        impl Op {
            /// Every op, in declaration order.
            pub const ALL: [Op; 16] = [$(Op::$op),*];

            /// This op's bit in the slave's masks.
            #[inline(always)]
            pub const fn bit(self) -> u32 {
                1 << self as u32
            }
        }

        /// The function of a version's state table that performs an op.
        pub trait OpFunc: Version {
            /// The table's function that performs `op`; `None` when the version has none (the
            /// op is then no call at all).
            fn func(op: Op) -> Option<Self::Func>;
        }

        impl OpFunc for crate::fmi2::Fmi2 {
            #[inline(always)]
            fn func(op: Op) -> Option<Func2> {
                use Func2::*;
                match op {
                    $(Op::$op => $f2),*
                }
            }
        }

        impl OpFunc for crate::fmi3::Fmi3 {
            #[inline(always)]
            fn func(op: Op) -> Option<Func3> {
                use Func3::*;
                match op {
                    $(Op::$op => $f3),*
                }
            }
        }

        /// One call of the slave with its arguments; value buffers have one element per value
        /// reference (the slave checks). `Instantiate` is never invoked
        /// ([`FmiApi::instantiate`] takes its arguments).
        pub enum Call<'a, B> {
            $($(#[$doc])* $op $(($($arg),*))?),*
        }

        impl<B> Call<'_, B> {
            #[inline(always)]
            pub fn op(&self) -> Op {
                match self {
                    $(Call::$op { .. } => Op::$op),*
                }
            }
        }
    };
}

// Each op with its arguments, then its FMI 2.0 and its FMI 3.0 function. FMI 3.0 has no
// SetupExperiment (the times go to fmi3EnterInitializationMode) and no CancelStep (with
// eventModeUsed = false and earlyReturnAllowed = false no step is ever in progress).
ops!(
    Instantiate => Some(Instantiate), Some(InstantiateCoSimulation),
    SetDebugLogging(bool, &'a [*const c_char]) => Some(SetDebugLogging), Some(SetDebugLogging),
    SetupExperiment(f64, Option<f64>) => Some(SetupExperiment), None,
    EnterInitializationMode(f64, Option<f64>) => Some(EnterInitializationMode), Some(EnterInitializationMode),
    ExitInitializationMode => Some(ExitInitializationMode), Some(ExitInitializationMode),
    GetReal(&'a [u32], &'a mut [f64]) => Some(GetReal), Some(GetFloat64),
    SetReal(&'a [u32], &'a [f64]) => Some(SetReal), Some(SetFloat64),
    GetInteger(&'a [u32], &'a mut [i32]) => Some(GetInteger), Some(GetInt32),
    SetInteger(&'a [u32], &'a [i32]) => Some(SetInteger), Some(SetInt32),
    GetBoolean(&'a [u32], &'a mut [B]) => Some(GetBoolean), Some(GetBoolean),
    SetBoolean(&'a [u32], &'a [B]) => Some(SetBoolean), Some(SetBoolean),
    /// From `t` by `h`, with `noSetFMUStatePriorToCurrentPoint` true; FMI 3.0 fills the flags.
    DoStep(f64, f64, &'a mut StepFlags) => Some(DoStep), Some(DoStep),
    CancelStep => Some(CancelStep), None,
    Terminate => Some(Terminate), Some(Terminate),
    Reset => Some(Reset), Some(Reset),
    /// The instance must not be used afterwards; called at most once per instance.
    FreeInstance => Some(FreeInstance), Some(FreeInstance),
);

/// What `fmi3DoStep` returns besides its status (FMI 2.0's doStep returns nothing else): its
/// booleans as the bytes the FMU writes, read as integers (so that a value other than 0 and 1
/// is no undefined behaviour).
#[derive(Debug, Clone, Copy, Default)]
pub struct StepFlags {
    pub event_handling_needed: u8,
    pub terminate_simulation: u8,
    pub early_return: u8,
    pub last_successful_time: f64,
}

/// A model description with what the load path and the slave read from it.
pub struct Described<D> {
    pub description: D,
    /// The co-simulation modelIdentifier.
    pub identifier: String,
    /// The GUID or instantiationToken the binary checks at instantiation.
    pub token: String,
    pub log_categories: Vec<String>,
    pub model: ModelInfo,
}

/// A version's model description as the load path reads it: both versions'
/// `model-description` types name these elements alike (`description_view!`).
pub trait DescriptionView: Sized {
    /// The version's variable element.
    type Variable;
    fn from_xml_bytes(bytes: &[u8]) -> Result<Self, model_description::Error>;
    fn validate(&self) -> Result<(), Vec<Problem>>;
    /// The `fmiVersion`, the GUID or instantiationToken, the co-simulation modelIdentifier
    /// (`None` without a co-simulation interface) and the log categories' names.
    fn loading(&self) -> (&str, &str, Option<&str>, Vec<String>);
    /// The master's view of the description (a [`ModelInfo`]).
    fn model_info<V: FmiApi<Description = Self>>(&self) -> ModelInfo;
}

/// Implements [`DescriptionView`] for a version's description type `$md` with variables of type
/// `$variable`, whose token is the field `$token`; `$display` makes a display unit a
/// [`DisplayUnitInfo`] (FMI 3.0's type).
macro_rules! description_view {
    ($md:ty, $variable:ty, $token:ident, $display:expr) => {
        impl DescriptionView for $md {
            type Variable = $variable;
            fn from_xml_bytes(bytes: &[u8]) -> Result<Self, model_description::Error> {
                <$md>::from_xml_bytes(bytes)
            }
            fn validate(&self) -> Result<(), Vec<Problem>> {
                <$md>::validate(self)
            }
            fn loading(&self) -> (&str, &str, Option<&str>, Vec<String>) {
                (
                    &self.fmi_version,
                    &self.$token,
                    (self.co_simulation.as_ref()).map(|cs| cs.model_identifier.as_str()),
                    self.log_categories.iter().map(|c| c.name.clone()).collect(),
                )
            }
            fn model_info<V: FmiApi<Description = Self>>(&self) -> ModelInfo {
                let variables = (self.model_variables.iter())
                    .map(|v| {
                        let (causality, variability) = (v.causality, V::variability(v));
                        let initial = v.effective_initial();
                        let settable_at_start =
                            V::settable_at_start(causality, variability, initial);
                        let (unit, relative_quantity) = V::unit(self, v);
                        VariableInfo {
                            name: v.name.clone(),
                            value_reference: v.value_reference,
                            causality,
                            variability,
                            kind: V::kind(v),
                            settable_at_start,
                            unit,
                            relative_quantity,
                        }
                    })
                    .collect();
                let mut info = ModelInfo::new(&self.model_name, &self.fmi_version, variables);
                if let Some(e) = &self.default_experiment {
                    info.default_stop = e.stop_time;
                    info.default_step = e.step_size;
                }
                info.units = (self.unit_definitions.iter())
                    .map(|u| UnitInfo {
                        name: u.name.clone(),
                        base_unit: u.base_unit.clone(),
                        display_units: u.display_units.iter().map($display).collect(),
                    })
                    .collect();
                info
            }
        }
    };
}
description_view!(
    model_description::ModelDescription,
    model_description::ScalarVariable,
    guid,
    |d: &model_description::DisplayUnit| DisplayUnitInfo {
        name: d.name.clone(),
        factor: d.factor,
        offset: d.offset,
        inverse: false,
    }
);
description_view!(
    model_description::fmi3::ModelDescription,
    model_description::fmi3::Variable,
    instantiation_token,
    DisplayUnitInfo::clone
);

/// The description's problems that make loading unsafe or meaningless in both versions (each
/// version adds its own, [`FmiApi::LOAD_RULES`]).
const LOAD_RULES: [Rule; 3] = [Rule::FmiVersion, Rule::NoInterface, Rule::DuplicateName];

/// Reads the description and checks what loading relies on: the version, a co-simulation
/// interface, and the rules whose problems make loading unsafe or meaningless.
pub(crate) fn read_description<V: FmiApi>(
    bytes: &[u8],
) -> Result<Described<V::Description>, String> {
    let description = V::Description::from_xml_bytes(bytes).map_err(|e| e.to_string())?;
    let (fmi_version, token, identifier, log_categories) = description.loading();
    if !V::reads(fmi_version) {
        return Err(format!(
            "fmiVersion \"{fmi_version}\" is not {}",
            V::FMI_VERSIONS
        ));
    }
    let Some(identifier) = identifier else {
        return Err("the FMU does not support co-simulation".to_string());
    };
    if let Err(problems) = description.validate() {
        let fatal: Vec<&str> = (problems.iter())
            .filter(|p| LOAD_RULES.contains(&p.rule) || V::LOAD_RULES.contains(&p.rule))
            .map(|p| p.message.as_str())
            .collect();
        if !fatal.is_empty() {
            return Err(fatal.join("; "));
        }
    }
    Ok(Described {
        identifier: identifier.to_string(),
        token: token.to_string(),
        log_categories,
        model: description.model_info::<V>(),
        description,
    })
}

/// The functions a version's slave calls, typed by `fmi_abi`, resolved from a loaded library.
pub trait Functions: Sized {
    /// Resolves every function of the table by its C name; `Err(name)` for one missing.
    ///
    /// # Safety
    /// The library must be a binary of the table's FMI version: each symbol gets the type
    /// `fmi_abi` declares for it.
    unsafe fn resolve(library: &libloading::Library) -> Result<Self, &'static str>;
    /// What the binary's `fmiNGetVersion` returns (a static string per the standard; NULL is
    /// handled), which must be a version [`FmiApi::reads`].
    ///
    /// # Safety
    /// The table was resolved from a loaded library.
    unsafe fn version(&self) -> String;
}

/// Declares a version's table of [`Functions`]: one field per function, of the function type
/// `fmi_abi` declares (`fmiNxyzTYPE`), resolved by the C name that type is named after. Every
/// table has `get_version`.
macro_rules! functions {
    ($table:ident { $($field:ident: $type:ident),* $(,)? }) => {
        /// The functions of this version that the slave calls, resolved at load.
        pub struct $table {
            $($field: $type,)*
        }

        impl $crate::importer::api::Functions for $table {
            unsafe fn resolve(library: &libloading::Library) -> Result<Self, &'static str> {
                Ok($table {
                    $($field: {
                        let name = stringify!($type).trim_end_matches("TYPE");
                        *library.get::<$type>(name.as_bytes()).map_err(|_| name)?
                    },)*
                })
            }
            unsafe fn version(&self) -> String {
                fmi_abi::fmi2::host::lossy_string((self.get_version)())
            }
        }
    };
}
pub(crate) use functions;

/// One FMI version, as the importer needs it, over its ABI's names, status type and state
/// table ([`Version`]). Implemented by `fmi_abi`'s [`crate::fmi2::Fmi2`] and
/// [`crate::fmi3::Fmi3`] only: its supertrait `OpFunc`, which only they implement, cannot be
/// named outside this crate.
///
/// # Safety of the calls
/// Every `unsafe fn` taking `functions` and `instance` requires that `functions` were resolved
/// from the library that created `instance`, that `instance` is live (not freed), and that
/// value buffers have one element per value reference.
pub trait FmiApi: Version + OpFunc {
    /// The `binaries/` folder of this platform.
    const PLATFORM: &'static str;
    /// The functions of the version's header that a co-simulation binary must export, in lists
    /// as `fmi_abi` has them: all of them are looked up at load (as FMPy does).
    const ALL_FUNCTIONS: &'static [&'static [&'static str]];
    type Functions: Functions;
    /// Checks the binary's own answer about its platform types (FMI 2.0), before its version.
    ///
    /// # Safety
    /// `functions` were resolved from a loaded library.
    unsafe fn check_binary(_functions: &Self::Functions) -> Result<(), String> {
        Ok(())
    }

    /// The version's model description.
    type Description: DescriptionView;
    /// The `fmiVersion` attributes this version reads, for messages ("2.0", "3.x").
    const FMI_VERSIONS: &'static str;
    /// Whether this version reads a description with this `fmiVersion`.
    fn reads(fmi_version: &str) -> bool;
    /// The version's own rules whose problems make loading unsafe or meaningless.
    const LOAD_RULES: &'static [Rule];
    /// A variable's variability in force.
    fn variability(variable: &VariableOf<Self>) -> Variability;
    /// What a variable's type is to the master.
    fn kind(variable: &VariableOf<Self>) -> ValueKind;
    /// Whether the master may set a variable before initialization (the version's rule).
    fn settable_at_start(
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
    ) -> bool;
    /// A Real's (Float64's) unit and relativeQuantity, `(None, false)` for other types.
    fn unit(description: &Self::Description, variable: &VariableOf<Self>)
        -> (Option<String>, bool);

    /// A boolean as it crosses the C boundary, read as an integer (never as a Rust `bool`, which
    /// an FMU could fill with a value other than 0 and 1); false is the default.
    type Boolean: Copy + Default + PartialEq + From<bool>;
    /// What the FMU's logger receives as its environment.
    type Environment;
    /// The resource location handed to the FMU for the folder `resources`.
    fn resource_location(resources: &Path) -> String;
    /// The logging environment around the instance's log; boxed, so that the address handed to
    /// the FMU stays put.
    fn environment(log: FmuLog) -> Box<Self::Environment>;
    /// The instance's log inside its environment.
    fn log(environment: &Self::Environment) -> &FmuLog;
    /// Instantiates for co-simulation; NULL when the FMU refuses.
    ///
    /// # Safety
    /// `functions` were resolved from a loaded library; `environment` neither moves nor is
    /// dropped while the instance lives (its address is handed to the FMU).
    unsafe fn instantiate(
        functions: &Self::Functions,
        name: &CStr,
        token: &CStr,
        resources: &CStr,
        environment: &mut Self::Environment,
        logging_on: bool,
    ) -> Instance;

    /// The state after `func`, allowed in `state`, returned `status` (an undefined value counts
    /// as an error); `None` after a fatal error, when no function may be called any more.
    fn after(func: Self::Func, state: Self::State, status: KnownStatus) -> Option<Self::State>;

    /// Makes the call; returns the raw status (OK for FreeInstance, which returns nothing).
    /// Never given an op without a function, nor Instantiate.
    ///
    /// # Safety
    /// See "Safety of the calls" above.
    unsafe fn invoke(
        functions: &Self::Functions,
        instance: Instance,
        call: Call<'_, Self::Boolean>,
    ) -> c_int;
}

/// The variable element of version `V`'s description.
pub type VariableOf<V> = <<V as FmiApi>::Description as DescriptionView>::Variable;

/// The slice's address, NULL for an empty one (as FMI's array arguments expect).
pub(crate) fn or_null<T>(slice: &[T]) -> *const T {
    if slice.is_empty() {
        std::ptr::null()
    } else {
        slice.as_ptr()
    }
}
