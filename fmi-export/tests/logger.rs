//! The importer's logger: called with the message as its format (every '%' doubled) and no
//! variadic arguments, so that a logger that cannot read C varargs shows the text.

mod common;

use common::*;
use fmi_export::api;
use fmi_export::fmi_sys::fmi2::*;
use fmi_export::testing::Instance;
use std::ffi::{c_char, CStr, CString};
use std::sync::Mutex;

static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// A logger as ctypes, JNA or P/Invoke callbacks are: it takes the fixed arguments only.
unsafe extern "C" fn no_varargs(
    _env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    SEEN.lock().unwrap().push(text);
}

/// What printf makes of a format without arguments: "%%" is '%'.
fn printed(format: &str) -> String {
    format.replace("%%", "%")
}

#[test]
fn a_logger_that_cannot_read_varargs_sees_the_message_itself() {
    type Variadic = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );
    // SAFETY (of the test): on x86-64 and aarch64 a callee that takes the fixed arguments only
    // is called the same way; the layer passes no variadic argument.
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let logger: Variadic = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
            ),
            Variadic,
        >(no_varargs)
    };
    let callbacks = fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("plain").unwrap();
    let guid = CString::new(fmi_export::guid::<Lag>()).unwrap();
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let c = unsafe {
        api::instantiate::<Lag>(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    // A category name full of printf directives: the message that names it must arrive whole.
    let bad = CString::new("%s%n%d 100%").unwrap();
    let cats: [*const c_char; 1] = [bad.as_ptr()];
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let s = unsafe { api::set_debug_logging::<Lag>(c, 1, 1, cats.as_ptr()) };
    assert_eq!(s, fmi2Status_fmi2Error);
    let seen = SEEN.lock().unwrap().pop().expect("a log line");
    assert!(
        printed(&seen).starts_with("fmi2SetDebugLogging: unknown log category \"%s%n%d 100%\""),
        "{seen}"
    );
    assert!(seen.contains("\"%%s%%n%%d 100%%\""), "{seen}");
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    unsafe { api::free_instance::<Lag>(c) };
}

#[test]
fn a_formatting_logger_shows_the_same_text_and_log_calls_names_the_arguments() {
    // fmi-sys's C shim formats with vsnprintf, as C importers do.
    let i = Instance::<Lag>::new("formatting");
    let bad = CString::new("50% done").unwrap();
    let cats: [*const c_char; 1] = [bad.as_ptr()];
    assert_eq!(
        // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
        // (or NULL, which the layer refuses).
        unsafe { api::set_debug_logging::<Lag>(i.c, 1, 1, cats.as_ptr()) },
        fmi2Status_fmi2Error
    );
    assert!(
        i.last_line()
            .starts_with("fmi2SetDebugLogging: unknown log category \"50% done\""),
        "{}",
        i.last_line()
    );
    let i = Instance::<Lag>::new("calls");
    let all = CString::new("logCalls").unwrap();
    let cats: [*const c_char; 1] = [all.as_ptr()];
    assert_eq!(
        // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
        // (or NULL, which the layer refuses).
        unsafe { api::set_debug_logging::<Lag>(i.c, 1, 1, cats.as_ptr()) },
        fmi2Status_fmi2OK
    );
    i.initialize();
    assert_eq!(i.set_real(&[U], &[1.5]), fmi2Status_fmi2OK);
    assert_eq!(i.do_step(0.0, 0.25), fmi2Status_fmi2OK);
    let lines = i.lines();
    assert!(
        lines.contains(&"fmi2SetReal(vr = [1], value = [1.5])".to_string()),
        "{lines:?}"
    );
    assert!(
        lines.contains(
            &"fmi2DoStep(currentCommunicationPoint = 0, communicationStepSize = 0.25)".to_string()
        ),
        "{lines:?}"
    );
}

#[test]
fn a_model_exchange_function_of_a_model_without_states_refuses_naming_itself() {
    let i = Instance::<Lag>::new("me");
    i.initialize();
    let mut dx = [0.0; 1];
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let s = unsafe {
        api::get_continuous::<Lag>(i.c, api::Continuous::Derivatives, dx.as_mut_ptr(), 1)
    };
    assert_eq!(s, fmi2Status_fmi2Error);
    assert_eq!(
        i.last_line(),
        "fmi2GetDerivatives: Lag offers Co-Simulation only; fmi2GetDerivatives is a Model Exchange function"
    );
    let i = Instance::<Lag>::new("me2");
    i.initialize();
    // SAFETY: the instance is live, the pointers are to buffers of the lengths passed
    // (or NULL, which the layer refuses).
    let s = unsafe { api::enter_event_mode::<Lag>(i.c) };
    assert_eq!(s, fmi2Status_fmi2Error);
    assert!(
        i.last_line().starts_with("fmi2EnterEventMode: "),
        "{}",
        i.last_line()
    );
}
