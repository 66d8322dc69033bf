//! Communication steps of any size through the exported C functions, against
//! `fopid::DiscreteFopid` stepped directly: the samples in (t, t+h] run on the input held since
//! t, `u` is held between samples (zero-order hold). Sample counts come from exact integer
//! arithmetic on a microsecond grid, independently of the FMU's clock.

use std::ffi::c_int;

use fmi_abi::fmi2::fmi2StatusKind;
use fmi_test_kit::{fmu2, Fmi2, Fmu, Host, DISCARD, ERROR, OK};
use fopid::{Approximation, ControllerConfig, DiscreteFopid, FopidParams};

fn fmu() -> Fmu<Fmi2> {
    fmu2!(fmu_controller)
}

/// C1 of eq. 30 at the interface's defaults, written out independently of the FMU.
fn c1() -> ControllerConfig {
    ControllerConfig {
        params: FopidParams {
            kp: 8.032,
            ki: 13.207,
            kd: 0.0076,
            lambda: 0.983,
            mu: 0.983,
        },
        ts: 1e-4,
        approximation: Approximation::default(),
        limits: None,
    }
}

/// Value references of the inputs (the table's order, not the FMU's).
const REFERENCE: u32 = 0;
const MEASUREMENT: u32 = 1;

struct Inst<'a> {
    host: Host<'a, Fmi2>,
    u: u32,
}

impl<'a> Inst<'a> {
    fn new(fmu: &'a Fmu<Fmi2>) -> Self {
        Inst {
            host: Host::new(fmu),
            u: fmu.real_outputs()[0],
        }
    }
    fn set(&self, vr: u32, v: f64) {
        assert_eq!(self.host.set(vr, v).0, OK);
    }
    fn u(&self) -> f64 {
        self.host.get(self.u)
    }
    fn init(&self, reference: f64, measurement: f64) {
        self.host.enter(0.0);
        self.set(REFERENCE, reference);
        self.set(MEASUREMENT, measurement);
        self.host.exit();
    }
    fn step(&self, t: f64, h: f64) -> c_int {
        self.host.step(t, h).0
    }
}

/// Runs the FMU over steps of `steps_us` microseconds (Ts = 100 µs) with a measurement that
/// changes at every communication point, and the directly stepped controller next to it.
fn compare(steps_us: &[i64]) {
    let fmu = fmu();
    let inst = Inst::new(&fmu);
    let measurement = |t_us: i64| 250.0 * (t_us as f64 * 1e-6 * 37.0).sin() + 0.01 * t_us as f64;
    let reference = 1000.0;
    inst.init(reference, measurement(0));
    let mut direct = DiscreteFopid::new(c1()).unwrap();
    direct.step(reference - measurement(0)).unwrap();
    assert_eq!(
        inst.u().to_bits(),
        direct.output().to_bits(),
        "first sample at t0"
    );
    let ts_us = 100;
    let mut t_us = 0i64;
    let mut t = 0.0;
    for (i, &h_us) in steps_us.iter().enumerate() {
        let y = measurement(t_us);
        inst.set(MEASUREMENT, y);
        let h = h_us as f64 * 1e-6;
        assert_eq!(inst.step(t, h), OK, "step {i}: h = {h}");
        let samples = ((t_us + 1)..=(t_us + h_us))
            .filter(|x| x % ts_us == 0)
            .count();
        for _ in 0..samples {
            direct.step(reference - y).unwrap();
        }
        assert_eq!(
            inst.u().to_bits(),
            direct.output().to_bits(),
            "step {i} (t = {t}, h = {h}, {samples} samples): u = {} but the controller gives {}",
            inst.u(),
            direct.output()
        );
        t += h;
        t_us += h_us;
    }
}

#[test]
fn steps_of_two_and_a_half_periods() {
    compare(&[250; 40]);
}

#[test]
fn steps_of_one_and_a_half_periods() {
    compare(&[150; 40]);
}

#[test]
fn steps_shorter_than_a_period_hold_the_output() {
    compare(&[37; 100]);
}

#[test]
fn irregular_steps() {
    // A fixed pseudo-random sequence (xorshift) of 1..=700 µs steps, with exact multiples and
    // steps that end on a sample mixed in.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut steps = vec![250, 150, 37, 100, 63, 1, 99, 100, 1000, 7, 93];
    for _ in 0..400 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        steps.push(1 + (x % 700) as i64);
    }
    compare(&steps);
}

#[test]
fn steps_of_exactly_one_period_match_the_in_process_loop_sample_for_sample() {
    compare(&[100; 2000]);
}

#[test]
fn a_step_beyond_the_work_bound_is_refused_at_once_and_changes_nothing() {
    let fmu = fmu();
    let inst = Inst::new(&fmu);
    inst.init(1000.0, 0.0);
    assert_eq!(inst.step(0.0, 1e-4), OK);
    let u = inst.u();
    let start = std::time::Instant::now();
    let status = inst.step(1e-4, 1e300);
    assert!(status == DISCARD || status == ERROR, "status {status}");
    assert!(
        start.elapsed().as_secs_f64() < 1.0,
        "took {:?}",
        start.elapsed()
    );
    assert_eq!(inst.u().to_bits(), u.to_bits());
    let mut last = f64::NAN;
    let kind = fmi2StatusKind::fmi2LastSuccessfulTime;
    assert_eq!(
        // SAFETY: a live instance and an output local.
        unsafe { (fmu.functions.fmi2GetRealStatus)(inst.host.c, kind, &mut last) }.0,
        OK
    );
    assert_eq!(last, 1e-4, "last successful time");
}
