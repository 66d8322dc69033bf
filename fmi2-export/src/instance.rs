//! One FMU instance: the model, the layer's own state (mode, time, logging) and the semantic
//! checks of every call, in safe Rust on slices. [`crate::entry`] turns C pointers into these.

use std::ffi::{c_void, CString};

use fmi2_abi::{fmi2CallbackLogger, fmi2Status};
use serde::{Deserialize, Serialize};

use crate::state_machine::Mode;
use crate::variable::{Causality, Initial, VarType, Variability, Variable};
use crate::CoSimModel;

/// The log categories declared in every modelDescription (`<LogCategories>`).
pub const LOG_CATEGORIES: [(&str, &str); 3] = [
    (
        "logStatusError",
        "Calls that return fmi2Error, with the reason (always logged)",
    ),
    (
        "logStatusWarning",
        "Calls that return fmi2Warning or fmi2Discard, with the reason",
    ),
    ("logCalls", "Every FMI function call with its arguments"),
];
pub(crate) const CAT_ERROR: usize = 0;
pub(crate) const CAT_WARNING: usize = 1;
pub(crate) const CAT_CALLS: usize = 2;

/// Magic first word of a live instance, checked on every call to catch a foreign or freed
/// pointer early (it cannot make a dangling pointer safe, only make misuse loud).
pub(crate) const INSTANCE_COOKIE: u64 = 0x4649_4d32_494e_5354;

/// Relative tolerance for `currentCommunicationPoint` against the end of the previous step:
/// |t − t_end| ≤ 1e-9 · max(|t_end|, h).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// fmi2Get* calls with at most this many value references stage their values on the stack.
pub(crate) const GET_BATCH: usize = 8;

/// What an FMU state (fmi2GetFMUstate) captures: the model and the layer's time bookkeeping.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Core<M> {
    pub(crate) model: M,
    pub(crate) mode: Mode,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) time: f64,
    pub(crate) last_successful_time: f64,
}

#[repr(C)]
pub struct Instance<M: CoSimModel> {
    pub(crate) cookie: u64,
    pub(crate) name: CString,
    pub(crate) logger: Option<fmi2CallbackLogger>,
    pub(crate) environment: *mut c_void,
    pub(crate) logging_on: bool,
    pub(crate) categories: [bool; LOG_CATEGORIES.len()],
    pub(crate) guid: String,
    pub(crate) core: Core<M>,
    /// In initialization mode: the model as it would be after exit, for fmi2Get* of calculated
    /// values; dropped on every set.
    pub(crate) preview: Option<M>,
    /// [`Access`] of every value reference, indexed by value reference: built once at
    /// instantiation so that a one-value get/set checks type and state with two compares
    /// instead of walking the variable table.
    pub(crate) access: Box<[Access]>,
}

/// What the one-value fast paths need to know about a value reference, precomputed from the
/// variable table with the same rules ([`settable`]) the checked path applies.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Access {
    /// None for a value reference no variable has.
    var_type: Option<VarType>,
    /// Bit `Mode::bit()` set when the variable may be set in that mode.
    settable_in: u16,
}

/// Modes a variable can be settable in (every other mode rejects all sets).
const SETTABLE_MODES: [Mode; 3] = [
    Mode::Instantiated,
    Mode::InitializationMode,
    Mode::StepComplete,
];

/// Value references above this (relative to the table size) get no fast-path entry: a sparse
/// numbering would make the index table large, and the checked path handles it anyway.
const MAX_ACCESS_SLACK: usize = 64;

/// The access table of `variables`, indexed by value reference (empty for sparse numberings).
pub(crate) fn access_table(variables: &[Variable]) -> Box<[Access]> {
    let Some(max_vr) = variables.iter().map(|v| v.value_reference as usize).max() else {
        return Box::new([]);
    };
    if max_vr > 4 * variables.len() + MAX_ACCESS_SLACK {
        return Box::new([]);
    }
    let mut table = vec![
        Access {
            var_type: None,
            settable_in: 0,
        };
        max_vr + 1
    ];
    for var in variables {
        let settable_in = SETTABLE_MODES
            .iter()
            .filter(|&&mode| settable(var, mode))
            .fold(0, |bits, &mode| bits | mode.bit());
        table[var.value_reference as usize] = Access {
            var_type: Some(var.var_type),
            settable_in,
        };
    }
    table.into_boxed_slice()
}

