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
