//! The barrier every exported function of both versions goes through: the registry look-up
//! before any dereference, the re-entrancy guard, the state-table check, the panic barrier
//! and hook, and the failure path that logs and enters the state a status asks for.
//!
//! Re-entry: a host's logger runs inside the FMU's call, and a careless one calls the FMU
//! back. Each instance records the thread inside a call on it, so a nested call on that
//! instance is refused (Error, nothing read or written: the outer call holds the instance),
//! except FreeInstance, which is deferred: the outer call frees the instance when it returns,
//! so no call ever touches freed memory. Calls on other instances go through. The record is
//! a word in the instance, not a per-thread stack: in a dynamically loaded library every
//! thread-local access is a call into the loader (`__tls_get_addr`), and a get or set is only
//! a few dozen instructions. Thread-locals are left to the slow paths (instantiation, frees)
//! and the panic hook. The master's usual get and set take `fast`, which enters the call
//! and leaves everything else to the barrier proper.
//!
//! Panics: Rust's panic hook runs before unwinding reaches `catch_unwind` and would print
//! "thread '…' panicked at …" on the host's stderr. The first instantiation (of either
//! version) installs a hook that, while the thread is inside one of the FMU's functions (an
//! instance records the thread, or a slow path marks it), keeps the message with its location
//! for that call's log line instead; a panic anywhere else goes on to the hook installed
//! before. An FMU built as a cdylib links its own std, so
//! the hook governs that library's panics only; linked into a Rust program (tests) it is
//! chained, never replaced or restored. Fuzz builds (`cfg(fuzzing)`) install nothing, so the
//! fuzzer's own hook sees every panic as the bug it is.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

use std::any::{Any, TypeId};
use std::cell::{Cell, RefCell, UnsafeCell};
use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

use fmi_abi::KnownStatus;

use crate::instance::Instance;
use crate::registry::Registry;
use crate::version::FmiVersion;
use crate::{Model, ModelError};

/// Every live instance of this library, keyed by (model, version): a pointer of another
/// model, another version's front end, another FMU or a freed one is not found. Each is a
/// [`Slot`].
pub(crate) static INSTANCES: Registry = Registry::new();
/// Every live FMU state of this library, keyed the same way.
pub(crate) static STATES: Registry = Registry::new();

/// How many slow-path calls (instantiations, frees) one thread may be inside at once when it
/// instantiates (a logger that instantiates from inside an instantiation's log call, ...);
/// deeper instantiations are refused. Calls on instances need no bound: each instance holds
/// at most one.
const MAX_DEPTH: usize = 8;

/// The low bit of [`Header::call`]: FreeInstance came during the call.
const FREE_PENDING: usize = 1;

/// What the handle of every instance, of any model and version, begins with: its type and
/// its call, readable knowing only that the address is live.
#[repr(C)]
struct Header {
    /// `TypeId::of::<(M, V)>()`.
    kind: TypeId,
    /// 0 when no call is on the instance, else the [`thread_token`] of the thread inside
    /// one, with [`FREE_PENDING`]. Atomic only so that a panic hook on another thread may
    /// read it; the standards forbid concurrent calls on one instance, so plain loads and
    /// stores suffice.
    call: AtomicUsize,
}

/// An instance as the host holds it: its address is the `fmi2Component` or `fmi3Instance`.
#[repr(C)]
pub(crate) struct Slot<M: Model, V: FmiVersion> {
    header: Header,
    /// Borrowed mutably by the call on it only, apart from the header.
    instance: UnsafeCell<Instance<M, V>>,
}

