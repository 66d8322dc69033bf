//! Continuous models: ordinary differential equations x' = f(t, x, u) with state and time
//! events, turned into co-simulation FMUs whose DoStep integrates them with an adaptive,
//! error-controlled solver.
//!
//! A model is a struct with `#[derive(Variables)]` whose continuous states are variables with
//! a derivative (`#[variable(name = "der(x)", causality = local, derivative = "x")]`), that
//! implements [`OdeModel`] (the derivatives, and where it has them event indicators with a
//! handler, and time events) and is exported with `export_fmu!(ode: MyModel)`. The layer wraps
//! it in [`Ode`], which is the [`Model`] the FMI front ends serve. The model code only computes
//! values from its fields: it sees no solver and no C pointer, so a Model Exchange front end
//! can serve the same models (the states, derivatives and event indicators are what FMI's
//! Model Exchange asks for; the description already lists states and derivatives).
//!
//! Within `DoStep(t, h)` the inputs are held constant. The solver is DOP853 (Dormand and
//! Prince's explicit Runge-Kutta pair of order 8(5,3), Hairer's step-size control, 7th-order
//! dense output) from the crate `differential-equations`: explicit, since the models this layer
//! serves are not stiff, and of high order, so that tight tolerances cost few steps. It is
//! driven one step at a time so that the layer can land exactly on the end of the
//! communication step, stop at time events, and locate state events on the dense output. Why
//! this crate: it exposes exactly that stepper (`init`, `step`, the accepted interval and its
//! interpolant), is pure Rust with no default features (no system library, no linear-algebra
//! backend pulled in), and is maintained; `ode_solvers` integrates whole intervals only and
//! would bring a second nalgebra, `diffsol` is a far larger implicit-solver stack, and
//! `russell_ode` needs a system BLAS/LAPACK.
//!
//! Tolerances: the parameters `rtol` and `atol` of a `#[tolerances]` field (defaults
//! [`Tolerances::DEFAULT`]); an importer's experiment tolerance (fmi2SetupExperiment,
//! fmi3EnterInitializationMode) tightens `rtol` when it is smaller. A state event is an event
//! indicator z changing domain between z ≥ 0 and z < 0; it is located by bisection on the dense
//! output to [`EVENT_TIME_RESOLUTION`] relative, the event time is the first point of the new
//! domain, and the model's [`OdeModel::event`] handler runs there before the integration goes
//! on. The work of one DoStep is bounded ([`MAX_SOLVER_STEPS`] over the whole step,
//! [`MAX_EVENTS_PER_STEP`]); a step that exceeds it, or whose states or derivatives stop being
//! finite, fails with Error.

use std::cell::RefCell;
use std::cmp::Ordering;

use differential_equations::interpolate::Interpolation;
use differential_equations::methods::ExplicitRungeKutta;
use differential_equations::ode::{OrdinaryNumericalMethod, ODE};
use differential_equations::status::Status as SolverStatus;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{Model, ModelError, ModelInfo, UnitDecl, Value, Variable, Variables};

/// Solver steps (accepted and rejected) in one communication step, over all its events.
pub const MAX_SOLVER_STEPS: usize = 1_000_000;

/// State and time events within one communication step.
pub const MAX_EVENTS_PER_STEP: usize = 10_000;

/// How close, relative to max(1, |t|), a state event's time is located.
pub const EVENT_TIME_RESOLUTION: f64 = 1e-13;

/// The solver tolerances of a continuous model; a field `#[tolerances] tolerances: Tolerances`
/// makes them the parameters `rtol` and `atol`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    pub relative: f64,
    pub absolute: f64,
}

impl Tolerances {
    /// The defaults: the accuracy of a careful engineering simulation, and cheap for DOP853.
    pub const DEFAULT: Tolerances = Tolerances {
        relative: 1e-6,
        absolute: 1e-9,
    };
    /// Below this the step-size control of a double-precision solver degrades.
    pub const MIN_RELATIVE: f64 = 1e-13;
    pub const MAX_RELATIVE: f64 = 0.1;
}

