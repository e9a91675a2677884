//! The FMI 3.0 C entry points on the toy model of common/: the same behaviour as FMI 2.0's
//! under FMI 3.0's names, statuses and states.

mod common;

use common::*;
use fmi_export::fmi3::api;
use fmi_export::fmi_sys::fmi3::*;
use fmi_export::testing::Instance as Fmi2Instance;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

const OK: fmi3Status = fmi3Status_fmi3OK;
const DISCARD: fmi3Status = fmi3Status_fmi3Discard;
const ERROR: fmi3Status = fmi3Status_fmi3Error;

/// Every message logged, with the instance environment it came with.
static LINES: Mutex<Vec<(usize, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the layer passes NUL-terminated strings that live during the call.
    let (category, message) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(message)) };
    LINES.lock().unwrap().push((
        env as usize,
        format!(
            "[{}] {}",
            category.to_string_lossy(),
            message.to_string_lossy()
        ),
    ));
}

fn lines_of(env: usize) -> Vec<String> {
    LINES
        .lock()
        .unwrap()
        .iter()
        .filter(|(e, _)| *e == env)
        .map(|(_, l)| l.clone())
        .collect()
}

/// One FMI 3.0 Co-Simulation instance of Lag, freed when dropped.
struct Lag3 {
    instance: fmi3Instance,
    env: usize,
}

fn next_env() -> usize {
    static N: AtomicUsize = AtomicUsize::new(1);
    N.fetch_add(1, Ordering::SeqCst)
}

/// fmi3InstantiateCoSimulation of Lag with these arguments; NULL or the instance.
fn instantiate(token: &str, logging_on: bool, event_mode_used: bool) -> (fmi3Instance, usize) {
    let env = next_env();
    let token = CString::new(token).unwrap();
    // SAFETY: valid strings and callback; no intermediate variables.
    let instance = unsafe {
        api::instantiate_co_simulation::<Lag>(
            c"lag3".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            logging_on,
            event_mode_used,
            false,
            ptr::null(),
            0,
            env as *mut c_void,
            Some(log_message),
            None,
        )
    };
    (instance, env)
}

impl Lag3 {
    fn new(logging_on: bool) -> Self {
        let (instance, env) = instantiate(&fmi_export::guid::<Lag>(), logging_on, false);
        assert!(!instance.is_null());
        Lag3 { instance, env }
    }

    fn last_line(&self) -> String {
        lines_of(self.env).pop().unwrap_or_default()
    }

    fn initialize(&self) {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                api::enter_initialization_mode::<Lag>(self.instance, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(api::exit_initialization_mode::<Lag>(self.instance), OK);
        }
    }

