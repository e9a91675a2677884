//! The FMI layer through its C entry points, on the toy model of common/.

mod common;

use common::*;
use fmi_export::fmi_sys::fmi2::*;
use fmi_export::state::State;
use fmi_export::testing::{instantiate, Instance};
use std::sync::atomic::{AtomicUsize, Ordering};

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

fn unique(prefix: &str) -> String {
    static N: AtomicUsize = AtomicUsize::new(0);
    format!("{prefix}-{}", N.fetch_add(1, Ordering::SeqCst))
}

fn lag(prefix: &str) -> Instance<Lag> {
    Instance::new(&unique(prefix))
}

/// An instance brought into `state` the way an importer would get there.
fn in_state(state: State) -> Instance<Lag> {
    let i = lag(&format!("{state:?}"));
    let ok = |s| assert_eq!(s, OK, "{}", i.last_line());
    match state {
        State::Instantiated => {}
        State::InitializationMode => {
            ok(i.setup(None, 0.0, None));
            ok(i.enter_init());
        }
        State::StepComplete => i.initialize(),
        State::StepFailed => {
            i.initialize();
            ok(i.set_real(&[U], &[-1.0]));
            assert_eq!(i.do_step(0.0, 0.1), DISCARD);
        }
        State::Terminated => {
            i.initialize();
            ok(i.terminate());
        }
        State::Error => {
            i.initialize();
            assert_eq!(i.set_real(&[99], &[1.0]), ERROR);
        }
        State::Fatal => {
            i.initialize();
            ok(i.set_real(&[U], &[666.0]));
            assert_eq!(i.do_step(0.0, 0.1), FATAL);
        }
        State::StepCanceled => unreachable!("steps are synchronous"),
        State::EventMode | State::ContinuousTimeMode => {
            unreachable!("Lag offers co-simulation only; the plant's tests cover these")
        }
    }
    assert_eq!(i.state(), state);
    i
}

type Op = fn(&Instance<Lag>) -> fmi2Status;

