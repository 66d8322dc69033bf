//! [`FmuSlave`]: an instantiated FMU of either FMI version, with the one load path and the one
//! state-keeping of both.
//!
//! Loading: the description is read and checked with `model-description` (the rules loading
//! depends on: the version, a co-simulation interface, unique names, a modelIdentifier that is
//! a C identifier) before anything is loaded; the binary `binaries/<platform>/<id>.<ext>` must
//! resolve, after links, inside the extraction folder; a binary that cannot be loaded gets the
//! loader's reason and, for an ELF file, the machine it was built for; every function of the
//! version's header must be exported (as FMPy requires), and the binary's version must match;
//! then the instance is created. Every load error names the `.fmu` file.
//!
//! State: the slave follows its instance through the version's state table (`fmi_abi`), and
//! makes no call the table forbids in the current state: such a call is
//! [`Error::NotAllowed`] without reaching the FMU. An error status moves the instance where
//! the standard says (FMI 2.0's Error state, FMI 3.0's Terminated); a value that is no status
//! counts as an error; after a fatal error no function is called at all, not even
//! `FreeInstance`. Dropping the slave calls, of CancelStep (FMI 2.0), Terminate and
//! FreeInstance, each one the table allows at that point, then unloads the library and deletes
//! the extracted files.
//!
//! The FMU's log messages reach stderr as `[component] level: category: message` when their
//! level is enabled (see [`LogLevel`]); the last few are attached to the error of a failing
//! call.

use std::ffi::CString;
use std::os::raw::{c_char, c_int};
use std::path::{Path, PathBuf};

use fmi_abi::KnownStatus;

use super::api::{read_description, Call, Described, FmiApi, Functions, Instance, Op, StepFlags};
use super::{ExtractedFmu, LoadOptions};
use crate::log::{enables_category, FmuLog};
use crate::model::ModelInfo;
use crate::slave::check_lengths;
use crate::temp::TempFolder;
use crate::{Error, LogLevel, Result, Slave};

/// An instantiated co-simulation FMU of the version `V` (see the module docs).
pub struct FmuSlave<V: FmiApi> {
    instance: Instance,
    functions: V::Functions,
    /// The instance's state in `V`'s table; `None` after a fatal error.
    state: Option<V::State>,
    /// The ops the table allows in `state`, and those of them whose success keeps `state`, as
    /// [`Op::bit`]s: derived from the table whenever the state changes.
    allowed: u32,
    keeps: u32,
    start: f64,
    stop: Option<f64>,
    time: f64,
    name: String,
    path: PathBuf,
    /// The description as read, with what loading took from it.
    described: Described<V::Description>,
    // Kept alive while the instance exists; dropped in this order after `Drop::drop`.
    environment: Box<V::Environment>,
    _library: libloading::Library,
    _folder: TempFolder,
}

/// The binary's file extension on this platform.
const LIBRARY_EXTENSION: &str = std::env::consts::DLL_EXTENSION;

fn is_c_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// ELF `e_machine` values: (value, Rust's name of the architecture, the name for messages).
const ELF_MACHINES: [(u16, &str, &str); 5] = [
    (3, "x86", "x86 (32-bit)"),
    (40, "arm", "ARM (32-bit)"),
    (62, "x86_64", "x86-64"),
    (183, "aarch64", "AArch64"),
    (243, "riscv64", "RISC-V"),
];

/// The machine an ELF file was built for, from its header, when it is not this one's.
fn elf_machine_mismatch(binary: &Path) -> Option<String> {
    use std::io::Read;
    let mut header = [0u8; 20];
    std::fs::File::open(binary)
        .ok()?
        .read_exact(&mut header)
        .ok()?;
    if &header[..4] != b"\x7fELF" {
        return Some("the file is not an ELF shared library".to_string());
    }
    let machine = if header[5] == 2 {
        u16::from_be_bytes([header[18], header[19]])
    } else {
        u16::from_le_bytes([header[18], header[19]])
    };
    let name = (ELF_MACHINES.iter().find(|m| m.0 == machine)).map_or("another machine", |m| m.2);
    let native = ELF_MACHINES
        .iter()
        .find(|m| m.1 == std::env::consts::ARCH)?
        .0;
    (machine != native).then(|| {
        format!(
            "it is built for {name} (ELF machine {machine}), this host is {}",
            std::env::consts::ARCH
        )
    })
}

