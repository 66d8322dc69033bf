//! A small model exported through `export_fmi3!` in the test binary, and a C-like host around
//! its functions: the tests call the exported `unsafe extern "C"` functions exactly as an
//! importer would, with a logger that records every message per instance.

#![allow(dead_code)]

use std::ffi::{c_char, CStr, CString};
use std::sync::Mutex;

use fmi_export::abi::fmi3::*;
use fmi_export::{DefaultExperiment, Model, ModelError, ModelInfo, Value, Variable, Variables};
use serde::{Deserialize, Serialize};

/// y integrates k·u; `n` steps per call are counted; `flag` makes a huge input panic (to test
/// the panic barrier) and a very negative one is discarded.
#[derive(Debug, Clone, Serialize, Deserialize, fmi_export::Variables)]
pub struct Accumulator {
    /// input
    #[variable(causality = input, start = 0.0)]
    u: f64,
    /// integral of k·u
    #[variable(causality = output, depends_on = [], initial_depends_on = ["y0"])]
    y: f64,
    /// gain
    #[variable(causality = parameter, variability = tunable, start = 2.0)]
    k: f64,
    /// initial value of y
    #[variable(causality = parameter, start = 0.5)]
    y0: f64,
    /// 2·k, computed at initialization
    #[variable(causality = calculated_parameter, initial_depends_on = ["k"])]
    twice_k: f64,
    /// must be ≥ 0
    #[variable(causality = parameter, start = 3)]
    n: i32,
    /// enables the panic on u > 1e300
    #[variable(causality = parameter, start = false)]
    flag: bool,
    steps: u64,
    /// Not a variable: NaN after a step with u = 5678.
    memory: f64,
}

impl Model for Accumulator {
    const MODEL_IDENTIFIER: &'static str = "Accumulator";

    fn info() -> ModelInfo {
        ModelInfo {
            description: "test model: y' = k u",
            semantics_html: "<p>fmi3DoStep integrates k·u exactly for constant u.</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
        }
    }

    fn new() -> Self {
        Accumulator {
            u: 0.0,
            y: 0.0,
            k: 0.0,
            y0: 0.0,
            twice_k: 0.0,
            n: 0,
            flag: false,
            steps: 0,
            memory: 0.0,
        }
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        if self.n < 0 {
            return Err(ModelError::error(format!("n = {} must be >= 0", self.n)));
        }
        self.y = self.y0;
        self.twice_k = 2.0 * self.k;
        Ok(())
    }

    fn check_set(&self, var: &'static Variable, value: Value) -> Result<(), ModelError> {
        match (var.value_reference, value) {
            (vr::K, Value::Real(k)) if k.abs() > 1e3 => Err(ModelError::error(format!(
                "k = {k} is out of range: |k| must be at most 1000"
            ))),
            _ => Ok(()),
        }
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        if self.flag && self.u > 1e300 {
            panic!("deliberate panic for the test");
        }
        if self.u < -1e6 {
            return Err(ModelError::discard(format!(
                "u = {} is too negative",
                self.u
            )));
        }
        if self.u == 5678.0 {
            self.memory = f64::NAN;
        }
        self.y += self.k * self.u * h;
        self.steps += 1;
        Ok(())
    }
}

fmi_export::export_fmi3!(Accumulator);

pub mod vrs {
    #[allow(unused_imports)]
    pub use super::vr::*;
    /// `time` follows the model's variables.
    pub const TIME: u32 = 7;
}

/// The messages one instance logged: (status, category, message).
#[derive(Default)]
pub struct Log {
    pub entries: Mutex<Vec<(i32, String, String)>>,
}

impl Log {
    pub fn take(&self) -> Vec<(i32, String, String)> {
        std::mem::take(&mut *self.entries.lock().unwrap())
    }
    pub fn last_error(&self) -> Option<String> {
        self.entries
            .lock()
            .unwrap()
            .iter()
            .rev()
            .find(|e| e.0 == 3 || e.0 == 4)
            .map(|e| e.2.clone())
    }
}

pub unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    log.entries
        .lock()
        .unwrap()
        .push((status.0, text(category), text(message)));
}

pub fn token() -> CString {
    CString::new(fmi_export::description::token::<
        Accumulator,
        fmi_export::fmi3::Fmi3,
    >())
    .unwrap()
}

/// Instantiates with the right token and a recording logger.
pub fn instantiate(log: &Log) -> fmi3Instance {
    let name = CString::new("acc").unwrap();
    let token = token();
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            log as *const Log as fmi3InstanceEnvironment,
            Some(record),
            None,
        )
    }
}

/// Instantiated, initialized at t = 0, in Step Mode.
pub fn stepping(log: &Log) -> fmi3Instance {
    let i = instantiate(log);
    assert!(!i.is_null());
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(i), fmi3Status::fmi3OK);
    }
    i
}

pub fn get_f64(i: fmi3Instance, vr: u32) -> (fmi3Status, f64) {
    let mut v = f64::NAN;
    let s = unsafe { fmi3GetFloat64(i, &vr, 1, &mut v, 1) };
    (s, v)
}

pub fn set_f64(i: fmi3Instance, vr: u32, value: f64) -> fmi3Status {
    unsafe { fmi3SetFloat64(i, &vr, 1, &value, 1) }
}

/// fmi3DoStep with all four output arguments; returns (status, lastSuccessfulTime, flags).
pub fn step(i: fmi3Instance, t: f64, h: f64) -> (fmi3Status, f64, [bool; 3]) {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    let s = unsafe {
        fmi3DoStep(
            i,
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    (s, last, [event, terminate, early])
}

pub fn variables() -> &'static [Variable] {
    Accumulator::VARIABLES
}
