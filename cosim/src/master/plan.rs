//! The plan of a run: times and step count, the wiring of every component (what to fetch after
//! each step, which inputs come from which outputs or signals), the recorded columns, all
//! resolved by name once and checked before any slave is touched.

use super::options::{
    Assignment, InputTarget, SimulationOptions, Value, VariableName, MAX_STEPS_LIMIT,
};
use super::schedule::{Schedule, Source, Stage};
use crate::error::error;
use crate::model::{Causality, ModelInfo, ValueKind};
use crate::system::variable;
use crate::{Error, Result, Signal, System};

pub(super) struct Plan {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// Communication steps from start to stop (the last one possibly shorter).
    pub steps: u64,
    /// The wiring and the signals, flattened for stepping.
    pub schedule: Schedule,
    pub names: Vec<String>,
    /// The assignments resolved to component indices, in order.
    pub parameters: Vec<(usize, String, Value)>,
}

fn times(system: &System, options: &SimulationOptions) -> Result<(f64, f64, f64, u64)> {
    // The smallest value the FMUs' DefaultExperiments state.
    let smallest = |of: fn(&ModelInfo) -> Option<f64>| {
        (system.components.iter())
            .filter_map(|c| of(c.slave.model()))
            .reduce(f64::min)
    };
    let (fmu_stop, fmu_step) = (smallest(|m| m.default_stop), smallest(|m| m.default_step));
    let none = |what| move || Error::option(what, "none given and none in the system or its FMUs");
    let start = options.start.or(system.structure.start_time).unwrap_or(0.0);
    let stop = options.stop.or(system.structure.stop_time).or(fmu_stop);
    let stop = stop.ok_or_else(none("stop time"))?;
    let step = options.step.or(system.structure.step_size).or(fmu_step);
    let step = step.ok_or_else(none("step size"))?;
    if !start.is_finite() {
        return Err(error!(option("start time"), "{start} is not finite"));
    }
    if !stop.is_finite() || stop <= start {
        return Err(error!(
            option("stop time"),
            "{stop} must be finite and after the start time {start}"
        ));
    }
    if !step.is_finite() || step <= 0.0 {
        return Err(error!(option("step size"), "{step} must be > 0"));
    }
    let limit = options.max_steps.min(MAX_STEPS_LIMIT);
    if options.max_steps > MAX_STEPS_LIMIT {
        return Err(error!(
            option("step limit"),
            "{} is more than {MAX_STEPS_LIMIT} (2^53, where the step counter stops being exact)",
            options.max_steps
        ));
    }
    // Within 1e-9 of a whole number of steps, the last step is a full one.
    let count = ((stop - start) / step - 1e-9).ceil().max(1.0);
    // NaN cannot occur (finite stop, start, step > 0); a count beyond the limit, or infinite
    // (span/step overflows), is refused.
    if count > limit as f64 {
        return Err(error!(option("step count"), "{start} to {stop} s in steps of {step} s is {count:.3e} communication steps, more than the limit of {limit}"));
    }
    Ok((start, stop, step, count as u64))
}