/// Turns text into a C string, replacing interior NULs (the message must reach the host).
pub(crate) fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).unwrap_or_default()
}

/// Calls a host logger with format "%s" and the message as its argument.
///
/// # Safety
/// `logger` must be a valid fmi2CallbackLogger (or None).
pub(crate) unsafe fn call_logger(
    logger: Option<fmi2CallbackLogger>,
    environment: *mut c_void,
    instance: &CString,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    if let Some(logger) = logger {
        let category = c_text(category);
        let message = c_text(message);
        logger(
            environment,
            instance.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

/// Whether `var` may be set in `mode` (footnotes of the table in FMI 2.0.4 section 4.2.4).
#[inline]
pub fn settable(var: &Variable, mode: Mode) -> bool {
    if var.variability == Variability::Constant {
        return false;
    }
    let input = var.causality == Causality::Input;
    match mode {
        Mode::Instantiated => {
            input
                || matches!(
                    var.effective_initial(),
                    Some(Initial::Exact | Initial::Approx)
                )
        }
        Mode::InitializationMode => input || var.effective_initial() == Some(Initial::Exact),
        Mode::StepComplete => {
            input
                || (var.causality == Causality::Parameter
                    && var.variability == Variability::Tunable)
        }
        _ => false,
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

/// A value the layer can pass to the model's typed setters.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    /// False only for a non-finite Real (which no setter accepts).
    #[inline]
    fn is_finite(self) -> bool {
        match self {
            Value::Real(x) => x.is_finite(),
            _ => true,
        }
    }
}

/// `a.max(b)` for the step checks, without `f64::max`'s NaN handling: it differs only when `h`
/// is NaN, and then `h > 0.0` already rejects the step.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

impl<M: CoSimModel> Instance<M> {
    /// A fresh model with every start value of the table applied.
    pub(crate) fn fresh_core(start_time: f64) -> Result<Core<M>, String> {
        let mut model = M::new();
        for var in M::variables() {
            if !settable(var, Mode::Instantiated) {
                continue;
            }
            let vr = var.value_reference;
            match var.start {
                Some(crate::Start::Real(x)) => model.set_real(vr, x)?,
                Some(crate::Start::Integer(x)) => model.set_integer(vr, x)?,
                Some(crate::Start::Boolean(x)) => model.set_boolean(vr, x)?,
                None => {}
            }
        }
        Ok(Core {
            model,
            mode: Mode::Instantiated,
            start_time,
            stop_time: None,
            time: start_time,
            last_successful_time: start_time,
        })
    }

    pub(crate) fn log(&self, status: fmi2Status, category: usize, message: &str) {
        let enabled = category == CAT_ERROR || (self.logging_on && self.categories[category]);
        if enabled {
            // SAFETY: the logger was handed in by the host at instantiation for this instance.
            unsafe {
                call_logger(
                    self.logger,
                    self.environment,
                    &self.name,
                    status,
                    LOG_CATEGORIES[category].0,
                    message,
                )
            }
        }
    }

    /// Logs a call if `logCalls` is on; `describe` runs only then.
    #[inline(always)]
    pub(crate) fn log_call(&self, describe: impl FnOnce() -> String) {
        // `logging_on` is true whenever any category is (instantiation and
        // `set_debug_logging` keep it so), so the category alone decides: one load per call.
        if self.categories[CAT_CALLS] {
            self.log_call_now(describe);
        }
    }

    #[cold]
    #[inline(never)]
    fn log_call_now(&self, describe: impl FnOnce() -> String) {
        self.log(fmi2Status::fmi2OK, CAT_CALLS, &describe());
    }

    /// Logs a discard and returns fmi2Discard (does not change the state).
    pub(crate) fn discard(&self, message: &str) -> fmi2Status {
        self.log(fmi2Status::fmi2Discard, CAT_WARNING, message);
        fmi2Status::fmi2Discard
    }

    /// Logs an error, enters the error state and returns fmi2Error.
    pub(crate) fn fail(&mut self, message: &str) -> fmi2Status {
        self.log(fmi2Status::fmi2Error, CAT_ERROR, message);
        self.core.mode = Mode::Error;
        fmi2Status::fmi2Error
    }

    /// The variable with value reference `vr`, checked to be of type `wanted`.
    #[inline]
    fn lookup(vr: u32, wanted: VarType) -> Result<&'static Variable, String> {
        let variables = M::variables();
        // Fast path: tables listed in value-reference order (both of ours) are indexed
        // directly; value references are unique (`validate_table`), so this finds the same
        // variable as the search.
        let var = match variables.get(vr as usize) {
            Some(var) if var.value_reference == vr => var,
            _ => variables
                .iter()
                .find(|v| v.value_reference == vr)
                .ok_or_else(|| format!("unknown value reference {vr}"))?,
        };
        if var.var_type != wanted {
            return Err(Self::type_mismatch(vr, var, wanted));
        }
        Ok(var)
    }

    #[cold]
    fn type_mismatch(vr: u32, var: &Variable, wanted: VarType) -> String {
        format!(
            "value reference {vr} is `{}`, a {} variable, not a {} one",
            var.name,
            type_name(var.var_type),
            type_name(wanted)
        )
    }

    /// Sets values after checking every one (so a rejected call changes nothing). `convert`
    /// turns the C values into [`Value`]s; nothing is allocated.
    #[inline(always)]
    pub(crate) fn set<T: Copy>(
        &mut self,
        vrs: &[u32],
        given: &[T],
        wanted: VarType,
        convert: impl Fn(T) -> Value,
    ) -> Result<(), String> {
        // One value (the master's usual call): known, of the wanted type, settable in this
        // mode and finite means every check of `set_many` passes, so apply it directly.
        if let ([vr], [raw]) = (vrs, given) {
            if let Some(access) = self.access.get(*vr as usize) {
                let value = convert(*raw);
                if access.var_type == Some(wanted)
                    && access.settable_in & self.core.mode.bit() != 0
                    && value.is_finite()
                {
                    self.apply(*vr, value)?;
                    self.preview = None;
                    return Ok(());
                }
            }
        }
        self.set_many(vrs, given, wanted, convert)
    }

    #[inline]
    fn apply(&mut self, vr: u32, value: Value) -> Result<(), String> {
        match value {
            Value::Real(x) => self.core.model.set_real(vr, x),
            Value::Integer(x) => self.core.model.set_integer(vr, x),
            Value::Boolean(x) => self.core.model.set_boolean(vr, x),
        }
    }

    #[inline(never)]
    fn set_many<T: Copy>(
        &mut self,
        vrs: &[u32],
        given: &[T],
        wanted: VarType,
        convert: impl Fn(T) -> Value,
    ) -> Result<(), String> {
        let mode = self.core.mode;
        for (&vr, &raw) in vrs.iter().zip(given) {
            let var = Self::lookup(vr, wanted)?;
            if !settable(var, mode) {
                return Err(format!(
                    "`{}` (value reference {vr}, causality {:?}, variability {:?}) cannot be set in state {:?}",
                    var.name, var.causality, var.variability, mode
                ));
            }
            if let Value::Real(x) = convert(raw) {
                if !x.is_finite() {
                    return Err(format!(
                        "value {x} for `{}` (value reference {vr}) is not a finite number",
                        var.name
                    ));
                }
            }
        }
        for (&vr, &raw) in vrs.iter().zip(given) {
            self.apply(vr, convert(raw))?;
        }
        self.preview = None;
        Ok(())
    }

    /// The model to read values from: in initialization mode, the model as initialised from
    /// the values set so far (computed once per batch of sets).
    #[inline]
    fn readable_model(&mut self) -> Result<&M, String> {
        if self.core.mode != Mode::InitializationMode {
            return Ok(&self.core.model);
        }
        self.preview_model()
    }

    #[cold]
    fn preview_model(&mut self) -> Result<&M, String> {
        if self.preview.is_none() {
            let mut preview = self.core.model.clone();
            preview
                .exit_initialization(self.core.start_time)
                .map_err(|e| format!("initial values cannot be calculated: {e}"))?;
            self.preview = Some(preview);
        }
        match &self.preview {
            Some(preview) => Ok(preview),
            None => Err("internal error: no initialization preview".into()),
        }
    }

    /// Reads values into `out` (as long as `vrs`); on an error `out` is left untouched.
    /// Nothing is allocated for up to [`GET_BATCH`] values.
    #[inline(always)]
    pub(crate) fn get<T: Copy + Default>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        wanted: VarType,
        convert: impl Fn(Value) -> T,
    ) -> Result<(), String> {
        // One value outside initialization mode (the master's usual call): inline.
        if let ([vr], [slot]) = (vrs, &mut *out) {
            if self.core.mode != Mode::InitializationMode {
                if let Some(access) = self.access.get(*vr as usize) {
                    if access.var_type == Some(wanted) {
                        *slot = convert(Self::read(&self.core.model, *vr, wanted)?);
                        return Ok(());
                    }
                }
            }
        }
        self.get_many(vrs, out, wanted, convert)
    }

    #[inline(always)]
    fn read(model: &M, vr: u32, wanted: VarType) -> Result<Value, String> {
        Ok(match wanted {
            VarType::Real => Value::Real(model.get_real(vr)?),
            VarType::Integer => Value::Integer(model.get_integer(vr)?),
            VarType::Boolean => Value::Boolean(model.get_boolean(vr)?),
        })
    }

    #[inline(never)]
    fn get_many<T: Copy + Default>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        wanted: VarType,
        convert: impl Fn(Value) -> T,
    ) -> Result<(), String> {
        for &vr in vrs {
            Self::lookup(vr, wanted)?;
        }
        let model = self.readable_model()?;
        let read = |vr: u32| -> Result<T, String> { Ok(convert(Self::read(model, vr, wanted)?)) };
        // Staged so that a failing getter leaves the host's buffer as it was.
        if vrs.len() <= GET_BATCH {
            let mut staged = [T::default(); GET_BATCH];
            for (slot, &vr) in staged.iter_mut().zip(vrs) {
                *slot = read(vr)?;
            }
            for (slot, value) in out.iter_mut().zip(staged) {
                *slot = value;
            }
        } else {
            let staged = vrs
                .iter()
                .map(|&vr| read(vr))
                .collect::<Result<Vec<T>, _>>()?;
            for (slot, value) in out.iter_mut().zip(staged) {
                *slot = value;
            }
        }
        Ok(())
    }

    pub(crate) fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), String> {
        if !start_time.is_finite() {
            return Err(format!("startTime {start_time} is not a finite number"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return Err(format!(
                    "stopTime {stop} must be a finite number not before startTime {start_time}"
                ));
            }
        }
        self.core.start_time = start_time;
        self.core.stop_time = stop_time;
        self.core.time = start_time;
        self.core.last_successful_time = start_time;
        Ok(())
    }

    pub(crate) fn enter_initialization(&mut self) {
        self.core.mode = Mode::InitializationMode;
        self.core.time = self.core.start_time;
        self.preview = None;
    }

    pub(crate) fn exit_initialization(&mut self) -> Result<(), String> {
        self.core.model.exit_initialization(self.core.start_time)?;
        self.preview = None;
        self.core.mode = Mode::StepComplete;
        self.core.time = self.core.start_time;
        self.core.last_successful_time = self.core.start_time;
        Ok(())
    }

    #[inline]
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let expected = self.core.time;
        let tolerance = TIME_TOLERANCE * larger(expected.abs(), h);
        // One branch on the usual path; the cold function says which check failed. Comparisons
        // are false for NaN, and with h finite the tolerance is finite, so the last test also
        // rejects a non-finite t. Non-short-circuit `&`: a few compares are cheaper than the
        // branches. h·0 is 0 exactly for finite h (NaN otherwise): written so because LLVM turns
        // `h > 0.0 && h.is_finite()` into a ~16-instruction bitwise float classification.
        let step_ok = (h > 0.0) & (h * 0.0 == 0.0) & ((t - expected).abs() <= tolerance);
        let within_stop = match self.core.stop_time {
            Some(stop) => t + h <= stop + TIME_TOLERANCE * larger(stop.abs(), h),
            None => true,
        };
        if !(step_ok & within_stop) {
            return Err(self.step_rejected(t, h));
        }
        self.core.model.do_step(t, h)?;
        self.core.time = t + h;
        self.core.last_successful_time = self.core.time;
        Ok(())
    }

    /// The message for a rejected doStep, in the order the checks are documented.
    #[cold]
    #[inline(never)]
    fn step_rejected(&self, t: f64, h: f64) -> String {
        if !(h.is_finite() && h > 0.0) {
            return format!("communicationStepSize h = {h} must be a finite number > 0");
        }
        if !t.is_finite() {
            return format!("currentCommunicationPoint {t} is not a finite number");
        }
        let expected = self.core.time;
        let tolerance = TIME_TOLERANCE * expected.abs().max(h);
        if (t - expected).abs() > tolerance {
            return format!(
                "currentCommunicationPoint {t} does not continue the previous step, which ended at {expected} (tolerance {tolerance:e})"
            );
        }
        let stop = self.core.stop_time.unwrap_or(f64::NAN);
        format!(
            "the step to {} goes beyond stopTime {stop} of fmi2SetupExperiment",
            t + h
        )
    }

    pub(crate) fn reset(&mut self) -> Result<(), String> {
        self.core = Self::fresh_core(0.0)?;
        self.preview = None;
        Ok(())
    }

    pub(crate) fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        let mut indices = Vec::with_capacity(names.len());
        for name in names {
            let index = LOG_CATEGORIES
                .iter()
                .position(|(n, _)| n == name)
                .ok_or_else(|| {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    format!(
                        "unknown log category `{name}` (known: {})",
                        known.join(", ")
                    )
                })?;
            indices.push(index);
        }
        if indices.is_empty() {
            self.categories = [on; LOG_CATEGORIES.len()];
        } else {
            for i in indices {
                self.categories[i] = on;
            }
        }
        self.logging_on = self.categories.iter().any(|&c| c);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast path's table against the cells of FMI 2.0.4 section 4.2.4 for each kind of
    /// variable, with gaps in the numbering and out-of-order entries.
    #[test]
    fn access_table_matches_the_standards_settable_cells() {
        let variables = [
            Variable::real_input(5, "in", None, 0.0),
            Variable::real_output(0, "out", None, Variability::Continuous),
            Variable::real_parameter(2, "p", None, 1.0),
            Variable::real_calculated_parameter(3, "cp", None),
            Variable::integer_parameter(7, "n", 1),
            Variable::boolean_parameter(9, "flag", false),
        ];
        let table = access_table(&variables);
        assert_eq!(table.len(), 10);
        let all =
            Mode::Instantiated.bit() | Mode::InitializationMode.bit() | Mode::StepComplete.bit();
        let before_step = Mode::Instantiated.bit() | Mode::InitializationMode.bit();
        let expected: [(usize, Option<VarType>, u16); 10] = [
            (0, Some(VarType::Real), 0),
            (1, None, 0),
            (2, Some(VarType::Real), before_step),
            (3, Some(VarType::Real), 0),
            (4, None, 0),
            (5, Some(VarType::Real), all),
            (6, None, 0),
            (7, Some(VarType::Integer), before_step),
            (8, None, 0),
            (9, Some(VarType::Boolean), before_step),
        ];
        for (vr, var_type, settable_in) in expected {
            assert_eq!(table[vr].var_type, var_type, "vr {vr}");
            assert_eq!(table[vr].settable_in, settable_in, "vr {vr}");
        }
    }

    #[test]
    fn sparse_numbering_gets_no_fast_path_table() {
        let variables = [
            Variable::real_input(0, "in", None, 0.0),
            Variable::real_input(1_000_000, "far", None, 0.0),
        ];
        assert!(access_table(&variables).is_empty());
        assert!(access_table(&[]).is_empty());
    }
}
