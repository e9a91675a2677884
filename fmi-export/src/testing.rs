//! Test support: an FMU instance driven through the same C entry points an importer calls,
//! with its log lines captured (through fmi-sys's C shim for the variadic logger).

// FMU-state pointers are handed to the layer as an importer would; the layer checks them.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use crate::api;
use crate::model::Model;
use crate::state::State;
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::marker::PhantomData;
use std::sync::Mutex;

static LINES: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        let mut lines = LINES.lock().unwrap_or_else(|e| e.into_inner());
        lines.push((r.target().to_string(), r.level(), r.args().to_string()));
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

fn install() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// The importer's callbacks, with fmi-sys's variadic logger.
pub fn callbacks() -> fmi2CallbackFunctions {
    install();
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// Drops the lines logged so far under `instance_name` (a long test keeps memory flat).
pub fn forget_lines(instance_name: &str) {
    LINES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .retain(|(t, _, _)| t != instance_name);
}

/// Every line logged so far under `instance_name`.
pub fn lines_of(instance_name: &str) -> Vec<String> {
    LINES
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .filter(|(t, _, _)| t == instance_name)
        .map(|(_, _, m)| m.clone())
        .collect()
}

/// Calls fmi2Instantiate; `None` if it returned NULL.
pub fn instantiate<M: Model>(
    name: &str,
    guid: &str,
    fmu_type: fmi2Type,
    logging_on: bool,
) -> Option<Instance<M>> {
    instantiate_at(name, guid, fmu_type, logging_on, None)
}

/// Calls fmi2Instantiate with fmuResourceLocation `resources` (NULL if None).
pub fn instantiate_at<M: Model>(
    name: &str,
    guid: &str,
    fmu_type: fmi2Type,
    logging_on: bool,
    resources: Option<&str>,
) -> Option<Instance<M>> {
    let cb = callbacks();
    let n = CString::new(name).unwrap();
    let g = CString::new(guid).unwrap();
    let r = resources.map(|r| CString::new(r).unwrap());
    // SAFETY: the strings are NUL-terminated and live, the callbacks a valid struct.
    let c = unsafe {
        api::instantiate::<M>(
            n.as_ptr(),
            fmu_type,
            g.as_ptr(),
            r.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
            &cb,
            0,
            logging_on as i32,
        )
    };
    (!c.is_null()).then(|| Instance {
        c,
        name: name.to_string(),
        _m: PhantomData,
    })
}

/// An instance of `M`, freed on drop.
pub struct Instance<M: Model> {
    pub c: fmi2Component,
    pub name: String,
    _m: PhantomData<M>,
}

// SAFETY: the component is used from one thread at a time, as FMI requires, and owns
// nothing tied to the thread that made it.
unsafe impl<M: Model> Send for Instance<M> {}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::free_instance::<M>(self.c) }
    }
}

impl<M: Model> Instance<M> {
    /// A co-simulation instance with the right GUID.
    pub fn new(name: &str) -> Self {
        instantiate::<M>(name, &crate::guid::<M>(), fmi2Type_fmi2CoSimulation, false)
            .expect("instantiates")
    }

    /// The log lines of this instance so far.
    pub fn lines(&self) -> Vec<String> {
        lines_of(&self.name)
    }

    /// The last log line, or "".
    pub fn last_line(&self) -> String {
        self.lines().pop().unwrap_or_default()
    }

    /// The state of the state machine.
    pub fn state(&self) -> State {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { (*(self.c as *const crate::instance::Instance<M>)).state() }
    }

    /// The model inside, for white-box checks.
    pub fn model(&self) -> M {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe {
            (*(self.c as *const crate::instance::Instance<M>))
                .model
                .clone()
        }
    }

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe {
            api::setup_experiment::<M>(
                self.c,
                tolerance.is_some() as i32,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::enter_initialization_mode::<M>(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::exit_initialization_mode::<M>(self.c) }
    }
    /// setup(None, 0, None), enter and exit initialization mode, each must be fmi2OK.
    pub fn initialize(&self) {
        assert_eq!(
            self.setup(None, 0.0, None),
            fmi2Status_fmi2OK,
            "{}",
            self.last_line()
        );
        assert_eq!(self.enter_init(), fmi2Status_fmi2OK, "{}", self.last_line());
        assert_eq!(self.exit_init(), fmi2Status_fmi2OK, "{}", self.last_line());
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::do_step::<M>(self.c, t, h, 0) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::terminate::<M>(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::reset::<M>(self.c) }
    }
    pub fn get_real(&self, vr: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![0.0; vr.len()];
        let s = self.get_real_into(vr, &mut v);
        (s, v)
    }
    /// fmi2GetReal into `out`, without the allocation of [`Self::get_real`] (for benchmarks).
    pub fn get_real_into(&self, vr: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vr.len(), out.len());
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::get_real::<M>(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, fmi2Status_fmi2OK, "{}", self.last_line());
        v[0]
    }
    pub fn set_real(&self, vr: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len());
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::set_real::<M>(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }
    pub fn get_integer(&self, vr: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut v = vec![0; vr.len()];
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let s = unsafe { api::get_integer::<M>(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_integer(&self, vr: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::set_integer::<M>(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }
    pub fn get_boolean(&self, vr: &[u32]) -> (fmi2Status, Vec<bool>) {
        let mut v = vec![0; vr.len()];
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let s = unsafe { api::get_boolean::<M>(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v.into_iter().map(|b| b != 0).collect())
    }
    pub fn set_boolean(&self, vr: &[u32], values: &[bool]) -> fmi2Status {
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::set_boolean::<M>(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    /// fmi2GetFMUstate into a new state.
    pub fn get_fmu_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let status = unsafe { api::get_fmu_state::<M>(self.c, &mut s) };
        (status, s)
    }
    pub fn set_fmu_state(&self, s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::set_fmu_state::<M>(self.c, s) }
    }
    pub fn free_fmu_state(&self, mut s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        unsafe { api::free_fmu_state::<M>(self.c, &mut s) }
    }
    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate.
    pub fn serialize(&self, s: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let st = unsafe { api::serialized_fmu_state_size::<M>(self.c, s, &mut size) };
        if st != fmi2Status_fmi2OK {
            return (st, vec![]);
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let st = unsafe {
            api::serialize_fmu_state::<M>(self.c, s, bytes.as_mut_ptr() as *mut fmi2Byte, size)
        };
        (st, bytes)
    }
    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: self.c is the live instance this wrapper made (freed only on drop); the
        // pointers are to live buffers of the lengths passed.
        let st = unsafe {
            api::deserialize_fmu_state::<M>(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            )
        };
        (st, s)
    }
}