    fn get_float64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: a live instance and arrays of the lengths passed.
        let s = unsafe {
            api::get_float64::<Lag>(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        (s, out)
    }

    fn set_float64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        // SAFETY: a live instance and arrays of the lengths passed.
        unsafe {
            api::set::<Lag, fmi_export::values::Float64>(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn set_boolean_bytes(&self, vrs: &[u32], values: &[u8]) -> fmi3Status {
        // SAFETY: a live instance and arrays of the lengths passed.
        unsafe {
            api::set::<Lag, fmi_export::values::Boolean3>(
                self.instance,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn do_step(&self, t: f64, h: f64) -> (fmi3Status, [bool; 3], f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: a live instance and four writable flags.
        let s = unsafe {
            api::do_step::<Lag>(
                self.instance,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (s, [event, terminate, early], last)
    }
}

impl Drop for Lag3 {
    fn drop(&mut self) {
        // SAFETY: made by instantiate_co_simulation, freed once.
        unsafe { api::free_instance::<Lag>(self.instance) }
    }
}

#[test]
fn a_co_simulation_run_through_fmi3_equals_the_fmi2_run_bit_for_bit() {
    let three = Lag3::new(false);
    let two = Fmi2Instance::<Lag>::new("lag2-twin");
    three.initialize();
    two.initialize();
    let mut t = 0.0;
    for (k, u) in [1.0, 1.0, -0.5, 2.0, 2.0, 0.25].into_iter().enumerate() {
        assert_eq!(three.set_float64(&[U], &[u]), OK);
        assert_eq!(two.set_real(&[U], &[u]), 0);
        let h = 0.1 + 0.05 * k as f64;
        let (s, flags, last) = three.do_step(t, h);
        assert_eq!((s, flags), (OK, [false; 3]), "{}", three.last_line());
        assert_eq!(two.do_step(t, h), 0);
        t += h;
        assert_eq!(last, t);
        let (s, y) = three.get_float64(&[Y]);
        assert_eq!(s, OK);
        assert_eq!(y[0].to_bits(), two.real(Y).to_bits());
    }
}

#[test]
fn time_is_the_independent_variable_readable_and_never_set() {
    let i = Lag3::new(true);
    let time = fmi_export::time_value_reference::<Lag>();
    assert_eq!(time, RATE + 1, "the one after the table's largest");
    i.initialize();
    assert_eq!(i.do_step(0.0, 0.25).0, OK);
    let (s, v) = i.get_float64(&[Y, time, U]);
    assert_eq!(s, OK);
    assert_eq!(v[1], 0.25);
    assert_eq!(i.set_float64(&[time], &[1.0]), ERROR);
    assert!(
        i.last_line().contains("fmi3SetFloat64") && i.last_line().contains("independent"),
        "{}",
        i.last_line()
    );
}

#[test]
fn values_need_as_many_values_as_value_references() {
    let i = Lag3::new(true);
    let mut out = [0.0; 1];
    // SAFETY: a live instance; the arrays are at least as long as the lengths passed.
    let s = unsafe { api::get_float64::<Lag>(i.instance, [Y, U].as_ptr(), 2, out.as_mut_ptr(), 1) };
    assert_eq!(s, ERROR);
    assert!(i.last_line().contains("nValues = 1"), "{}", i.last_line());
}

#[test]
fn a_boolean_byte_other_than_0_or_1_is_refused_with_the_variable_named() {
    let i = Lag3::new(true);
    assert_eq!(i.set_boolean_bytes(&[HOLD], &[2]), ERROR);
    let line = i.last_line();
    assert!(
        line.contains("fmi3SetBoolean") && line.contains("hold = 2"),
        "{line}"
    );
    let i = Lag3::new(true);
    assert_eq!(i.set_boolean_bytes(&[HOLD], &[1]), OK);
}

#[test]
fn after_an_error_the_instance_is_terminated_and_says_so_in_fmi3_names() {
    let i = Lag3::new(true);
    i.initialize();
    assert_eq!(i.set_float64(&[99], &[1.0]), ERROR);
    assert!(
        i.last_line().contains("no Float64 variable"),
        "{}",
        i.last_line()
    );
    assert_eq!(i.do_step(0.0, 0.1).0, ERROR);
    let line = i.last_line();
    assert!(
        line.contains("fmi3DoStep")
            && line.contains("Terminated (after an error)")
            && line.contains("only in StepMode"),
        "{line}"
    );
    // SAFETY: a live instance.
    assert_eq!(unsafe { api::reset::<Lag>(i.instance) }, OK);
    i.initialize();
    assert_eq!(i.do_step(0.0, 0.1).0, OK);
}

#[test]
fn a_discarded_step_reports_the_last_successful_time() {
    let i = Lag3::new(true);
    i.initialize();
    assert_eq!(i.do_step(0.0, 0.5).0, OK);
    assert_eq!(i.set_float64(&[U], &[-1.0]), OK);
    let (s, flags, last) = i.do_step(0.5, 0.5);
    assert_eq!(s, DISCARD);
    assert_eq!(flags, [false; 3]);
    assert_eq!(last, 0.5);
}

#[test]
fn what_is_not_offered_is_refused_with_the_reason() {
    let (none, env) = instantiate("{not-the-token}", true, false);
    assert!(none.is_null());
    assert!(lines_of(env)
        .iter()
        .any(|l| l.contains("instantiationToken")));
    let (none, env) = instantiate(&fmi_export::guid::<Lag>(), true, true);
    assert!(none.is_null());
    assert!(lines_of(env)
        .iter()
        .any(|l| l.contains("hasEventMode = false")));
    let env = next_env();
    let token = CString::new(fmi_export::guid::<Lag>()).unwrap();
    // SAFETY: valid strings and callback.
    let me = unsafe {
        api::instantiate_model_exchange::<Lag>(
            c"me".as_ptr() as *const c_char,
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            env as *mut c_void,
            Some(log_message),
        )
    };
    assert!(me.is_null(), "Lag has no continuous states");
    assert!(lines_of(env)
        .iter()
        .any(|l| l.contains("fmi3InstantiateModelExchange") && l.contains("Co-Simulation only")));
    let i = Lag3::new(true);
    i.initialize();
    // SAFETY: a live instance.
    let s = unsafe { api::enter_continuous_time_mode::<Lag>(i.instance) };
    assert_eq!(s, ERROR);
    assert!(
        i.last_line().contains("fmi3EnterContinuousTimeMode")
            && i.last_line().contains("Co-Simulation only"),
        "{}",
        i.last_line()
    );
    // SAFETY: a live instance.
    assert_eq!(unsafe { api::reset::<Lag>(i.instance) }, OK);
    i.initialize();
    // SAFETY: a live instance.
    assert_eq!(unsafe { api::enter_event_mode::<Lag>(i.instance) }, ERROR);
    assert!(
        i.last_line().contains("hasEventMode = false"),
        "{}",
        i.last_line()
    );
    // SAFETY: a live instance.
    assert_eq!(unsafe { api::reset::<Lag>(i.instance) }, OK);
    i.initialize();
    // SAFETY: a live instance.
    let s = unsafe { api::not_offered::<Lag>(i.instance, "fmi3EnterEventMode", "no event mode") };
    assert_eq!(s, ERROR);
    assert!(i.last_line().contains("fmi3EnterEventMode: no event mode"));
}

#[test]
fn with_logging_off_nothing_is_logged_and_the_status_still_says_it() {
    let i = Lag3::new(false);
    assert_eq!(i.set_float64(&[TAU], &[f64::NAN]), ERROR);
    assert!(lines_of(i.env).is_empty());
}

#[test]
fn an_fmu_state_survives_serialization_through_fmi3() {
    let i = Lag3::new(true);
    i.initialize();
    assert_eq!(i.set_float64(&[U], &[1.0]), OK);
    assert_eq!(i.do_step(0.0, 0.3).0, OK);
    let mut state: fmi3FMUState = ptr::null_mut();
    let mut size = 0;
    // SAFETY: a live instance, and the state and buffer it hands out.
    unsafe {
        assert_eq!(api::get_fmu_state::<Lag>(i.instance, &mut state), OK);
        assert_eq!(
            api::serialized_fmu_state_size::<Lag>(i.instance, state, &mut size),
            OK
        );
    }
    let mut bytes = vec![0u8; size];
    let mut copy: fmi3FMUState = ptr::null_mut();
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            api::serialize_fmu_state::<Lag>(i.instance, state, bytes.as_mut_ptr(), size),
            OK
        );
        assert_eq!(
            api::deserialize_fmu_state::<Lag>(i.instance, bytes.as_ptr(), size, &mut copy),
            OK
        );
    }
    let y = i.get_float64(&[Y]).1[0];
    assert_eq!(i.do_step(0.3, 0.3).0, OK);
    assert_ne!(i.get_float64(&[Y]).1[0], y);
    // SAFETY: as above.
    unsafe {
        assert_eq!(api::set_fmu_state::<Lag>(i.instance, copy), OK);
        assert_eq!(api::free_fmu_state::<Lag>(i.instance, &mut copy), OK);
        assert_eq!(api::free_fmu_state::<Lag>(i.instance, &mut state), OK);
    }
    assert!(copy.is_null() && state.is_null());
    assert_eq!(i.get_float64(&[Y]).1[0].to_bits(), y.to_bits());
}

#[test]
fn the_fmi3_description_is_the_fmi2_one_in_fmi3_spelling() {
    let xml = fmi_export::model_description_fmi3::<Lag>("2026-01-01T00:00:00Z").unwrap();
    let guid = fmi_export::guid::<Lag>();
    assert!(xml.contains(&format!("instantiationToken=\"{guid}\"")));
    assert!(xml.contains("fmiVersion=\"3.0\""));
    assert!(xml.contains(
        "<Float64 name=\"time\" valueReference=\"8\" description=\"Simulation time\" \
         causality=\"independent\" variability=\"continuous\" unit=\"s\"/>"
    ));
    assert!(xml.contains("<Boolean name=\"hold\" valueReference=\"5\""));
    assert!(xml.contains("<Int32 name=\"n\" valueReference=\"6\""));
    assert!(xml.contains("<Output valueReference=\"2\" dependencies=\"\"/>"));
    assert!(!xml.contains("ModelExchange") && !xml.contains("ScalarVariable"));
}