impl<V: FmiApi> FmuSlave<V> {
    /// Loads the FMU at `path` and instantiates it as `instance_name` for co-simulation
    /// (default [`LoadOptions`] but for the log level).
    pub fn load(path: &Path, instance_name: &str, level: LogLevel) -> Result<Self> {
        let extracted = ExtractedFmu::extract(path, &LoadOptions::with_log_level(level))?;
        Self::from_extracted(extracted, instance_name, level)
    }

    /// Reads, checks, loads and instantiates an extracted FMU of this version.
    pub fn from_extracted(
        extracted: ExtractedFmu,
        instance_name: &str,
        level: LogLevel,
    ) -> Result<Self> {
        let ExtractedFmu {
            path,
            folder,
            description: bytes,
        } = extracted;
        let fail = |message: String| Error::fmu(&path, message);
        let described = read_description::<V>(&bytes)
            .map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
        let (identifier, token) = (&described.identifier, &described.token);
        let token_name = V::TOKEN_NAME;
        drop(bytes);
        if !is_c_identifier(&identifier) {
            return Err(fail(format!(
                "modelDescription.xml: modelIdentifier \"{identifier}\" is not a C identifier"
            )));
        }
        // A C identifier keeps the path inside binaries/<platform>/; checked again after
        // resolving links, so that nothing outside the extraction folder loads.
        let relative = format!("binaries/{}/{identifier}.{LIBRARY_EXTENSION}", V::PLATFORM);
        let binary = folder.path().join(&relative);
        if !binary.is_file() {
            return Err(fail(format!(
                "no binary for this platform: {relative} is missing"
            )));
        }
        let resolved = (binary.canonicalize(), folder.path().canonicalize());
        if !matches!(resolved, (Ok(b), Ok(f)) if b.starts_with(&f)) {
            return Err(fail(format!(
                "{relative} resolves outside the extracted FMU"
            )));
        }
        // SAFETY: loading a library runs its initialisers; an FMU binary is trusted code.
        let library = unsafe { libloading::Library::new(&binary) }.map_err(|e| {
            let why = elf_machine_mismatch(&binary)
                .map(|m| format!(" ({m})"))
                .unwrap_or_default();
            // libloading's Display says only "dlopen failed"; the loader's text is the source.
            let reason = std::error::Error::source(&e)
                .map(|s| s.to_string())
                .unwrap_or_else(|| e.to_string());
            fail(format!("cannot load {relative}{why}: {reason}"))
        })?;
        let lacks = |name: &str| fail(format!("{relative} lacks the function {name}"));
        for &name in V::ALL_FUNCTIONS.iter().flat_map(|list| list.iter()) {
            // SAFETY: only the symbol's presence is checked; nothing is called.
            unsafe { library.get::<*const ()>(name.as_bytes()) }.map_err(|_| lacks(name))?;
        }
        // SAFETY: the library is a binary of this version (its description says so): the
        // symbols get the types fmi_abi declares for them.
        let functions = unsafe { V::Functions::resolve(&library) }.map_err(lacks)?;
        // SAFETY: resolved just above.
        unsafe { V::check_binary(&functions) }.map_err(|e| fail(format!("{relative}: {e}")))?;
        // SAFETY: as above.
        let version = unsafe { functions.version() };
        if !V::reads(&version) {
            let (prefix, expected) = (V::PREFIX, V::VERSION);
            return Err(fail(format!(
                "{relative}: {prefix}GetVersion is \"{version}\", expected \"{expected}\""
            )));
        }
        let mut environment = V::environment(FmuLog::new(instance_name, level));
        let c_string = |text: String, what: &str| {
            CString::new(text).map_err(|_| fail(format!("{what} contains a NUL byte")))
        };
        let c_name = c_string(instance_name.to_string(), "the instance name")?;
        let c_token = c_string(token.clone(), &format!("the {token_name}"))?;
        let resources = V::resource_location(&folder.path().join("resources"));
        let c_resources = c_string(resources, "the resource path")?;
        let instantiate = V::func(Op::Instantiate).expect("every version instantiates");
        // SAFETY: valid NUL-terminated strings; the environment is boxed and outlives the
        // instance (it is dropped after Drop::drop).
        let instance = unsafe {
            V::instantiate(
                &functions,
                &c_name,
                &c_token,
                &c_resources,
                &mut environment,
                level >= LogLevel::Debug,
            )
        };
        if instance.is_null() {
            let log = V::log(&environment).take();
            let log = (!log.is_empty()).then(|| format!("; FMU log: {}", log.join(" | ")));
            return Err(fail(format!(
                "{} returned NULL ({token_name} {token} rejected, or instantiation refused){}",
                V::c_name(instantiate),
                log.unwrap_or_default()
            )));
        }
        let mut slave = FmuSlave {
            instance,
            functions,
            state: None,
            allowed: 0,
            keeps: 0,
            start: 0.0,
            stop: None,
            time: 0.0,
            name: instance_name.to_string(),
            path: path.clone(),
            described,
            environment,
            _library: library,
            _folder: folder,
        };
        slave.enter(V::after(instantiate, V::START, KnownStatus::OK));
        slave.set_log_level(level)?;
        Ok(slave)
    }