/// A continuous model: what the layer needs besides the variables.
pub trait OdeModel: Variables + Clone + Serialize + DeserializeOwned + Send + 'static {
    /// `modelIdentifier` and `modelName`; the binary is `<MODEL_IDENTIFIER>.so`.
    const MODEL_IDENTIFIER: &'static str;
    /// The units the variables name.
    const UNITS: &'static [UnitDecl] = &[];
    /// How many event indicators [`OdeModel::event_indicators`] writes.
    const EVENT_INDICATORS: usize = 0;

    fn info() -> ModelInfo;

    /// The model before the start values are applied.
    fn new() -> Self;

    /// Called before `value` is stored into `var` (type, phase, finiteness and the declared
    /// min and max already checked).
    fn check_set(&self, _var: &'static Variable, _value: Value) -> Result<(), ModelError> {
        Ok(())
    }

    /// Leaves initialization at `start_time`: parameters and start values are set; validate
    /// them and compute what follows from them. The derivatives are computed afterwards.
    fn initialize(&mut self, _start_time: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Writes the derivative variables (and any other value computed from the states) from
    /// the states, inputs and parameters at time `t`.
    fn derivatives(&mut self, t: f64);

    /// Writes the [`OdeModel::EVENT_INDICATORS`] event indicators at time `t` (`z.len()` is that
    /// number): a state event happens where one changes between z ≥ 0 and z < 0.
    fn event_indicators(&self, _t: f64, _z: &mut [f64]) {}

    /// Handles an event at `t` (a state event or a time event): may change states,
    /// parameters' consequences and other fields; the integration restarts from the states it
    /// leaves.
    fn event(&mut self, _t: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// The time of the next time event after `t`, if any.
    fn next_time_event(&self, _t: f64) -> Option<f64> {
        None
    }

    /// Called on a model restored from serialized bytes, as [`Model::check_restored`].
    fn check_restored(&self, _current: &Self) -> Result<(), ModelError> {
        Ok(())
    }
}

/// A continuous model as the FMI front ends serve it: `export_fmu!(ode: M)` exports `Ode<M>`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(bound(serialize = "M: Serialize", deserialize = "M: DeserializeOwned"))]
pub struct Ode<M> {
    model: M,
    /// The importer's experiment tolerance, when it gave one.
    experiment_tolerance: Option<f64>,
    /// The step size the solver proposed last, where the next communication step starts (0:
    /// let the solver estimate one). Saved with the FMU state, so that a restored instance
    /// continues bit for bit as the saved one would have; checked on restore.
    step_hint: f64,
}

impl<M> Ode<M> {
    /// The model inside.
    pub fn model(&self) -> &M {
        &self.model
    }
}

/// The model's variables, each accessor forwarded to the model inside.
macro_rules! forward {
    ($($get:ident: $set:ident($ty:ty)),*) => {
        impl<M: OdeModel> Variables for Ode<M> {
            const VARIABLES: &'static [Variable] = M::VARIABLES;
            const TOLERANCES: Option<[u32; 2]> = M::TOLERANCES;
            $(
                fn $get(&self, vr: u32) -> Option<$ty> {
                    self.model.$get(vr)
                }
                fn $set(&mut self, vr: u32, value: $ty) -> bool {
                    self.model.$set(vr, value)
                }
            )*
            fn set_state(&mut self, vr: u32, value: f64) -> bool {
                self.model.set_state(vr, value)
            }
        }
    };
}
forward!(get_real: set_real(f64), get_integer: set_integer(i32), get_boolean: set_boolean(bool));

/// The states' and their derivatives' value references, in the derivatives' order.
fn layout<M: Variables>() -> Vec<(u32, u32)> {
    (M::VARIABLES.iter())
        .filter_map(|v| v.derivative.map(|state| (state, v.value_reference)))
        .collect()
}

fn read_states<M: Variables>(model: &M, layout: &[(u32, u32)], x: &mut [f64]) {
    for (x, &(state, _)) in x.iter_mut().zip(layout) {
        *x = model.get_real(state).unwrap_or(f64::NAN);
    }
}

fn write_states<M: Variables>(model: &mut M, layout: &[(u32, u32)], x: &[f64]) {
    for (&x, &(state, _)) in x.iter().zip(layout) {
        model.set_state(state, x);
    }
}

/// The right-hand side the solver calls: the model with the solver's states written in.
struct Rhs<'a, M> {
    model: RefCell<&'a mut M>,
    layout: &'a [(u32, u32)],
}

impl<M: OdeModel> ODE<f64, Vec<f64>> for Rhs<'_, M> {
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let mut model = self.model.borrow_mut();
        write_states(&mut **model, self.layout, y);
        model.derivatives(t);
        for (d, &(_, derivative)) in dydt.iter_mut().zip(self.layout) {
            *d = model.get_real(derivative).unwrap_or(f64::NAN);
        }
    }
}

impl<M: OdeModel> Rhs<'_, M> {
    /// The event indicators at `(t, x)`, into `z`.
    fn indicators(&self, t: f64, x: &[f64], z: &mut [f64]) {
        let mut model = self.model.borrow_mut();
        write_states(&mut **model, self.layout, x);
        model.event_indicators(t, z);
    }
}

