//! Bytes offered to PmsmPlant as a serialized FMU state (raw, or a payload in a valid envelope),
//! then set, stepped and serialized again (`hostile_host::run_fmu_state`).
#![no_main]

use std::sync::OnceLock;

use hostile_host::{fmu_under_test, run_fmu_state, Fmu};
use libfuzzer_sys::fuzz_target;

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| fmu_under_test!(fmu_plant, "PmsmPlant"))
}

fuzz_target!(|data: &[u8]| run_fmu_state(fmu(), data));
