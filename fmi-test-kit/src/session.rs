//! The hostile host: arbitrary bytes decoded into a sequence of FMI calls with arguments on one
//! FMU, in process, for either version ([`run_api_sequence`]). It panics when the FMU breaks a
//! guarantee every host relies on:
//! * every call returns (libFuzzer's `-timeout`, or [`replay`]'s deadline, catches a hang) and
//!   returns a status the standard defines (0..=4);
//! * every Error/Fatal of a live instance with a logger comes with a log line of that status
//!   (the host must learn why);
//! * a Real output read with OK after a successful step is a number (not NaN);
//! * a foreign pointer passed as an instance is refused with Error, as an FMU state is refused;
//! * FMI 3.0: `nValues` that differ from the number of scalar value references are refused.
//!
//! Crashes (SIGSEGV, aborts) are found by the fuzzer itself. The host only ever passes pointers
//! it owns: live instances and states it got from the FMU, NULL, or its own junk buffers (a
//! "foreign object"), never freed ones.
//!
//! Each call is an opcode byte ([`op`], modulo [`op::COUNT`]) and its arguments. FMI 2.0 reads
//! every call exactly as the FMI 2.0-only host before this crate did, so its corpora kept their
//! meaning; FMI 3.0 reads one `nValues` byte more per get/set, its own instantiation flags, and
//! its own two version operations (one, or all, of the 53 functions no other operation calls).

use std::ffi::{c_char, c_void};
use std::path::Path;
use std::ptr;
use std::time::Duration;

use crate::reader::Reader;
use crate::version::{Experiment, Instance, Set, State, StateCall};
use crate::{state, Fmi, Fmu, LogRecorder, Status, ERROR, FATAL, OK};

/// Opcodes of [`run_api_sequence`] (the first byte of each call, modulo their number).
pub mod op {
    pub const INSTANTIATE: u8 = 0;
    pub const FREE_INSTANCE: u8 = 1;
    /// FMI 2.0: fmi2SetupExperiment; FMI 3.0: the experiment of the next
    /// fmi3EnterInitializationMode.
    pub const SETUP_EXPERIMENT: u8 = 2;
    pub const ENTER_INITIALIZATION: u8 = 3;
    pub const EXIT_INITIALIZATION: u8 = 4;
    pub const TERMINATE: u8 = 5;
    pub const RESET: u8 = 6;
    pub const SET_REAL: u8 = 7;
    pub const GET_REAL: u8 = 8;
    pub const SET_INTEGER: u8 = 9;
    pub const GET_INTEGER: u8 = 10;
    pub const SET_BOOLEAN: u8 = 11;
    pub const GET_BOOLEAN: u8 = 12;
    pub const STRINGS: u8 = 13;
    pub const DO_STEP: u8 = 14;
    pub const GET_FMU_STATE: u8 = 15;
    pub const SET_FMU_STATE: u8 = 16;
    pub const FREE_FMU_STATE: u8 = 17;
    pub const SERIALIZE: u8 = 18;
    pub const DESERIALIZE: u8 = 19;
    pub const MUTATE_BUFFER: u8 = 20;
    /// FMI 2.0: derivatives and fmi2CancelStep; FMI 3.0: one of the 53 other functions.
    pub const OPTIONAL_FUNCTIONS: u8 = 21;
    /// FMI 2.0: the status getters; FMI 3.0: all 53 other functions in a row.
    pub const VERSION_EXTRA: u8 = 22;
    pub const DEBUG_LOGGING: u8 = 23;
    pub const FOREIGN_OBJECT: u8 = 24;
    pub const SELECT_INSTANCE: u8 = 25;
    pub const COUNT: u8 = 26;
}

/// Largest number of calls decoded from one input (keeps each input short in time).
pub const MAX_CALLS: usize = 256;
/// FMU state slots of a session.
pub const STATES: usize = 4;

struct Slot {
    c: Instance,
    /// The instance's environment (kept alive while the instance lives).
    log: Option<Box<LogRecorder>>,
    /// Whether the instance got a logger that records (only then must errors be logged).
    has_logger: bool,
    /// End of the last successful step (or start time): the usual next communication point.
    now: f64,
    stepped_ok: bool,
}

impl Slot {
    fn empty() -> Slot {
        Slot {
            c: ptr::null_mut(),
            log: None,
            has_logger: false,
            now: 0.0,
            stepped_ok: false,
        }
    }
}