/// Whether some indicator changed domain (z ≥ 0 or z < 0) from `before` to `after`.
fn crossed(before: &[f64], after: &[f64]) -> bool {
    (before.iter().zip(after)).any(|(a, b)| (*a >= 0.0) != (*b >= 0.0))
}

impl<M: OdeModel> Ode<M> {
    /// The tolerances in force: the model's, `rtol` tightened by the experiment's.
    fn tolerances(&self) -> Tolerances {
        // The parameter `rtol` (0) or `atol` (1), or its default.
        let read = |i: usize, default: f64| {
            (M::TOLERANCES.and_then(|vrs| self.model.get_real(vrs[i]))).unwrap_or(default)
        };
        let relative = read(0, Tolerances::DEFAULT.relative);
        Tolerances {
            relative: (self.experiment_tolerance).map_or(relative, |e| relative.min(e)),
            absolute: read(1, Tolerances::DEFAULT.absolute),
        }
    }

    /// Integrates from `(from, x)` towards `to`, stopping early at a state event (whose time it
    /// returns); `x` is left at the point reached.
    fn integrate(
        &mut self,
        layout: &[(u32, u32)],
        x: &mut Vec<f64>,
        from: f64,
        to: f64,
        budget: &mut usize,
    ) -> Result<Option<f64>, ModelError> {
        let tolerances = self.tolerances();
        let hint = self.step_hint;
        let rhs = Rhs {
            model: RefCell::new(&mut self.model),
            layout,
        };
        let mut solver = ExplicitRungeKutta::dop853()
            .rtol(tolerances.relative)
            .atol(tolerances.absolute)
            .max_steps(usize::MAX);
        if hint > 0.0 && hint.is_finite() {
            solver = solver.h0(hint.min(to - from));
        }
        let failed = |t: f64, e: &dyn std::fmt::Debug| {
            ModelError::error(format!("the solver failed at t = {t}: {e:?}"))
        };
        solver
            .init(&rhs, from, to, x)
            .map_err(|e| failed(from, &e))?;
        let n = M::EVENT_INDICATORS;
        let (mut z_before, mut z_after) = (vec![0.0; n], vec![0.0; n]);
        rhs.indicators(from, x, &mut z_before);
        // Done when within a few units in the last place of `to` (the landing step's rounding).
        let done = |t: f64| to - t <= 4.0 * f64::EPSILON * to.abs().max(f64::MIN_POSITIVE);
        while !done(solver.t()) {
            let t = solver.t();
            if *budget == 0 {
                return Err(ModelError::error(format!(
                    "the solver needs more than {MAX_SOLVER_STEPS} steps for the communication step (at t = {t}): the model is stiff or the step too long"
                )));
            }
            *budget -= 1;
            // Land on `to` rather than leave a sliver of a step (which the solver refuses).
            if t + 1.01 * solver.h() >= to {
                solver.set_h(to - t);
            }
            solver.step(&rhs).map_err(|e| failed(t, &e))?;
            if matches!(solver.status(), SolverStatus::RejectedStep) {
                continue;
            }
            let (t_new, y_new) = (solver.t(), solver.y());
            if !(y_new.iter().all(|v| v.is_finite())) {
                return Err(ModelError::error(format!(
                    "the states are not finite at t = {t_new}: {y_new:?}"
                )));
            }
            if n > 0 {
                rhs.indicators(t_new, y_new, &mut z_after);
                if crossed(&z_before, &z_after) {
                    let (t_prev, t_event) = (solver.t_prev(), t_new);
                    let event = locate(&rhs, &mut solver, t_prev, t_event, &z_before, n)?;
                    *x = solver.interpolate(event).map_err(|e| failed(event, &e))?;
                    self.step_hint = solver.h();
                    return Ok(Some(event));
                }
                std::mem::swap(&mut z_before, &mut z_after);
            }
        }
        x.clone_from(solver.y());
        self.step_hint = solver.h();
        Ok(None)
    }
}

/// The first time in `(a, b]` at which an indicator has left its domain at `a`, to
/// [`EVENT_TIME_RESOLUTION`], by bisection on the solver's dense output of its last step.
fn locate<M: OdeModel, S>(
    rhs: &Rhs<'_, M>,
    solver: &mut S,
    mut a: f64,
    mut b: f64,
    z_at_a: &[f64],
    n: usize,
) -> Result<f64, ModelError>
where
    S: Interpolation<f64, Vec<f64>>,
{
    let resolution = EVENT_TIME_RESOLUTION * b.abs().max(1.0);
    let mut z = vec![0.0; n];
    // 200 halvings reach any resolution from any double interval.
    for _ in 0..200 {
        if b - a <= resolution {
            break;
        }
        let mid = a + 0.5 * (b - a);
        if mid <= a || mid >= b {
            break;
        }
        let x = solver.interpolate(mid).map_err(|e| {
            ModelError::error(format!("locating a state event at t = {mid}: {e:?}"))
        })?;
        rhs.indicators(mid, &x, &mut z);
        if crossed(z_at_a, &z) {
            b = mid;
        } else {
            a = mid;
        }
    }
    Ok(b)
}

