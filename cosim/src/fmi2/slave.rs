//! The FMU importer: a `.fmu` archive extracted safely into a private temporary folder, its
//! `modelDescription.xml` read with the `model-description` crate, its binary loaded with
//! `libloading` (all 34 FMI 2.0 common and co-simulation functions resolved up front, as FMPy
//! does) and instantiated; [`FmuSlave`] then implements [`Slave`] over the C API.
//!
//! Every load error names the `.fmu` file. The FMU's log messages reach the user on stderr as
//! `[component] level: category: message` when their level is enabled (see [`LogLevel`]); the
//! last few are kept regardless and attached to the error of a failing call.
//!
//! Dropping an [`FmuSlave`] terminates an initialized instance (unless it failed), frees it,
//! unloads the library and deletes the extracted files, in that order.

use std::collections::VecDeque;
use std::ffi::{CStr, CString};
use std::io::Write;
use std::os::raw::{c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Mutex;

use fmi2_abi::host::{host_logger, lossy_string, LogSink};
use fmi2_abi::*;
use model_description::ModelDescription;

use crate::archive::extract_safely;
use crate::{Error, LogLevel, Result, Slave};

/// How many of an FMU's last log messages an error carries.
const KEPT_LOG_LINES: usize = 4;

/// The FMI 2.0 platform folder of this build.
pub const PLATFORM: &str = if cfg!(target_os = "linux") {
    "linux64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "win64"
};

/// The binary's file extension on this platform.
const LIBRARY_EXTENSION: &str = std::env::consts::DLL_EXTENSION;

/// The environment handed to the FMU as `componentEnvironment`: the [`LogSink`] must come first.
#[repr(C)]
struct LogEnvironment {
    sink: LogSink,
    component: String,
    level: AtomicU8,
    recent: Mutex<VecDeque<String>>,
}

fn level_code(level: LogLevel) -> u8 {
    level as u8
}

unsafe extern "C" fn receive_log(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into the FMU's C frames.
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        let env = &*(env as *const LogEnvironment);
        let category = lossy_string(category);
        let message = lossy_string(message);
        let level = LogLevel::of_message(status, &category);
        if level_code(level) <= env.level.load(Ordering::Relaxed) {
            let _ = writeln!(
                std::io::stderr(),
                "[{}] {}: {}: {}",
                env.component,
                level.as_str(),
                category,
                message
            );
        }
        if let Ok(mut recent) = env.recent.lock() {
            if recent.len() == KEPT_LOG_LINES {
                recent.pop_front();
            }
            recent.push_back(format!("{category}: {message}"));
        }
    });
}

extern "C" {
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(obj: *mut c_void);
}

unsafe extern "C" fn allocate_memory(nobj: usize, size: usize) -> *mut c_void {
    calloc(nobj, size)
}

unsafe extern "C" fn free_memory(obj: *mut c_void) {
    free(obj)
}

/// The 34 functions, resolved at load.
#[allow(dead_code)] // every symbol is resolved (a missing one fails the load), not all are called
struct Api {
    get_types_platform: fmi2GetTypesPlatformTYPE,
    get_version: fmi2GetVersionTYPE,
    set_debug_logging: fmi2SetDebugLoggingTYPE,
    instantiate: fmi2InstantiateTYPE,
    free_instance: fmi2FreeInstanceTYPE,
    setup_experiment: fmi2SetupExperimentTYPE,
    enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    terminate: fmi2TerminateTYPE,
    reset: fmi2ResetTYPE,
    get_real: fmi2GetRealTYPE,
    get_integer: fmi2GetIntegerTYPE,
    get_boolean: fmi2GetBooleanTYPE,
    get_string: fmi2GetStringTYPE,
    set_real: fmi2SetRealTYPE,
    set_integer: fmi2SetIntegerTYPE,
    set_boolean: fmi2SetBooleanTYPE,
    set_string: fmi2SetStringTYPE,
    get_fmu_state: fmi2GetFMUstateTYPE,
    set_fmu_state: fmi2SetFMUstateTYPE,
    free_fmu_state: fmi2FreeFMUstateTYPE,
    serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    de_serialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
    get_directional_derivative: fmi2GetDirectionalDerivativeTYPE,
    set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE,
    get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE,
    do_step: fmi2DoStepTYPE,
    cancel_step: fmi2CancelStepTYPE,
    get_status: fmi2GetStatusTYPE,
    get_real_status: fmi2GetRealStatusTYPE,
    get_integer_status: fmi2GetIntegerStatusTYPE,
    get_boolean_status: fmi2GetBooleanStatusTYPE,
    get_string_status: fmi2GetStringStatusTYPE,
}

