//! The fixed-step master: initialization per FMI 2.0 and Gauss–Seidel or Jacobi stepping.
//!
//! Initialization: `setupExperiment` on every component; then, still in the instantiated state,
//! the SSD's parameter bindings, the `--set` values (which win) and the external signals'
//! values at the start time (only inputs and variables with initial exact/approx may be set);
//! `enterInitializationMode`; the connections are propagated in the stepping order, repeated
//! until no connected value changes (at most one pass per component plus one);
//! `exitInitializationMode`; the same propagation once more before the first step. The first
//! recorded row is taken then, at the start time.
//!
//! Each communication step from t to t + h:
//! * Gauss–Seidel: for each component in [`crate::System::step_order`]: set its connected
//!   inputs from the latest outputs (those of components already stepped are at t + h), set
//!   its external inputs, `doStep(t, h)`, read its outputs;
//! * Jacobi: every component gets its inputs from the outputs at t, all step, then all outputs
//!   are read.
//!
//! External signals are evaluated at the communication point at the *start* of each step, t,
//! and held over the step. Communication points are computed as start + k·h (no accumulated
//! rounding); the last step is shortened to land on the stop time if h does not divide the span
//! (within 1e-9 relative it is taken as a full step).
//!
//! Nothing is allocated and nothing is looked up by name inside the step loop: value references,
//! buffers and the wiring are resolved once by the plan.

use std::str::FromStr;
use std::time::Instant;

use model_description::{BaseType, Causality, Initial, ScalarVariable, Variability};

use crate::ssp::ParameterValue;
use crate::system::{split_qualified, variable};
use crate::{Error, LogLevel, Result, Signal, Slave, System};

/// The coupling algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// Sequential: each component sees the outputs of those stepped before it at t + h.
    #[default]
    GaussSeidel,
    /// Parallel: every component sees the outputs at t (one step of delay on every link).
    Jacobi,
}

impl FromStr for Algorithm {
    type Err = Error;
    fn from_str(text: &str) -> Result<Self> {
        match text {
            "gauss-seidel" => Ok(Algorithm::GaussSeidel),
            "jacobi" => Ok(Algorithm::Jacobi),
            other => Err(Error::option(
                "--algorithm",
                format!("'{other}' is not one of gauss-seidel, jacobi"),
            )),
        }
    }
}

/// What to simulate and how. `None` fields take the system's defaults.
#[derive(Debug, Clone, Default)]
pub struct SimulationOptions {
    /// Start time; default the SSD's DefaultExperiment startTime, else 0.
    pub start: Option<f64>,
    /// Stop time; default the SSD's stopTime, else the smallest FMU DefaultExperiment stopTime.
    pub stop: Option<f64>,
    /// Communication step; default the smallest FMU DefaultExperiment stepSize.
    pub step: Option<f64>,
    pub algorithm: Algorithm,
    /// `(component.variable, value text)` start values / parameters, applied after the SSD's.
    pub sets: Vec<(String, String)>,
    /// `(target, signal)`: target is `component.variable` (an input no connection drives) or
    /// the name of a system input connector (feeding every input it is connected to).
    pub inputs: Vec<(String, Signal)>,
    /// Variables to record (`component.variable`, Real); default every Real output.
    pub record: Option<Vec<String>>,
    /// Log level for this run; default: leave the components' level as it is.
    pub log_level: Option<LogLevel>,
}

/// Parses `NAME=VALUE` (as in `--set` and `--input`) into its two halves.
pub fn parse_assignment(text: &str, option: &str) -> Result<(String, String)> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() && !value.trim().is_empty() => {
            Ok((name.trim().to_string(), value.trim().to_string()))
        }
        _ => Err(Error::option(
            option,
            format!("'{text}' is not of the form component.variable=VALUE"),
        )),
    }
}

