//! The fixed-step master: initialization per FMI 2.0 and Gauss–Seidel or Jacobi stepping.
//!
//! Modules: [`options`] (what to simulate, typed), `plan` (names resolved and checked once),
//! `schedule` (the plan flattened for stepping), [`recorder`] (where rows go); this file is the
//! run itself.
//!
//! Initialization: `setupExperiment` on every component; then, still in the instantiated state,
//! the SSD's parameter bindings, the assigned parameters (which win) and the external signals'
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
//! buffers and the wiring are resolved once by the plan. Each row goes to the [`RowSink`] as
//! soon as it exists, so memory does not grow with the number of steps (which is checked
//! against [`SimulationOptions::max_steps`] before anything runs).

use std::time::Instant;

pub mod options;
mod plan;
pub mod recorder;
mod schedule;

pub use options::{
    Algorithm, Assignment, Input, InputTarget, SimulationOptions, Value, VariableName,
    DEFAULT_MAX_STEPS, MAX_STEPS_LIMIT,
};
pub use recorder::{RowSink, RunSummary, SimResult, Trajectories};

use plan::{apply_value, build_plan};
use schedule::{propagate, Schedule, Slaves};

use crate::{Result, System};

/// Simulates the system and returns the recorded trajectories, kept in memory.
pub fn simulate(system: &mut System, options: &SimulationOptions) -> Result<SimResult> {
    let mut trajectories = Trajectories::default();
    let summary = simulate_with(system, options, &mut trajectories)?;
    Ok(trajectories.into_result(summary))
}

/// Simulates the system, handing every recorded row to `sink` as soon as it exists; keeps
/// nothing but the last row.
pub fn simulate_with(
    system: &mut System,
    options: &SimulationOptions,
    sink: &mut dyn RowSink,
) -> Result<RunSummary> {
    let started = Instant::now();
    let mut plan = build_plan(system, options)?;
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
    let (start, stop, h, n_steps) = (plan.start, plan.stop, plan.step, plan.steps);
    for component in &mut system.components {
        component.slave.setup_experiment(start, Some(stop))?;
    }
    for c in 0..system.components.len() {
        for (name, value) in system.components[c].parameters.clone() {
            apply_value(system, c, &name, &value, "SSD parameter binding")?;
        }
    }
    for (c, name, value) in std::mem::take(&mut plan.parameters) {
        apply_value(system, c, &name, &value, "parameter")?;
    }
    let (names, mut schedule) = (plan.names, plan.schedule);
    let component_order = schedule.component_order();
    // The slaves in stepping order: component c steps with the stage component_order[c] (the
    // stepping order is a permutation of the components, System::new builds it so).
    let mut slaves: Vec<_> = (component_order.iter().zip(&mut system.components))
        .map(|(&s, c)| (s, c.slave.as_mut()))
        .collect();
    slaves.sort_by_key(|&(s, _)| s);
    let mut slaves: Slaves = slaves.into_iter().map(|(_, slave)| slave).collect();
    for &s in &component_order {
        // Constant signals are evaluated here once; the others again at every step.
        schedule.stages[s].set_external(&mut *slaves[s], &schedule.signals, start, true)?;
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
    let wants_rows = sink.wants_rows();
    let gauss_seidel = options.algorithm == Algorithm::GaussSeidel;
    let mut row = vec![0.0; names.len()];
    let fill = |row: &mut [f64], schedule: &Schedule| {
        for (value, &slot) in row.iter_mut().zip(&schedule.record) {
            *value = schedule.outputs[slot];
        }
    };
    if wants_rows {
        fill(&mut row, &schedule);
        sink.row(start, &row)?;
    }
    // k as f64, kept as a float counter (exact below 2^53, the step limit) to skip an integer
    // conversion.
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
        // Gauss–Seidel reads each component's outputs right after its step, Jacobi all of them
        // after every component stepped.
        for (stage, slave) in stages.iter_mut().zip(slaves.iter_mut()) {
            stage.set_connected(*slave, outputs)?;
            stage.set_external(*slave, signals, t, false)?;
            slave.do_step(t, step)?;
            if gauss_seidel {
                stage.fetch(*slave, outputs)?;
            }
        }
        if !gauss_seidel {
            for (stage, slave) in stages.iter().zip(slaves.iter_mut()) {
                stage.fetch(*slave, outputs)?;
            }
        }
        if wants_rows {
            fill(&mut row, &schedule);
            sink.row(t_next, &row)?;
        }
    }
    fill(&mut row, &schedule);
    drop(slaves);
    for component in &mut system.components {
        component.slave.terminate()?;
    }
    Ok(RunSummary {
        names,
        steps: n_steps,
        start,
        stop,
        step: h,
        final_values: row,
        wall_time: started.elapsed().as_secs_f64(),
    })
}
