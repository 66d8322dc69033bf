//! A toy model (an integrator y' = gain·x) exported through `export_fmi2!` in the test binary,
//! and a C-like host around its functions with a recording logger.

#![allow(dead_code)]

// SAFETY (every `unsafe` block below): the tests call the exported functions as a C host
// would, with valid pointers and lengths, except where a test passes a bad pointer on purpose
// to check that it is refused without being read.

use std::ffi::CString;
use std::ptr;

use fmi_abi::fmi2::{fmi2Component, fmi2FMUstate, fmi2Status, fmi2StatusKind, fmi2Type};
use fmi_export::{DefaultExperiment, Model, ModelError, ModelInfo, UnitDecl, Variables};
use fmi_test_kit::LogRecorder;
use serde::{Deserialize, Serialize};

#[derive(Clone, Serialize, Deserialize, Variables)]
pub(crate) struct Toy {
    /// integrand
    #[variable(causality = input, unit = "A", start = 1.0)]
    x: f64,
    #[variable(causality = output, depends_on = [], initial_depends_on = ["y0"])]
    y: f64,
    #[variable(causality = parameter, start = 2.0)]
    gain: f64,
    #[variable(causality = parameter, start = 0.0)]
    y0: f64,
    #[variable(causality = parameter, min = 1, max = 5, start = 3)]
    n: i32,
    #[variable(causality = parameter, start = false)]
    flag: bool,
    #[variable(causality = calculated_parameter, initial_depends_on = ["gain"])]
    gain_twice: f64,
    /// Not a variable: what a model may keep beside its variables (NaN after x = 5678).
    memory: f64,
}

/// How often Toy's initialization ran (previews included).
pub(crate) static INITIALIZATIONS: std::sync::atomic::AtomicUsize =
    std::sync::atomic::AtomicUsize::new(0);

impl Model for Toy {
    const MODEL_IDENTIFIER: &'static str = "Toy";
    const UNITS: &'static [UnitDecl] = &[UnitDecl::new(
        "A",
        fmi_export::units::BaseUnit {
            a: 1,
            ..fmi_export::units::SI_ONE
        },
    )];
    fn info() -> ModelInfo {
        ModelInfo {
            description: "toy integrator <&> \"quoted\"",
            semantics_html: "<p>y' = gain x</p>",
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 1e-4,
            },
        }
    }
    fn new() -> Self {
        // Values no start value has: the tests see that every start value is applied.
        Toy {
            x: f64::MAX,
            y: 0.0,
            gain: f64::MAX,
            y0: f64::MAX,
            n: -1,
            flag: true,
            gain_twice: 0.0,
            memory: 0.0,
        }
    }
    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ModelError> {
        INITIALIZATIONS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if self.gain > 100.0 {
            return Err(ModelError::error(format!(
                "gain = {} must be at most 100",
                self.gain
            )));
        }
        self.y = self.y0;
        self.gain_twice = 2.0 * self.gain;
        Ok(())
    }
    fn check_set(
        &self,
        var: &'static fmi_export::Variable,
        value: fmi_export::Value,
    ) -> Result<(), ModelError> {
        match (var.name, value) {
            ("gain", fmi_export::Value::Real(g)) if g < 0.0 => Err(ModelError::error(format!(
                "gain = {g} must not be negative"
            ))),
            ("x", fmi_export::Value::Real(4321.0)) => {
                panic!("the toy model's check panics on purpose")
            }
            ("y0", fmi_export::Value::Real(y)) if y > 1e6 => {
                Err(ModelError::warning(format!("y0 = {y} is unusually large")))
            }
            _ => Ok(()),
        }
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), ModelError> {
        match self.x {
            1234.0 => panic!("the toy model panics on purpose"),
            -1.0 => return Err(ModelError::discard("x = -1: step not taken")),
            -3.0 => return Err(ModelError::fatal("x = -3: beyond repair")),
            5678.0 => self.memory = f64::NAN,
            _ => {}
        }
        self.y += self.gain * self.x * h;
        if self.x == -2.0 {
            return Err(ModelError::warning("x = -2: step taken, with a remark"));
        }
        Ok(())
    }
}

fmi_export::export_fmi2!(Toy);

#[allow(non_upper_case_globals)]
pub(crate) mod statuses {
    use fmi_abi::fmi2::fmi2Status;
    pub const fmi2OK: fmi2Status = fmi2Status::fmi2OK;
    pub const fmi2Warning: fmi2Status = fmi2Status::fmi2Warning;
    pub const fmi2Discard: fmi2Status = fmi2Status::fmi2Discard;
    pub const fmi2Error: fmi2Status = fmi2Status::fmi2Error;
    pub const fmi2Fatal: fmi2Status = fmi2Status::fmi2Fatal;
}
pub(crate) use statuses::*;

pub(crate) struct Host {
    pub(crate) c: fmi2Component,
    pub(crate) log: Box<LogRecorder>,
}

impl Host {
    pub(crate) fn new(logging_on: bool) -> Host {
        let log = LogRecorder::new();
        let c = instantiate_with(
            &log,
            "toy",
            &fmi_export::description::token::<Toy, fmi_export::fmi2::Fmi2>(),
            1,
            logging_on,
        );
        assert!(!c.is_null(), "instantiate failed: {:?}", log.take());
        Host { c, log }
    }
    pub(crate) fn initialized() -> Host {
        let h = Host::new(true);
        assert_eq!(
            unsafe { fmi2SetupExperiment(h.c, 0, 0.0, 0.0, 0, 0.0) },
            fmi2OK
        );
        assert_eq!(unsafe { fmi2EnterInitializationMode(h.c) }, fmi2OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(h.c) }, fmi2OK);
        h.log.take();
        h
    }
    pub(crate) fn set(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    pub(crate) fn get(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) }, fmi2OK);
        v
    }
    /// Asserts fmi2Error and a logged error message containing `needle`.
    /// An unsupported optional call: fmi2Discard, logged with its reason, and the instance
    /// goes on (a step still succeeds).
    pub(crate) fn expect_declined(&self, status: fmi2Status, needle: &str) {
        assert_eq!(status, fmi2Discard);
        let records = self.log.take();
        assert!(
            records
                .iter()
                .any(|r| r.status == 2 && r.message.contains(needle)),
            "no fmi2Discard log line mentions {needle:?}: {records:?}"
        );
    }

    pub(crate) fn expect_error(&self, status: fmi2Status, needle: &str) {
        assert_eq!(status, fmi2Error);
        let message = self.log.last_error().expect("an error message was logged");
        assert!(
            message.contains(needle),
            "message {message:?} does not mention {needle:?}"
        );
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

pub(crate) fn instantiate_with(
    log: &LogRecorder,
    name: &str,
    guid: &str,
    fmu_type: i32,
    logging_on: bool,
) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let callbacks = log.callbacks();
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2Type(fmu_type),
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            0,
            logging_on as i32,
        )
    }
}
