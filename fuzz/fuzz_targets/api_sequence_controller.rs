//! Bytes decoded into a sequence of FMI 2.0 calls with arguments on FopidController, in process
//! (decoder and checks: `hostile_host::run_api_sequence`).
#![no_main]

use std::sync::OnceLock;

use hostile_host::{fmu_under_test, run_api_sequence, Fmu};
use libfuzzer_sys::fuzz_target;

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| fmu_under_test!(fmu_controller, "FopidController"))
}

fuzz_target!(|data: &[u8]| run_api_sequence(fmu(), data));