thread_local! {
    /// How many slow-path calls (instantiations, frees) the thread is inside.
    static SLOW_DEPTH: Cell<usize> = const { Cell::new(0) };
    /// The last panic caught inside an FMU function on this thread, with its location.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// A non-zero, even number unique to the running thread, without a thread-local access.
#[inline(always)]
fn thread_token() -> usize {
    #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
    {
        let token: usize;
        // SAFETY: the x86-64 ELF TLS ABI keeps the thread control block's address in its own
        // first word, %fs:0 (what the local-exec TLS model reads); reading it has no effect.
        unsafe {
            std::arch::asm!(
                "mov {}, qword ptr fs:[0]",
                out(reg) token,
                options(nostack, readonly, preserves_flags, pure)
            )
        };
        token
    }
    #[cfg(not(all(target_arch = "x86_64", target_os = "linux")))]
    {
        thread_local! {
            static TOKEN: u64 = const { 0 };
        }
        TOKEN.with(|t| t as *const u64 as usize)
    }
}

/// The slot of the live instance of `M` under `V` behind `c`, if it is one: the lock-free
/// table and the type in the header, else the list under its lock.
#[inline(always)]
fn find<M: Model, V: FmiVersion>(c: *mut c_void) -> Option<*const Slot<M, V>> {
    let address = c as usize;
    let live = if INSTANCES.is_hot(address) {
        // SAFETY: a live object of INSTANCES, so a `Slot` of some model and version, all of
        // which begin with a `Header`.
        unsafe { (*(address as *const Header)).kind == TypeId::of::<(M, V)>() }
    } else {
        listed::<M, V>(address)
    };
    live.then_some(address as *const Slot<M, V>)
}

#[cold]
#[inline(never)]
fn listed<M: Model, V: FmiVersion>(address: usize) -> bool {
    INSTANCES.contains::<(M, V)>(address)
}

/// Enters a call on the live instance in `slot` (records this thread in its header); false
/// when a call on it is already in progress (a nested call from its logger).
#[inline(always)]
fn enter<M: Model, V: FmiVersion>(slot: *const Slot<M, V>) -> bool {
    // SAFETY: a live slot (found by `find`).
    let call = unsafe { &(*slot).header.call };
    let idle = call.load(Relaxed) == 0;
    if idle {
        call.store(thread_token(), Relaxed);
    }
    idle
}

/// Ends the call [`enter`] (or [`fast`]) entered; true when FreeInstance came meanwhile, which
/// then frees the instance.
#[inline(always)]
fn leave<M: Model, V: FmiVersion>(slot: *const Slot<M, V>) -> bool {
    // SAFETY: still live: a FreeInstance during the call only marks it.
    let call = unsafe { &(*slot).header.call };
    let pending = call.load(Relaxed) & FREE_PENDING != 0;
    call.store(0, Relaxed);
    if pending {
        free_deferred(slot);
    }
    pending
}

/// Frees an instance whose FreeInstance came inside the call that just ended.
#[cold]
#[inline(never)]
fn free_deferred<M: Model, V: FmiVersion>(slot: *const Slot<M, V>) {
    slow(|| unregister(slot))
}

/// Unregisters and frees an instance allocated by [`register_instance`], with the FMU states
/// it owns, unless it is no longer registered (then it was freed already). The caller holds no
/// call on it.
fn unregister<M: Model, V: FmiVersion>(slot: *const Slot<M, V>) {
    if INSTANCES.remove::<(M, V)>(slot as usize) {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: allocated with Box::into_raw and unregistered just now, so freed exactly
            // once, and nothing else reaches it.
            let slot = unsafe { Box::from_raw(slot as *mut Slot<M, V>) };
            // In place: a state knows its owner by the instance's address.
            // SAFETY: the box is the only reference.
            unsafe { &*slot.instance.get() }.free_owned_states();
        }));
    }
}

/// Runs a slow-path call (an instantiation, a free) marked on the thread for the panic hook.
/// Every body catches its own panics, so the mark is always taken off again.
fn slow<T>(body: impl FnOnce() -> T) -> T {
    let marked = SLOW_DEPTH.try_with(|d| d.set(d.get() + 1)).is_ok();
    let out = body();
    if marked {
        let _ = SLOW_DEPTH.try_with(|d| d.set(d.get() - 1));
    }
    out
}

/// Allocates and registers an instance; its slot's address is the C handle.
pub(crate) fn register_instance<M: Model, V: FmiVersion>(inst: Instance<M, V>) -> *mut c_void {
    let raw = Box::into_raw(Box::new(Slot {
        header: Header {
            kind: TypeId::of::<(M, V)>(),
            call: AtomicUsize::new(0),
        },
        instance: UnsafeCell::new(inst),
    }));
    INSTANCES.insert::<(M, V)>(raw as usize);
    raw as *mut c_void
}

