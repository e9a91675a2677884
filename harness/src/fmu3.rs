//! An FMI 3.0 Co-Simulation FMU's library and instances, as [`Unit`]s beside FMI 2.0's: the
//! master calls the same trait, so exchange order, checks, recording, containment and
//! supervision are the same for both.
//!
//! Instances are made with `eventModeUsed = false` and `earlyReturnAllowed = false`: the FMU
//! handles its events inside fmi3DoStep, and each step runs to its end, as in FMI 2.0.
//! Float64, Int32, Boolean and String variables are exchanged (the description reader refuses
//! the others).

use crate::archive::Extracted;
use crate::fmu::in_progress;
use crate::fmu_log;
use crate::unit::{CallError, Unit};
use anyhow::anyhow;
use fmi_sys::fmi3::*;
use model_description::ScalarVariable;
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::sync::Arc;

/// The functions the master calls, each with how to tell that the binary lacks it.
macro_rules! required {
    ($($f:ident),* $(,)?) => {
        const REQUIRED: &[(&str, fn(&Fmi3Binding) -> bool)] =
            &[$((stringify!($f), |b| b.$f.is_err())),*];
    };
}

required!(
    fmi3GetVersion,
    fmi3InstantiateCoSimulation,
    fmi3FreeInstance,
    fmi3EnterInitializationMode,
    fmi3ExitInitializationMode,
    fmi3Terminate,
    fmi3GetFloat64,
    fmi3SetFloat64,
    fmi3GetInt32,
    fmi3SetInt32,
    fmi3GetBoolean,
    fmi3SetBoolean,
    fmi3DoStep,
);

/// An FMI 3.0 library, loaded and checked, with the extraction it was loaded from (dropped
/// after the library is unloaded).
pub struct Library3 {
    binding: Fmi3Binding,
    extracted: Extracted,
}

impl Library3 {
    /// Loads `binary` of the FMU at `path` and checks that it has the functions the master
    /// calls and says it is FMI 3.0.
    pub fn load(path: &Path, binary: &Path, extracted: Extracted) -> anyhow::Result<Library3> {
        // SAFETY: loading an FMU's library runs its initializers; that is what importing means.
        let binding = unsafe { Fmi3Binding::new(binary) }
            .map_err(|e| anyhow!("{}: cannot load {}: {e}", path.display(), binary.display()))?;
        let absent: Vec<&str> = REQUIRED
            .iter()
            .filter(|(_, lacks)| lacks(&binding))
            .map(|(name, _)| *name)
            .collect();
        // SAFETY: fmi3GetVersion exists if nothing is absent (checked first), and takes no
        // arguments.
        crate::fmu::check_binary(path, &absent, "fmi3GetVersion", "3", || unsafe {
            binding.fmi3GetVersion()
        })?;
        Ok(Library3 { binding, extracted })
    }

    /// The FMU's extraction.
    pub fn extracted(&self) -> &Extracted {
        &self.extracted
    }

    /// Instantiates the library (kept loaded by `library`) for Co-Simulation as `name`, with
    /// `resources` as its resource path and `token` its instantiation token.
    pub fn instantiate(
        library: &Arc<Library3>,
        fmu: &Path,
        name: &str,
        token: &str,
        resources: &Path,
        logging_on: bool,
    ) -> anyhow::Result<Instance3> {
        fmu_log::install();
        // The resource path of FMI 3.0 is a file path ending in the separator, not a URI.
        let mut folder = resources.as_os_str().to_os_string();
        folder.push(std::path::MAIN_SEPARATOR_STR);
        let (n, t, r) = (cstr(name), cstr(token), cstr(&folder.to_string_lossy()));
        let env = Box::new(cstr(name));
        fmu_log::forget(name);
        in_progress::mark(name, "fmi3InstantiateCoSimulation");
        // SAFETY: the library exports the function (checked at load); the strings are live
        // and NUL-terminated; the environment (the instance name) and the callback live as
        // long as the instance (kept in it); no intermediate variables are asked for.
        let instance = unsafe {
            library.binding.fmi3InstantiateCoSimulation(
                n.as_ptr(),
                t.as_ptr(),
                r.as_ptr(),
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                &*env as *const CString as *mut c_void,
                Some(log_message),
                None,
            )
        };
        in_progress::clear();
        if instance.is_null() {
            return Err(anyhow!(
                "{}: fmi3InstantiateCoSimulation of \"{name}\" returned NULL{}",
                fmu.display(),
                fmu_log::last_lines(name)
            ));
        }
        Ok(Instance3 {
            name: name.to_string(),
            instance,
            library: library.clone(),
            _env: env,
            setup: (None, 0.0, None),
            termination: None,
            freed: false,
        })
    }
}

