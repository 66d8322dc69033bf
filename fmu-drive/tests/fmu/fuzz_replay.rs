//! The fuzz targets' inputs as ordinary tests, both FMI versions: every committed corpus file
//! and every crash or hang input found (fuzz/corpus/<target>/, fuzz/artifacts/<target>/ of the
//! targets `api_sequence_drive`, `fmu_state_drive` (FMI 2.0), `api_sequence3_drive` and
//! `fmu_state3_drive` (FMI 3.0)) runs through the same `fmi_test_kit` functions as under
//! cargo-fuzz, each within a deadline. Seeds: `cargo test --release -p fmu-drive --test fmu
//! fuzz_replay -- --ignored`.

fmi_test_kit::fuzz_replay_tests!(fmu_drive, "drive", "PmsmDrive");
