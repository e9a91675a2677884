//! The FMI 2.0 common and co-simulation functions, generic over the model. The
//! [`crate::export_fmi2!`] macro exports them under their C names; tests call them directly.
//!
//! Every function checks the call sequence and its arguments, logs why it fails, and catches
//! panics so that none crosses the C ABI (a panic becomes fmi2Fatal).

#![allow(clippy::missing_safety_doc)] // the safety contract is the FMI 2.0 standard's

use crate::description::guid;
use crate::instance::{rust_string, Instance, Kind};
use crate::logging::{CALLS, DISCARD, EVENTS, FATAL};
use crate::model::{Access, Causality, Model, StepContext, StepError, Variable};
use crate::snapshot::Snapshot;
use crate::state::{self, Allowed, State};
use fmi_sys::fmi2::*;
use std::any::Any;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

const OK: fmi2Status = fmi2Status_fmi2OK;
const DISCARD_STATUS: fmi2Status = fmi2Status_fmi2Discard;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL_STATUS: fmi2Status = fmi2Status_fmi2Fatal;

fn panic_text(p: &(dyn Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` if `function` is allowed in its state, turning a
/// panic into fmi2Fatal.
unsafe fn with<M: Model>(
    c: fmi2Component,
    function: &str,
    allowed: Allowed,
    body: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return ERROR; // no instance, so no logger to say why
    }
    // SAFETY: a non-null fmi2Component is one that fmi2Instantiate of this model returned.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    let result = catch_unwind(AssertUnwindSafe(|| {
        if inst.state == State::Fatal {
            inst.log(
                FATAL,
                FATAL_STATUS,
                &format!(
                    "{function}: the instance had a fatal error; only fmi2FreeInstance is allowed"
                ),
            );
            return FATAL_STATUS;
        }
        if let Err(status) = inst.check_state(function, allowed) {
            return status;
        }
        if inst.sink.is_on(CALLS) {
            inst.log(CALLS, OK, function);
        }
        body(inst)
    }));
    result.unwrap_or_else(|p| {
        inst.state = State::Fatal;
        inst.log(
            FATAL,
            FATAL_STATUS,
            &format!("{function}: internal error (panic: {})", panic_text(&*p)),
        );
        FATAL_STATUS
    })
}

/// A slice from an importer's pointer and length; `None` if the pointer is NULL and n > 0.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes an array of n elements.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes an array of n elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

#[cold]
fn null(inst: &mut Instance<impl Model>, function: &str, argument: &str) -> fmi2Status {
    inst.error(function, &format!("{argument} must not be NULL"))
}

pub fn get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr() as *const c_char
}

pub fn get_version() -> *const c_char {
    fmi2Version.as_ptr() as *const c_char
}

pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(|| {
        if functions.is_null() {
            return ptr::null_mut();
        }
        // SAFETY: non-null, and points to the importer's callback struct.
        let f = unsafe { &*functions };
        let Some(logger) = f.logger else {
            return ptr::null_mut();
        };
        let name = unsafe { rust_string(instance_name) }.unwrap_or_default();
        let shown = if name.is_empty() { "(no name)" } else { &name };
        let inst = Instance::<M>::new(shown, f.componentEnvironment, logger, logging_on != 0);
        let refuse = |why: String| {
            inst.log(
                crate::logging::ERROR,
                ERROR,
                &format!("fmi2Instantiate: {why}"),
            );
            ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("instanceName must be a non-empty string".into());
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return refuse(format!(
                "fmuType {fmu_type} is not supported: {} implements Co-Simulation only (fmi2CoSimulation = {})",
                M::INFO.identifier,
                fmi2Type_fmi2CoSimulation
            ));
        }
        let expected = guid::<M>();
        match unsafe { rust_string(fmu_guid) } {
            None => return refuse("fmuGUID is NULL".into()),
            Some(g) if g != expected => {
                return refuse(format!(
                    "fmuGUID \"{g}\" does not match the GUID of this binary, \"{expected}\" \
                     (modelDescription.xml and the binary come from different builds)"
                ))
            }
            Some(_) => {}
        }
        Box::into_raw(Box::new(inst)) as fmi2Component
    });
    made.unwrap_or(ptr::null_mut())
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: c came from fmi2Instantiate of this model and is freed once, as the standard says.
    let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance<M>) }));
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    unsafe {
        with::<M>(c, F, state::SET_DEBUG_LOGGING, |inst| {
            let Some(cats) = slice(categories, n) else {
                return null(inst, F, "categories[]");
            };
            let mut names = Vec::with_capacity(n);
            for &p in cats {
                match rust_string(p) {
                    Some(s) => names.push(s),
                    None => return null(inst, F, "an entry of categories[]"),
                }
            }
            match inst.set_debug_logging(logging_on != 0, &names) {
                Ok(()) => OK,
                Err(e) => inst.error(F, &e),
            }
        })
    }
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    unsafe {
        with::<M>(c, F, state::SETUP_EXPERIMENT, |inst| {
            if tolerance_defined != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
                return inst.error(
                    F,
                    &format!("tolerance = {tolerance}; it must be a finite number > 0"),
                );
            }
            if !start_time.is_finite() {
                return inst.error(F, &format!("startTime = {start_time}; it must be finite"));
            }
            if stop_time_defined != 0 && !(stop_time.is_finite() && stop_time >= start_time) {
                return inst.error(
                    F,
                    &format!(
                        "stopTime = {stop_time}; it must be finite and >= startTime = {start_time}"
                    ),
                );
            }
            inst.tolerance = (tolerance_defined != 0).then_some(tolerance);
            inst.start_time = start_time;
            inst.stop_time = (stop_time_defined != 0).then_some(stop_time);
            OK
        })
    }
}

/// `update` then `start` on a copy of the model, committed only if both succeed.
fn prepare<M: Model>(inst: &mut Instance<M>, function: &str, restart: bool) -> fmi2Status {
    let mut m = inst.model.clone();
    if let Err(e) = m.update() {
        return inst.error(function, &e.0);
    }
    if restart {
        m.start();
    }
    inst.model = m;
    OK
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    unsafe {
        with::<M>(c, F, state::ENTER_INITIALIZATION_MODE, |inst| {
            let status = prepare(inst, F, true);
            if status == OK {
                inst.state = State::InitializationMode;
                inst.time = inst.start_time;
                inst.last_successful_time = inst.start_time;
            }
            status
        })
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    unsafe {
        with::<M>(c, F, state::EXIT_INITIALIZATION_MODE, |inst| {
            let status = prepare(inst, F, true);
            if status == OK {
                inst.state = State::StepComplete;
            }
            status
        })
    }
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Terminate", state::TERMINATE, |inst| {
            inst.state = State::Terminated;
            OK
        })
    }
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2Reset", state::RESET, |inst| {
            inst.model = M::default();
            inst.state = State::Instantiated;
            inst.time = 0.0;
            inst.start_time = 0.0;
            inst.stop_time = None;
            inst.tolerance = None;
            inst.last_successful_time = 0.0;
            OK
        })
    }
}

/// Which value function runs, for the lookups and the messages of get_values and set_values.
#[derive(Clone, Copy)]
struct ValueCall {
    function: &'static str,
    kind: Kind,
}

/// Reads `vrs` of `kind` into `out` with `read`.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    ValueCall { function, kind }: ValueCall,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    read: impl Fn(&Access<M>, &M) -> T,
) -> fmi2Status {
    unsafe {
        with::<M>(c, function, state::GET_VALUES, |inst| {
            let Some(vrs) = slice(vr, n) else {
                return null(inst, function, "vr[]");
            };
            let Some(values) = slice_mut(out, n) else {
                return null(inst, function, "value[]");
            };
            for (&r, value) in vrs.iter().zip(values.iter_mut()) {
                match inst.lookup(kind, r) {
                    Ok(v) => *value = read(&v.access, &inst.model),
                    Err(e) => return inst.error(function, &e),
                }
            }
            OK
        })
    }
}

/// Checks every value first, then writes them all, so that a refused call changes nothing.
unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    ValueCall { function, kind }: ValueCall,
    vr: *const fmi2ValueReference,
    n: usize,
    input: *const T,
    check: impl Fn(&Variable<M>, T) -> Result<(), String>,
    write: impl Fn(&Access<M>, &mut M, T),
) -> fmi2Status {
    unsafe {
        with::<M>(c, function, state::SET_VALUES, |inst| {
            let Some(vrs) = slice(vr, n) else {
                return null(inst, function, "vr[]");
            };
            let Some(values) = slice(input, n) else {
                return null(inst, function, "value[]");
            };
            // First every value is checked, then all are written: a refused call changes nothing,
            // and no allocation is needed on this hot path.
            let mut parameter_changed = false;
            for (&r, &x) in vrs.iter().zip(values) {
                let v = match inst.lookup(kind, r) {
                    Ok(v) => v,
                    Err(e) => return inst.error(function, &e),
                };
                if let Some(why) = inst.not_settable(v) {
                    return inst.error(function, &why);
                }
                if let Err(why) = check(v, x) {
                    return inst.error(function, &why);
                }
                parameter_changed |= v.causality == Causality::Parameter;
            }
            match inst.state {
                // Parameters are checked together when initialization mode is entered.
                State::Instantiated => write_all(inst, kind, vrs, values, &write),
                // Initial values must be right at once: check and recompute on a copy.
                State::InitializationMode => {
                    let saved = inst.model.clone();
                    write_all(inst, kind, vrs, values, &write);
                    if prepare(inst, function, true) != OK {
                        inst.model = saved;
                        return ERROR;
                    }
                }
                _ if parameter_changed => {
                    let saved = inst.model.clone();
                    write_all(inst, kind, vrs, values, &write);
                    if prepare(inst, function, false) != OK {
                        inst.model = saved;
                        return ERROR;
                    }
                }
                _ => write_all(inst, kind, vrs, values, &write),
            }
            OK
        })
    }
}

/// Writes values that the first pass of `set_values` has checked.
fn write_all<M: Model, T: Copy>(
    inst: &mut Instance<M>,
    kind: Kind,
    vrs: &[fmi2ValueReference],
    values: &[T],
    write: &impl Fn(&Access<M>, &mut M, T),
) {
    for (&r, &x) in vrs.iter().zip(values) {
        let v = inst.variable(kind, r).expect("checked in the first pass");
        write(&v.access, &mut inst.model, x);
    }
}

#[inline]
fn check_real<M>(v: &Variable<M>, x: f64) -> Result<(), String> {
    if v.admits(x) {
        Ok(())
    } else {
        Err(real_not_allowed(v, x))
    }
}

#[cold]
fn real_not_allowed<M>(v: &Variable<M>, x: f64) -> String {
    format!(
        "{} = {x} is not allowed; allowed values are finite numbers in {}",
        v.name,
        v.range_text()
    )
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get_values::<M, f64>(
            c,
            ValueCall {
                function: "fmi2GetReal",
                kind: Kind::Real,
            },
            vr,
            n,
            value,
            |a, m| match a {
                Access::Real { get, .. } => get(m),
                _ => unreachable!("looked up as Real"),
            },
        )
    }
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_values::<M, i32>(
            c,
            ValueCall {
                function: "fmi2GetInteger",
                kind: Kind::Integer,
            },
            vr,
            n,
            value,
            |a, m| match a {
                Access::Integer { get, .. } => get(m),
                _ => unreachable!("looked up as Integer"),
            },
        )
    }
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_values::<M, fmi2Boolean>(
            c,
            ValueCall {
                function: "fmi2GetBoolean",
                kind: Kind::Boolean,
            },
            vr,
            n,
            value,
            |a, m| match a {
                Access::Boolean { get, .. } => get(m) as fmi2Boolean,
                _ => unreachable!("looked up as Boolean"),
            },
        )
    }
}

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // No model of this layer has String variables, so any reference is unknown.
    unsafe {
        get_values::<M, fmi2String>(
            c,
            ValueCall {
                function: "fmi2GetString",
                kind: Kind::String,
            },
            vr,
            n,
            value,
            |_, _| ptr::null(),
        )
    }
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        set_values::<M, f64>(
            c,
            ValueCall {
                function: "fmi2SetReal",
                kind: Kind::Real,
            },
            vr,
            n,
            value,
            check_real,
            |a, m, x| {
                if let Access::Real { set: Some(set), .. } = a {
                    set(m, x)
                }
            },
        )
    }
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_values::<M, i32>(
            c,
            ValueCall {
                function: "fmi2SetInteger",
                kind: Kind::Integer,
            },
            vr,
            n,
            value,
            |v, x| check_real(v, x as f64),
            |a, m, x| {
                if let Access::Integer { set: Some(set), .. } = a {
                    set(m, x)
                }
            },
        )
    }
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_values::<M, fmi2Boolean>(
            c,
            ValueCall {
                function: "fmi2SetBoolean",
                kind: Kind::Boolean,
            },
            vr,
            n,
            value,
            |_, _| Ok(()),
            |a, m, x| {
                if let Access::Boolean { set: Some(set), .. } = a {
                    set(m, x != 0)
                }
            },
        )
    }
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set_values::<M, fmi2String>(
            c,
            ValueCall {
                function: "fmi2SetString",
                kind: Kind::String,
            },
            vr,
            n,
            value,
            |_, _| Ok(()),
            |_, _, _| {},
        )
    }
}

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            let snap = Snapshot::of(inst);
            let existing = *state as *mut Snapshot<M>;
            if existing.is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else if (*existing).is_valid() {
                *existing = snap;
            } else {
                return inst.error(
                    F,
                    "*FMUstate is not NULL and is not an FMU state of this FMU",
                );
            }
            OK
        })
    }
}

/// The snapshot behind an importer's FMU state pointer, if it is one of ours.
unsafe fn snapshot<'a, M: Model>(state: fmi2FMUstate) -> Result<&'a Snapshot<M>, &'static str> {
    if state.is_null() {
        return Err("FMUstate must not be NULL");
    }
    // SAFETY: the importer passes a pointer that fmi2GetFMUstate or fmi2DeSerializeFMUstate returned.
    let s = unsafe { &*(state as *const Snapshot<M>) };
    if s.is_valid() {
        Ok(s)
    } else {
        Err("FMUstate is not an FMU state of this FMU")
    }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| match snapshot::<M>(state) {
            Ok(s) => {
                s.restore(inst);
                OK
            }
            Err(e) => inst.error(F, e),
        })
    }
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| {
            if state.is_null() || (*state).is_null() {
                return OK; // nothing to free
            }
            if let Err(e) = snapshot::<M>(*state) {
                return inst.error(F, e);
            }
            drop(Box::from_raw(*state as *mut Snapshot<M>));
            *state = ptr::null_mut();
            OK
        })
    }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| {
            if size.is_null() {
                return null(inst, F, "size");
            }
            match snapshot::<M>(state) {
                Ok(s) => {
                    *size = s.to_bytes().len();
                    OK
                }
                Err(e) => inst.error(F, e),
            }
        })
    }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| {
            let s = match snapshot::<M>(state) {
                Ok(s) => s,
                Err(e) => return inst.error(F, e),
            };
            let bytes = s.to_bytes();
            if size < bytes.len() {
                return inst.error(
                    F,
                    &format!("size = {size} is too small: the state needs {} bytes (fmi2SerializedFMUstateSize)", bytes.len()),
                );
            }
            if out.is_null() {
                return null(inst, F, "serializedState[]");
            }
            ptr::copy_nonoverlapping(bytes.as_ptr(), out as *mut u8, bytes.len());
            OK
        })
    }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        with::<M>(c, F, state::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            let Some(data) = slice(bytes as *const u8, size) else {
                return null(inst, F, "serializedState[]");
            };
            let snap = match Snapshot::<M>::from_bytes(data) {
                Ok(s) => s,
                Err(e) => return inst.error(F, &e),
            };
            let existing = *state as *mut Snapshot<M>;
            if existing.is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else if (*existing).is_valid() {
                *existing = snap;
            } else {
                return inst.error(
                    F,
                    "*FMUstate is not NULL and is not an FMU state of this FMU",
                );
            }
            OK
        })
    }
}

pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    unsafe {
        with::<M>(c, F, state::DIRECTIONAL_DERIVATIVE, |inst| {
            inst.error(
                F,
                "directional derivatives are not provided (providesDirectionalDerivative = false)",
            )
        })
    }
}

pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        with::<M>(c, F, state::SET_INPUT_DERIVATIVES, |inst| {
            inst.error(F, "input derivatives are not supported (canInterpolateInputs = false): inputs are held constant over a step")
        })
    }
}

pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    unsafe {
        with::<M>(c, F, state::GET_OUTPUT_DERIVATIVES, |inst| {
            inst.error(
                F,
                "output derivatives are not provided (maxOutputDerivativeOrder = 0)",
            )
        })
    }
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    unsafe {
        with::<M>(c, F, state::DO_STEP, |inst| {
            if !(h.is_finite() && h > 0.0) {
                return inst.error(
                    F,
                    &format!("communicationStepSize = {h}; it must be a finite number > 0"),
                );
            }
            let slack = 1e-9 * inst.time.abs().max(1.0);
            if !t.is_finite() || (t - inst.time).abs() > slack {
                return inst.error(
                    F,
                    &format!(
                        "currentCommunicationPoint = {t}, but the FMU is at t = {} (the end of the previous step)",
                        inst.time
                    ),
                );
            }
            if let Some(stop) = inst.stop_time {
                if t + h > stop + slack {
                    return inst.error(
                        F,
                        &format!("the step would end at t = {}, after stopTime = {stop} of fmi2SetupExperiment", t + h),
                    );
                }
            }
            let sink = &inst.sink;
            let events_on = sink.is_on(EVENTS);
            let mut events = |message: &str| {
                if events_on {
                    sink.log(EVENTS, OK, message)
                }
            };
            let mut ctx = StepContext {
                tolerance: inst.tolerance,
                events: &mut events,
            };
            match inst.model.do_step(t, h, &mut ctx) {
                Ok(()) => {
                    inst.time = t + h;
                    inst.last_successful_time = inst.time;
                    OK
                }
                Err(StepError::Discard(why)) => {
                    inst.state = State::StepFailed;
                    inst.last_successful_time = t;
                    inst.log(
                        DISCARD,
                        DISCARD_STATUS,
                        &format!("{F}: step from t = {t} with h = {h} discarded: {why}"),
                    );
                    DISCARD_STATUS
                }
                Err(StepError::Error(why)) => inst.error(F, &why),
            }
        })
    }
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2CancelStep", state::CANCEL_STEP, |_| OK) }
}

/// A status function: checks the state and the value pointer, then answers `kind` with
/// `answer`; `None` means the kind is not defined for this function here (fmi2Discard, since
/// fmi2DoStep never returns fmi2Pending).
unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    function: &'static str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with::<M>(c, function, state::GET_STATUS, |inst| {
            if value.is_null() {
                return null(inst, function, "value");
            }
            match answer(inst, kind) {
                Some(v) => {
                    *value = v;
                    OK
                }
                None => {
                    inst.log(
                        DISCARD,
                        DISCARD_STATUS,
                        &format!(
                            "{function}: status kind {kind} is not defined for this function here \
                             (fmi2DoStep never returns fmi2Pending)"
                        ),
                    );
                    DISCARD_STATUS
                }
            }
        })
    }
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        status_query::<M, _>(c, "fmi2GetRealStatus", kind, value, |inst, k| {
            (k == fmi2StatusKind_fmi2LastSuccessfulTime).then_some(inst.last_successful_time)
        })
    }
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // A discarded step leaves the model intact: the master may retry with a smaller step, so
    // the FMU never asks to terminate.
    unsafe {
        status_query::<M, _>(c, "fmi2GetBooleanStatus", kind, value, |_, k| {
            (k == fmi2StatusKind_fmi2Terminated).then_some(fmi2False as fmi2Boolean)
        })
    }
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}
