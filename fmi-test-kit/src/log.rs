//! A log recorder for both versions: FMI 2.0 calls it through the variadic trampoline
//! `fmi_abi::fmi2::host::host_logger` ([`LogRecorder::callbacks`]), FMI 3.0 through its plain
//! callback ([`LogRecorder::FMI3_LOGGER`]), both with the recorder as environment.

use std::ffi::{c_char, c_int, c_void};
use std::sync::Mutex;

use fmi_abi::fmi2::fmi2CallbackFunctions;
use fmi_abi::fmi2::host::{host_logger, lossy_string, LogSink};
use fmi_abi::fmi3::{fmi3LogMessageCallback, fmi3Status, fmi3String};

/// One message received from an FMU (FMI 3.0 passes no instance name: empty).
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

/// Records log messages. Keep it boxed (its address is the environment pointer) and alive
/// until the instance is freed.
#[repr(C)]
pub struct LogRecorder {
    /// First field: what FMI 2.0's trampoline reads from the environment.
    sink: LogSink,
    records: Mutex<Vec<LogRecord>>,
}

/// Records one message: FMI 2.0's sink behind the trampoline, and what [`record3`] passes on.
///
/// # Safety
/// `env` is NULL or a live [`LogRecorder`]; the strings are NULL or NUL-terminated.
unsafe extern "C" fn record2(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the environment this recorder handed out, and the FMU's strings.
    let Some(recorder) = (unsafe { (env as *const LogRecorder).as_ref() }) else {
        return;
    };
    let record = unsafe {
        LogRecord {
            instance: lossy_string(instance),
            status,
            category: lossy_string(category),
            message: lossy_string(message),
        }
    };
    if let Ok(mut records) = recorder.records.lock() {
        records.push(record);
    }
}

unsafe extern "C" fn record3(
    env: *mut c_void,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: as `record2`.
    unsafe { record2(env, std::ptr::null(), status.0, category, message) }
}

impl LogRecorder {
    pub fn new() -> Box<Self> {
        Box::new(LogRecorder {
            sink: LogSink {
                sink: Some(record2),
            },
            records: Mutex::new(Vec::new()),
        })
    }

    /// The environment pointer (FMI 2.0's `componentEnvironment`, FMI 3.0's
    /// `instanceEnvironment`).
    pub fn environment(&self) -> *mut c_void {
        self as *const LogRecorder as *mut c_void
    }

    /// FMI 2.0 callbacks: the variadic host logger with this recorder as environment.
    pub fn callbacks(&self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: Some(host_logger()),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self.environment(),
        }
    }

    /// FMI 3.0's `logMessage`, to pass with [`LogRecorder::environment`].
    pub const FMI3_LOGGER: fmi3LogMessageCallback = record3;

    /// Removes and returns every message recorded so far.
    pub fn take(&self) -> Vec<LogRecord> {
        self.records
            .lock()
            .map(|mut r| std::mem::take(&mut *r))
            .unwrap_or_default()
    }

    /// Removes all messages and returns the text of the last one logged with status Error (3),
    /// if any.
    pub fn last_error(&self) -> Option<String> {
        self.take()
            .into_iter()
            .rev()
            .find(|r| r.status == 3)
            .map(|r| r.message)
    }

    /// How many of the messages recorded so far have `status`.
    pub fn count(&self, status: c_int) -> usize {
        self.records
            .lock()
            .map(|r| r.iter().filter(|r| r.status == status).count())
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_callbacks_record_into_one_recorder() {
        let log = LogRecorder::new();
        let callbacks = log.callbacks();
        unsafe {
            (callbacks.logger.unwrap())(
                callbacks.componentEnvironment,
                c"i".as_ptr(),
                fmi_abi::fmi2::fmi2Status::fmi2Error,
                c"logStatusError".as_ptr(),
                c"%s".as_ptr(),
                c"two".as_ptr(),
            );
            (LogRecorder::FMI3_LOGGER)(
                log.environment(),
                fmi3Status::fmi3Warning,
                c"logStatusWarning".as_ptr(),
                c"three".as_ptr(),
            );
            // A NULL environment is dropped, not dereferenced.
            (LogRecorder::FMI3_LOGGER)(
                std::ptr::null_mut(),
                fmi3Status::fmi3OK,
                c"c".as_ptr(),
                c"lost".as_ptr(),
            );
        }
        assert_eq!(log.count(3), 1);
        let records = log.take();
        assert_eq!(records.len(), 2);
        assert_eq!((records[0].instance.as_str(), records[0].status), ("i", 3));
        assert_eq!(records[0].message, "two");
        assert_eq!(
            (records[1].status, records[1].message.as_str()),
            (1, "three")
        );
        assert!(log.take().is_empty());
    }
}
