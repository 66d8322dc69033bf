//! Leak tests of both front ends: 1,000 whole instance lives (instantiate, set, initialize,
//! step, save, serialize, restore, an error, free; the layers' `life_cycle`) leave no memory
//! behind, measured with a counting global allocator in this test binary. Only the test's own
//! thread is counted (the test harness's main thread may still be allocating its output), and
//! the tests run one at a time (the registries' tables are shared by all threads).

use fmi2_export::test_host::{
    life_cycle, live_bytes_after, one_at_a_time, CountingAllocator, LogRecorder,
};
use fmi_export::Value;
use fmu_plant::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// A current step, so the speed moves.
const SETTINGS: &[(u32, Value)] = &[(vr::IQ_REF, Value::Real(1.5))];
/// Communication step (s).
const STEP: f64 = 1e-4;

#[test]
fn a_thousand_fmi2_lives_leak_nothing() {
    let _serial = one_at_a_time();
    let log = LogRecorder::new();
    // Warm-up: lazily built immutable tables are allocated once and kept.
    life_cycle::<PmsmPlant>(&log, SETTINGS, STEP);
    let leaked = live_bytes_after(|| {
        for _ in 0..1000 {
            life_cycle::<PmsmPlant>(&log, SETTINGS, STEP);
        }
    });
    assert_eq!(
        leaked, 0,
        "{leaked} bytes still live after 1000 FMI 2.0 lives"
    );
}

#[test]
fn a_thousand_fmi3_lives_leak_nothing() {
    let _serial = one_at_a_time();
    fmi3_export::test_host::life_cycle::<PmsmPlant>(SETTINGS, STEP);
    let leaked = live_bytes_after(|| {
        for _ in 0..1000 {
            fmi3_export::test_host::life_cycle::<PmsmPlant>(SETTINGS, STEP);
        }
    });
    assert_eq!(
        leaked, 0,
        "{leaked} bytes still live after 1000 FMI 3.0 lives"
    );
}

#[test]
fn the_count_sees_a_leak() {
    let _serial = one_at_a_time();
    let log = LogRecorder::new();
    life_cycle::<PmsmPlant>(&log, SETTINGS, STEP);
    let kept = live_bytes_after(|| {
        std::mem::forget(vec![0u8; 64]);
        life_cycle::<PmsmPlant>(&log, SETTINGS, STEP);
    });
    assert_eq!(kept, 64);
}
