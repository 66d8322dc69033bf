//! This front end's registries of live FMI 3.0 instances and FMU states
//! ([`fmi_export::registry`]): its own, so a pointer of another front end or another FMU is
//! refused without being read.

use std::cell::Cell;

use fmi_export::registry::{Registry, Remembered};

thread_local! {
    /// The last instance this thread found in [`INSTANCES`] (no heap, no destructor).
    static LAST_INSTANCE: Remembered = const { Cell::new(None) };
}

/// Every live `fmi3Instance` of this library.
pub(crate) static INSTANCES: Registry = Registry::new();
/// Every live `fmi3FMUState` of this library.
pub(crate) static STATES: Registry = Registry::new();

/// Whether `address` is a live instance of model type `M` (the per-call check, lock-free while
/// the thread asks for the same instance and nothing was freed).
#[inline]
pub(crate) fn is_live_instance<M: 'static>(address: usize) -> bool {
    LAST_INSTANCE
        .try_with(|last| INSTANCES.contains_remembered::<M>(address, last))
        .unwrap_or_else(|_| INSTANCES.contains::<M>(address))
}