impl Api {
    /// Resolves every function; `Err(name)` for the first one missing.
    unsafe fn resolve(library: &libloading::Library) -> std::result::Result<Api, String> {
        macro_rules! sym {
            ($name:literal) => {
                *library
                    .get(concat!($name, "\0").as_bytes())
                    .map_err(|_| $name.to_string())?
            };
        }
        Ok(Api {
            get_types_platform: sym!("fmi2GetTypesPlatform"),
            get_version: sym!("fmi2GetVersion"),
            set_debug_logging: sym!("fmi2SetDebugLogging"),
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            setup_experiment: sym!("fmi2SetupExperiment"),
            enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
            terminate: sym!("fmi2Terminate"),
            reset: sym!("fmi2Reset"),
            get_real: sym!("fmi2GetReal"),
            get_integer: sym!("fmi2GetInteger"),
            get_boolean: sym!("fmi2GetBoolean"),
            get_string: sym!("fmi2GetString"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            set_boolean: sym!("fmi2SetBoolean"),
            set_string: sym!("fmi2SetString"),
            get_fmu_state: sym!("fmi2GetFMUstate"),
            set_fmu_state: sym!("fmi2SetFMUstate"),
            free_fmu_state: sym!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: sym!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: sym!("fmi2SerializeFMUstate"),
            de_serialize_fmu_state: sym!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: sym!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
            do_step: sym!("fmi2DoStep"),
            cancel_step: sym!("fmi2CancelStep"),
            get_status: sym!("fmi2GetStatus"),
            get_real_status: sym!("fmi2GetRealStatus"),
            get_integer_status: sym!("fmi2GetIntegerStatus"),
            get_boolean_status: sym!("fmi2GetBooleanStatus"),
            get_string_status: sym!("fmi2GetStringStatus"),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    /// A call returned fmi2Error/fmi2Fatal: only reset or free are allowed.
    Failed,
}

/// An instantiated FMU (see the module docs).
pub struct FmuSlave {
    instance: fmi2Component,
    api: Api,
    phase: Phase,
    time: f64,
    name: String,
    path: PathBuf,
    description: ModelDescription,
    booleans: Vec<fmi2Boolean>,
    // Kept alive while the instance exists; dropped in this order after `Drop::drop`.
    _callbacks: Box<fmi2CallbackFunctions>,
    environment: Box<LogEnvironment>,
    _library: libloading::Library,
    _folder: tempfile::TempDir,
}

/// Percent-encodes a path into a `file://` URI (RFC 3986 unreserved characters and `/` kept).
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for byte in path.to_string_lossy().bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

/// Which categories to enable for a level: the FMU's declared categories filtered by name.
fn categories_for(description: &ModelDescription, level: LogLevel) -> Vec<String> {
    description
        .log_categories
        .iter()
        .map(|c| c.name.clone())
        .filter(|name| {
            let lower = name.to_ascii_lowercase();
            match level {
                LogLevel::Error => lower.contains("error"),
                LogLevel::Warning => {
                    lower.contains("error")
                        || lower.contains("warning")
                        || lower.contains("discard")
                }
                LogLevel::Info => !lower.contains("call") && !lower.contains("debug"),
                LogLevel::Debug => true,
            }
        })
        .collect()
}

impl FmuSlave {
    /// Loads the FMU at `path` and instantiates it as `instance_name` for co-simulation.
    pub fn load(path: &Path, instance_name: &str, level: LogLevel) -> Result<FmuSlave> {
        let fail = |message: String| Error::fmu(path, message);
        if !path.is_file() {
            return Err(fail("no such FMU file".to_string()));
        }
        let folder = tempfile::Builder::new()
            .prefix("cosim-fmu-")
            .tempdir()
            .map_err(|e| fail(format!("cannot create a temporary folder: {e}")))?;
        extract_safely(path, folder.path()).map_err(|e| fail(e.to_string()))?;
        let xml_path = folder.path().join("modelDescription.xml");
        let bytes = std::fs::read(&xml_path)
            .map_err(|_| fail("the archive has no modelDescription.xml".to_string()))?;
        let description = ModelDescription::from_xml_bytes(&bytes)
            .map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
        if description.fmi_version != "2.0" {
            return Err(fail(format!(
                "modelDescription.xml: fmiVersion \"{}\" is not 2.0",
                description.fmi_version
            )));
        }
        let identifier = description
            .co_simulation_model_identifier()
            .ok_or_else(|| {
                fail("modelDescription.xml: the FMU does not support co-simulation".to_string())
            })?
            .to_string();
        let relative = format!("binaries/{PLATFORM}/{identifier}.{LIBRARY_EXTENSION}");
        let binary = folder.path().join(&relative);
        if !binary.is_file() {
            return Err(fail(format!(
                "no binary for this platform: {relative} is missing"
            )));
        }
        // SAFETY: loading a library runs its initialisers; an FMU binary is trusted code.
        let library = unsafe { libloading::Library::new(&binary) }
            .map_err(|e| fail(format!("cannot load {relative}: {e}")))?;
        // SAFETY: the symbols are given the FMI 2.0 signatures of fmi2FunctionTypes.h.
        let api = unsafe { Api::resolve(&library) }
            .map_err(|name| fail(format!("{relative} lacks the function {name}")))?;
        // SAFETY: both return static strings per the standard; NULL is checked.
        let platform = unsafe { c_str_or_empty((api.get_types_platform)()) };
        if platform != FMI2_TYPES_PLATFORM {
            return Err(fail(format!(
                "{relative}: fmi2GetTypesPlatform is \"{platform}\", expected \"{FMI2_TYPES_PLATFORM}\""
            )));
        }
        let version = unsafe { c_str_or_empty((api.get_version)()) };
        if version != FMI2_VERSION {
            return Err(fail(format!(
                "{relative}: fmi2GetVersion is \"{version}\", expected \"{FMI2_VERSION}\""
            )));
        }
        let mut environment = Box::new(LogEnvironment {
            sink: LogSink {
                sink: Some(receive_log),
            },
            component: instance_name.to_string(),
            level: AtomicU8::new(level_code(level)),
            recent: Mutex::new(VecDeque::new()),
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(host_logger()),
            allocateMemory: Some(allocate_memory),
            freeMemory: Some(free_memory),
            stepFinished: None,
            componentEnvironment: environment.as_mut() as *mut LogEnvironment as *mut c_void,
        });
        let c_name = CString::new(instance_name)
            .map_err(|_| fail("the instance name contains a NUL byte".to_string()))?;
        let c_guid = CString::new(description.guid.clone())
            .map_err(|_| fail("the GUID contains a NUL byte".to_string()))?;
        let c_resources = CString::new(file_uri(&folder.path().join("resources")))
            .map_err(|_| fail("the resource path contains a NUL byte".to_string()))?;
        let logging_on = if level >= LogLevel::Debug {
            fmi2True
        } else {
            fmi2False
        };
        // SAFETY: all pointers are valid NUL-terminated strings / a live callback struct.
        let instance = unsafe {
            (api.instantiate)(
                c_name.as_ptr(),
                fmi2Type::fmi2CoSimulation,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                callbacks.as_ref(),
                fmi2False,
                logging_on,
            )
        };
        if instance.is_null() {
            let log = take_log(&environment);
            return Err(fail(format!(
                "fmi2Instantiate returned NULL (GUID {} rejected, or instantiation refused){}",
                description.guid,
                if log.is_empty() {
                    String::new()
                } else {
                    format!("; FMU log: {}", log.join(" | "))
                }
            )));
        }
        let mut slave = FmuSlave {
            instance,
            api,
            phase: Phase::Instantiated,
            time: 0.0,
            name: instance_name.to_string(),
            path: path.to_path_buf(),
            description,
            booleans: Vec::new(),
            _callbacks: callbacks,
            environment,
            _library: library,
            _folder: folder,
        };
        slave.set_log_level(level)?;
        Ok(slave)
    }

    /// The `.fmu` file this instance came from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Maps a status to `Ok` (OK, Warning) or an error carrying the FMU's last log lines.
    #[inline(always)]
    fn check(&mut self, function: &'static str, raw: fmi2Status) -> Result<()> {
        match raw {
            fmi2Status::fmi2OK | fmi2Status::fmi2Warning => Ok(()),
            status => self.failed(function, status),
        }
    }

    /// The error of a call that did not return OK or Warning (kept out of the stepping path).
    #[cold]
    #[inline(never)]
    fn failed(&mut self, function: &'static str, status: fmi2Status) -> Result<()> {
        if matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Fatal) {
            self.phase = Phase::Failed;
        }
        Err(Error::Status {
            component: self.name.clone(),
            function,
            status: status.name(),
            time: self.time,
            last_log: take_log(&self.environment),
        })
    }
}

unsafe fn c_str_or_empty(ptr: *const c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        CStr::from_ptr(ptr).to_string_lossy().into_owned()
    }
}

fn take_log(environment: &LogEnvironment) -> Vec<String> {
    environment
        .recent
        .lock()
        .map(|mut r| r.drain(..).collect())
        .unwrap_or_default()
}

#[inline]
fn check_lengths(vrs: usize, values: usize) -> Result<()> {
    if vrs != values {
        return Err(length_mismatch(vrs, values));
    }
    Ok(())
}

#[cold]
fn length_mismatch(vrs: usize, values: usize) -> Error {
    Error::option(
        "value buffer",
        format!("{vrs} value references but {values} values"),
    )
}

impl Slave for FmuSlave {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn description(&self) -> &ModelDescription {
        &self.description
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.time = start;
        // SAFETY (all calls below): `instance` is live until Drop; buffers have `nvr` elements.
        let status = unsafe {
            (self.api.setup_experiment)(
                self.instance,
                fmi2False,
                0.0,
                start,
                if stop.is_some() { fmi2True } else { fmi2False },
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", status)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        let status = unsafe { (self.api.enter_initialization_mode)(self.instance) };
        self.check("fmi2EnterInitializationMode", status)?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        let status = unsafe { (self.api.exit_initialization_mode)(self.instance) };
        self.check("fmi2ExitInitializationMode", status)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let status =
            unsafe { (self.api.set_real)(self.instance, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check("fmi2SetReal", status)
    }

    #[inline]
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let status = unsafe {
            (self.api.get_real)(self.instance, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", status)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let status = unsafe {
            (self.api.set_integer)(self.instance, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", status)
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let status = unsafe {
            (self.api.get_integer)(self.instance, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetInteger", status)
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.booleans.clear();
        self.booleans
            .extend(values.iter().map(|&b| if b { fmi2True } else { fmi2False }));
        let status = unsafe {
            (self.api.set_boolean)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_ptr(),
            )
        };
        self.check("fmi2SetBoolean", status)
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.booleans.clear();
        self.booleans.resize(vrs.len(), fmi2False);
        let status = unsafe {
            (self.api.get_boolean)(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                self.booleans.as_mut_ptr(),
            )
        };
        self.check("fmi2GetBoolean", status)?;
        for (v, &b) in values.iter_mut().zip(&self.booleans) {
            *v = b != fmi2False;
        }
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.time = t;
        let status = unsafe { (self.api.do_step)(self.instance, t, h, fmi2True) };
        self.check("fmi2DoStep", status)?;
        self.time = t + h;
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        let status = unsafe { (self.api.terminate)(self.instance) };
        self.check("fmi2Terminate", status)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Result<()> {
        let status = unsafe { (self.api.reset)(self.instance) };
        self.check("fmi2Reset", status)?;
        self.phase = Phase::Instantiated;
        Ok(())
    }

    fn set_log_level(&mut self, level: LogLevel) -> Result<()> {
        self.environment
            .level
            .store(level_code(level), Ordering::Relaxed);
        if self.description.log_categories.is_empty() {
            // No declared categories: all or nothing.
            let on = if level >= LogLevel::Info {
                fmi2True
            } else {
                fmi2False
            };
            let status =
                unsafe { (self.api.set_debug_logging)(self.instance, on, 0, std::ptr::null()) };
            return self.check("fmi2SetDebugLogging", status);
        }
        // Switch everything off, then on only the categories this level shows.
        let status =
            unsafe { (self.api.set_debug_logging)(self.instance, fmi2False, 0, std::ptr::null()) };
        self.check("fmi2SetDebugLogging", status)?;
        let names: Vec<CString> = categories_for(&self.description, level)
            .into_iter()
            .filter_map(|n| CString::new(n).ok())
            .collect();
        if names.is_empty() {
            return Ok(());
        }
        let pointers: Vec<fmi2String> = names.iter().map(|n| n.as_ptr()).collect();
        let status = unsafe {
            (self.api.set_debug_logging)(self.instance, fmi2True, pointers.len(), pointers.as_ptr())
        };
        self.check("fmi2SetDebugLogging", status)
    }
}

impl Drop for FmuSlave {
    fn drop(&mut self) {
        // SAFETY: the instance is live; it is freed exactly once, here.
        unsafe {
            if matches!(self.phase, Phase::Initialization | Phase::Stepping) {
                (self.api.terminate)(self.instance);
            }
            (self.api.free_instance)(self.instance);
        }
    }
}