/// Two instance slots, four FMU state slots and a serialized-state buffer, driven by
/// [`Session::run_one`].
pub struct Session<'f, V: Fmi> {
    pub(crate) fmu: &'f Fmu<V>,
    instances: [Slot; 2],
    current: usize,
    pub(crate) states: [State; STATES],
    pub(crate) buffer: Vec<u8>,
    junk: Vec<u64>,
    experiment: Experiment,
}

impl<'f, V: Fmi> Session<'f, V> {
    pub(crate) fn new(fmu: &'f Fmu<V>) -> Self {
        Session {
            fmu,
            instances: [Slot::empty(), Slot::empty()],
            current: 0,
            states: [ptr::null_mut(); STATES],
            buffer: Vec::new(),
            junk: vec![0; 64],
            experiment: Experiment::default(),
        }
    }

    fn slot(&mut self) -> &mut Slot {
        &mut self.instances[self.current]
    }

    pub(crate) fn instance(&self) -> Instance {
        self.instances[self.current].c
    }

    /// Runs `call` on the current instance and checks its status and what it logged; `what`
    /// is the C name without its version prefix.
    pub(crate) fn call(
        &mut self,
        what: &str,
        call: impl FnOnce(&V::Functions, Instance) -> Status,
    ) -> Status {
        let slot = &self.instances[self.current];
        if let Some(log) = &slot.log {
            log.take();
        }
        let status = call(&self.fmu.functions, slot.c);
        let (name, prefix) = (&self.fmu.name, V::PREFIX);
        assert!(
            (OK..=FATAL).contains(&status),
            "{name}: {prefix}{what} returned status {status}, which {} does not define",
            V::NAME
        );
        if (status == ERROR || status == FATAL) && !slot.c.is_null() && slot.has_logger {
            if let Some(log) = &slot.log {
                assert!(
                    log.count(status) > 0,
                    "{name}: {prefix}{what} returned status {status} without logging why"
                );
            }
        }
        status
    }

    /// [`Session::call`], which must return OK.
    pub(crate) fn call_ok(
        &mut self,
        what: &str,
        call: impl FnOnce(&V::Functions, Instance) -> Status,
    ) {
        assert_eq!(self.call(what, call), OK);
    }

    pub(crate) fn instantiate(&mut self, r: &mut Reader) {
        self.free_instance(false);
        let flags = r.byte();
        let log = LogRecorder::new();
        let (c, has_logger) =
            (V::INSTANTIATE)(&self.fmu.functions, &self.fmu.token_c, &log, flags, r);
        let slot = self.slot();
        *slot = Slot {
            c,
            log: (!c.is_null()).then_some(log),
            has_logger,
            ..Slot::empty()
        };
    }

    /// Frees the current instance, if there is one, and first the FMU states when `states`
    /// (without an instance to free them with they are kept for the other one).
    fn free_instance(&mut self, states: bool) {
        let c = self.slot().c;
        if c.is_null() {
            return;
        }
        for s in self.states.iter_mut().filter(|s| states && !s.is_null()) {
            (V::FREE_STATE)(&self.fmu.functions, c, s);
        }
        (V::FREE_INSTANCE)(&self.fmu.functions, c);
        *self.slot() = Slot::empty();
    }

    /// A get/set of `r.byte() % max` value references with values `read` from `r`, and its
    /// `nValues`: as many, or for FMI 3.0 sometimes another number (accepting that for scalar
    /// value references is a broken promise). Returns the status, the references and values.
    fn values<'a, T>(
        &mut self,
        r: &mut Reader<'a>,
        what: &str,
        max: u8,
        read: impl Fn(&mut Reader<'a>) -> T,
        call: impl FnOnce(&V::Functions, Instance, &[u32], &mut [T], usize) -> Status,
    ) -> (Status, Vec<u32>, Vec<T>) {
        let n = (r.byte() % max) as usize;
        let nv = match V::N_VALUES.then(|| r.byte()) {
            Some(b) if b >= 224 => (b % 8) as usize,
            _ => n,
        };
        let vrs = r.value_references(n);
        let mut values: Vec<T> = (0..n.max(nv)).map(|_| read(r)).collect();
        let status = self.call(what, |f, c| call(f, c, &vrs, &mut values, nv));
        assert!(
            !(status == OK && n != nv && self.fmu.scalars_only),
            "{}: {}{what} accepted nValues = {nv} for {n} scalar value references",
            self.fmu.name,
            V::PREFIX
        );
        (status, vrs, values)
    }