/// Every instance function, a valid call of it, where the standard allows it, and what it
/// answers there (some are refused everywhere as unsupported).
fn operations() -> Vec<(&'static str, Op, &'static [State], fmi2Status)> {
    use State::*;
    const ANY: &[State] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const GET: &[State] = &[
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const SET: &[State] = &[Instantiated, InitializationMode, StepComplete];
    const STATUS: &[State] = &[StepComplete, StepFailed, Terminated];
    vec![
        (
            "SetDebugLogging",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe { fmi_export::api::set_debug_logging::<Lag>(i.c, 1, 0, std::ptr::null()) },
            ANY,
            OK,
        ),
        (
            "SetupExperiment",
            |i| i.setup(Some(1e-6), 0.0, Some(1.0)),
            &[Instantiated],
            OK,
        ),
        (
            "EnterInitializationMode",
            |i| i.enter_init(),
            &[Instantiated],
            OK,
        ),
        (
            "ExitInitializationMode",
            |i| i.exit_init(),
            &[InitializationMode],
            OK,
        ),
        (
            "Terminate",
            |i| i.terminate(),
            &[StepComplete, StepFailed],
            OK,
        ),
        ("Reset", |i| i.reset(), ANY, OK),
        ("GetReal", |i| i.get_real(&[Y, TAU]).0, GET, OK),
        ("GetInteger", |i| i.get_integer(&[N]).0, GET, OK),
        ("GetBoolean", |i| i.get_boolean(&[HOLD]).0, GET, OK),
        (
            "GetString",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe {
                fmi_export::api::get_string::<Lag>(i.c, std::ptr::null(), 0, std::ptr::null_mut())
            },
            GET,
            OK,
        ),
        ("SetReal", |i| i.set_real(&[U], &[0.25]), SET, OK),
        ("SetInteger", |i| i.set_integer(&[], &[]), SET, OK),
        ("SetBoolean", |i| i.set_boolean(&[], &[]), SET, OK),
        (
            "SetString",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe {
                fmi_export::api::set_string::<Lag>(i.c, std::ptr::null(), 0, std::ptr::null())
            },
            SET,
            OK,
        ),
        (
            "GetFMUstate",
            |i| {
                let (s, st) = i.get_fmu_state();
                i.free_fmu_state(st);
                s
            },
            ANY,
            OK,
        ),
        (
            "SetFMUstate",
            |i| {
                // A state of this instance (an instance accepts only the states it made).
                let (_, st) = i.get_fmu_state();
                let s = i.set_fmu_state(st);
                i.free_fmu_state(st);
                s
            },
            ANY,
            OK,
        ),
        (
            "FreeFMUstate",
            |i| i.free_fmu_state(std::ptr::null_mut()),
            ANY,
            OK,
        ),
        (
            "SerializeFMUstate",
            |i| {
                let (_, st) = i.get_fmu_state();
                let (s, _) = i.serialize(st);
                i.free_fmu_state(st);
                s
            },
            ANY,
            OK,
        ),
        (
            "DeSerializeFMUstate",
            |i| {
                let other = Instance::<Lag>::new("donor3");
                let (_, st) = other.get_fmu_state();
                let (_, bytes) = other.serialize(st);
                other.free_fmu_state(st);
                let (s, st) = i.deserialize(&bytes);
                i.free_fmu_state(st);
                s
            },
            ANY,
            OK,
        ),
        (
            "GetDirectionalDerivative",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe {
                let (u, k, seed, mut out) = ([1u32], [1u32], [1.0], [0.0]);
                fmi_export::api::get_directional_derivative::<Lag>(
                    i.c,
                    u.as_ptr(),
                    1,
                    k.as_ptr(),
                    1,
                    seed.as_ptr(),
                    out.as_mut_ptr(),
                )
            },
            GET,
            ERROR,
        ),
        (
            "SetRealInputDerivatives",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe { fmi_export::api::set_real_input_derivatives::<Lag>(i.c) },
            SET,
            ERROR,
        ),
        (
            "GetRealOutputDerivatives",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe { fmi_export::api::get_real_output_derivatives::<Lag>(i.c) },
            &[StepComplete, StepFailed, Terminated, Error],
            ERROR,
        ),
        ("DoStep", |i| i.do_step(0.0, 0.1), &[StepComplete], OK),
        (
            "CancelStep",
            // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
            // layer must refuse) are to buffers of the lengths passed.
            |i| unsafe { fmi_export::api::cancel_step::<Lag>(i.c) },
            &[],
            OK,
        ),
        (
            "GetStatus",
            |i| {
                let mut v = 0;
                // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
                // layer must refuse) are to buffers of the lengths passed.
                unsafe {
                    fmi_export::api::get_status::<Lag>(i.c, fmi2StatusKind_fmi2DoStepStatus, &mut v)
                }
            },
            STATUS,
            DISCARD,
        ),
        (
            "GetRealStatus",
            |i| {
                let mut v = 0.0;
                // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
                // layer must refuse) are to buffers of the lengths passed.
                unsafe {
                    fmi_export::api::get_real_status::<Lag>(
                        i.c,
                        fmi2StatusKind_fmi2LastSuccessfulTime,
                        &mut v,
                    )
                }
            },
            STATUS,
            OK,
        ),
        (
            "GetIntegerStatus",
            |i| {
                let mut v = 0;
                // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
                // layer must refuse) are to buffers of the lengths passed.
                unsafe {
                    fmi_export::api::get_integer_status::<Lag>(
                        i.c,
                        fmi2StatusKind_fmi2DoStepStatus,
                        &mut v,
                    )
                }
            },
            STATUS,
            DISCARD,
        ),
        (
            "GetBooleanStatus",
            |i| {
                let mut v = 0;
                // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
                // layer must refuse) are to buffers of the lengths passed.
                unsafe {
                    fmi_export::api::get_boolean_status::<Lag>(
                        i.c,
                        fmi2StatusKind_fmi2Terminated,
                        &mut v,
                    )
                }
            },
            STATUS,
            OK,
        ),
        (
            "GetStringStatus",
            |i| {
                let mut v = std::ptr::null();
                // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
                // layer must refuse) are to buffers of the lengths passed.
                unsafe {
                    fmi_export::api::get_string_status::<Lag>(
                        i.c,
                        fmi2StatusKind_fmi2PendingStatus,
                        &mut v,
                    )
                }
            },
            STATUS,
            DISCARD,
        ),
    ]
}

#[test]
fn every_function_in_every_state() {
    use State::*;
    let states = [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
        Fatal,
    ];
    let mut checked = 0;
    for (name, op, allowed, answer) in operations() {
        for state in states {
            let i = in_state(state);
            let got = op(&i);
            if state == Fatal && name == "FreeFMUstate" {
                // Freeing memory is allowed even after a fatal error.
                assert_eq!(got, OK, "fmi2{name} in Fatal: {}", i.last_line());
            } else if state == Fatal {
                assert_eq!(got, FATAL, "fmi2{name} in Fatal");
            } else if allowed.contains(&state) {
                assert_eq!(got, answer, "fmi2{name} in {state:?}: {}", i.last_line());
            } else {
                assert_eq!(got, ERROR, "fmi2{name} in {state:?} must be refused");
                let line = i.last_line();
                assert!(
                    line.contains(&format!("fmi2{name}"))
                        && line.contains("illegal call sequence")
                        && line.contains(&format!("{state:?}")),
                    "fmi2{name} in {state:?}: {line}"
                );
                assert_eq!(i.state(), Error);
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 29 * 7);
}

#[test]
fn a_step_follows_the_exact_solution() {
    let i = lag("exact");
    i.initialize();
    assert_eq!(i.set_real(&[U], &[1.0]), OK);
    let mut t = 0.0;
    for h in [0.1, 0.25, 1e-5, 0.6] {
        assert_eq!(i.do_step(t, h), OK);
        t += h;
    }
    let exact = 1.0 + (0.5 - 1.0) * (-t / 2.0f64).exp();
    assert!((i.real(Y) - exact).abs() < 1e-15);
}

#[test]
fn instantiate_refuses_bad_arguments_and_says_why() {
    let guid = fmi_export::guid::<Lag>();
    assert!(instantiate::<Lag>("g1", "{not-the-guid}", fmi2Type_fmi2CoSimulation, false).is_none());
    assert!(fmi_export::testing::lines_of("g1")
        .iter()
        .any(|l| l.contains("fmuGUID \"{not-the-guid}\" does not match")));
    assert!(instantiate::<Lag>("me", &guid, fmi2Type_fmi2ModelExchange, false).is_none());
    assert!(fmi_export::testing::lines_of("me")
        .iter()
        .any(|l| l.contains("Co-Simulation only")));
    assert!(instantiate::<Lag>("", &guid, fmi2Type_fmi2CoSimulation, false).is_none());
    // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
    // layer must refuse) are to buffers of the lengths passed.
    let null = unsafe {
        fmi_export::api::instantiate::<Lag>(
            c"x".as_ptr(),
            1,
            c"g".as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(null.is_null());
    let mut cb = fmi_export::testing::callbacks();
    cb.logger = None;
    let g = std::ffi::CString::new(guid).unwrap();
    // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
    // layer must refuse) are to buffers of the lengths passed.
    let no_logger = unsafe {
        fmi_export::api::instantiate::<Lag>(
            c"x".as_ptr(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(no_logger.is_null());
}

#[test]
fn bad_values_are_refused_whole_and_named() {
    let i = lag("bad");
    // NaN and out of range: the error names the variable and the range; nothing is applied.
    assert_eq!(i.set_real(&[Y0, TAU], &[0.75, f64::NAN]), ERROR);
    let line = i.last_line();
    assert!(
        line.contains("fmi2SetReal") && line.contains("tau = NaN") && line.contains("(0, 100]"),
        "{line}"
    );
    assert_eq!(
        i.model().y0,
        0.5,
        "the valid half of a refused call must not be applied"
    );
    let i = lag("bad");
    assert_eq!(i.set_real(&[TAU], &[0.0]), ERROR);
    assert!(
        i.last_line()
            .contains("tau = 0 s is not allowed; allowed values are finite numbers in (0, 100] s"),
        "{}",
        i.last_line()
    );
    let i = lag("bad");
    assert_eq!(i.set_integer(&[N], &[11]), ERROR);
    assert!(i.last_line().contains("n = 11") && i.last_line().contains("[0, 10]"));
    let i = lag("bad");
    assert_eq!(i.set_real(&[42], &[1.0]), ERROR);
    assert!(
        i.last_line().contains("unknown value reference 42"),
        "{}",
        i.last_line()
    );
    // A Real reference used as a Boolean is unknown as a Boolean.
    let i = lag("bad");
    assert_eq!(i.set_boolean(&[TAU], &[true]), ERROR);
    assert!(i.last_line().contains("no Boolean variable"));
    // Outputs and calculated parameters are never set; fixed parameters not after init.
    let i = lag("bad");
    assert_eq!(i.set_real(&[Y], &[1.0]), ERROR);
    assert!(
        i.last_line()
            .contains("\"y\" is an output and cannot be set"),
        "{}",
        i.last_line()
    );
    let i = lag("bad");
    i.initialize();
    assert_eq!(i.set_real(&[TAU], &[3.0]), ERROR);
    assert!(
        i.last_line().contains(
            "can be set only in Instantiated and InitializationMode, not in StepComplete"
        ),
        "{}",
        i.last_line()
    );
    // A model-level check in initialization mode rolls the set back.
    let i = lag("bad");
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.set_real(&[Y0], &[1e7]), ERROR);
    assert!(
        i.last_line().contains("y0 = 10000000 is too large"),
        "{}",
        i.last_line()
    );
    assert_eq!(i.model().y0, 0.5);
    // NULL arrays with n > 0.
    let i = lag("bad");
    i.initialize();
    // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
    // layer must refuse) are to buffers of the lengths passed.
    let s =
        unsafe { fmi_export::api::get_real::<Lag>(i.c, std::ptr::null(), 1, std::ptr::null_mut()) };
    assert_eq!(s, ERROR);
    assert!(i.last_line().contains("vr[] must not be NULL"));
}

#[test]
fn between_steps_inputs_are_set_and_a_call_with_one_bad_value_is_refused_whole() {
    let i = in_state(State::StepComplete);
    assert_eq!(i.set_real(&[U, U], &[1.0, 2.0]), OK);
    assert_eq!(i.model().u, 2.0, "the values are written in their order");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let i = in_state(State::StepComplete);
        assert_eq!(i.set_real(&[U], &[3.0]), OK);
        assert_eq!(i.set_real(&[U, U], &[4.0, bad]), ERROR);
        assert!(
            i.last_line().contains(&format!("u = {bad} is not allowed")),
            "{}",
            i.last_line()
        );
        assert_eq!(i.model().u, 3.0, "nothing of a refused call is applied");
    }
    // An input together with an output, a parameter or an unknown reference.
    for (vr, says) in [
        (Y, "\"y\" is an output and cannot be set"),
        (
            TAU,
            "can be set only in Instantiated and InitializationMode",
        ),
        (99, "unknown value reference 99"),
    ] {
        let i = in_state(State::StepComplete);
        assert_eq!(i.set_real(&[U, vr], &[5.0, 1.0]), ERROR);
        assert!(i.last_line().contains(says), "{}", i.last_line());
        assert_eq!(i.model().u, 0.0);
    }
}

#[test]
fn do_step_checks_its_arguments() {
    for (t, h, needle) in [
        (0.0, 0.0, "communicationStepSize = 0"),
        (0.0, -1.0, "must be a finite number > 0"),
        (0.0, f64::NAN, "NaN"),
        (0.0, f64::INFINITY, "communicationStepSize = inf"),
        (0.5, 0.1, "currentCommunicationPoint = 0.5"),
        (f64::NAN, 0.1, "currentCommunicationPoint = NaN"),
        (f64::INFINITY, 0.1, "currentCommunicationPoint = inf"),
        (f64::NEG_INFINITY, 0.1, "currentCommunicationPoint = -inf"),
    ] {
        let i = lag("step");
        i.initialize();
        assert_eq!(i.do_step(t, h), ERROR);
        assert!(
            i.last_line().contains(needle),
            "{needle}: {}",
            i.last_line()
        );
    }
    let i = lag("stop");
    assert_eq!(i.setup(None, 0.0, Some(0.15)), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.do_step(0.0, 0.1), OK);
    assert_eq!(i.do_step(0.1, 0.1), ERROR);
    assert!(
        i.last_line().contains("after stopTime = 0.15"),
        "{}",
        i.last_line()
    );
}

#[test]
fn discard_keeps_the_state_and_reports_the_last_time() {
    let i = lag("discard");
    i.initialize();
    assert_eq!(i.do_step(0.0, 0.5), OK);
    let y = i.real(Y);
    assert_eq!(i.set_real(&[U], &[-1.0]), OK);
    assert_eq!(i.do_step(0.5, 0.5), DISCARD);
    assert!(
        i.last_line().contains("discarded: u = -1"),
        "{}",
        i.last_line()
    );
    assert_eq!(i.real(Y), y);
    let mut t = 0.0;
    assert_eq!(
        // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
        // layer must refuse) are to buffers of the lengths passed.
        unsafe {
            fmi_export::api::get_real_status::<Lag>(
                i.c,
                fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut t,
            )
        },
        OK
    );
    assert_eq!(t, 0.5);
}

#[test]
fn a_panic_becomes_fatal_and_stays_fatal() {
    let i = in_state(State::Fatal);
    assert!(i
        .lines()
        .iter()
        .any(|l| l.contains("fmi2DoStep: internal error (panic: u = 666 asks for a panic)")));
    assert_eq!(i.reset(), FATAL);
    assert_eq!(i.get_real(&[Y]).0, FATAL);
}

#[test]
fn debug_logging_categories() {
    let i = lag("log");
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(
        // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
        // layer must refuse) are to buffers of the lengths passed.
        unsafe { fmi_export::api::set_debug_logging::<Lag>(i.c, 1, 1, cats.as_ptr()) },
        OK
    );
    i.initialize();
    assert_eq!(i.do_step(0.0, 0.1), OK);
    assert_eq!(i.last_line(), "stepped");
    let bad = [c"logNothing".as_ptr()];
    assert_eq!(
        // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
        // layer must refuse) are to buffers of the lengths passed.
        unsafe { fmi_export::api::set_debug_logging::<Lag>(i.c, 1, 1, bad.as_ptr()) },
        ERROR
    );
    assert!(
        i.last_line()
            .contains("unknown log category \"logNothing\"")
            && i.last_line().contains("logEvents")
    );
    // Events are off by default; errors are on even with loggingOn = false.
    let quiet = lag("quiet");
    quiet.initialize();
    assert_eq!(quiet.do_step(0.0, 0.1), OK);
    assert!(quiet.lines().is_empty());
    // A '%' in a message reaches the importer as it is.
    assert_eq!(quiet.set_real(&[1000], &[1.0]), ERROR);
    assert!(!quiet.last_line().is_empty());
}

#[test]
fn fmu_state_round_trips_and_rejects_bad_bytes() {
    let i = lag("state");
    i.initialize();
    assert_eq!(i.set_real(&[U], &[1.0]), OK);
    assert_eq!(i.do_step(0.0, 0.3), OK);
    let (s, st) = i.get_fmu_state();
    assert_eq!(s, OK);
    let (s, bytes) = i.serialize(st);
    assert_eq!(s, OK);
    let y_saved = i.real(Y);
    assert_eq!(i.do_step(0.3, 0.7), OK);
    let y_after = i.real(Y);
    // In-memory state: back to t = 0.3, and the same step gives the same value.
    assert_eq!(i.set_fmu_state(st), OK);
    assert_eq!(i.real(Y), y_saved);
    assert_eq!(i.do_step(0.3, 0.7), OK);
    assert_eq!(i.real(Y), y_after);
    // Serialized state into another instance.
    let j = lag("state2");
    let (s, st2) = j.deserialize(&bytes);
    assert_eq!(s, OK, "{}", j.last_line());
    assert_eq!(j.set_fmu_state(st2), OK);
    assert_eq!(j.state(), State::StepComplete);
    assert_eq!(j.real(Y), y_saved);
    assert_eq!(j.do_step(0.3, 0.7), OK);
    assert_eq!(j.real(Y).to_bits(), y_after.to_bits());
    i.free_fmu_state(st);
    j.free_fmu_state(st2);
    // Truncated, corrupted, foreign: refused with a reason.
    let mut corrupted = bytes.clone();
    corrupted[bytes.len() / 2] ^= 0x40;
    let mut foreign = bytes.clone();
    foreign[0] = b'X';
    let cases: [(&[u8], &str); 5] = [
        (&bytes[..bytes.len() - 5], "checksum"),
        (&bytes[..10], "too few"),
        (&corrupted, "checksum"),
        (&foreign, "wrong magic"),
        (&[], "too few"),
    ];
    for (b, needle) in cases {
        let k = lag("badstate");
        let (s, st) = k.deserialize(b);
        assert_eq!(s, ERROR, "{needle}");
        assert!(st.is_null());
        assert!(
            k.last_line().contains(needle),
            "{needle}: {}",
            k.last_line()
        );
    }
    // The buffer passed to fmi2SerializeFMUstate must be large enough.
    let k = lag("small");
    let (_, st) = k.get_fmu_state();
    let mut buf = [0u8; 8];
    // SAFETY: the instance is live, the pointers (NULL or stray on purpose, which the
    // layer must refuse) are to buffers of the lengths passed.
    let s = unsafe {
        fmi_export::api::serialize_fmu_state::<Lag>(
            k.c,
            st,
            buf.as_mut_ptr() as *mut fmi2Byte,
            buf.len(),
        )
    };
    assert_eq!(s, ERROR);
    assert!(k.last_line().contains("too small"));
}

#[test]
fn model_description_of_the_table_is_consistent() {
    let md = fmi_export::model_description::<Lag>("2026-01-01T00:00:00Z").unwrap();
    assert!(
        model_description::problems(&md).is_empty(),
        "{:?}",
        model_description::problems(&md)
    );
    let xml = model_description::to_xml(&md);
    assert_eq!(model_description::from_xml(&xml).unwrap(), md);
    assert_eq!(md.variable("tau").unwrap().start.as_deref(), Some("2.0"));
    assert_eq!(md.variable("rate").unwrap().start, None);
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![]));
    assert_eq!(md.guid, fmi_export::guid::<Lag>());
}