/// The recorded trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// `component.variable` of each column.
    pub names: Vec<String>,
    /// Communication points, starting with the start time.
    pub times: Vec<f64>,
    /// One vector per name, aligned with `times`.
    pub columns: Vec<Vec<f64>>,
    /// Number of communication steps taken.
    pub steps: usize,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Wall-clock time of the run (initialization and stepping), in seconds.
    pub wall_time: f64,
}

impl SimResult {
    /// The column of a recorded variable.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// The last recorded value of each column.
    pub fn final_values(&self) -> Vec<(String, f64)> {
        self.names
            .iter()
            .zip(&self.columns)
            .filter_map(|(n, c)| c.last().map(|v| (n.clone(), *v)))
            .collect()
    }
}

/// Receives the recorded rows as they are produced (e.g. a CSV writer).
pub trait RowSink {
    fn header(&mut self, names: &[String]) -> Result<()>;
    fn row(&mut self, time: f64, values: &[f64]) -> Result<()>;
    /// Whether [`RowSink::row`] should be called at all; a sink that drops rows says `false`
    /// so that the master does not assemble them.
    fn wants_rows(&self) -> bool {
        true
    }
}

/// A sink that drops everything.
pub struct NoSink;

impl RowSink for NoSink {
    fn header(&mut self, _names: &[String]) -> Result<()> {
        Ok(())
    }
    fn row(&mut self, _time: f64, _values: &[f64]) -> Result<()> {
        Ok(())
    }
    fn wants_rows(&self) -> bool {
        false
    }
}

/// Simulates the system and returns the recorded trajectories.
pub fn simulate(system: &mut System, options: &SimulationOptions) -> Result<SimResult> {
    simulate_with(system, options, &mut NoSink)
}

/// Per-component wiring, resolved once.
struct Wiring {
    /// Value references read after each step (connection sources and recorded variables).
    fetch_vrs: Vec<u32>,
    fetch_vals: Vec<f64>,
    /// Connected inputs: value references and their sources (component, fetch slot, factor, offset).
    input_vrs: Vec<u32>,
    input_vals: Vec<f64>,
    input_sources: Vec<(usize, usize, f64, f64)>,
    /// Inputs fed by external signals: value references and signal indices.
    external_vrs: Vec<u32>,
    external_vals: Vec<f64>,
    external_signals: Vec<usize>,
}

impl Wiring {
    fn fetch_slot(&mut self, vr: u32) -> usize {
        match self.fetch_vrs.iter().position(|&v| v == vr) {
            Some(slot) => slot,
            None => {
                self.fetch_vrs.push(vr);
                self.fetch_vals.push(0.0);
                self.fetch_vrs.len() - 1
            }
        }
    }
}

struct Plan {
    start: f64,
    stop: f64,
    step: f64,
    wiring: Vec<Wiring>,
    signals: Vec<(String, Signal)>,
    /// (component, fetch slot) per recorded column.
    record: Vec<(usize, usize)>,
    names: Vec<String>,
}

fn settable(var: &ScalarVariable) -> bool {
    var.variability != Variability::Constant
        && (var.causality == Causality::Input
            || matches!(
                var.effective_initial(),
                Some(Initial::Exact | Initial::Approx)
            ))
}

fn default_times(system: &System, options: &SimulationOptions) -> Result<(f64, f64, f64)> {
    let experiments = system
        .components
        .iter()
        .filter_map(|c| c.slave.description().default_experiment.clone());
    let (mut fmu_stop, mut fmu_step) = (None::<f64>, None::<f64>);
    for e in experiments {
        if let Some(s) = e.stop_time {
            fmu_stop = Some(fmu_stop.map_or(s, |v| v.min(s)));
        }
        if let Some(s) = e.step_size {
            fmu_step = Some(fmu_step.map_or(s, |v| v.min(s)));
        }
    }
    let start = options.start.or(system.structure.start_time).unwrap_or(0.0);
    let stop = options
        .stop
        .or(system.structure.stop_time)
        .or(fmu_stop)
        .ok_or_else(|| {
            Error::option(
                "--stop",
                "no stop time given and none in the system or its FMUs",
            )
        })?;
    let step = options
        .step
        .or(fmu_step)
        .ok_or_else(|| Error::option("--step", "no step size given and none in the FMUs"))?;
    if !start.is_finite() {
        return Err(Error::option(
            "start time",
            format!("{start} is not finite"),
        ));
    }
    if !stop.is_finite() || stop <= start {
        return Err(Error::option(
            "--stop",
            format!("stop time {stop} must be finite and after the start time {start}"),
        ));
    }
    if !step.is_finite() || step <= 0.0 {
        return Err(Error::option(
            "--step",
            format!("step size {step} must be > 0"),
        ));
    }
    Ok((start, stop, step))
}