/// FreeInstance of both versions: unknown pointers are ignored; freed after its last log line,
/// or, when called from inside a call on the same instance (a logger), when that call ends.
pub(crate) fn free_instance<M: Model, V: FmiVersion>(c: *mut c_void) {
    let Some(slot) = find::<M, V>(c) else {
        return;
    };
    // SAFETY: a live slot.
    let call = unsafe { &(*slot).header.call };
    if call.load(Relaxed) != 0 {
        call.fetch_or(FREE_PENDING, Relaxed);
        return;
    }
    slow(|| {
        call.store(thread_token(), Relaxed);
        let _ = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: a live instance, and this thread's only call on it.
            let inst = unsafe { &*(*slot).instance.get() };
            inst.log_call(|| V::c_name(V::FREE_INSTANCE).to_string());
            if !inst.fatal && !V::allowed(V::FREE_INSTANCE, inst.core.state) {
                // Freed anyway: refusing would only leak the instance.
                inst.log(
                    KnownStatus::Warning,
                    crate::log_categories::WARNING,
                    &format!(
                        "{} called in state {:?}",
                        V::c_name(V::FREE_INSTANCE),
                        inst.core.state
                    ),
                );
            }
        }));
        // Unregistered after the last log line, and freed once, whether or not the logger
        // freed it meanwhile.
        call.store(0, Relaxed);
        unregister(slot);
    });
}

/// Why a call failed, turned into its log message only on the failure path.
pub(crate) enum Failure {
    /// Called in a state the standard's table forbids.
    State,
    /// After a call returned Fatal.
    AfterFatal,
    Model(ModelError),
    Panic(Box<dyn Any + Send>),
}

/// Runs `body` on the live instance behind `c` after the re-entrancy, fatal and (when
/// `check_state`) state-table checks; maps failures and panics to their status with a log
/// line. Inlined into every C function so that the successful path is a straight line; all
/// message building lives in the cold [`failed`].
#[inline(always)]
pub(crate) fn barrier<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    check_state: bool,
    body: impl FnOnce(&mut Instance<M, V>) -> Result<KnownStatus, ModelError>,
) -> V::Status {
    let Some(slot) = find::<M, V>(c) else {
        // No instance, hence no logger to tell: the status is all the host gets.
        return V::status(KnownStatus::Error);
    };
    if !enter(slot) {
        // A callback calling back into the instance it was called from: refused untouched.
        return V::status(KnownStatus::Error);
    }
    // SAFETY: a live slot; only this call borrows its instance.
    let ptr = unsafe { (*slot).instance.get() };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `ptr` is a live instance of `M` under `V` (registered, so allocated by
        // `register_instance` and not yet freed); this is the thread's only call on it, and
        // the standard forbids concurrent calls on one instance.
        let inst = unsafe { &mut *ptr };
        if inst.fatal {
            return Err(Failure::AfterFatal);
        }
        if check_state && !V::allowed(func, inst.core.state) {
            return Err(Failure::State);
        }
        body(inst).map_err(Failure::Model)
    }));
    let status = V::status(match outcome {
        Ok(Ok(status)) => status,
        Ok(Err(failure)) => failed(ptr, func, failure),
        Err(payload) => failed(ptr, func, Failure::Panic(payload)),
    });
    leave(slot);
    status
}

/// The barrier's fast path for the calls a master makes every step: the instance behind `c`,
/// entered, when the call needs nothing but the guard (a live instance, no call in progress
/// on it, not after Fatal, `func` allowed in its state, logCalls off). The caller completes
/// the call, or changes nothing, and ends it with [`Entered::finish`]: OK, or None to go through
/// [`run_checked`], which does it all again with logging and failure handling. It runs model
/// code only through [`caught`]. No closure and nothing cold on the way, so that a step's get
/// or set inlines into a straight line.
#[inline(always)]
pub(crate) fn fast<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
) -> Option<Entered<M, V>> {
    // Only an instance in the lock-free table, and every check before the call is entered: a
    // miss then calls nothing before the barrier, so it keeps nothing in saved registers.
    let address = c as usize;
    if !INSTANCES.is_hot(address) {
        return None;
    }
    // SAFETY: a live object of INSTANCES, so a `Slot` of some model and version, all of which
    // begin with a `Header`.
    let header = unsafe { &*(address as *const Header) };
    if header.kind != TypeId::of::<(M, V)>() || header.call.load(Relaxed) != 0 {
        return None;
    }
    let slot = address as *const Slot<M, V>;
    // SAFETY: a live slot of `M` under `V` with no call on it; read only.
    let inst = unsafe { &*(*slot).instance.get() };
    if inst.fatal
        || !V::allowed(func, inst.core.state)
        || inst.categories.is_on(crate::log_categories::CALLS)
    {
        return None;
    }
    header.call.store(thread_token(), Relaxed);
    Some(Entered { slot })
}

/// A call on one live instance entered by [`fast`].
pub(crate) struct Entered<M: Model, V: FmiVersion> {
    slot: *const Slot<M, V>,
}

