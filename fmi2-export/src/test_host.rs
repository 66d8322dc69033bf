//! A minimal in-process host for tests of FMUs built with this layer: a log recorder usable as
//! `componentEnvironment` with `fmi2_abi::host::host_logger`, so that every message an FMU
//! logs can be asserted on.

use std::ffi::{c_char, c_int, c_void};
use std::sync::Mutex;

use fmi2_abi::fmi2CallbackFunctions;
use fmi2_abi::host::{host_logger, lossy_string, LogSink};

/// One message received from an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

/// Records log messages; pass [`LogRecorder::callbacks`] to fmi2Instantiate. Keep it boxed
/// (its address is the environment pointer) and alive until the instance is freed.
#[repr(C)]
pub struct LogRecorder {
    sink: LogSink,
    records: Mutex<Vec<LogRecord>>,
}

unsafe extern "C" fn record(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let recorder = &*(env as *const LogRecorder);
    if let Ok(mut records) = recorder.records.lock() {
        records.push(LogRecord {
            instance: lossy_string(instance),
            status,
            category: lossy_string(category),
            message: lossy_string(message),
        });
    }
}

impl LogRecorder {
    pub fn new() -> Box<Self> {
        Box::new(LogRecorder {
            sink: LogSink { sink: Some(record) },
            records: Mutex::new(Vec::new()),
        })
    }

    /// Callbacks with the variadic host logger and this recorder as environment.
    pub fn callbacks(&self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: Some(host_logger()),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self as *const LogRecorder as *mut c_void,
        }
    }

    /// Removes and returns every message recorded so far.
    pub fn take(&self) -> Vec<LogRecord> {
        self.records
            .lock()
            .map(|mut r| std::mem::take(&mut *r))
            .unwrap_or_default()
    }

    /// Removes all messages and returns the text of the last one logged with status
    /// fmi2Error (3), if any.
    pub fn last_error(&self) -> Option<String> {
        self.take()
            .into_iter()
            .rev()
            .find(|r| r.status == 3)
            .map(|r| r.message)
    }
}

/// A counting global allocator for leak tests of FMUs linked into a test binary.
///
/// Install it with `#[global_allocator] static A: CountingAllocator = CountingAllocator;` and
/// measure with [`live_bytes_after`]. Only allocations made on the measuring thread count: the
/// test harness's own threads may allocate (their output) at any time.
pub struct CountingAllocator;

static LIVE_BYTES: std::sync::atomic::AtomicIsize = std::sync::atomic::AtomicIsize::new(0);

thread_local! {
    /// Set on the measuring thread only (const-initialised: no allocation inside the allocator).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn counted() -> bool {
    COUNTED.try_with(std::cell::Cell::get).unwrap_or(false)
}

unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if counted() {
            LIVE_BYTES.fetch_add(layout.size() as isize, std::sync::atomic::Ordering::SeqCst);
        }
        std::alloc::System.alloc(layout)
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: std::alloc::Layout) {
        if counted() {
            LIVE_BYTES.fetch_sub(layout.size() as isize, std::sync::atomic::Ordering::SeqCst);
        }
        std::alloc::System.dealloc(p, layout)
    }
}

/// Bytes allocated and not freed on this thread while `work` ran (0 for leak-free work), as
/// counted by a [`CountingAllocator`] installed as the test binary's global allocator.
pub fn live_bytes_after(work: impl FnOnce()) -> isize {
    use std::sync::atomic::Ordering;
    COUNTED.with(|c| c.set(true));
    let before = LIVE_BYTES.load(Ordering::SeqCst);
    work();
    let after = LIVE_BYTES.load(Ordering::SeqCst);
    COUNTED.with(|c| c.set(false));
    after - before
}