pub(super) fn build_plan(system: &System, options: &SimulationOptions) -> Result<Plan> {
    let (start, stop, step, steps) = times(system, options)?;
    let mut stages: Vec<Stage> = (0..system.components.len())
        .map(|component| Stage {
            component,
            ..Stage::default()
        })
        .collect();
    for link in &system.links {
        let component = link.from_component;
        let slot = stages[component].fetch_slot(link.from_vr);
        let to = &mut stages[link.to_component];
        to.input_vrs.push(link.to_vr);
        to.input_sources.push(Source {
            component,
            slot,
            factor: link.factor,
            offset: link.offset,
        });
    }
    // Assignments: the variable must exist and take a value of this kind before initialization.
    let mut parameters = Vec::with_capacity(options.parameters.len());
    for Assignment { variable, value } in &options.parameters {
        let (c, var) = system.resolve(variable, &format!("parameter {variable}"))?;
        check_settable(&variable.component, var, "parameter")?;
        parameters.push((c, variable.variable.clone(), value.clone()));
    }
    // External signals: resolve targets and check nothing is driven twice.
    let mut signals = Vec::new();
    for input in &options.inputs {
        let index = signals.len();
        let mut add = |c: usize, vr: u32, name: &str| -> Result<()> {
            let stage = &mut stages[c];
            if stage.input_vrs.contains(&vr) || stage.external_vrs.contains(&vr) {
                return Err(error!(
                    option("input"),
                    "{name} is already driven by a connection or another input"
                ));
            }
            stage.external_vrs.push(vr);
            stage.external_signals.push(index);
            stage.externals_vary |= !matches!(input.signal, Signal::Constant(_));
            Ok(())
        };
        match &input.target {
            InputTarget::Connector(connector) => {
                let port = system.ports.iter().find(|p| &p.name == connector);
                let port = port.ok_or_else(|| {
                    let known: Vec<&str> = system.ports.iter().map(|p| p.name.as_str()).collect();
                    error!(
                        option("input"),
                        "'{connector}' is not a system input connector (the system has: {})",
                        known.join(", ")
                    )
                })?;
                for &(c, vr, factor, offset) in &port.targets {
                    if factor != 1.0 || offset != 0.0 {
                        return Err(error!(option("input"), "system connector '{connector}' has a LinearTransformation, which is not supported for external signals"));
                    }
                    add(c, vr, &format!("{}.{vr}", system.components[c].name))?;
                }
            }
            InputTarget::Variable(name) => {
                let (component, var_name) = (name.component.as_str(), name.variable.as_str());
                let (c, var) = system.resolve(name, &format!("input {name}"))?;
                if var.causality != Causality::Input {
                    return Err(error!(
                        variable(component, var_name),
                        "is not an input (causality {}), so no signal can drive it",
                        var.causality.as_str()
                    ));
                }
                if var.kind != ValueKind::Real {
                    return Err(Error::variable(
                        component,
                        var_name,
                        "signals drive Real inputs only",
                    ));
                }
                add(c, var.value_reference, &name.to_string())?;
            }
        }
        signals.push((input.target.to_string(), input.signal.clone()));
    }
    // Recorded variables.
    let names: Vec<VariableName> = match &options.record {
        Some(list) => list.clone(),
        None => system
            .components
            .iter()
            .flat_map(|c| {
                c.slave
                    .model()
                    .variables()
                    .iter()
                    .filter(|v| v.causality == Causality::Output && v.kind == ValueKind::Real)
                    .map(move |v| VariableName::new(&c.name, &v.name))
            })
            .collect(),
    };
    let mut record = Vec::with_capacity(names.len());
    for name in &names {
        if name.component.is_empty() || name.variable.is_empty() {
            let message = format!("'{name}' is not of the form component.variable");
            return Err(Error::option("recorded variable", message));
        }
        let (c, var) = system.resolve(name, &format!("recorded variable {name}"))?;
        if var.kind != ValueKind::Real {
            return Err(Error::variable(
                &name.component,
                &name.variable,
                "only Real variables can be recorded",
            ));
        }
        let slot = stages[c].fetch_slot(var.value_reference);
        record.push((c, slot));
    }
    Ok(Plan {
        start,
        stop,
        step,
        steps,
        schedule: Schedule::new(stages, signals, &record, &system.order),
        names: names.iter().map(ToString::to_string).collect(),
        parameters,
    })
}

fn check_settable(component: &str, var: &crate::model::VariableInfo, context: &str) -> Result<()> {
    if var.settable_at_start {
        return Ok(());
    }
    Err(error!(variable(component, &var.name), "cannot be set ({context}): causality {}, variability {}; only inputs and variables with initial exact/approx can",
            var.causality.as_str(),
            var.variability.as_str()))
}

/// Writes a start value/parameter into a slave, converting between numeric kinds where exact.
pub(super) fn apply_value(
    system: &mut System,
    c: usize,
    var_name: &str,
    value: &Value,
    context: &str,
) -> Result<()> {
    let component = system.components[c].name.clone();
    let slave = system.components[c].slave.as_mut();
    let var = variable(slave, &component, var_name)?;
    check_settable(&component, var, context)?;
    let vr = [var.value_reference];
    let kind = var.kind;
    let mismatch = || {
        error!(
            variable(&component, var_name),
            "{context}: value {value:?} does not fit a {kind} variable"
        )
    };
    match (kind, value) {
        (_, Value::Real(v)) if !v.is_finite() => Err(error!(
            variable(&component, var_name),
            "{context}: value {v} is not a finite number"
        )),
        (ValueKind::Real, Value::Real(v)) => slave.set_real(&vr, &[*v]),
        (ValueKind::Real, Value::Integer(v)) if (*v as f64) as i64 == *v => {
            slave.set_real(&vr, &[*v as f64])
        }
        (ValueKind::Integer | ValueKind::Enumeration, Value::Integer(v)) => {
            let v = i32::try_from(*v).map_err(|_| mismatch())?;
            slave.set_integer(&vr, &[v])
        }
        (ValueKind::Integer | ValueKind::Enumeration, Value::Real(v))
            if v.fract() == 0.0 && v.abs() <= i32::MAX as f64 =>
        {
            slave.set_integer(&vr, &[*v as i32])
        }
        (ValueKind::Boolean, Value::Boolean(b)) => slave.set_boolean(&vr, &[*b]),
        (ValueKind::String, _) => Err(Error::variable(
            &component,
            var_name,
            "String variables are not supported",
        )),
        _ => Err(mismatch()),
    }
}
