//! The fuzz targets' inputs as ordinary tests, both FMI versions: every committed corpus file
//! and every crash or hang input found (fuzz/corpus/<target>/, fuzz/artifacts/<target>/ of the
//! targets `api_sequence_controller`, `fmu_state_controller` (FMI 2.0), `api_sequence3_controller` and
//! `fmu_state3_controller` (FMI 3.0)) runs through the same `fmi_test_kit` functions as under
//! cargo-fuzz, each within a deadline. Seeds: `cargo test --release -p fmu-controller --test fmu
//! fuzz_replay -- --ignored`.

fmi_test_kit::fuzz_replay_tests!(fmu_controller, "controller", "FopidController");