    /// The model description as read from the archive.
    pub fn model_description(&self) -> &V::Description {
        &self.described.description
    }

    /// Moves to `state` and derives from the table what may be called there.
    fn enter(&mut self, state: Option<V::State>) {
        self.state = state;
        self.allowed = 0;
        self.keeps = 0;
        let Some(state) = state else { return };
        for op in Op::ALL {
            let Some(func) = V::func(op).filter(|&func| V::allowed(func, state)) else {
                continue;
            };
            self.allowed |= op.bit();
            if V::after(func, state, KnownStatus::OK) == Some(state) {
                self.keeps |= op.bit();
            }
        }
    }

    /// Moves to the state after `func` returned `status` (none after a fatal error).
    fn enter_after(&mut self, func: V::Func, status: KnownStatus) {
        self.enter(self.state.and_then(|s| V::after(func, s, status)));
    }

    /// Makes `call` if the table allows it in the current state, and follows the state it
    /// leads to; OK and Warning are success. An op without a function in `V` is no call.
    #[inline(always)]
    fn call(&mut self, call: Call<'_, V::Boolean>) -> Result<()> {
        let op = call.op();
        let Some(func) = V::func(op) else {
            return Ok(());
        };
        if self.allowed & op.bit() == 0 {
            return Err(self.not_allowed(func));
        }
        // SAFETY: `functions` come from the library that created `instance`, which is live
        // until Drop; the slave's buffers have one element per value reference (check_lengths).
        let status = unsafe { V::invoke(&self.functions, self.instance, call) };
        if (status as u32) <= 1 && self.keeps & op.bit() != 0 {
            return Ok(());
        }
        self.after(func, status)
    }

    /// The state after a call that changes it or failed (kept out of the stepping path).
    #[cold]
    #[inline(never)]
    fn after(&mut self, func: V::Func, status: c_int) -> Result<()> {
        let (known, name) = V::classify(status);
        self.enter_after(func, known.unwrap_or(KnownStatus::Error));
        let function = V::c_name(func);
        match (known, name) {
            (Some(KnownStatus::OK | KnownStatus::Warning), _) => Ok(()),
            (Some(_), Some(name)) => Err(Error::Status {
                component: self.name.clone(),
                function,
                status: name,
                time: self.time,
                last_log: V::log(&self.environment).take(),
            }),
            _ => Err(Error::InvalidStatus {
                component: self.name.clone(),
                fmu: self.path.clone(),
                function,
                value: status,
            }),
        }
    }

    #[cold]
    #[inline(never)]
    fn not_allowed(&self, func: V::Func) -> Error {
        Error::NotAllowed {
            component: self.name.clone(),
            function: V::c_name(func),
            state: (self.state).map_or_else(|| "Fatal".to_string(), |s| format!("{s:?}")),
        }
    }