/// fmi3LogMessageCallback: the message goes to the log with the instance name (the
/// environment) as target, as FMI 2.0 messages do.
unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-null, and NUL-terminated during the call (the standard's contract).
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let name = if env.is_null() {
        String::from("fmu")
    } else {
        // SAFETY: the environment is the CString this harness gave at instantiation, alive
        // as long as the instance.
        unsafe { &*(env as *const CString) }
            .to_string_lossy()
            .into_owned()
    };
    let level = match status {
        s if s == fmi3Status_fmi3OK => log::Level::Info,
        s if s == fmi3Status_fmi3Warning => log::Level::Warn,
        s if s == fmi3Status_fmi3Discard => log::Level::Trace,
        _ => log::Level::Error,
    };
    let message = text(message);
    log::logger().log(
        &log::Record::builder()
            .args(format_args!("{message}"))
            .level(level)
            .target(&name)
            .build(),
    );
}

fn cstr(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NUL replaced")
}

/// One instance of an FMI 3.0 Co-Simulation FMU.
pub struct Instance3 {
    name: String,
    instance: fmi3Instance,
    library: Arc<Library3>,
    _env: Box<CString>,
    /// fmi2SetupExperiment's arguments, which FMI 3.0 gives to fmi3EnterInitializationMode.
    setup: (Option<f64>, f64, Option<f64>),
    /// Where the last discarded step got to, if the FMU asked to end the simulation.
    termination: Option<f64>,
    freed: bool,
}

// SAFETY: as fmu::Instance: used by one thread at a time, and FMI 3.0 lets an instance be
// called from any thread as long as its calls do not overlap; `library` keeps the code loaded.
unsafe impl Send for Instance3 {}

impl Instance3 {
    #[inline]
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&Fmi3Binding) -> fmi3Status,
    ) -> Result<(), CallError> {
        in_progress::mark(&self.name, function);
        let status = f(&self.library.binding);
        in_progress::clear();
        // fmi3Status is a C enum: u32 here, i32 where C enums are signed (Windows).
        #[allow(clippy::unnecessary_cast)]
        crate::unit::check_status(&self.name, function, status as u32)
    }

    #[cold]
    fn missing(&self, function: &str) -> CallError {
        CallError::Failed(format!("{}: the FMU's binary has no {function}", self.name))
    }

    fn release(&mut self) {
        if !self.freed {
            in_progress::mark(&self.name, "fmi3FreeInstance");
            // SAFETY: a live instance of this library, freed once.
            unsafe { self.library.binding.fmi3FreeInstance(self.instance) };
            in_progress::clear();
            self.freed = true;
        }
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        self.release();
    }
}