fn parse_value(var: &ScalarVariable, component: &str, text: &str) -> Result<ParameterValue> {
    let bad = |expected: &str| {
        Error::variable(
            component,
            &var.name,
            format!("value '{text}' is not {expected}"),
        )
    };
    Ok(match var.base_type() {
        BaseType::Real => {
            let v: f64 = text.parse().map_err(|_| bad("a number"))?;
            if !v.is_finite() {
                return Err(bad("a finite number"));
            }
            ParameterValue::Real(v)
        }
        BaseType::Integer | BaseType::Enumeration => {
            ParameterValue::Integer(text.parse().map_err(|_| bad("an integer"))?)
        }
        BaseType::Boolean => ParameterValue::Boolean(match text {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad("true or false")),
        }),
        BaseType::String => ParameterValue::String(text.to_string()),
    })
}

/// Writes a start value/parameter into a slave, converting between numeric kinds where exact.
fn apply_value(
    system: &mut System,
    c: usize,
    var_name: &str,
    value: &ParameterValue,
    context: &str,
) -> Result<()> {
    let component = system.components[c].name.clone();
    let slave = system.components[c].slave.as_mut();
    let var = variable(slave, &component, var_name)?;
    if !settable(var) {
        return Err(Error::variable(
            &component,
            var_name,
            format!(
                "cannot be set ({context}): causality {}, variability {}; only inputs and variables with initial exact/approx can",
                var.causality.as_str(),
                var.variability.as_str()
            ),
        ));
    }
    let vr = [var.value_reference];
    let mismatch = || {
        Error::variable(
            &component,
            var_name,
            format!(
                "{context}: value {value:?} does not fit a {:?} variable",
                var.base_type()
            ),
        )
    };
    match (var.base_type(), value) {
        (BaseType::Real, ParameterValue::Real(v)) => slave.set_real(&vr, &[*v]),
        (BaseType::Real, ParameterValue::Integer(v)) => slave.set_real(&vr, &[*v as f64]),
        (BaseType::Integer | BaseType::Enumeration, ParameterValue::Integer(v)) => {
            slave.set_integer(&vr, &[*v])
        }
        (BaseType::Integer | BaseType::Enumeration, ParameterValue::Real(v))
            if v.fract() == 0.0 && v.abs() <= i32::MAX as f64 =>
        {
            slave.set_integer(&vr, &[*v as i32])
        }
        (BaseType::Boolean, ParameterValue::Boolean(b)) => slave.set_boolean(&vr, &[*b]),
        (BaseType::String, _) => Err(Error::variable(
            &component,
            var_name,
            "String variables are not supported",
        )),
        _ => Err(mismatch()),
    }
}

