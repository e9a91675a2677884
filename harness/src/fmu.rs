//! Importing a co-simulation FMU of FMI 2.0 or 3.0: extract it safely, read and check its
//! modelDescription.xml, load its binary for this machine, instantiate it, and check every
//! status. FMI 3.0's library and instances are in [`crate::fmu3`].
use anyhow::anyhow;

use crate::archive::{self, Extracted};
pub use crate::description::Description;
use crate::description::{model_identifier, shareable};
use crate::fmu3::Library3;
use crate::fmu_log;
use crate::unit::Unit;
use fmi_sys::fmi2::*;
use model_description::{ModelDescription, ScalarVariable};
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The functions a co-simulation master calls, each with how to tell that the binary lacks
/// it; an FMU lacking one is refused when loaded.
macro_rules! required {
    ($($f:ident),* $(,)?) => {
        const REQUIRED: &[(&str, fn(&Fmi2Binding) -> bool)] =
            &[$((stringify!($f), |b| b.$f.is_err())),*];
    };
}

required!(
    fmi2Instantiate,
    fmi2FreeInstance,
    fmi2SetupExperiment,
    fmi2EnterInitializationMode,
    fmi2ExitInitializationMode,
    fmi2Terminate,
    fmi2GetReal,
    fmi2SetReal,
    fmi2GetInteger,
    fmi2SetInteger,
    fmi2GetBoolean,
    fmi2SetBoolean,
    fmi2DoStep,
    fmi2GetVersion,
);

/// The names of the functions a co-simulation master calls: an FMU's binary must have them all.
pub fn required_functions() -> impl Iterator<Item = &'static str> {
    REQUIRED.iter().map(|(name, _)| *name)
}

/// The FMI call in progress on this thread, so that a supervisor can say which FMU and which
/// call died. It is read from a signal handler on the thread that faulted, so it is kept in
/// plain thread-local cells (const-initialized, no destructor: no lazy registration): where
/// the instance name and the function name are, and how long. Each thread of a sweep has its
/// own.
pub mod in_progress {
    use std::cell::Cell;

    /// The call in progress on a thread: its instance's name and its function, as pointers
    /// and lengths (a signal handler reads them). One thread-local with two cells: a mark is
    /// one thread-local access, a clear one store (8 ns less per closed-loop step of Task 9.2
    /// than two thread-locals).
    struct Call {
        instance: Cell<(*const u8, usize)>,
        function: Cell<(*const u8, usize)>,
    }

    thread_local! {
        static CALL: Call = const {
            Call {
                instance: Cell::new((std::ptr::null(), 0)),
                function: Cell::new((std::ptr::null(), 0)),
            }
        };
    }

    /// Marks `function` of `instance` as the call in progress.
    #[inline]
    pub fn mark(instance: &str, function: &'static str) {
        CALL.with(|c| {
            c.instance.set((instance.as_ptr(), instance.len()));
            c.function.set((function.as_ptr(), function.len()));
        });
    }

    /// No call is in progress.
    #[inline]
    pub fn clear() {
        CALL.with(|c| c.function.set((std::ptr::null(), 0)));
    }

    /// The bytes of the instance name and the function of this thread's call in progress
    /// (empty if none).
    ///
    /// # Safety
    /// The instance whose call was marked is still alive (true while that call runs, and in a
    /// signal handler on the thread that made it).
    pub unsafe fn current() -> (&'static [u8], &'static [u8]) {
        let ((i, il), (f, fl)) = CALL.with(|c| (c.instance.get(), c.function.get()));
        if i.is_null() || f.is_null() {
            return (&[], &[]);
        }
        // SAFETY: the pointers and lengths were stored from live strings (the caller's
        // contract for the instance name; function names are 'static).
        unsafe {
            (
                std::slice::from_raw_parts(i, il),
                std::slice::from_raw_parts(f, fl),
            )
        }
    }
}

/// The folders of `binaries/` that hold this machine's binaries, in the order they are tried:
/// FMI 2.0's name, then the FMI 3.0 platform tuple that FMI 2.0.4 names every other platform
/// by (a universal `darwin64` file serves Apple silicon too).
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
const PLATFORMS: &[&str] = &["linux64", "x86_64-linux"];
#[cfg(all(target_os = "linux", target_arch = "aarch64"))]
const PLATFORMS: &[&str] = &["aarch64-linux"];
#[cfg(all(windows, target_arch = "x86_64"))]
const PLATFORMS: &[&str] = &["win64", "x86_64-windows"];
#[cfg(all(target_os = "macos", target_arch = "x86_64"))]
const PLATFORMS: &[&str] = &["darwin64", "x86_64-darwin"];
#[cfg(all(target_os = "macos", target_arch = "aarch64"))]
const PLATFORMS: &[&str] = &["aarch64-darwin", "darwin64"];
/// The binary's file name extension here.
const SUFFIX: &str = std::env::consts::DLL_EXTENSION;