impl<M: OdeModel> Model for Ode<M> {
    const MODEL_IDENTIFIER: &'static str = M::MODEL_IDENTIFIER;
    const UNITS: &'static [UnitDecl] = M::UNITS;

    fn info() -> ModelInfo {
        M::info()
    }

    fn new() -> Self {
        Ode {
            model: M::new(),
            experiment_tolerance: None,
            step_hint: 0.0,
        }
    }

    fn check_set(&self, var: &'static Variable, value: Value) -> Result<(), ModelError> {
        // Whether `value` lies on `side` of `bound` (never for NaN).
        let beyond = |bound: Option<Value>, side: Ordering| match (bound, value) {
            (Some(Value::Real(b)), Value::Real(x)) => x.partial_cmp(&b) == Some(side),
            (Some(Value::Integer(b)), Value::Integer(x)) => x.cmp(&b) == side,
            _ => false,
        };
        if beyond(var.min, Ordering::Less) || beyond(var.max, Ordering::Greater) {
            let show = |b: Option<Value>| b.map_or("-".to_string(), |b| b.to_string());
            return Err(ModelError::error(format!(
                "{} = {value} is outside [{}, {}]",
                var.name,
                show(var.min),
                show(var.max)
            )));
        }
        if let (Some([_, atol]), Value::Real(x)) = (M::TOLERANCES, value) {
            if var.value_reference == atol && x <= 0.0 {
                return Err(ModelError::error(format!("atol = {value} must be > 0")));
            }
        }
        self.model.check_set(var, value)
    }

    fn set_experiment_tolerance(&mut self, relative: f64) -> Result<(), ModelError> {
        check_experiment_tolerance(relative)?;
        self.experiment_tolerance = Some(relative.max(Tolerances::MIN_RELATIVE));
        Ok(())
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), ModelError> {
        self.model.initialize(start_time)?;
        self.model.derivatives(start_time);
        check_finite(&self.model, start_time)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
        let layout = layout::<M>();
        let mut x = vec![0.0; layout.len()];
        read_states(&self.model, &layout, &mut x);
        let end = t + h;
        let mut now = t;
        let mut events = 0;
        let mut budget = MAX_SOLVER_STEPS;
        while now < end {
            let time_event = (self.model.next_time_event(now)).filter(|&te| te > now && te <= end);
            let stop = time_event.unwrap_or(end);
            let state_event = if layout.is_empty() {
                None
            } else {
                self.integrate(&layout, &mut x, now, stop, &mut budget)?
            };
            write_states(&mut self.model, &layout, &x);
            now = state_event.unwrap_or(stop);
            if state_event.is_some() || time_event.is_some() {
                events += 1;
                if events > MAX_EVENTS_PER_STEP {
                    return Err(ModelError::error(format!(
                        "more than {MAX_EVENTS_PER_STEP} events in the step from t = {t} to {end}: the model chatters"
                    )));
                }
                self.model.event(now)?;
                read_states(&self.model, &layout, &mut x);
            }
        }
        self.model.derivatives(end);
        check_finite(&self.model, end)
    }

    fn check_restored(&self, current: &Self) -> Result<(), ModelError> {
        if let Some(tolerance) = self.experiment_tolerance {
            check_experiment_tolerance(tolerance)?;
        }
        if !(self.step_hint >= 0.0 && self.step_hint.is_finite()) {
            return Err(ModelError::error(format!(
                "the solver's step size {} is not a finite number >= 0",
                self.step_hint
            )));
        }
        self.model.check_restored(&current.model)
    }
}

fn check_experiment_tolerance(relative: f64) -> Result<(), ModelError> {
    if relative > 0.0 && relative.is_finite() {
        Ok(())
    } else {
        Err(ModelError::error(format!(
            "the experiment tolerance {relative} is not a positive number"
        )))
    }
}

/// Every Real variable of the model is finite after a step or initialization.
fn check_finite<M: Variables>(model: &M, t: f64) -> Result<(), ModelError> {
    for var in M::VARIABLES {
        if let Some(x) = model.get_real(var.value_reference) {
            if !x.is_finite() {
                return Err(ModelError::error(format!(
                    "{} = {x} at t = {t} is not a finite number",
                    var.name
                )));
            }
        }
    }
    Ok(())
}