// SAFETY (for every block below): self.instance is a live instance of this library (freed
// only on drop), its functions exist (checked at load, or tested before the call), and each
// pointer is to a live buffer of the length passed.
impl Unit for Instance3 {
    fn name(&self) -> &str {
        &self.name
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        self.setup = (tolerance, start, stop);
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let (tolerance, start, stop) = self.setup;
        // SAFETY: see the impl.
        self.call("fmi3EnterInitializationMode", |b| unsafe {
            b.fmi3EnterInitializationMode(
                self.instance,
                tolerance.is_some(),
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        })
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3ExitInitializationMode", |b| unsafe {
            b.fmi3ExitInitializationMode(self.instance)
        })
    }

    fn terminate(&mut self) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3Terminate", |b| unsafe {
            b.fmi3Terminate(self.instance)
        })
    }

    fn reset(&mut self) -> Result<(), CallError> {
        fmu_log::forget(&self.name);
        if self.library.binding.fmi3Reset.is_err() {
            return Err(self.missing("fmi3Reset"));
        }
        self.termination = None;
        // SAFETY: see the impl (fmi3Reset tested above).
        self.call("fmi3Reset", |b| unsafe { b.fmi3Reset(self.instance) })
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: see the impl; the four flags are locals.
        let result = self.call("fmi3DoStep", |b| unsafe {
            b.fmi3DoStep(
                self.instance,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        });
        self.termination = (terminate && last.is_finite()).then_some(last);
        if result.is_ok() && terminate {
            return Err(CallError::Discard(format!(
                "{}: fmi3DoStep from t = {t} set terminateSimulation (the FMU ends the \
                 simulation at t = {last}){}",
                self.name,
                fmu_log::last_lines(&self.name)
            )));
        }
        result
    }

    fn termination(&mut self) -> Option<f64> {
        self.termination
    }

    #[inline]
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3GetFloat64", |b| unsafe {
            b.fmi3GetFloat64(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })
    }

    #[inline]
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3SetFloat64", |b| unsafe {
            b.fmi3SetFloat64(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3GetInt32", |b| unsafe {
            b.fmi3GetInt32(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        })
    }

    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        // SAFETY: see the impl.
        self.call("fmi3SetInt32", |b| unsafe {
            b.fmi3SetInt32(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3Boolean is a C bool: read as bytes, so that an FMU's byte other than 0 and 1 is
    /// a value (true) instead of undefined behaviour.
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        let mut bytes = vec![0u8; out.len()];
        // SAFETY: see the impl; a u8 buffer has bool's size and alignment.
        self.call("fmi3GetBoolean", |b| unsafe {
            b.fmi3GetBoolean(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                bytes.as_mut_ptr() as *mut bool,
                bytes.len(),
            )
        })?;
        for (o, b) in out.iter_mut().zip(bytes) {
            *o = (b != 0) as i32;
        }
        Ok(())
    }

    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        let values: Vec<bool> = values.iter().map(|&v| v != 0).collect();
        // SAFETY: see the impl.
        self.call("fmi3SetBoolean", |b| unsafe {
            b.fmi3SetBoolean(
                self.instance,
                vr.as_ptr(),
                vr.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    fn get_string(&mut self, v: &ScalarVariable) -> Result<String, CallError> {
        if self.library.binding.fmi3GetString.is_err() {
            return Err(self.missing("fmi3GetString"));
        }
        let vr = [v.value_reference];
        let mut p: fmi3String = std::ptr::null();
        // SAFETY: see the impl (fmi3GetString tested above).
        self.call("fmi3GetString", |b| unsafe {
            b.fmi3GetString(self.instance, vr.as_ptr(), 1, &mut p, 1)
        })?;
        if p.is_null() {
            return Err(CallError::Failed(format!(
                "{}: fmi3GetString returned NULL for \"{}\"",
                self.name, v.name
            )));
        }
        // SAFETY: non-null, and a NUL-terminated string valid until the next call.
        Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }

    fn set_string(&mut self, v: &ScalarVariable, text: &str) -> Result<(), CallError> {
        if self.library.binding.fmi3SetString.is_err() {
            return Err(self.missing("fmi3SetString"));
        }
        let vr = [v.value_reference];
        let c = cstr(text);
        // SAFETY: see the impl (fmi3SetString tested above).
        self.call("fmi3SetString", |b| unsafe {
            b.fmi3SetString(self.instance, vr.as_ptr(), 1, &c.as_ptr(), 1)
        })
    }
}
