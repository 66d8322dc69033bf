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
use crate::{Error, LogLevel, Result, Signal, System};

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

/// Evaluates component `c`'s external signals at `t` and writes them.
fn set_external(system: &mut System, plan: &mut Plan, c: usize, t: f64) -> Result<()> {
    let w = &mut plan.wiring[c];
    if w.external_vrs.is_empty() {
        return Ok(());
    }
    for (value, &s) in w.external_vals.iter_mut().zip(&w.external_signals) {
        let (target, signal) = &plan.signals[s];
        *value = signal.value_at(t);
        if !value.is_finite() {
            return Err(Error::Signal {
                spec: target.clone(),
                message: format!("value {value} at t = {t} is not finite"),
            });
        }
    }
    system.components[c]
        .slave
        .set_real(&w.external_vrs, &w.external_vals)
}

/// Copies the latest fetched outputs into component `c`'s connected inputs and writes them.
fn set_connected(system: &mut System, plan: &mut Plan, c: usize) -> Result<()> {
    if plan.wiring[c].input_vrs.is_empty() {
        return Ok(());
    }
    for i in 0..plan.wiring[c].input_sources.len() {
        let (from, slot, factor, offset) = plan.wiring[c].input_sources[i];
        plan.wiring[c].input_vals[i] = factor * plan.wiring[from].fetch_vals[slot] + offset;
    }
    let w = &plan.wiring[c];
    system.components[c]
        .slave
        .set_real(&w.input_vrs, &w.input_vals)
}

fn fetch(system: &mut System, plan: &mut Plan, c: usize) -> Result<()> {
    let w = &mut plan.wiring[c];
    if w.fetch_vrs.is_empty() {
        return Ok(());
    }
    system.components[c]
        .slave
        .get_real(&w.fetch_vrs, &mut w.fetch_vals)
}

/// Propagates outputs to inputs in stepping order until nothing changes (bounded passes).
fn propagate(system: &mut System, plan: &mut Plan) -> Result<()> {
    let order = system.order.clone();
    for _ in 0..=order.len() {
        let mut changed = false;
        for &c in &order {
            set_connected(system, plan, c)?;
            let before = plan.wiring[c].fetch_vals.clone();
            fetch(system, plan, c)?;
            changed |= before
                .iter()
                .zip(&plan.wiring[c].fetch_vals)
                .any(|(a, b)| a.to_bits() != b.to_bits());
        }
        if !changed {
            break;
        }
    }
    Ok(())
}

/// Simulates the system, handing every recorded row to `sink` as soon as it exists.
pub fn simulate_with(
    system: &mut System,
    options: &SimulationOptions,
    sink: &mut dyn RowSink,
) -> Result<SimResult> {
    let started = Instant::now();
    let mut plan = build_plan(system, options)?;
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
    for c in 0..system.components.len() {
        set_external(system, &mut plan, c, start)?;
    }
    for component in &mut system.components {
        component.slave.enter_initialization_mode()?;
    }
    propagate(system, &mut plan)?;
    for component in &mut system.components {
        component.slave.exit_initialization_mode()?;
    }
    propagate(system, &mut plan)?;

    sink.header(&plan.names)?;
    let span = stop - start;
    let n_steps = ((span / h) - 1e-9).ceil().max(1.0) as usize;
    let mut times = Vec::with_capacity(n_steps + 1);
    let mut columns: Vec<Vec<f64>> = plan
        .names
        .iter()
        .map(|_| Vec::with_capacity(n_steps + 1))
        .collect();
    let mut row = vec![0.0; plan.record.len()];
    let mut emit = |plan: &Plan, t: f64, row: &mut [f64], sink: &mut dyn RowSink| -> Result<()> {
        for (value, &(c, slot)) in row.iter_mut().zip(&plan.record) {
            *value = plan.wiring[c].fetch_vals[slot];
        }
        times.push(t);
        for (column, value) in columns.iter_mut().zip(row.iter()) {
            column.push(*value);
        }
        sink.row(t, row)
    };
    emit(&plan, start, &mut row, sink)?;
    let order = system.order.clone();
    for k in 0..n_steps {
        let t = start + k as f64 * h;
        let remaining = stop - t;
        let (step, t_next) = if k + 1 < n_steps || (remaining - h).abs() <= 1e-9 * h {
            (h, start + (k + 1) as f64 * h)
        } else {
            (remaining, stop)
        };
        match options.algorithm {
            Algorithm::GaussSeidel => {
                for &c in &order {
                    set_connected(system, &mut plan, c)?;
                    set_external(system, &mut plan, c, t)?;
                    system.components[c].slave.do_step(t, step)?;
                    fetch(system, &mut plan, c)?;
                }
            }
            Algorithm::Jacobi => {
                for &c in &order {
                    set_connected(system, &mut plan, c)?;
                    set_external(system, &mut plan, c, t)?;
                    system.components[c].slave.do_step(t, step)?;
                }
                for &c in &order {
                    fetch(system, &mut plan, c)?;
                }
            }
        }
        emit(&plan, t_next, &mut row, sink)?;
    }
    for component in &mut system.components {
        component.slave.terminate()?;
    }
    Ok(SimResult {
        names: plan.names,
        times,
        columns,
        steps: n_steps,
        start,
        stop,
        step: h,
        wall_time: started.elapsed().as_secs_f64(),
    })
}