/// The functions of every closed-loop step, taken from the binding once: its wrappers test at
/// every call whether the library has the function, which the load checked already.
struct Hot {
    get_real: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *mut fmi2Real,
    ) -> fmi2Status,
    set_real: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Real,
    ) -> fmi2Status,
    do_step: unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status,
}

/// A loaded FMU: its files, its description and its library, shared by its instances.
#[derive(Clone)]
pub struct Fmu {
    pub path: PathBuf,
    pub md: ModelDescription,
    inner: Inner,
}

/// The loaded library of an FMI 2.0 or an FMI 3.0 FMU, with its extraction.
#[derive(Clone)]
enum Inner {
    Fmi2(Arc<Loaded>),
    Fmi3(Arc<Library3>),
}

struct Loaded {
    binding: Fmi2Binding,
    hot: Hot,
    // Kept alive while the library is loaded: its resources folder is the FMU's.
    extracted: Extracted,
}

impl Fmu {
    /// Opens `path`: extraction, modelDescription.xml (FMI 2.0, CoSimulation), the linux64
    /// binary and its functions.
    pub fn open(path: &Path) -> anyhow::Result<Fmu> {
        Fmu::open_described(Description::read(path)?, &mut archive::Budget::default())
    }

    /// The FMU that `description` describes, its extraction counted against `budget` (the
    /// run's archives together).
    pub fn open_described(
        description: Description,
        budget: &mut archive::Budget,
    ) -> anyhow::Result<Fmu> {
        let checked = archive::check(&description.path, budget)?;
        Fmu::open_checked(description, checked)
    }

    /// The bytes its extraction wrote.
    pub fn extracted_bytes(&self) -> u64 {
        match &self.inner {
            Inner::Fmi2(l) => l.extracted.written,
            Inner::Fmi3(l) => l.extracted().written,
        }
    }

    /// The FMU that `description` describes, from its archive whose table of contents is
    /// checked (its budget taken): the part that may run on another thread. The description
    /// is not parsed again; modelDescription.xml is extracted all the same, next to the
    /// resources, for an FMU that reads it there.
    pub fn open_checked(
        description: Description,
        checked: archive::Checked,
    ) -> anyhow::Result<Fmu> {
        let extracted = checked.extract_matching(|name| {
            PLATFORMS
                .iter()
                .any(|platform| archive::needed_on(platform)(name))
        })?;
        Fmu::load(description, extracted)
    }

