//! The continuous-model path through the C functions of both versions: 1,000 whole instance
//! lives (`fmi_test_kit::life_cycle`: instantiate, set, initialize, step across bounces, save,
//! serialize, restore, an error, free) leave no memory behind (a counting global allocator in
//! this test binary, one test at a time).

use example_bouncing_ball::vr;
use fmi_test_kit::{assert_lives_leak_nothing, fmu2, fmu3, life_cycle, CountingAllocator, Value};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const SETTINGS: &[(u32, Value)] = &[(vr::E, Value::Real(0.8))];
/// A communication step long enough that the lives' steps reach the floor.
const STEP: f64 = 0.25;

#[test]
fn a_thousand_fmi2_lives_leak_nothing() {
    let fmu = fmu2!(example_bouncing_ball);
    assert_lives_leak_nothing("FMI 2.0 lives", || life_cycle(&fmu, SETTINGS, STEP));
}

#[test]
fn a_thousand_fmi3_lives_leak_nothing() {
    let fmu = fmu3!(example_bouncing_ball);
    assert_lives_leak_nothing("FMI 3.0 lives", || life_cycle(&fmu, SETTINGS, STEP));
}