    /// A set of [`Session::values`].
    fn set<'a, T>(
        &mut self,
        r: &mut Reader<'a>,
        what: &str,
        max: u8,
        read: fn(&mut Reader<'a>) -> T,
        set: Set<V, T>,
    ) {
        self.values(r, what, max, read, |f, c, vrs, v, n| set(f, c, vrs, v, n));
    }

    /// Decodes and runs one call.
    pub(crate) fn run_one(&mut self, r: &mut Reader) {
        let f = self.fmu.functions;
        let code = r.byte() % op::COUNT;
        match code {
            op::INSTANTIATE => self.instantiate(r),
            op::FREE_INSTANCE => self.free_instance(true),
            op::SETUP_EXPERIMENT => {
                let flags = r.byte();
                let (tolerance, start, stop) = (r.real(), r.real(), r.real());
                let e = Experiment {
                    tolerance_defined: flags & 1 != 0,
                    tolerance,
                    start: if flags & 4 == 0 { 0.0 } else { start },
                    stop_defined: flags & 2 != 0,
                    stop,
                };
                self.experiment = e;
                if let Some(setup) = V::SETUP_EXPERIMENT {
                    if self.call("SetupExperiment", |f, c| setup(f, c, &e)) == OK {
                        self.slot().now = e.start;
                    }
                }
            }
            op::ENTER_INITIALIZATION => {
                let e = self.experiment;
                let status = self.call("EnterInitializationMode", |f, c| {
                    (V::ENTER_INITIALIZATION_MODE)(f, c, &e)
                });
                if V::SETUP_EXPERIMENT.is_none() && status == OK {
                    self.slot().now = e.start;
                }
            }
            op::EXIT_INITIALIZATION => {
                self.call("ExitInitializationMode", V::EXIT_INITIALIZATION_MODE);
            }
            op::TERMINATE => {
                self.call("Terminate", V::TERMINATE);
            }
            op::RESET => {
                if self.call("Reset", V::RESET) == OK {
                    self.slot().now = 0.0;
                    self.slot().stepped_ok = false;
                }
            }
            op::SET_REAL => self.set(r, "SetReal", 4, Reader::real, V::SET_REAL),
            op::GET_REAL => {
                let (status, vrs, values) = self.values(r, "GetReal", 4, |_| 0.0, V::GET_REAL);
                if status == OK && self.slot().stepped_ok {
                    let outputs = self.fmu.real_outputs();
                    for (vr, v) in vrs.iter().zip(&values) {
                        assert!(
                            !(outputs.contains(vr) && v.is_nan()),
                            "{}: output vr {vr} is NaN after a successful step",
                            self.fmu.name
                        );
                    }
                }
            }
            op::SET_INTEGER => self.set(r, "SetInteger", 3, Reader::integer, V::SET_INTEGER),
            op::GET_INTEGER => {
                self.values(r, "GetInteger", 3, |_| 0, V::GET_INTEGER);
            }
            op::SET_BOOLEAN => self.set(r, "SetBoolean", 3, Reader::integer, V::SET_BOOLEAN),
            op::GET_BOOLEAN => {
                self.values(r, "GetBoolean", 3, |_| 0, V::GET_BOOLEAN);
            }
            op::STRINGS => {
                let vr = [r.value_reference()];
                let values = [c"text".as_ptr()];
                let mut out: [*const c_char; 1] = [ptr::null()];
                self.call("SetString", |f, c| (V::SET_STRING)(f, c, &vr, &values, 1));
                self.call("GetString", |f, c| (V::GET_STRING)(f, c, &vr, &mut out, 1));
            }
            op::DO_STEP => {
                let flags = r.byte();
                // Long but valid steps are bounded work, yet seconds of it under a sanitizer: the
                // fuzzer reaches the bound itself with 1e300 or a tiny sample period instead.
                let h = match r.real() {
                    h if h > 0.01 && h < 1e7 => 0.01,
                    h => h,
                };
                let t = if flags & 1 == 0 {
                    self.slot().now
                } else {
                    r.real()
                };
                self.step(t, h, (flags >> 1) & 1 != 0, flags >> 2);
            }
            op::GET_FMU_STATE | op::FREE_FMU_STATE => {
                let i = r.byte() as usize % STATES;
                let (what, call): (_, StateCall<V>) = match code {
                    op::GET_FMU_STATE => ("GetFMUState", V::GET_STATE),
                    _ => ("FreeFMUState", V::FREE_STATE),
                };
                let mut s = self.states[i];
                self.call(what, |f, c| call(f, c, &mut s));
                self.states[i] = s;
            }
            op::SET_FMU_STATE => {
                let s = self.states[r.byte() as usize % STATES];
                if self.call("SetFMUState", |f, c| (V::SET_STATE)(f, c, s)) == OK {
                    self.after_state_set();
                }
            }
            op::SERIALIZE => {
                let s = self.states[r.byte() as usize % STATES];
                let mut size = 0usize;
                if self.call("SerializedFMUStateSize", |f, c| {
                    (V::STATE_SIZE)(f, c, s, &mut size)
                }) == OK
                {
                    assert!(
                        size < 1 << 30,
                        "{}: serialized size {size} is absurd",
                        self.fmu.name
                    );
                    let shorter = r.byte() & 1 == 1 && size > 0;
                    let mut buffer = vec![0u8; size];
                    let given = if shorter { size - 1 } else { size };
                    if self.call("SerializeFMUState", |f, c| {
                        (V::SERIALIZE)(f, c, s, &mut buffer, given)
                    }) == OK
                    {
                        self.buffer = buffer;
                    }
                }
            }
            op::DESERIALIZE => {
                let i = r.byte() as usize % STATES;
                let bytes: Vec<u8> = match r.byte() % 4 {
                    0 => self.buffer.clone(),
                    1 => {
                        let n = r.byte() as usize * 4;
                        r.bytes(n).to_vec()
                    }
                    2 => {
                        let n = r.byte() as usize * 4;
                        state::envelope(&self.fmu.token, r.bytes(n))
                    }
                    // The buffer as mutated, with its checksum made right again.
                    _ => state::resigned(&self.buffer).unwrap_or_else(|| self.buffer.clone()),
                };
                let mut s = self.states[i];
                if !s.is_null() {
                    // Deserializing overwrites the slot: free what was there first.
                    self.call("FreeFMUState", |f, c| (V::FREE_STATE)(f, c, &mut s));
                    if !s.is_null() {
                        return;
                    }
                }
                let status = self.deserialize(&bytes, &mut s);
                self.states[i] = if status == OK { s } else { ptr::null_mut() };
            }
            op::MUTATE_BUFFER => {
                let at = r.byte() as usize * 7 + r.byte() as usize;
                let value = r.byte();
                if !self.buffer.is_empty() {
                    let at = at % self.buffer.len();
                    self.buffer[at] = value;
                }
            }
            op::OPTIONAL_FUNCTIONS => V::optional_functions(self, r),
            op::VERSION_EXTRA => V::extra(self, r),
            op::DEBUG_LOGGING => {
                let flags = r.byte();
                let mut names: Vec<*const c_char> = self
                    .fmu
                    .categories_c
                    .iter()
                    .take(3)
                    .map(|c| c.as_ptr())
                    .collect();
                names.push(c"noSuchCategory".as_ptr());
                let n = ((flags >> 1) % 5) as usize;
                let names = &names[..n.min(names.len())];
                self.call("SetDebugLogging", |f, c| {
                    (V::SET_DEBUG_LOGGING)(f, c, flags & 1 == 1, names)
                });
            }
            op::FOREIGN_OBJECT => {
                // A pointer to the host's own memory (zeroed, or filled from the input) passed
                // where an instance or a state is expected: must be rejected, never used.
                let mut fill = Reader::new(r.bytes(64));
                for word in &mut self.junk {
                    *word = u64::from_le_bytes(fill.raw());
                }
                let junk = self.junk.as_mut_ptr() as *mut c_void;
                let name = self.fmu.name.clone();
                let status = match r.byte() % 3 {
                    0 => (V::DO_STEP)(&f, junk, 0.0, 1e-4, false, 0),
                    1 => (V::EXIT_INITIALIZATION_MODE)(&f, junk),
                    _ => {
                        let status =
                            self.call("SetFMUState(foreign)", |f, c| (V::SET_STATE)(f, c, junk));
                        assert_ne!(status, OK, "{name}: a foreign FMU state was accepted");
                        return;
                    }
                };
                assert_eq!(
                    status, ERROR,
                    "{name}: a foreign instance pointer was accepted"
                );
            }
            _ => {
                self.current = (r.byte() & 1) as usize;
            }
        }
    }

