//! The closed loops behind the report's time responses: the [`LoopRunner`] trait (one run of
//! controller + plant for a [`Scenario`]), its in-process implementation over
//! `fopid::sim::closed_loop`, and the exact continuous response by superposition of
//! `fopid::reference`'s unit responses, which every trace is compared with.

use fopid::sim::Scenario;
use fopid::{Approximation, ControllerConfig, FopidParams, OutputLimits, Plant};

use crate::error::{core, ReportError, Result};

/// A sampled response: speed `y` (rpm) at times `t` (s).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
}

/// Runs one closed loop of a FOPID and a plant for a scenario.
pub trait LoopRunner {
    /// One line saying what produces the traces (shown in the report).
    fn describe(&self) -> String;
    fn run(&self, params: &FopidParams, plant: &Plant, scenario: &Scenario) -> Result<Trace>;
}

/// The in-process sampled-data loop (`fopid::sim::closed_loop`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InProcessLoop {
    /// Controller sample period (s).
    pub ts: f64,
    pub approximation: Approximation,
    pub limits: Option<OutputLimits>,
}

/// The fractional-operator setting used everywhere in the report: Oustaloup with N = 5 (11
/// zero/pole pairs) on [1e-2, 1e5] rad/s, which keeps the continuous loops within ~0.1 % of
/// the exact response (a narrower band costs a few %).
pub const REPORT_APPROXIMATION: Approximation = Approximation::Oustaloup {
    wb: 1e-2,
    wh: 1e5,
    order: 5,
};

/// The report's controller sample period: 10 kHz.
pub const REPORT_TS: f64 = 1e-4;

impl Default for InProcessLoop {
    fn default() -> Self {
        InProcessLoop {
            ts: REPORT_TS,
            approximation: REPORT_APPROXIMATION,
            limits: None,
        }
    }
}

impl LoopRunner for InProcessLoop {
    fn describe(&self) -> String {
        format!(
            "in-process sampled-data loop (fopid::sim::closed_loop), Ts = {} s, {:?}",
            self.ts, self.approximation
        )
    }

    fn run(&self, params: &FopidParams, plant: &Plant, scenario: &Scenario) -> Result<Trace> {
        let config = ControllerConfig {
            params: *params,
            ts: self.ts,
            approximation: self.approximation,
            limits: self.limits,
        };
        let (t, y) = fopid::sim::closed_loop(config, *plant, *scenario)
            .map_err(core("in-process closed loop"))?;
        Ok(Trace { t, y })
    }
}

/// The exact continuous response to `scenario` at `times`: reference · (unit step response)
/// plus load · (unit load response shifted to the load time). Valid because the loop is linear
/// (no saturation).
pub fn exact_response(
    params: &FopidParams,
    plant: &Plant,
    scenario: &Scenario,
    times: &[f64],
) -> Result<Vec<f64>> {
    let step = fopid::reference::step_response(params, plant, times)
        .map_err(core("exact reference step response"))?;
    let mut y: Vec<f64> = step.iter().map(|v| v * scenario.reference).collect();
    if let Some((t_load, current)) = scenario.load_step {
        let (idx, shifted): (Vec<usize>, Vec<f64>) = times
            .iter()
            .enumerate()
            .filter(|(_, &t)| t > t_load)
            .map(|(i, &t)| (i, t - t_load))
            .unzip();
        if !shifted.is_empty() {
            let load = fopid::reference::load_response(params, plant, &shifted)
                .map_err(core("exact reference load response"))?;
            for (i, v) in idx.into_iter().zip(load) {
                y[i] += current * v;
            }
        }
    }
    Ok(y)
}

/// A trace with its exact reference evaluated at every `stride`-th sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Compared {
    pub trace: Trace,
    /// The exact response at `exact.t` (a subset of `trace.t`).
    pub exact: Trace,
    /// max |y − y_exact| over those samples (rpm).
    pub max_deviation: f64,
}

/// Evaluates the exact response at every `stride`-th sample (t > 0) of `trace` and the largest
/// deviation there.
pub fn compare_with_exact(
    trace: Trace,
    params: &FopidParams,
    plant: &Plant,
    scenario: &Scenario,
    stride: usize,
) -> Result<Compared> {
    if trace.t.len() != trace.y.len() || trace.t.is_empty() {
        return Err(ReportError::InvalidInput(format!(
            "trace has {} times and {} values",
            trace.t.len(),
            trace.y.len()
        )));
    }
    let stride = stride.max(1);
    let idx: Vec<usize> = (0..trace.t.len())
        .step_by(stride)
        .filter(|&i| trace.t[i] > 0.0)
        .collect();
    let times: Vec<f64> = idx.iter().map(|&i| trace.t[i]).collect();
    let exact_y = exact_response(params, plant, scenario, &times)?;
    let max_deviation = idx
        .iter()
        .zip(&exact_y)
        .map(|(&i, e)| (trace.y[i] - e).abs())
        .fold(0.0, f64::max);
    Ok(Compared {
        exact: Trace {
            t: times,
            y: exact_y,
        },
        trace,
        max_deviation,
    })
}