fn build_plan(system: &System, options: &SimulationOptions) -> Result<Plan> {
    let (start, stop, step) = default_times(system, options)?;
    let mut wiring: Vec<Wiring> = system
        .components
        .iter()
        .map(|_| Wiring {
            fetch_vrs: Vec::new(),
            fetch_vals: Vec::new(),
            input_vrs: Vec::new(),
            input_vals: Vec::new(),
            input_sources: Vec::new(),
            external_vrs: Vec::new(),
            external_vals: Vec::new(),
            external_signals: Vec::new(),
        })
        .collect();
    for link in &system.links {
        let slot = wiring[link.from_component].fetch_slot(link.from_vr);
        let w = &mut wiring[link.to_component];
        w.input_vrs.push(link.to_vr);
        w.input_vals.push(0.0);
        w.input_sources
            .push((link.from_component, slot, link.factor, link.offset));
    }
    // External signals: resolve targets and check nothing is driven twice.
    let mut signals = Vec::new();
    for (target, signal) in &options.inputs {
        let index = signals.len();
        let mut add = |c: usize, vr: u32, name: &str| -> Result<()> {
            let w = &mut wiring[c];
            if w.input_vrs.contains(&vr) || w.external_vrs.contains(&vr) {
                return Err(Error::option(
                    "--input",
                    format!("{name} is already driven by a connection or another --input"),
                ));
            }
            w.external_vrs.push(vr);
            w.external_vals.push(0.0);
            w.external_signals.push(index);
            Ok(())
        };
        if let Some(port) = system.ports.iter().find(|p| &p.name == target) {
            for &(c, vr, factor, offset) in &port.targets {
                if factor != 1.0 || offset != 0.0 {
                    return Err(Error::option(
                        "--input",
                        format!("system connector '{target}' has a LinearTransformation, which is not supported for external signals"),
                    ));
                }
                add(c, vr, &format!("{}.{vr}", system.components[c].name))?;
            }
        } else {
            let (component, name) = split_qualified(target, "--input")?;
            let c = system.component_index(component, &format!("--input {target}"))?;
            let var = variable(system.components[c].slave.as_ref(), component, name)?;
            if var.causality != Causality::Input {
                return Err(Error::variable(
                    component,
                    name,
                    format!(
                        "is not an input (causality {}), so --input cannot drive it",
                        var.causality.as_str()
                    ),
                ));
            }
            if var.base_type() != BaseType::Real {
                return Err(Error::variable(
                    component,
                    name,
                    "--input drives Real inputs only",
                ));
            }
            add(c, var.value_reference, target)?;
        }
        signals.push((target.clone(), signal.clone()));
    }
    // Recorded variables.
    let names: Vec<String> = match &options.record {
        Some(list) => list.clone(),
        None => system
            .components
            .iter()
            .flat_map(|c| {
                c.slave
                    .description()
                    .model_variables
                    .iter()
                    .filter(|v| v.causality == Causality::Output && v.base_type() == BaseType::Real)
                    .map(move |v| format!("{}.{}", c.name, v.name))
            })
            .collect(),
    };
    let mut record = Vec::with_capacity(names.len());
    for name in &names {
        let (component, var_name) = split_qualified(name, "record")?;
        let c = system.component_index(component, &format!("recorded variable {name}"))?;
        let var = variable(system.components[c].slave.as_ref(), component, var_name)?;
        if var.base_type() != BaseType::Real {
            return Err(Error::variable(
                component,
                var_name,
                "only Real variables can be recorded",
            ));
        }
        let slot = wiring[c].fetch_slot(var.value_reference);
        record.push((c, slot));
    }
    Ok(Plan {
        start,
        stop,
        step,
        wiring,
        signals,
        record,
        names,
    })
}

/// A connected input's source: `factor · outputs[slot] + offset`.
#[derive(Clone, Copy)]
struct Source {
    /// Index into [`Schedule::outputs`].
    slot: usize,
    factor: f64,
    offset: f64,
}

/// One component's share of a communication step, resolved to flat indices once so that the
/// step loop does no lookups and no nested indexing.
struct Stage {
    /// Index of the component in `System::components`.
    component: usize,
    /// Connected inputs: written with one `fmi2SetReal` per step.
    input_vrs: Vec<u32>,
    input_vals: Vec<f64>,
    input_sources: Vec<Source>,
    /// Inputs fed by external signals: written with one `fmi2SetReal` per step.
    external_vrs: Vec<u32>,
    external_vals: Vec<f64>,
    external_signals: Vec<usize>,
    /// Every external signal of this stage is a constant: its values are evaluated (and
    /// checked) once, at the start time, and only written afterwards.
    externals_constant: bool,
    /// Value references read with one `fmi2GetReal` after each step, into
    /// `outputs[output_start..output_start + output_vrs.len()]`.
    output_vrs: Vec<u32>,
    output_start: usize,
}

