//! 1,000 instantiate/initialize/step/free cycles leave no memory behind, measured with a
//! counting global allocator in this test binary (which calls the rlib's exported functions
//! in-process). Only the test's own thread is counted: the test harness's main thread may
//! still be allocating (its output) when the test starts, which made the count flaky.

use std::ffi::CString;
use std::ptr;

use fmi2_abi::fmi2FMUstate;
use fmi2_abi::fmi2Status::fmi2OK;
use fmi2_export::test_host::{live_bytes_after, CountingAllocator, LogRecorder};
use fmu_plant::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn cycle(log: &LogRecorder, name: &CString, guid: &CString) {
    let cb = log.callbacks();
    let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), ptr::null(), &cb, 0, 1) };
    assert!(!c.is_null());
    let iq = 1.5;
    assert_eq!(unsafe { fmi2SetReal(c, &vr::IQ_REF, 1, &iq) }, fmi2OK);
    assert_eq!(
        unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2OK);
    for n in 0..5 {
        assert_eq!(unsafe { fmi2DoStep(c, n as f64 * 1e-4, 1e-4, 1) }, fmi2OK);
    }
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut state) }, fmi2OK);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(c, state, &mut size) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2FreeFMUstate(c, &mut state) }, fmi2OK);
    // An error path too (its message is logged and then dropped).
    assert_ne!(unsafe { fmi2DoStep(c, 0.0, -1.0, 1) }, fmi2OK);
    unsafe { fmi2FreeInstance(c) };
    log.take();
}

#[test]
fn a_thousand_cycles_leak_nothing() {
    let log = LogRecorder::new();
    let name = CString::new("plant").unwrap();
    let guid = CString::new(fmi2_export::description::guid::<PmsmPlant>()).unwrap();
    // Warm-up: lazily built immutable tables are allocated once and kept.
    cycle(&log, &name, &guid);
    let leaked = live_bytes_after(|| {
        for _ in 0..1000 {
            cycle(&log, &name, &guid);
        }
    });
    assert_eq!(leaked, 0, "{leaked} bytes still live after 1000 cycles");
}