/// The Rust co-simulation master (`cosim`) stepping the two FMUs of an SSP system
/// (`systems/pmsm_speed_loop.ssd`: `controller` = FopidController.fmu, `plant` = PmsmPlant.fmu)
/// with fixed-step Gauss–Seidel, plant first. The controller gains and the plant parameters are
/// set per run; the reference is a constant from t = 0 and the load a step of `load_torque`
/// with the plant's torque constant set to 1 N·m/A, so the torque equals the equivalent current.
#[derive(Debug, Clone, PartialEq)]
pub struct CosimLoop {
    pub system: std::path::PathBuf,
    /// Communication step (s) = controller sample period.
    pub step: f64,
}

impl CosimLoop {
    pub fn new(system: impl Into<std::path::PathBuf>) -> Self {
        CosimLoop {
            system: system.into(),
            step: REPORT_TS,
        }
    }
}

/// The recorded speed of the co-simulated loop.
pub const COSIM_SPEED: &str = "plant.speed";

impl LoopRunner for CosimLoop {
    fn describe(&self) -> String {
        format!(
            "Rust co-simulation master (cosim, Gauss–Seidel, plant first) stepping FopidController.fmu and PmsmPlant.fmu of {} at h = {} s",
            self.system.display(),
            self.step
        )
    }

    fn run(&self, params: &FopidParams, plant: &Plant, scenario: &Scenario) -> Result<Trace> {
        let cosim_err =
            |e: cosim::Error| ReportError::Cosim(format!("{}: {e}", self.system.display()));
        let mut system = cosim::System::load(&self.system).map_err(cosim_err)?;
        let set = |name: &str, v: f64| cosim::Assignment::real("controller", name, v);
        let plant_set = |name: &str, v: f64| cosim::Assignment::real("plant", name, v);
        let mut parameters = vec![
            set("Kp", params.kp),
            set("Ki", params.ki),
            set("Kd", params.kd),
            set("lambda", params.lambda),
            set("mu", params.mu),
            plant_set("K", plant.k),
            plant_set("tau1", plant.tau1),
            plant_set("tau2", plant.tau2),
            plant_set("torque_constant", 1.0),
            set("sample_period", self.step),
        ];
        // The report's fractional-operator setting, stated in the report, not the FMU default.
        if let Approximation::Oustaloup { wb, wh, order } = REPORT_APPROXIMATION {
            parameters.push(set("oustaloup_wb", wb));
            parameters.push(set("oustaloup_wh", wh));
            parameters.push(cosim::Assignment::integer("controller", "approximation", 1));
            parameters.push(cosim::Assignment::integer(
                "controller",
                "oustaloup_order",
                order as i64,
            ));
        }
        parameters.push(cosim::Assignment::boolean(
            "controller",
            "design_mode",
            false,
        ));
        parameters.push(cosim::Assignment::boolean(
            "controller",
            "limit_output",
            false,
        ));
        let reference = cosim::Signal::Constant(scenario.reference);
        let load = match scenario.load_step {
            Some((time, current)) => cosim::Signal::Step {
                time,
                before: 0.0,
                after: current,
            },
            None => cosim::Signal::Constant(0.0),
        };
        let connector = |name: &str| cosim::InputTarget::Connector(name.to_string());
        let (speed_component, speed_variable) = COSIM_SPEED
            .split_once('.')
            .expect("COSIM_SPEED is component.variable");
        let options = cosim::SimulationOptions {
            start: Some(0.0),
            stop: Some(scenario.stop_time),
            step: Some(self.step),
            algorithm: cosim::Algorithm::GaussSeidel,
            parameters,
            inputs: vec![
                cosim::Input::new(connector("reference"), reference),
                cosim::Input::new(connector("load_torque"), load),
            ],
            record: Some(vec![cosim::VariableName::new(
                speed_component,
                speed_variable,
            )]),
            ..Default::default()
        };
        let result = cosim::simulate(&mut system, &options).map_err(cosim_err)?;
        let y = result
            .column(COSIM_SPEED)
            .ok_or_else(|| ReportError::Cosim(format!("{COSIM_SPEED} was not recorded")))?
            .to_vec();
        Ok(Trace { t: result.times, y })
    }
}