    /// A step that succeeded but asks for what this master does not do (FMI 3.0's flags).
    /// An event or an early return breaks the contract of the instantiation
    /// (`eventModeUsed = earlyReturnAllowed = false`): the instance is then treated as after an
    /// error, so that its drop calls only what the table allows after one. A request to
    /// terminate is reported first only when it comes alone; the instance stays where it is
    /// and is terminated at drop.
    #[cold]
    #[inline(never)]
    fn step_request(&mut self, t: f64, flags: StepFlags) -> Error {
        let do_step = V::func(Op::DoStep).expect("every version steps");
        let message = if flags.event_handling_needed | flags.early_return != 0 {
            self.enter_after(do_step, KnownStatus::Error);
            format!(
                "{}: {} at t = {t} returned eventHandlingNeeded = {} / earlyReturn = {}, which the FMU must not signal when instantiated with eventModeUsed = earlyReturnAllowed = false",
                self.name,
                V::c_name(do_step),
                flags.event_handling_needed != 0,
                flags.early_return != 0
            )
        } else {
            format!(
                "{}: the FMU requested to terminate the simulation at t = {}",
                self.name, flags.last_successful_time
            )
        };
        Error::fmu(&self.path, message)
    }
}

impl<V: FmiApi> Slave for FmuSlave<V> {
    fn instance_name(&self) -> &str {
        &self.name
    }

    fn model(&self) -> &ModelInfo {
        &self.described.model
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        (self.start, self.stop, self.time) = (start, stop, start);
        self.call(Call::SetupExperiment(start, stop))
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        self.call(Call::EnterInitializationMode(self.start, self.stop))
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        self.call(Call::ExitInitializationMode)
    }

    #[inline]
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.call(Call::SetReal(vrs, values))
    }

    #[inline]
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.call(Call::GetReal(vrs, values))
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.call(Call::SetInteger(vrs, values))
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        self.call(Call::GetInteger(vrs, values))
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let booleans: Vec<V::Boolean> = values.iter().map(|&b| b.into()).collect();
        self.call(Call::SetBoolean(vrs, &booleans))
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<()> {
        check_lengths(vrs.len(), values.len())?;
        let mut booleans = vec![V::Boolean::default(); vrs.len()];
        self.call(Call::GetBoolean(vrs, &mut booleans))?;
        for (v, &b) in values.iter_mut().zip(&booleans) {
            *v = b != V::Boolean::default();
        }
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.time = t;
        let mut flags = StepFlags::default();
        self.call(Call::DoStep(t, h, &mut flags))?;
        if flags.event_handling_needed | flags.early_return | flags.terminate_simulation != 0 {
            return Err(self.step_request(t, flags));
        }
        self.time = t + h;
        Ok(())
    }

    fn terminate(&mut self) -> Result<()> {
        self.call(Call::Terminate)
    }

    fn reset(&mut self) -> Result<()> {
        self.call(Call::Reset)
    }

    fn set_log_level(&mut self, level: LogLevel) -> Result<()> {
        V::log(&self.environment).set_level(level);
        if self.described.log_categories.is_empty() {
            // No declared categories: all or nothing.
            return self.call(Call::SetDebugLogging(level >= LogLevel::Info, &[]));
        }
        // Switch everything off, then on only the categories this level shows.
        self.call(Call::SetDebugLogging(false, &[]))?;
        let names: Vec<CString> = (self.described.log_categories.iter())
            .filter(|name| enables_category(level, name))
            .filter_map(|name| CString::new(name.as_str()).ok())
            .collect();
        if names.is_empty() {
            return Ok(());
        }
        let pointers: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        self.call(Call::SetDebugLogging(true, &pointers))
    }
}

impl<V: FmiApi> Drop for FmuSlave<V> {
    fn drop(&mut self) {
        // Each of these the table allows now, in this order: a pending step (FMI 2.0) is
        // canceled, an initialized instance terminated, the instance freed (exactly once,
        // here); nothing after a fatal error. Failures change the state like any call's.
        for call in [Call::CancelStep, Call::Terminate, Call::FreeInstance] {
            if self.allowed & call.op().bit() != 0 {
                let _ = self.call(call);
            }
        }
    }
}
#[cfg(test)]
mod tests {
    #[test]
    fn c_identifiers() {
        assert!(super::is_c_identifier("PmsmPlant") && super::is_c_identifier("_x1"));
        assert!(!super::is_c_identifier("../x") && !super::is_c_identifier("1x"));
        assert!(!super::is_c_identifier(""));
    }
}