impl Stage {
    /// Computes the connected inputs from the latest outputs and writes them.
    #[inline(always)]
    fn set_connected(&mut self, slave: &mut dyn Slave, outputs: &[f64]) -> Result<()> {
        if self.input_vrs.is_empty() {
            return Ok(());
        }
        for (value, source) in self.input_vals.iter_mut().zip(&self.input_sources) {
            *value = source.factor * outputs[source.slot] + source.offset;
        }
        slave.set_real(&self.input_vrs, &self.input_vals)
    }

    /// Evaluates the external signals at `t` (unless constant) and writes them.
    #[inline(always)]
    fn set_external(
        &mut self,
        slave: &mut dyn Slave,
        signals: &[(String, Signal)],
        t: f64,
    ) -> Result<()> {
        if self.external_vrs.is_empty() {
            return Ok(());
        }
        if !self.externals_constant {
            self.evaluate_external(signals, t)?;
        }
        slave.set_real(&self.external_vrs, &self.external_vals)
    }

    /// Evaluates every external signal at `t`, constant or not, and writes them.
    fn set_external_all(
        &mut self,
        slave: &mut dyn Slave,
        signals: &[(String, Signal)],
        t: f64,
    ) -> Result<()> {
        if self.external_vrs.is_empty() {
            return Ok(());
        }
        self.evaluate_external(signals, t)?;
        slave.set_real(&self.external_vrs, &self.external_vals)
    }

    #[inline(never)]
    fn evaluate_external(&mut self, signals: &[(String, Signal)], t: f64) -> Result<()> {
        for (value, &s) in self.external_vals.iter_mut().zip(&self.external_signals) {
            let (target, signal) = &signals[s];
            *value = signal.value_at(t);
            if !value.is_finite() {
                return Err(Error::Signal {
                    spec: target.clone(),
                    message: format!("value {value} at t = {t} is not finite"),
                });
            }
        }
        Ok(())
    }

    /// Reads this component's outputs into its range of `outputs`.
    #[inline(always)]
    fn fetch(&self, slave: &mut dyn Slave, outputs: &mut [f64]) -> Result<()> {
        if self.output_vrs.is_empty() {
            return Ok(());
        }
        let end = self.output_start + self.output_vrs.len();
        slave.get_real(&self.output_vrs, &mut outputs[self.output_start..end])
    }
}

/// The plan flattened for stepping: stages in stepping order, every fetched value in one array.
struct Schedule {
    stages: Vec<Stage>,
    /// The latest value of every fetched variable (all components, each in its own range).
    outputs: Vec<f64>,
    signals: Vec<(String, Signal)>,
    /// Index into `outputs` of each recorded column.
    record: Vec<usize>,
}

impl Schedule {
    fn new(plan: Plan, order: &[usize]) -> Schedule {
        // Each component's fetched values go to one contiguous range, in component order.
        let mut output_start = Vec::with_capacity(plan.wiring.len());
        let mut total = 0;
        for w in &plan.wiring {
            output_start.push(total);
            total += w.fetch_vrs.len();
        }
        let mut wiring: Vec<Option<Wiring>> = plan.wiring.into_iter().map(Some).collect();
        let stages = order
            .iter()
            .filter_map(|&c| {
                let w = wiring[c].take()?;
                let externals_constant = w
                    .external_signals
                    .iter()
                    .all(|&s| matches!(plan.signals[s].1, Signal::Constant(_)));
                Some(Stage {
                    component: c,
                    input_sources: w
                        .input_sources
                        .iter()
                        .map(|&(from, slot, factor, offset)| Source {
                            slot: output_start[from] + slot,
                            factor,
                            offset,
                        })
                        .collect(),
                    input_vrs: w.input_vrs,
                    input_vals: w.input_vals,
                    external_vrs: w.external_vrs,
                    external_vals: w.external_vals,
                    external_signals: w.external_signals,
                    externals_constant,
                    output_vrs: w.fetch_vrs,
                    output_start: output_start[c],
                })
            })
            .collect();
        Schedule {
            stages,
            outputs: vec![0.0; total],
            signals: plan.signals,
            record: plan
                .record
                .iter()
                .map(|&(c, slot)| output_start[c] + slot)
                .collect(),
        }
    }