impl<M: Model, V: FmiVersion> Entered<M, V> {
    #[inline(always)]
    pub(crate) fn instance(&mut self) -> &mut Instance<M, V> {
        // SAFETY: a live slot; only this call borrows its instance, and the borrow ends with
        // the call.
        unsafe { &mut *(*self.slot).instance.get() }
    }

    /// Ends the call: OK when `done`, else None (the barrier's turn). A FreeInstance that came
    /// meanwhile (only another thread's can, against the standards) is done here, and the
    /// call then returns its status without going on: an instance that is gone is Error.
    #[inline(always)]
    pub(crate) fn finish(self, done: bool) -> Option<V::Status> {
        if leave(self.slot) {
            return Some(V::status(if done {
                KnownStatus::OK
            } else {
                KnownStatus::Error
            }));
        }
        done.then(|| V::status(KnownStatus::OK))
    }
}

/// [`run`] out of line, one copy per model and version: the checked path of the calls whose
/// [`fast`] path is inlined.
#[inline(never)]
pub(crate) fn run_checked<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    body: &mut dyn FnMut(&mut Instance<M, V>) -> Result<KnownStatus, ModelError>,
) -> V::Status {
    run(c, func, body)
}

/// Model code on [`fast`]'s path: None if it panics, its message dropped, since the barrier
/// then repeats the call. A small closure, so that the unwinding machinery inlines away.
#[inline(always)]
pub(crate) fn caught<R>(body: impl FnOnce() -> R) -> Option<R> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(result) => Some(result),
        Err(payload) => forget_panic(payload),
    }
}

/// A panic of [`fast`]'s body, which the barrier is about to repeat: nothing to keep.
#[cold]
#[inline(never)]
fn forget_panic<T>(payload: Box<dyn Any + Send>) -> Option<T> {
    let _ = take_panic_message();
    let _ = catch_unwind(AssertUnwindSafe(|| drop(payload)));
    None
}

/// [`barrier`] with the state-table check: every function the FMU provides.
#[inline(always)]
pub(crate) fn run<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    body: impl FnOnce(&mut Instance<M, V>) -> Result<KnownStatus, ModelError>,
) -> V::Status {
    barrier(c, func, true, body)
}

/// A function of a capability this FMU does not have, in either version: Discard with the
/// reason (logged under logStatusWarning), in any state of a live instance, writing nothing
/// and changing nothing. Error would end the instance (FMI 2.0's error state, FMI 3.0's
/// Terminated) although nothing happened; a host probing for a capability keeps its instance.
pub(crate) fn decline<M: Model, V: FmiVersion>(
    c: *mut c_void,
    func: V::Func,
    reason: &str,
) -> V::Status {
    barrier::<M, V>(c, func, false, |inst| {
        inst.log_call(|| V::c_name(func).to_string());
        Ok(inst.discard(&format!("{}: ignored, {reason}", V::c_name(func))))
    })
}

/// Logs the failure under its status, enters the state that status asks for and returns it.
#[cold]
#[inline(never)]
fn failed<M: Model, V: FmiVersion>(
    ptr: *mut Instance<M, V>,
    func: V::Func,
    failure: Failure,
) -> KnownStatus {
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as in `barrier`, whose instance this is; the body's borrow has ended.
        let inst = unsafe { &mut *ptr };
        let name = V::c_name(func);
        let error = match failure {
            Failure::State => ModelError::error(format!(
                "{name} is not allowed in state {:?}",
                inst.core.state
            )),
            Failure::AfterFatal => {
                let message = format!(
                    "{name} after {}Fatal: only {} is possible",
                    V::PREFIX,
                    V::c_name(V::FREE_INSTANCE)
                );
                inst.log(KnownStatus::Error, crate::log_categories::ERROR, &message);
                return KnownStatus::Error;
            }
            Failure::Model(e) => ModelError::new(e.status, format!("{name}: {e}")),
            Failure::Panic(payload) => ModelError::error(format!(
                "{name}: internal error (caught panic): {}",
                take_panic_message().unwrap_or_else(|| payload_text(&*payload))
            )),
        };
        inst.fail(&error)
    }))
    .unwrap_or(KnownStatus::Error)
}

