//! The FMI 3.0 front end of this FMU: 1,000 instantiate/initialize/step/save/restore/free
//! cycles leave no memory behind, counted on the test's thread by the layer's counting
//! allocator while the rlib's exported fmi3 functions are called in-process.

use std::ffi::CString;
use std::ptr;

use fmi2_export::test_host::{live_bytes_after, CountingAllocator};
use fmi3_export::abi::{fmi3FMUState, fmi3Status};
use fmu_plant::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const OK: fmi3Status = fmi3Status::fmi3OK;

fn cycle(name: &CString, token: &CString) {
    unsafe {
        let i = fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        );
        assert!(!i.is_null());
        let value = 1.5;
        assert_eq!(fmi3SetFloat64(i, &vr::IQ_REF, 1, &value, 1), OK);
        assert_eq!(
            fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(i), OK);
        let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
        for n in 0..5 {
            assert_eq!(
                fmi3DoStep(
                    i,
                    n as f64 * 1e-4,
                    1e-4,
                    true,
                    &mut a,
                    &mut b,
                    &mut c,
                    &mut last
                ),
                OK
            );
        }
        let mut state: fmi3FMUState = ptr::null_mut();
        assert_eq!(fmi3GetFMUState(i, &mut state), OK);
        let mut size = 0;
        assert_eq!(fmi3SerializedFMUStateSize(i, state, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi3SerializeFMUState(i, state, bytes.as_mut_ptr(), size),
            OK
        );
        let mut restored: fmi3FMUState = ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(i, bytes.as_ptr(), size, &mut restored),
            OK
        );
        assert_eq!(fmi3SetFMUState(i, restored), OK);
        assert_eq!(fmi3FreeFMUState(i, &mut state), OK);
        assert_eq!(fmi3FreeFMUState(i, &mut restored), OK);
        // An error path too (no logger: nothing is kept).
        assert_ne!(
            fmi3DoStep(i, 5e-4, -1.0, true, &mut a, &mut b, &mut c, &mut last),
            OK
        );
        fmi3FreeInstance(i);
    }
}

#[test]
fn a_thousand_fmi3_cycles_leak_nothing() {
    let name = CString::new("x").unwrap();
    let token = CString::new(fmi3_export::description::instantiation_token::<PmsmPlant>()).unwrap();
    // Warm-up: lazily built immutable tables are allocated once and kept.
    cycle(&name, &token);
    let leaked = live_bytes_after(|| {
        for _ in 0..1000 {
            cycle(&name, &token);
        }
    });
    assert_eq!(
        leaked, 0,
        "{leaked} bytes still live after 1000 FMI 3.0 cycles"
    );
    // The count sees a leak: an instance not freed while measuring.
    let mut instance = ptr::null_mut();
    let kept = live_bytes_after(|| unsafe {
        instance = fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        );
    });
    assert!(!instance.is_null());
    assert!(kept > 0);
    unsafe { fmi3FreeInstance(instance) };
}