    /// The stage indices in component (SSD) order, for the calls made per component in that
    /// order during initialization.
    fn component_order(&self) -> Vec<usize> {
        let mut indices: Vec<usize> = (0..self.stages.len()).collect();
        indices.sort_by_key(|&s| self.stages[s].component);
        indices
    }
}

/// The slaves in stepping order (`slaves[i]` steps with `stages[i]`).
type Slaves<'a> = Vec<&'a mut (dyn Slave + 'static)>;

/// Propagates outputs to inputs in stepping order until nothing changes (bounded passes).
fn propagate(slaves: &mut Slaves, schedule: &mut Schedule) -> Result<()> {
    let Schedule {
        stages, outputs, ..
    } = schedule;
    let mut before = Vec::new();
    for _ in 0..=stages.len() {
        let mut changed = false;
        for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
            stage.set_connected(*slave, outputs)?;
            let range = stage.output_start..stage.output_start + stage.output_vrs.len();
            before.clear();
            before.extend_from_slice(&outputs[range.clone()]);
            stage.fetch(*slave, outputs)?;
            changed |= before
                .iter()
                .zip(&outputs[range])
                .any(|(a, b)| a.to_bits() != b.to_bits());
        }
        if !changed {
            break;
        }
    }
    Ok(())
}

/// The recorded trajectories, row-major in one buffer sized for the whole run (one row per
/// communication point), split into columns at the end.
struct Recorder {
    times: Vec<f64>,
    width: usize,
    rows: Vec<f64>,
    wants_rows: bool,
}

impl Recorder {
    fn new(points: usize, width: usize, sink: &dyn RowSink) -> Recorder {
        Recorder {
            times: vec![0.0; points],
            width,
            rows: vec![0.0; points * width],
            wants_rows: sink.wants_rows(),
        }
    }

    /// Records communication point number `point`, at time `t`.
    #[inline(always)]
    fn emit(
        &mut self,
        schedule: &Schedule,
        point: usize,
        t: f64,
        sink: &mut dyn RowSink,
    ) -> Result<()> {
        self.times[point] = t;
        let row = &mut self.rows[point * self.width..(point + 1) * self.width];
        for (value, &slot) in row.iter_mut().zip(&schedule.record) {
            *value = schedule.outputs[slot];
        }
        if !self.wants_rows {
            return Ok(());
        }
        sink.row(t, row)
    }

    /// The times and one column per recorded variable.
    fn finish(self) -> (Vec<f64>, Vec<Vec<f64>>) {
        if self.width == 1 {
            // One column: the rows are the column already; no second buffer to fill.
            return (self.times, vec![self.rows]);
        }
        let columns = (0..self.width)
            .map(|j| {
                self.rows
                    .iter()
                    .skip(j)
                    .step_by(self.width)
                    .copied()
                    .collect()
            })
            .collect();
        (self.times, columns)
    }
}