    /// After a successful SetFMUState the time is the state's: ask the FMU.
    pub(crate) fn after_state_set(&mut self) {
        let mut t = f64::NAN;
        let fmu = self.fmu;
        let status = self.call("time", |_, c| V::time(fmu, c, &mut t));
        let slot = self.slot();
        if status == OK && t.is_finite() {
            slot.now = t;
        }
        slot.stepped_ok = false;
    }

    /// Frees every state and instance the session holds.
    pub(crate) fn finish(&mut self) {
        for which in 0..2 {
            self.current = which;
            self.free_instance(true);
        }
        // States left without an instance (both freed first): free them with a fresh one.
        if self.states.iter().any(|s| !s.is_null()) {
            self.current = 0;
            self.instantiate(&mut Reader::new(&[0]));
            self.free_instance(true);
        }
    }

    /// `[OK, OK, OK]` of the ordinary start: instantiate, initialize at t = 0.
    pub(crate) fn start(&mut self) {
        self.instantiate(&mut Reader::new(&[0]));
        let name = &self.fmu.name;
        assert!(
            !self.instance().is_null(),
            "{name}: {}Instantiate failed",
            V::PREFIX
        );
        V::enter(&self.fmu.functions, self.instance(), &Experiment::default());
        self.call_ok("ExitInitializationMode", V::EXIT_INITIALIZATION_MODE);
    }