    /// The FMU `description` describes from its extraction: the binary and its functions.
    fn load(description: Description, extracted: Extracted) -> anyhow::Result<Fmu> {
        let Description { path, md, fmi3 } = description;
        let path = path.as_path();
        let identifier = model_identifier(&md).to_string();
        let file = format!("{identifier}.{SUFFIX}");
        let binaries = extracted.path().join("binaries");
        let binary = PLATFORMS
            .iter()
            .map(|platform| binaries.join(platform).join(&file))
            .find(|b| b.is_file())
            .unwrap_or_else(|| binaries.join(PLATFORMS[0]).join(&file));
        if !binary.is_file() {
            let mut found: Vec<&str> = extracted
                .entries
                .iter()
                .filter_map(|e| e.strip_prefix("binaries/")?.split('/').next())
                .filter(|platform| !platform.is_empty())
                .collect();
            found.sort_unstable();
            found.dedup();
            return Err(anyhow!(
                "{}: no binary {} for this machine (platforms in the archive: {})",
                path.display(),
                PLATFORMS
                    .iter()
                    .map(|p| format!("binaries/{p}/{file}"))
                    .collect::<Vec<_>>()
                    .join(" or "),
                if found.is_empty() {
                    "none".into()
                } else {
                    found.join(", ")
                }
            ));
        }
        if fmi3.is_some() {
            let library = Library3::load(path, &binary, extracted)?;
            return Ok(Fmu {
                path: path.to_path_buf(),
                md,
                inner: Inner::Fmi3(Arc::new(library)),
            });
        }
        // SAFETY: loading an FMU's library runs its initializers; that is what importing means.
        let binding = unsafe { Fmi2Binding::new(&binary) }
            .map_err(|e| anyhow!("{}: cannot load {}: {e}", path.display(), binary.display()))?;
        let absent: Vec<&str> = REQUIRED
            .iter()
            .filter(|(_, lacks)| lacks(&binding))
            .map(|(name, _)| *name)
            .collect();
        // SAFETY: fmi2GetVersion exists if nothing is absent (checked first), and takes no
        // arguments.
        check_binary(path, &absent, "fmi2GetVersion", "2", || unsafe {
            binding.fmi2GetVersion()
        })?;
        let lost = |name: &str| anyhow!("{}: {name} went missing after the check", path.display());
        let hot = Hot {
            get_real: *binding
                .fmi2GetReal
                .as_ref()
                .map_err(|_| lost("fmi2GetReal"))?,
            set_real: *binding
                .fmi2SetReal
                .as_ref()
                .map_err(|_| lost("fmi2SetReal"))?,
            do_step: *binding
                .fmi2DoStep
                .as_ref()
                .map_err(|_| lost("fmi2DoStep"))?,
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            md,
            inner: Inner::Fmi2(Arc::new(Loaded {
                binding,
                hot,
                extracted,
            })),
        })
    }

    /// See [`Description::shareable`].
    pub fn shareable(&self) -> bool {
        shareable(&self.md)
    }

    /// Whether `other` is this same loaded library.
    pub fn same_library(&self, other: &Fmu) -> bool {
        match (&self.inner, &other.inner) {
            (Inner::Fmi2(a), Inner::Fmi2(b)) => Arc::ptr_eq(a, b),
            (Inner::Fmi3(a), Inner::Fmi3(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.md.variable(name)
    }

    /// Instantiates the FMU as `name`, with the harness's logger and its resources folder
    /// (as a URI for FMI 2.0, a path for FMI 3.0).
    pub fn instantiate(&self, name: &str, logging_on: bool) -> anyhow::Result<Box<dyn Unit>> {
        let loaded = match &self.inner {
            Inner::Fmi2(loaded) => loaded,
            Inner::Fmi3(library) => {
                let resources = library.extracted().path().join("resources");
                return Ok(Box::new(Library3::instantiate(
                    library,
                    &self.path,
                    name,
                    &self.md.guid,
                    &resources,
                    logging_on,
                )?) as Box<dyn Unit>);
            }
        };
        Ok(Box::new(self.instantiate2(loaded, name, logging_on)?))
    }

    fn instantiate2(
        &self,
        loaded: &Arc<Loaded>,
        name: &str,
        logging_on: bool,
    ) -> anyhow::Result<Instance> {
        fmu_log::install();
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(libc_calloc),
            freeMemory: Some(libc_free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let resources = loaded.extracted.path().join("resources");
        let uri = file_uri(&resources);
        let (n, g, r) = (cstr(name), cstr(&self.md.guid), cstr(&uri));
        let b = &loaded.binding;
        fmu_log::forget(name);
        in_progress::mark(name, "fmi2Instantiate");
        // SAFETY: the library exports fmi2Instantiate (checked at load); the strings are live
        // and NUL-terminated, the callbacks live as long as the instance (kept in it).
        let c = unsafe {
            b.fmi2Instantiate(
                n.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                g.as_ptr(),
                r.as_ptr(),
                &*callbacks,
                0,
                logging_on as i32,
            )
        };
        in_progress::clear();
        if c.is_null() {
            return Err(anyhow!(
                "{}: fmi2Instantiate of \"{name}\" returned NULL{}",
                self.path.display(),
                fmu_log::last_lines(name)
            ));
        }
        Ok(Instance {
            name: name.to_string(),
            component: c,
            inner: loaded.clone(),
            _callbacks: callbacks,
            freed: false,
        })
    }
}

unsafe extern "C" fn libc_calloc(n: usize, size: usize) -> *mut std::ffi::c_void {
    // SAFETY: C's calloc, which any arguments may be given; FMI's allocateMemory promises it.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn libc_free(p: *mut std::ffi::c_void) {
    // SAFETY: p is NULL or came from libc_calloc (FMI's freeMemory contract).
    unsafe { free(p) }
}

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut std::ffi::c_void;
    fn free(p: *mut std::ffi::c_void);
}

/// Refuses a binary of the FMU at `path` that lacks functions (`absent`), or whose
/// `get_version` (called only if none is absent) does not say `major`.x.
pub(crate) fn check_binary(
    path: &Path,
    absent: &[&str],
    get_version: &str,
    major: &str,
    version: impl FnOnce() -> *const std::ffi::c_char,
) -> anyhow::Result<()> {
    if !absent.is_empty() {
        return Err(anyhow!(
            "{}: the binary does not export {}",
            path.display(),
            absent.join(", ")
        ));
    }
    let version = version();
    if version.is_null() {
        return Err(anyhow!(
            "{}: {get_version} returned NULL instead of \"{major}.0\"",
            path.display()
        ));
    }
    // SAFETY: non-null, and the standard makes it a NUL-terminated string.
    let version = unsafe { CStr::from_ptr(version) }.to_string_lossy();
    if !version.starts_with(&format!("{major}.")) {
        return Err(anyhow!(
            "{}: {get_version} says \"{version}\", not {major}.0",
            path.display()
        ));
    }
    Ok(())
}

fn cstr(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NUL replaced")
}

pub use crate::unit::CallError;

/// One instance of an FMU.
pub struct Instance {
    pub name: String,
    component: fmi2Component,
    inner: Arc<Loaded>,
    _callbacks: Box<fmi2CallbackFunctions>,
    freed: bool,
}

// SAFETY: an Instance is used by one thread at a time (&mut or its owner), and FMI 2.0 lets an
// instance be called from any thread as long as its calls do not overlap; the library it
// points into is kept loaded by `inner`. A sweep moves each worker's system to its thread.
unsafe impl Send for Instance {}

impl Instance {
    /// Calls `function` through `f`, marked as the call in progress, and checks its status.
    #[inline]
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&Fmi2Binding) -> fmi2Status,
    ) -> Result<(), CallError> {
        in_progress::mark(&self.name, function);
        let status = f(self.b());
        in_progress::clear();
        self.check(function, status)
    }

    #[inline]
    fn check(&self, function: &str, status: fmi2Status) -> Result<(), CallError> {
        // fmi2Status is a C enum: u32 here, i32 where C enums are signed (Windows).
        #[allow(clippy::unnecessary_cast)]
        crate::unit::check_status(&self.name, function, status as u32)
    }

    /// A function the master needs only for some FMUs (not checked at loading) is missing.
    #[cold]
    fn missing(&self, function: &str) -> CallError {
        CallError::Failed(format!("{}: the FMU's binary has no {function}", self.name))
    }

    fn b(&self) -> &Fmi2Binding {
        &self.inner.binding
    }

    /// Terminates (when it can) and frees the instance.
    pub fn free(mut self) {
        self.release();
    }

    fn release(&mut self) {
        if !self.freed {
            in_progress::mark(&self.name, "fmi2FreeInstance");
            // SAFETY: self.component is a live instance of this library (freed only on drop), and
            // each pointer is to a live buffer of the length passed.
            unsafe { self.b().fmi2FreeInstance(self.component) };
            in_progress::clear();
            self.freed = true;
        }
    }
}

