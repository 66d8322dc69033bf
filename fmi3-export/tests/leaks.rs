//! 1,000 instantiate/initialize/step/save/serialize/restore/free cycles leave no memory
//! behind: a counting global allocator measures the bytes this thread has live before and after
//! (counted per thread, so tests running beside it do not disturb the count).

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ptr;

use fmi3_export::abi::*;
use support::*;

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
}

fn live() -> isize {
    LIVE.with(Cell::get)
}

fn count(delta: isize) {
    // `try_with`: the thread-local may already be gone while a thread shuts down.
    let _ = LIVE.try_with(|c| c.set(c.get() + delta));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        count(-(layout.size() as isize));
        unsafe { System.dealloc(p, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn cycle(log: &Log) {
    unsafe {
        let i = stepping(log);
        set_f64(i, vr::U, 1.5);
        assert_eq!(step(i, 0.0, 0.1).0, fmi3Status::fmi3OK);
        let mut s: fmi3FMUState = ptr::null_mut();
        assert_eq!(fmi3GetFMUState(i, &mut s), fmi3Status::fmi3OK);
        let mut size = 0;
        fmi3SerializedFMUStateSize(i, s, &mut size);
        let mut bytes = vec![0u8; size];
        fmi3SerializeFMUState(i, s, bytes.as_mut_ptr(), size);
        let mut t: fmi3FMUState = ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(i, bytes.as_ptr(), size, &mut t),
            fmi3Status::fmi3OK
        );
        assert_eq!(fmi3SetFMUState(i, t), fmi3Status::fmi3OK);
        // An error path with its log line, too.
        assert_eq!(step(i, 5.0, 0.1).0, fmi3Status::fmi3Error);
        fmi3FreeFMUState(i, &mut s);
        fmi3FreeFMUState(i, &mut t);
        fmi3FreeInstance(i);
    }
    log.take();
}

#[test]
fn a_thousand_cycles_leak_nothing() {
    let log = Log::default();
    // Warm up once: lazily initialised statics (the token, the registries) are not leaks.
    cycle(&log);
    let before = live();
    for _ in 0..1000 {
        cycle(&log);
    }
    let after = live();
    assert_eq!(
        after - before,
        0,
        "bytes still allocated after 1,000 cycles"
    );
    // The measurement can see a leak: one leaked instance shows up.
    let leaked = stepping(&log);
    assert!(live() - after > 0);
    unsafe { fmi3FreeInstance(leaked) };
    log.take();
    assert_eq!(live(), after);
}