    /// The current instance's time of the last successful step (or start).
    pub(crate) fn now(&mut self) -> f64 {
        self.slot().now
    }

    /// A step from `t` over `h` (see [`Fmi::DO_STEP`]); a successful one moves the current
    /// instance's time to `t + h`.
    pub(crate) fn step(&mut self, t: f64, h: f64, no_prior: bool, null_outputs: u8) -> Status {
        let status = self.call("DoStep", |f, c| {
            (V::DO_STEP)(f, c, t, h, no_prior, null_outputs)
        });
        if status == OK {
            let slot = self.slot();
            slot.now = t + h;
            slot.stepped_ok = true;
        }
        status
    }

    /// fmi…DeserializeFMUState of `bytes` into `s`.
    pub(crate) fn deserialize(&mut self, bytes: &[u8], s: &mut State) -> Status {
        self.call("DeserializeFMUState", |f, c| {
            (V::DESERIALIZE)(f, c, bytes, s)
        })
    }
}

/// Decodes `data` into at most `limit` calls on `fmu` and runs them, then frees every instance
/// and state it holds; returns the last serialized state, or empty.
fn run<V: Fmi>(fmu: &Fmu<V>, data: &[u8], limit: usize) -> Vec<u8> {
    let mut session = Session::new(fmu);
    let mut r = Reader::new(data);
    let mut calls = 0;
    while !r.is_empty() && calls < limit {
        session.run_one(&mut r);
        calls += 1;
    }
    let bytes = std::mem::take(&mut session.buffer);
    session.finish();
    bytes
}

/// Decodes `data` into at most [`MAX_CALLS`] calls on `fmu` and runs them, then frees every
/// instance and state it holds. Panics when the FMU breaks a guarantee (module docs).
pub fn run_api_sequence<V: Fmi>(fmu: &Fmu<V>, data: &[u8]) {
    run(fmu, data, MAX_CALLS);
}

/// The last serialized FMU state `data` produced (run as [`run_api_sequence`] runs it, without
/// its call limit), or empty.
pub fn serialized_state_after<V: Fmi>(fmu: &Fmu<V>, data: &[u8]) -> Vec<u8> {
    run(fmu, data, usize::MAX)
}

/// Runs `run` on every file of `fuzz/corpus/<target>` and `fuzz/artifacts/<target>` under
/// `repo_root` (the committed corpus and every crash/hang input found), each within
/// `deadline` (a hang fails the test instead of blocking it). Returns how many files ran.
pub fn replay(
    repo_root: &Path,
    target: &str,
    deadline: Duration,
    run: impl Fn(&[u8]) + Copy + Send + 'static,
) -> usize {
    let mut files: Vec<_> = ["corpus", "artifacts"]
        .iter()
        .filter_map(|dir| std::fs::read_dir(repo_root.join("fuzz").join(dir).join(target)).ok())
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    for path in &files {
        let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (done, finished) = std::sync::mpsc::channel();
        let worker = std::thread::spawn(move || {
            run(&data);
            let _ = done.send(());
        });
        match finished.recv_timeout(deadline) {
            Ok(()) => worker.join().expect("nothing after the send panics"),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                let payload = worker.join().err();
                let message = payload
                    .and_then(|p| {
                        p.downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    })
                    .unwrap_or_default();
                panic!("{target}: {} failed: {message}", path.display());
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => panic!(
                "{target}: {} did not finish within {deadline:?} (hang)",
                path.display()
            ),
        }
    }
    files.len()
}
