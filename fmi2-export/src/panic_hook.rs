//! A panic inside the FMU reaches the host only as a log line of the failing call.
//!
//! Every exported function catches unwinding, but Rust's panic hook runs first and would print
//! "thread '…' panicked at …" (and a backtrace hint) on the host's stderr. So the first
//! fmi2Instantiate installs a hook that, while the current thread is inside one of the FMU's
//! functions, prints nothing and keeps the message with its location for that call's log line
//! (`fmi2Error`, category logStatusError); a panic anywhere else goes on to the hook that was
//! installed before.
//!
//! What "process-wide" means here: an FMU built as a cdylib links its own copy of std, so this
//! hook governs panics of that library's code only; FopidController.so, PmsmPlant.so and a Rust
//! host each keep their own hook. Linked into a Rust program as an rlib (tests), the FMU shares
//! the program's hook: it is chained, never replaced, and never restored (restoring could drop
//! a hook someone installed in between). Fuzz builds (`cfg(fuzzing)`) install nothing, so that
//! the fuzzer's own hook sees every panic as the bug it is.

use std::cell::{Cell, RefCell};

thread_local! {
    /// How many FMU functions the current thread is inside (a logger callback may re-enter).
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    /// The last panic caught inside an FMU function on this thread, with its location.
    static LAST: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// The hook that was installed before ours (the default one unless the FMU is linked into a
/// Rust program that set its own). A static, not a capture: the boxed hook we install is then
/// a zero-sized function item, so installing it allocates nothing that could outlive the
/// library when a host unloads it.
#[cfg(not(fuzzing))]
static PREVIOUS: std::sync::OnceLock<Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Sync + Send>> =
    std::sync::OnceLock::new();

#[cfg(not(fuzzing))]
fn hook(info: &std::panic::PanicHookInfo<'_>) {
    if DEPTH.with(Cell::get) > 0 {
        let text = match info.location() {
            Some(at) => format!(
                "{} (at {}:{})",
                payload_text(info.payload()),
                at.file(),
                at.line()
            ),
            None => payload_text(info.payload()),
        };
        LAST.with(|last| {
            if let Ok(mut last) = last.try_borrow_mut() {
                *last = Some(text);
            }
        });
    } else if let Some(previous) = PREVIOUS.get() {
        previous(info);
    }
}

/// Installs the hook (once per library).
pub(crate) fn install() {
    #[cfg(not(fuzzing))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            let _ = PREVIOUS.set(std::panic::take_hook());
            std::panic::set_hook(Box::new(hook));
        });
    }
}

#[cfg(not(fuzzing))]
fn payload_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Marks the current thread as inside an FMU function while it lives.
pub(crate) struct InFmuCall(());

impl InFmuCall {
    #[inline(always)]
    pub(crate) fn enter() -> Self {
        DEPTH.with(|d| d.set(d.get() + 1));
        InFmuCall(())
    }
}

impl Drop for InFmuCall {
    #[inline(always)]
    fn drop(&mut self) {
        DEPTH.with(|d| d.set(d.get().saturating_sub(1)));
    }
}

/// The message (with location) of the panic the hook kept on this thread, if any.
pub(crate) fn take_message() -> Option<String> {
    LAST.with(|last| last.try_borrow_mut().ok().and_then(|mut l| l.take()))
}