/// Runs an instantiation (no instance yet) inside the panic barrier, with the hook installed.
pub(crate) fn instantiating(body: impl FnOnce() -> *mut c_void) -> *mut c_void {
    install_panic_hook();
    if SLOW_DEPTH
        .try_with(Cell::get)
        .map_or(true, |depth| depth >= MAX_DEPTH)
    {
        return std::ptr::null_mut();
    }
    slow(|| catch_unwind(AssertUnwindSafe(body)).unwrap_or(std::ptr::null_mut()))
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
    if in_fmu_call() {
        let text = match info.location() {
            Some(at) => format!(
                "{} (at {}:{})",
                payload_text(info.payload()),
                at.file(),
                at.line()
            ),
            None => payload_text(info.payload()),
        };
        let _ = LAST_PANIC.try_with(|last| {
            if let Ok(mut last) = last.try_borrow_mut() {
                *last = Some(text);
            }
        });
    } else if let Some(previous) = PREVIOUS.get() {
        previous(info);
    }
}

/// Whether the thread is inside one of the FMU's functions: a slow path it marked, or an
/// instance whose call records this thread.
#[cfg(not(fuzzing))]
fn in_fmu_call() -> bool {
    if SLOW_DEPTH.try_with(Cell::get).unwrap_or(0) > 0 {
        return true;
    }
    let token = thread_token();
    // The list is write-locked only while an object is added or removed, which does not
    // panic: wait for that rather than block in a hook.
    for _ in 0..1000 {
        // SAFETY (the closure): every listed address is a live `Slot`, all of which begin with
        // a `Header`; the read lock keeps them from being freed meanwhile.
        let found = INSTANCES.any(|address| unsafe {
            (*(address as *const Header)).call.load(Relaxed) & !FREE_PENDING == token
        });
        if let Some(found) = found {
            return found;
        }
        std::thread::yield_now();
    }
    false
}

/// Installs the hook (once per library, whichever version instantiates first).
fn install_panic_hook() {
    #[cfg(not(fuzzing))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            let _ = PREVIOUS.set(std::panic::take_hook());
            std::panic::set_hook(Box::new(hook));
        });
    }
}

fn payload_text(payload: &(dyn Any + Send)) -> String {
    let text = payload.downcast_ref::<&str>().copied();
    (text.or_else(|| payload.downcast_ref::<String>().map(String::as_str)))
        .unwrap_or("unknown panic")
        .to_string()
}

/// The message (with location) of the panic the hook kept on this thread, if any.
fn take_panic_message() -> Option<String> {
    LAST_PANIC
        .try_with(|last| last.try_borrow_mut().ok().and_then(|mut l| l.take()))
        .ok()
        .flatten()
}

/// Instantiation of both versions after the version's own argument checks (`checks`, which
/// name what they refuse): the instance name given, the GUID or instantiationToken equal to
/// this binary's, the start values applied; NULL with a log line through the host's logger
/// (if any) for anything refused.
pub(crate) fn instantiate<M: Model, V: crate::description::Describe>(
    func: V::Func,
    name: Option<String>,
    token: Option<String>,
    logger: Option<V::Logger>,
    environment: *mut c_void,
    logging_on: bool,
    checks: impl FnOnce() -> Result<(), String>,
) -> *mut c_void {
    instantiating(|| {
        let c_name = crate::instance::c_text(name.as_deref().unwrap_or(""));
        let refuse = |message: String| {
            // SAFETY: the logger and environment come from the host for this call.
            unsafe {
                crate::instance::log_to::<V>(
                    logger,
                    environment,
                    &c_name,
                    KnownStatus::Error,
                    crate::log_categories::ERROR,
                    &format!("{}: {message}", V::c_name(func)),
                )
            };
            std::ptr::null_mut()
        };
        if name.is_none() {
            return refuse("instanceName is NULL".into());
        }
        if let Err(message) = checks() {
            return refuse(message);
        }
        let expected = crate::description::token::<M, V>();
        match token {
            None => return refuse(format!("the {} is NULL", V::TOKEN_NAME)),
            Some(given) if given != expected => {
                return refuse(format!(
                    "the {} {given} does not match this binary's {expected} (modelDescription.xml from another build?)",
                    V::TOKEN_NAME
                ))
            }
            Some(_) => {}
        }
        let inst = match Instance::<M, V>::new(
            c_name.clone(),
            logger,
            environment,
            logging_on,
            expected,
        ) {
            Ok(inst) => inst,
            Err(e) => return refuse(format!("start values rejected: {e}")),
        };
        inst.log_call(|| {
            format!(
                "{}(instanceName={:?}, loggingOn={logging_on})",
                V::c_name(func),
                name.unwrap_or_default()
            )
        });
        register_instance(inst)
    })
}
