//! One FMU instance of either FMI version: the model, the layer's own state (state machine,
//! time, logging) and the semantic checks of every call, in safe Rust on slices. The version
//! front ends (`fmi2`, `fmi3`) turn C arguments into these calls.

// The C boundary: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

use std::ffi::{c_void, CStr, CString};

use fmi_abi::KnownStatus;

use crate::log_categories::{self, LogSwitches};
use crate::version::{FmiVersion, LogText};
use crate::{Initial, Model, ModelError, Phase, Status, Value, VarType, Variable};

/// Relative tolerance for `currentCommunicationPoint` against the end of the previous step:
/// |t − t_end| ≤ 1e-9 · max(|t_end|, h).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Get calls with at most this many value references stage their values on the stack.
const GET_BATCH: usize = 8;

/// What an FMU state captures: the model, the state machine's state and the times.
#[derive(Debug, Clone)]
pub struct Core<M, V: FmiVersion> {
    pub(crate) model: M,
    pub(crate) state: V::State,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    /// The end of the last successful step (the start time before the first).
    pub(crate) time: f64,
}

/// One instance; its address is the `fmi2Component` or `fmi3Instance` (registered in
/// [`crate::barrier`]'s registry under the model and the version).
pub struct Instance<M: Model, V: FmiVersion> {
    pub(crate) name: CString,
    pub(crate) logger: Option<V::Logger>,
    pub(crate) environment: *mut c_void,
    /// The log categories on (loggingOn at instantiation, then SetDebugLogging).
    pub(crate) categories: LogSwitches,
    /// The GUID or instantiationToken the instance was created with (binds its FMU states).
    pub(crate) token: String,
    pub(crate) core: Core<M, V>,
    /// In initialization mode: the model as it would be after exit, for gets of calculated
    /// values; computed on the first such get, dropped on every set.
    pub(crate) preview: Option<M>,
    /// Set after a call returned Fatal: only FreeInstance is possible then.
    pub(crate) fatal: bool,
    /// [`Access`] of every value reference, indexed by value reference: built once at
    /// instantiation so that a one-value get/set checks type and state with two compares.
    access: Box<[Access]>,
    /// Addresses of the FMU states this instance allocated and the host has not freed: freed
    /// with the instance, as the standards' FreeInstance frees everything the instance holds.
    pub(crate) owned_states: std::cell::RefCell<Vec<usize>>,
}

/// What the get/set paths need to know about a value reference, precomputed from the variable
/// table with the rules the checked path applies ([`Variable::settable_in`]).
#[derive(Debug, Clone, Copy)]
struct Access {
    var_type: VarType,
    /// Bit `V::bit(state)` set when the variable may be set in that state.
    settable_in: u16,
    /// In initialization mode its value is computed by initialization (initial approx or
    /// calculated), so a get reads the preview; inputs and exact values are read as set.
    calculated: bool,
}

/// The access table of `variables` (value reference = position, as the derive numbers them):
/// a variable is settable in the states of the phases it may be set in (FMI 2.0.4 section
/// 4.2.4; FMI 3.0 has the same rules for the states this layer enters).
fn access_table<V: FmiVersion>(variables: &[Variable]) -> Box<[Access]> {
    variables
        .iter()
        .map(|var| Access {
            var_type: var.var_type,
            settable_in: [
                (V::INSTANTIATED, Phase::Instantiated),
                (V::INITIALIZATION, Phase::Initialization),
                (V::STEPPING, Phase::Stepping),
            ]
            .into_iter()
            .filter(|&(_, phase)| var.settable_in(phase))
            .fold(0, |bits, (state, _)| bits | V::bit(state)),
            calculated: var.causality != crate::Causality::Input
                && matches!(
                    var.effective_initial(),
                    Some(Initial::Approx | Initial::Calculated)
                ),
        })
        .collect()
}

/// Turns text into a C string, replacing interior NULs (the message must reach the host).
pub(crate) fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "?")).unwrap_or_default()
}

