//! One instance driven as an ordinary host drives it, for the tests of a model crate: every
//! call through the FMU's C functions, statuses in the version's type, what the FMU logs in a
//! [`LogRecorder`].

use std::ffi::c_int;
use std::ptr;

use crate::reader::Reader;
use crate::version::{Experiment, Instance, Set};
use crate::{Fmi, Fmu, LogRecorder, OK};

/// A co-simulation instance of `fmu` (loggingOn = false, the recorder as logger), freed on drop.
/// `c` is the handle, for the calls a test makes itself.
pub struct Host<'a, V: Fmi> {
    pub fmu: &'a Fmu<V>,
    pub c: Instance,
    pub log: Box<LogRecorder>,
}

impl<'a, V: Fmi> Host<'a, V> {
    pub fn new(fmu: &'a Fmu<V>) -> Self {
        let log = LogRecorder::new();
        let (c, _) = (V::INSTANTIATE)(&fmu.functions, &fmu.token_c, &log, 0, &mut Reader::new(&[]));
        assert!(!c.is_null(), "instantiation: {:?}", log.last_error());
        Host { fmu, c, log }
    }

    fn f(&self) -> &V::Functions {
        &self.fmu.functions
    }

    fn set_one<T>(&self, set: Set<V, T>, vr: u32, v: T) -> V::CStatus {
        (V::C_STATUS)(set(self.f(), self.c, &[vr], &[v], 1))
    }

    pub fn set(&self, vr: u32, v: f64) -> V::CStatus {
        self.set_one(V::SET_REAL, vr, v)
    }

    pub fn set_integer(&self, vr: u32, v: i32) -> V::CStatus {
        self.set_one(V::SET_INTEGER, vr, v)
    }

    pub fn set_bool(&self, vr: u32, v: bool) -> V::CStatus {
        self.set_one(V::SET_BOOLEAN, vr, c_int::from(v))
    }

    /// The value of a Real (Float64) variable; the get must succeed.
    pub fn get(&self, vr: u32) -> f64 {
        let mut v = [f64::NAN];
        let status = (V::GET_REAL)(self.f(), self.c, &[vr], &mut v, 1);
        assert_eq!(status, OK, "get {vr}: {:?}", self.log.take());
        v[0]
    }

    /// Into initialization mode with the experiment starting at `t0`; must succeed.
    pub fn enter(&self, t0: f64) {
        let e = Experiment {
            start: t0,
            ..Experiment::default()
        };
        V::enter(self.f(), self.c, &e);
    }

    /// Out of initialization mode; must succeed.
    pub fn exit(&self) {
        let status = (V::EXIT_INITIALIZATION_MODE)(self.f(), self.c);
        assert_eq!(status, OK, "{:?}", self.log.take());
    }

    /// Initialized at `t0` with the values set so far.
    pub fn init(&self, t0: f64) {
        self.enter(t0);
        self.exit();
    }

    /// A step (noSetFMUStatePriorToCurrentPoint = true).
    pub fn step(&self, t: f64, h: f64) -> V::CStatus {
        (V::C_STATUS)((V::DO_STEP)(self.f(), self.c, t, h, true, 0))
    }

    /// The instance's state, serialized (the state freed again).
    pub fn serialized(&self) -> Vec<u8> {
        let mut state = ptr::null_mut();
        assert_eq!((V::GET_STATE)(self.f(), self.c, &mut state), OK);
        let mut size = 0;
        assert_eq!((V::STATE_SIZE)(self.f(), self.c, state, &mut size), OK);
        let mut bytes = vec![0; size];
        assert_eq!(
            (V::SERIALIZE)(self.f(), self.c, state, &mut bytes, size),
            OK
        );
        assert_eq!((V::FREE_STATE)(self.f(), self.c, &mut state), OK);
        bytes
    }

    /// Deserializes and sets `bytes`; the logged message if the FMU refuses them.
    pub fn restore(&self, bytes: &[u8]) -> Result<(), String> {
        let mut state = ptr::null_mut();
        let status = (V::DESERIALIZE)(self.f(), self.c, bytes, &mut state);
        if status != OK {
            assert_eq!(status, crate::ERROR);
            return Err(self.log.last_error().expect("a refusal without a message"));
        }
        assert_eq!((V::SET_STATE)(self.f(), self.c, state), OK);
        assert_eq!((V::FREE_STATE)(self.f(), self.c, &mut state), OK);
        Ok(())
    }
}

impl<V: Fmi> Drop for Host<'_, V> {
    fn drop(&mut self) {
        (V::FREE_INSTANCE)(self.f(), self.c);
    }
}