/// Simulates the system, handing every recorded row to `sink` as soon as it exists.
pub fn simulate_with(
    system: &mut System,
    options: &SimulationOptions,
    sink: &mut dyn RowSink,
) -> Result<SimResult> {
    let started = Instant::now();
    let plan = build_plan(system, options)?;
    // Parse --set values against the variables' types before touching any slave.
    let mut sets = Vec::with_capacity(options.sets.len());
    for (target, text) in &options.sets {
        let (component, name) = split_qualified(target, "--set")?;
        let c = system.component_index(component, &format!("--set {target}"))?;
        let var = variable(system.components[c].slave.as_ref(), component, name)?;
        sets.push((c, name.to_string(), parse_value(var, component, text)?));
    }
    if system.used {
        for component in &mut system.components {
            component.slave.reset()?;
        }
    }
    system.used = true;
    if let Some(level) = options.log_level {
        for component in &mut system.components {
            component.slave.set_log_level(level)?;
        }
    }
    let (start, stop, h) = (plan.start, plan.stop, plan.step);
    for component in &mut system.components {
        component.slave.setup_experiment(start, Some(stop))?;
    }
    for c in 0..system.components.len() {
        for (name, value) in system.components[c].parameters.clone() {
            apply_value(system, c, &name, &value, "SSD parameter binding")?;
        }
    }
    for (c, name, value) in &sets {
        apply_value(system, *c, name, value, "--set")?;
    }
    let names = plan.names.clone();
    let mut schedule = Schedule::new(plan, &system.order);
    let component_order = schedule.component_order();
    let mut by_component: Vec<Option<&mut (dyn Slave + 'static)>> = system
        .components
        .iter_mut()
        .map(|c| Some(c.slave.as_mut()))
        .collect();
    let mut slaves: Slaves = schedule
        .stages
        .iter()
        .filter_map(|stage| by_component[stage.component].take())
        .collect();
    // The stepping order is a permutation of the components (System::new builds it so).
    debug_assert_eq!(slaves.len(), by_component.len());
    for &s in &component_order {
        // Constant signals are evaluated here once; the others again at every step.
        schedule.stages[s].set_external_all(&mut *slaves[s], &schedule.signals, start)?;
    }
    for &s in &component_order {
        slaves[s].enter_initialization_mode()?;
    }
    propagate(&mut slaves, &mut schedule)?;
    for &s in &component_order {
        slaves[s].exit_initialization_mode()?;
    }
    propagate(&mut slaves, &mut schedule)?;

    sink.header(&names)?;
    let span = stop - start;
    let n_steps = ((span / h) - 1e-9).ceil().max(1.0) as usize;
    let mut recorder = Recorder::new(n_steps + 1, names.len(), sink);
    recorder.emit(&schedule, 0, start, sink)?;
    // k as f64, kept as a float counter (exact below 2^53) to skip an integer conversion.
    let mut k_float = 0.0_f64;
    for k in 0..n_steps {
        let t = start + k_float * h;
        k_float += 1.0;
        let remaining = stop - t;
        let (step, t_next) = if k + 1 < n_steps || (remaining - h).abs() <= 1e-9 * h {
            (h, start + k_float * h)
        } else {
            (remaining, stop)
        };
        let Schedule {
            stages,
            outputs,
            signals,
            ..
        } = &mut schedule;
        match options.algorithm {
            Algorithm::GaussSeidel => {
                for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
                    stage.set_connected(*slave, outputs)?;
                    stage.set_external(*slave, signals, t)?;
                    slave.do_step(t, step)?;
                    stage.fetch(*slave, outputs)?;
                }
            }
            Algorithm::Jacobi => {
                for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
                    stage.set_connected(*slave, outputs)?;
                    stage.set_external(*slave, signals, t)?;
                    slave.do_step(t, step)?;
                }
                for (stage, slave) in stages.iter().zip(slaves.iter_mut()) {
                    stage.fetch(*slave, outputs)?;
                }
            }
        }
        recorder.emit(&schedule, k + 1, t_next, sink)?;
    }
    drop(slaves);
    drop(by_component);
    for component in &mut system.components {
        component.slave.terminate()?;
    }
    let (times, columns) = recorder.finish();
    Ok(SimResult {
        names,
        times,
        columns,
        steps: n_steps,
        start,
        stop,
        step: h,
        wall_time: started.elapsed().as_secs_f64(),
    })
}