impl Unit for Instance {
    fn name(&self) -> &str {
        &self.name
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        in_progress::mark(&self.name, "fmi2SetupExperiment");
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        let s = unsafe {
            self.b().fmi2SetupExperiment(
                self.component,
                tolerance.is_some() as i32,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        };
        in_progress::clear();
        self.check("fmi2SetupExperiment", s)
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2EnterInitializationMode", |b| unsafe {
            b.fmi2EnterInitializationMode(self.component)
        })
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2ExitInitializationMode", |b| unsafe {
            b.fmi2ExitInitializationMode(self.component)
        })
    }

    fn terminate(&mut self) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2Terminate", |b| unsafe {
            b.fmi2Terminate(self.component)
        })
    }

    /// Back to the state after instantiation, with the start values (fmi2Reset).
    fn reset(&mut self) -> Result<(), CallError> {
        fmu_log::forget(&self.name);
        if self.b().fmi2Reset.is_err() {
            return Err(self.missing("fmi2Reset"));
        }
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2Reset", |b| unsafe { b.fmi2Reset(self.component) })
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        let f = self.inner.hot.do_step;
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2DoStep", |_| unsafe { f(self.component, t, h, 1) })
    }

    /// After a discarded step: whether the FMU asks to end the simulation, and where it got
    /// to (fmi2GetBooleanStatus(fmi2Terminated), fmi2GetRealStatus(fmi2LastSuccessfulTime)).
    /// None if it does not say (the functions are optional, and may refuse).
    fn termination(&mut self) -> Option<f64> {
        let b = self.b();
        if b.fmi2GetBooleanStatus.is_err() || b.fmi2GetRealStatus.is_err() {
            return None;
        }
        let (mut terminated, mut at) = (fmi2False as fmi2Boolean, f64::NAN);
        // SAFETY: both functions exist (checked above); the pointers are to locals.
        let ok = unsafe {
            b.fmi2GetBooleanStatus(
                self.component,
                fmi2StatusKind_fmi2Terminated,
                &mut terminated,
            ) == fmi2Status_fmi2OK
                && terminated != 0
                && b.fmi2GetRealStatus(
                    self.component,
                    fmi2StatusKind_fmi2LastSuccessfulTime,
                    &mut at,
                ) == fmi2Status_fmi2OK
        };
        (ok && at.is_finite()).then_some(at)
    }

    #[inline]
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        let f = self.inner.hot.get_real;
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2GetReal", |_| unsafe {
            f(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        })
    }

    #[inline]
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        let f = self.inner.hot.set_real;
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2SetReal", |_| unsafe {
            f(self.component, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2GetInteger", |b| unsafe {
            b.fmi2GetInteger(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        })
    }

    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2SetInteger", |b| unsafe {
            b.fmi2SetInteger(self.component, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2GetBoolean", |b| unsafe {
            b.fmi2GetBoolean(self.component, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        })
    }

    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2SetBoolean", |b| unsafe {
            b.fmi2SetBoolean(self.component, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// Reads a String variable; a NULL from the FMU is an error naming it.
    fn get_string(&mut self, v: &ScalarVariable) -> Result<String, CallError> {
        if self.b().fmi2GetString.is_err() {
            return Err(self.missing("fmi2GetString"));
        }
        let vr = [v.value_reference];
        let mut p: fmi2String = std::ptr::null();
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2GetString", |b| unsafe {
            b.fmi2GetString(self.component, vr.as_ptr(), 1, &mut p)
        })?;
        if p.is_null() {
            return Err(CallError::Failed(format!(
                "{}: fmi2GetString returned NULL for \"{}\"",
                self.name, v.name
            )));
        }
        // SAFETY: non-null, and a NUL-terminated string valid until the next call (FMI 2.0).
        Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }

    /// Writes one String variable.
    fn set_string(&mut self, v: &ScalarVariable, text: &str) -> Result<(), CallError> {
        if self.b().fmi2SetString.is_err() {
            return Err(self.missing("fmi2SetString"));
        }
        let vr = [v.value_reference];
        let c = cstr(text);
        // SAFETY: self.component is a live instance of this library (freed only on drop), and
        // each pointer is to a live buffer of the length passed.
        self.call("fmi2SetString", |b| unsafe {
            b.fmi2SetString(self.component, vr.as_ptr(), 1, &c.as_ptr())
        })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.release();
    }
}