/// Calls the host's logger, if any, with a finished message.
///
/// # Safety
/// `logger` is the host's valid callback for `environment` (or None).
pub(crate) unsafe fn log_to<V: FmiVersion>(
    logger: Option<V::Logger>,
    environment: *mut c_void,
    instance: &CStr,
    status: KnownStatus,
    category: usize,
    message: &str,
) {
    if let Some(logger) = logger {
        let message = c_text(message);
        // SAFETY: the caller's contract; every text is NUL-terminated and outlives the call.
        unsafe {
            V::call_logger(
                logger,
                environment,
                V::status(status),
                LogText {
                    instance,
                    category: log_categories::C_NAMES[category],
                    message: &message,
                },
            )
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

impl<M: Model, V: FmiVersion> Instance<M, V> {
    /// A new instance in the instantiated state with every start value applied.
    pub(crate) fn new(
        name: CString,
        logger: Option<V::Logger>,
        environment: *mut c_void,
        logging_on: bool,
        token: String,
    ) -> Result<Self, ModelError> {
        Ok(Instance {
            name,
            logger,
            environment,
            categories: LogSwitches::all(logging_on),
            token,
            core: Self::fresh_core()?,
            preview: None,
            fatal: false,
            access: access_table::<V>(M::VARIABLES),
            owned_states: Default::default(),
        })
    }

    /// A fresh model with every start value of the table applied.
    fn fresh_core() -> Result<Core<M, V>, ModelError> {
        let model = crate::model::with_start_values::<M>()?;
        Ok(Core {
            model,
            state: V::INSTANTIATED,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
        })
    }

    /// The value reference of `time` (after the model's variables), where the version has it.
    #[inline(always)]
    fn is_time(vr: u32) -> bool {
        V::TIME_VARIABLE && vr as usize == M::VARIABLES.len()
    }

    pub(crate) fn log(&self, status: KnownStatus, category: usize, message: &str) {
        // Errors are always reported (the standards ask for it whenever a logger exists).
        if category == log_categories::ERROR || self.categories.is_on(category) {
            // SAFETY: the logger and environment were handed in by the host at instantiation
            // for this instance.
            unsafe {
                log_to::<V>(
                    self.logger,
                    self.environment,
                    &self.name,
                    status,
                    category,
                    message,
                )
            }
        }
    }

    /// Logs a call if `logCalls` is on; `describe` runs only then.
    #[inline(always)]
    pub(crate) fn log_call(&self, describe: impl FnOnce() -> String) {
        // One load per call.
        if self.categories.is_on(log_categories::CALLS) {
            self.log_call_now(describe);
        }
    }

    #[cold]
    #[inline(never)]
    fn log_call_now(&self, describe: impl FnOnce() -> String) {
        self.log(KnownStatus::OK, log_categories::CALLS, &describe());
    }

    /// Logs a discard and returns its status (the state does not change).
    pub(crate) fn discard(&self, message: &str) -> KnownStatus {
        self.log(KnownStatus::Discard, log_categories::WARNING, message);
        KnownStatus::Discard
    }

    /// Enters the state a failure's status asks for, then logs it and returns the status:
    /// Warning and Discard leave the state as it is (a discarded step has already moved on,
    /// see [`Instance::do_step`]); Error enters the version's error state; after Fatal only
    /// freeing is possible. The state changes before the log call, so a logger that calls
    /// back sees the instance as the status describes.
    pub(crate) fn fail(&mut self, error: &ModelError) -> KnownStatus {
        let (status, category) = match error.status {
            Status::Warning => (KnownStatus::Warning, log_categories::WARNING),
            Status::Discard => (KnownStatus::Discard, log_categories::WARNING),
            Status::Error => {
                self.core.state = V::after_error(self.core.state);
                self.preview = None;
                (KnownStatus::Error, log_categories::ERROR)
            }
            Status::Fatal => {
                self.fatal = true;
                (KnownStatus::Fatal, log_categories::ERROR)
            }
        };
        self.log(status, category, &error.message);
        status
    }

    /// The variable with value reference `vr`, checked to be of type `wanted`.
    #[inline]
    fn lookup(vr: u32, wanted: VarType) -> Result<&'static Variable, ModelError> {
        match M::variable(vr) {
            Some(var) if var.var_type == wanted => Ok(var),
            _ => Err(Self::not_of_type(vr, wanted)),
        }
    }

    #[cold]
    fn not_of_type(vr: u32, wanted: VarType) -> ModelError {
        ModelError::error(match Self::what_is(vr) {
            Some(what) => format!(
                "value reference {vr} is {what}, not a {} one",
                V::type_name(wanted)
            ),
            None => format!("unknown value reference {vr}"),
        })
    }

    /// The variable `vr` names, for messages ("`x`, a Float64 variable"); `None` if unknown.
    pub(crate) fn what_is(vr: u32) -> Option<String> {
        let (name, var_type) = match M::variable(vr) {
            Some(var) => (var.name, var.var_type),
            None if Self::is_time(vr) => ("time", VarType::Real),
            None => return None,
        };
        Some(format!("`{name}`, a {} variable", V::type_name(var_type)))
    }

    /// One value set when every check passes without a word to say (known, of the wanted
    /// type, settable in this state, finite, and the model's `check_set` content): stored, and
    /// Some. None, with nothing changed, for anything else: [`Instance::set`] then does the
    /// set with its messages.
    #[inline(always)]
    pub(crate) fn set_fast(&mut self, vr: u32, value: Value, wanted: VarType) -> Option<()> {
        let access = self.access.get(vr as usize)?;
        if access.var_type != wanted
            || access.settable_in & V::bit(self.core.state) == 0
            || !value.is_finite()
        {
            return None;
        }
        let var = &M::VARIABLES[vr as usize];
        // The model's own check may panic; the derive's setter only stores a field, and
        // refuses before it stores anything.
        let model = &mut self.core.model;
        if !crate::barrier::caught(|| model.check_set(var, value).is_ok())?
            || !model.set_value(vr, value)
        {
            return None;
        }
        if self.preview.is_some() {
            self.preview = None;
        }
        Some(())
    }

    #[inline]
    fn apply(&mut self, var: &Variable, value: Value) -> Result<(), ModelError> {
        if self.core.model.set_value(var.value_reference, value) {
            Ok(())
        } else {
            Err(ModelError::fatal(format!(
                "internal error: `{}` has no setter for a {} value",
                var.name,
                V::type_name(value.var_type())
            )))
        }
    }

    /// Sets values after checking every one (so a rejected call changes nothing; a model's
    /// warning from [`Model::check_set`] is returned after all values are stored). `convert`
    /// turns the C values into [`Value`]s; nothing is allocated. (The master's usual calls
    /// take [`Instance::set_fast`] first.)
    #[inline(never)]
    pub(crate) fn set<T: Copy>(
        &mut self,
        vrs: &[u32],
        given: &[T],
        wanted: VarType,
        convert: impl Fn(T) -> Value,
    ) -> Result<(), ModelError> {
        let state = self.core.state;
        let mut warning = None;
        for (&vr, &raw) in vrs.iter().zip(given) {
            if Self::is_time(vr) && wanted == VarType::Real {
                return Err(ModelError::error(format!(
                    "`time` (value reference {vr}) is the independent variable and cannot be set"
                )));
            }
            let var = Self::lookup(vr, wanted)?;
            if self.access[vr as usize].settable_in & V::bit(state) == 0 {
                return Err(ModelError::error(format!(
                    "`{}` (value reference {vr}, causality {}, variability {}) cannot be set in state {state:?}",
                    var.name, var.causality, var.variability
                )));
            }
            let value = convert(raw);
            if !value.is_finite() {
                return Err(ModelError::error(format!(
                    "value {value} for `{}` (value reference {vr}) is not a finite number",
                    var.name
                )));
            }
            match self.core.model.check_set(var, value) {
                Ok(()) => {}
                Err(e) if e.status == Status::Warning => warning = Some(e),
                Err(e) => return Err(e),
            }
        }
        for (&vr, &raw) in vrs.iter().zip(given) {
            self.apply(&M::VARIABLES[vr as usize], convert(raw))?;
        }
        if !vrs.is_empty() {
            self.preview = None;
        }
        warning.map_or(Ok(()), Err)
    }

    /// In initialization mode, the model as initialised from the values set so far (kept in
    /// `preview`), computed once until the next set. A model that cannot be initialised from them yet (a
    /// half-edited set of parameters) makes the get Discard: the host may set more and ask
    /// again, and the instance stays as it is.
    #[cold]
    #[inline(never)]
    fn preview_model(&mut self) -> Result<(), ModelError> {
        if self.preview.is_some() {
            return Ok(());
        }
        let mut preview = self.core.model.clone();
        match preview.exit_initialization(self.core.start_time) {
            Err(e) if e.status != Status::Warning => {
                let status = match e.status {
                    Status::Fatal => Status::Fatal,
                    _ => Status::Discard,
                };
                return Err(ModelError::new(
                    status,
                    format!("calculated values cannot be computed from the values set so far: {e}"),
                ));
            }
            _ => self.preview = Some(preview),
        }
        Ok(())
    }

    /// Up to [`GET_BATCH`] values outside initialization mode, every one known and of the
    /// wanted type (the master's usual call): read straight from the model, and Some. None,
    /// with `out` untouched, for anything else ([`Instance::get`] says why). The derive's
    /// getters only read a field, so nothing here can unwind.
    #[inline(always)]
    pub(crate) fn get_fast<T: Copy + Default>(
        &self,
        vrs: &[u32],
        out: &mut [T],
        wanted: VarType,
        convert: impl Fn(Value) -> T,
    ) -> Option<()> {
        if self.core.state == V::INITIALIZATION {
            return None;
        }
        if let ([vr], [slot]) = (vrs, &mut *out) {
            *slot = convert(self.read_fast(*vr, wanted)?);
            return Some(());
        }
        if vrs.len() > GET_BATCH || vrs.len() != out.len() {
            return None;
        }
        // Staged, so that a value that cannot be read leaves the buffer as it was.
        let mut staged = [T::default(); GET_BATCH];
        for (slot, &vr) in staged.iter_mut().zip(vrs) {
            *slot = convert(self.read_fast(vr, wanted)?);
        }
        for (slot, value) in out.iter_mut().zip(staged) {
            *slot = value;
        }
        Some(())
    }

    /// The value of `vr` if it is known and of type `wanted`.
    #[inline(always)]
    fn read_fast(&self, vr: u32, wanted: VarType) -> Option<Value> {
        match self.access.get(vr as usize) {
            Some(access) if access.var_type == wanted => self.core.model.get_value(vr, wanted),
            _ => None,
        }
    }

    #[cold]
    fn no_getter(vr: u32, wanted: VarType) -> ModelError {
        ModelError::fatal(format!(
            "internal error: value reference {vr} has no {} getter",
            V::type_name(wanted)
        ))
    }

    /// Reads values into `out` (as long as `vrs`); on an error `out` is left untouched.
    /// Nothing is allocated for up to [`GET_BATCH`] values. (The master's usual calls take
    /// [`Instance::get_fast`] first.)
    #[inline(never)]
    pub(crate) fn get<T: Copy + Default>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        wanted: VarType,
        convert: impl Fn(Value) -> T,
    ) -> Result<(), ModelError> {
        let mut needs_preview = false;
        for &vr in vrs {
            if Self::is_time(vr) && wanted == VarType::Real {
                continue;
            }
            Self::lookup(vr, wanted)?;
            needs_preview |= self.access[vr as usize].calculated;
        }
        let initializing = self.core.state == V::INITIALIZATION;
        if initializing && needs_preview {
            self.preview_model()?;
        }
        let time = self.core.time;
        let (model, preview) = (&self.core.model, self.preview.as_ref());
        let access = &self.access;
        let read = |vr: u32| -> Result<T, ModelError> {
            if Self::is_time(vr) {
                return Ok(convert(Value::Real(time)));
            }
            let source = match preview {
                Some(preview) if initializing && access[vr as usize].calculated => preview,
                _ => model,
            };
            let value = source.get_value(vr, wanted);
            Ok(convert(value.ok_or_else(|| Self::no_getter(vr, wanted))?))
        };
        // Staged so that a failing getter leaves the host's buffer as it was.
        if vrs.len() <= GET_BATCH {
            let mut staged = [T::default(); GET_BATCH];
            for (slot, &vr) in staged.iter_mut().zip(vrs) {
                *slot = read(vr)?;
            }
            out.copy_from_slice(&staged[..vrs.len()]);
        } else {
            let staged = vrs
                .iter()
                .map(|&vr| read(vr))
                .collect::<Result<Vec<T>, _>>()?;
            out.copy_from_slice(&staged);
        }
        Ok(())
    }

    /// The start and stop time and the tolerance of the experiment (FMI 2.0's SetupExperiment,
    /// FMI 3.0's EnterInitializationMode); the tolerance goes to the model
    /// ([`Model::set_experiment_tolerance`]).
    pub(crate) fn set_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), ModelError> {
        if !start_time.is_finite() {
            return Err(ModelError::error(format!(
                "startTime {start_time} is not a finite number"
            )));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return Err(ModelError::error(format!(
                    "stopTime {stop} must be a finite number not before startTime {start_time}"
                )));
            }
        }
        if let Some(tolerance) = tolerance {
            self.core.model.set_experiment_tolerance(tolerance)?;
        }
        self.core.start_time = start_time;
        self.core.stop_time = stop_time;
        self.core.time = start_time;
        Ok(())
    }

    pub(crate) fn enter_initialization(&mut self) {
        self.core.state = V::INITIALIZATION;
        self.core.time = self.core.start_time;
        self.preview = None;
    }

    /// Leaves initialization for stepping; a model's warning is returned after the state
    /// changed.
    pub(crate) fn exit_initialization(&mut self) -> Result<(), ModelError> {
        let outcome = self.core.model.exit_initialization(self.core.start_time);
        if outcome.as_ref().is_err_and(|e| e.status != Status::Warning) {
            return outcome;
        }
        self.preview = None;
        self.core.state = V::STEPPING;
        self.core.time = self.core.start_time;
        outcome
    }

    /// One communication step over (t, t + h]; a model's warning is returned after the time
    /// advanced; a discarded step leaves the time and enters the version's state for it.
    #[inline]
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<(), ModelError> {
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
            return Err(ModelError::error(self.step_rejected(t, h)));
        }
        match self.core.model.do_step(t, h) {
            Ok(()) => {
                self.core.time = t + h;
                Ok(())
            }
            Err(e) => self.step_not_ok(e, t + h),
        }
    }

    /// A step the model answered with `e`: a warning's step is taken (the time advances to
    /// `end`), a discarded one enters the version's state for it.
    #[cold]
    #[inline(never)]
    fn step_not_ok(&mut self, e: ModelError, end: f64) -> Result<(), ModelError> {
        match e.status {
            Status::Warning => self.core.time = end,
            Status::Discard => self.core.state = V::after_discarded_step(self.core.state),
            Status::Error | Status::Fatal => {}
        }
        Err(e)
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
            "the step to {} goes beyond stopTime {stop} of {}",
            t + h,
            V::c_name(V::SET_EXPERIMENT)
        )
    }

    pub(crate) fn terminate(&mut self) {
        self.core.state = V::TERMINATED;
    }

    pub(crate) fn reset(&mut self) -> Result<(), ModelError> {
        self.core = Self::fresh_core()?;
        self.preview = None;
        Ok(())
    }

    pub(crate) fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        self.categories.set(on, names)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::Fmi2;
    use crate::Variables;
    use fmi_abi::fmi2::state_machine::Mode;

    /// One variable of each kind whose settability differs.
    #[derive(crate::Variables)]
    #[allow(dead_code)]
    struct Cells {
        #[variable(causality = output)]
        out: f64,
        #[variable(causality = parameter, start = 1.0)]
        p: f64,
        #[variable(causality = calculated_parameter)]
        cp: f64,
        #[variable(causality = input, start = 0.0)]
        input: f64,
        #[variable(causality = parameter, variability = tunable, start = 1.0)]
        tunable: f64,
        #[variable(causality = parameter, start = 1)]
        n: i32,
        #[variable(causality = parameter, start = false)]
        flag: bool,
    }

    /// The fast path's table against the cells of FMI 2.0.4 section 4.2.4 for each kind of
    /// variable, and which values initialization computes.
    #[test]
    fn access_table_matches_the_standards_settable_cells() {
        let table = access_table::<Fmi2>(Cells::VARIABLES);
        assert_eq!(table.len(), 7);
        let all =
            Mode::Instantiated.bit() | Mode::InitializationMode.bit() | Mode::StepComplete.bit();
        let before_step = Mode::Instantiated.bit() | Mode::InitializationMode.bit();
        let expected: [(u32, VarType, u16, bool); 7] = [
            (vr::OUT, VarType::Real, 0, true),
            (vr::P, VarType::Real, before_step, false),
            (vr::CP, VarType::Real, 0, true),
            (vr::INPUT, VarType::Real, all, false),
            (vr::TUNABLE, VarType::Real, all, false),
            (vr::N, VarType::Integer, before_step, false),
            (vr::FLAG, VarType::Boolean, before_step, false),
        ];
        for (vr, var_type, settable_in, calculated) in expected {
            let entry = table[vr as usize];
            assert_eq!(entry.var_type, var_type, "vr {vr}");
            assert_eq!(entry.settable_in, settable_in, "vr {vr}");
            assert_eq!(entry.calculated, calculated, "vr {vr}");
        }
    }
}