/// The file URI of an absolute path, as FMUs expect their resource location: every byte but
/// the unreserved characters of RFC 3986 and '/' percent-encoded (as Python's
/// `Path.as_uri()` does), so that spaces, '%', '#' or non-ASCII names in the temporary folder
/// reach the FMU intact.
/// A Windows path (`C:\dir`) becomes `file:///C:/dir`, RFC 8089's form.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    let bytes = path.as_os_str().as_encoded_bytes();
    if bytes.get(1) == Some(&b':') && cfg!(windows) {
        uri.push('/');
    }
    for &b in bytes {
        let b = if b == b'\\' && cfg!(windows) { b'/' } else { b };
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) || (b == b':' && cfg!(windows)) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/heli-fmu-x1/resources")),
            "file:///tmp/heli-fmu-x1/resources"
        );
        assert_eq!(
            file_uri(Path::new("/home/a b/100%#/Grüße")),
            "file:///home/a%20b/100%25%23/Gr%C3%BC%C3%9Fe"
        );
    }

    #[test]
    fn the_call_in_progress_is_each_threads_own() {
        in_progress::mark("plant", "fmi2DoStep");
        let other = std::thread::spawn(|| {
            // SAFETY: nothing is marked on this thread, so nothing is dereferenced.
            let (i, f) = unsafe { in_progress::current() };
            let seen_before = (i.to_vec(), f.to_vec());
            in_progress::mark("controller", "fmi2GetReal");
            // SAFETY: "controller" is a 'static string.
            let (i, f) = unsafe { in_progress::current() };
            (seen_before, i.to_vec(), f.to_vec())
        })
        .join()
        .unwrap();
        assert_eq!(other.0, (vec![], vec![]));
        assert_eq!(
            (&other.1[..], &other.2[..]),
            (&b"controller"[..], &b"fmi2GetReal"[..])
        );
        // SAFETY: "plant" is a 'static string.
        let (i, f) = unsafe { in_progress::current() };
        assert_eq!((i, f), (&b"plant"[..], &b"fmi2DoStep"[..]));
        in_progress::clear();
        // SAFETY: cleared: nothing is dereferenced.
        assert_eq!(unsafe { in_progress::current() }, (&[][..], &[][..]));
    }
}
