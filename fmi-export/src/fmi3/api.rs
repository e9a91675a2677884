//! The C entry points of FMI 3.0, generic over the model: pointers to Rust values, then the
//! safe methods of [`Instance`] ([`super::functions`]). The [`crate::export_fmi3!`] macro
//! exports them under their C names, each checked against the header's function type.
//!
//! The FMU offers Co-Simulation without event mode, and Model Exchange for a model with
//! continuous states; every other function of the header is exported too (importers look all
//! of them up) and answers fmi3Error with the reason.

#![allow(clippy::missing_safety_doc)] // the safety contract is the FMI 3.0 standard's

use super::c_logger::{Callback, Fmi3Logger};
use super::functions::{DiscreteStates, StepReport};
use crate::api::{slice, slice_mut, Component};
use crate::c_logger::rust_string;
use crate::calls::Continuous;
use crate::calls::Refusal;
use crate::description::guid;
use crate::functions::null;
use crate::instance::{Instance, Standard};
use crate::logging::CATEGORIES;
use crate::model::Model;
use crate::state;
use crate::status::Status;
use crate::values::{self, FmiType};
use fmi_sys::fmi3::*;
use std::ffi::c_char;
use std::panic::catch_unwind;
use std::ptr;

const ERROR: fmi3Status = fmi3Status_fmi3Error;

// The safe core's numbers are the header's.
const _: () = {
    assert!(Status::Ok as fmi3Status == fmi3Status_fmi3OK);
    assert!(Status::Warning as fmi3Status == fmi3Status_fmi3Warning);
    assert!(Status::Discard as fmi3Status == fmi3Status_fmi3Discard);
    assert!(Status::Error as fmi3Status == fmi3Status_fmi3Error);
    assert!(Status::Fatal as fmi3Status == fmi3Status_fmi3Fatal);
    assert!(size_of::<fmi3Boolean>() == size_of::<values::Fmi3Boolean>());
};

#[inline(always)]
fn status(s: Status) -> fmi3Status {
    s as fmi3Status
}

/// The status of `f` on the instance behind `c`; NULL is fmi3Error (no instance, no logger).
#[inline(always)]
fn on<M: Model>(mut c: Component<M>, f: impl FnOnce(&mut Instance<M>) -> Status) -> fmi3Status {
    match c.instance() {
        Some(inst) => status(f(inst)),
        None => ERROR,
    }
}

/// The instance behind the importer's `instance`, as [`Component::new`] takes it.
///
/// # Safety
/// `instance` is NULL or an fmi3Instance of this model that fmi3FreeInstance has not freed,
/// and no other call on it runs at the same time (the standard's contract).
#[inline(always)]
unsafe fn component<M: Model>(instance: fmi3Instance) -> Component<M> {
    // SAFETY: the caller's contract is Component::new's.
    unsafe { Component::new(instance) }
}

pub fn get_version() -> *const c_char {
    fmi3Version.as_ptr() as *const c_char
}

/// Logs why `function` makes no instance (if the importer asked for messages), through an
/// instance made for that alone.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string.
unsafe fn refuse_instance<M: Model>(
    function: &str,
    name: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: Option<Callback>,
    why: &str,
) {
    let _ = catch_unwind(|| {
        // SAFETY: NULL or a NUL-terminated string (the caller's contract).
        let name = unsafe { rust_string(name) }.unwrap_or_default();
        let mut inst = Instance::<M>::new(&name, Box::new(Fmi3Logger::new(env, log)), logging_on);
        inst.sink.categories_on = [logging_on; CATEGORIES.len()];
        inst.log(
            crate::logging::ERROR,
            Status::Error,
            &format!("{function}: {why}"),
        );
    });
}

/// An instance of an interface this FMU does not offer (Scheduled Execution; Model Exchange
/// for a model without continuous states): NULL, with the reason logged.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string.
pub unsafe fn instantiate_not_offered<M: Model>(
    interface: &str,
    name: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: Option<Callback>,
) -> fmi3Instance {
    let offers = if crate::model::has_model_exchange::<M>() {
        "Co-Simulation and Model Exchange"
    } else {
        "Co-Simulation only (it has no continuous states for an importer to integrate)"
    };
    let why = format!("{} offers {offers}", M::INFO.identifier);
    let function = format!("fmi3Instantiate{interface}");
    // SAFETY: the caller's string.
    unsafe { refuse_instance::<M>(&function, name, logging_on, env, log, &why) };
    ptr::null_mut()
}

/// fmi3InstantiateModelExchange: an instance of a model with continuous states; refused (as
/// [`instantiate_not_offered`]) for one without.
#[allow(clippy::too_many_arguments)] // the header's
pub unsafe fn instantiate_model_exchange<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: Option<Callback>,
) -> fmi3Instance {
    if !crate::model::has_model_exchange::<M>() {
        // SAFETY: the importer's string (the standard's contract).
        return unsafe {
            instantiate_not_offered::<M>("ModelExchange", instance_name, logging_on, env, log)
        };
    }
    let how = Interface::ModelExchange;
    // SAFETY: the importer's strings (the standard's contract).
    unsafe {
        instantiate::<M>(
            how,
            instance_name,
            token,
            resource_path,
            logging_on,
            env,
            log,
        )
    }
}

/// The interface an instance is made for.
#[derive(Clone, Copy, PartialEq)]
enum Interface {
    CoSimulation,
    ModelExchange,
}

#[allow(clippy::too_many_arguments)] // the header's
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log: Option<Callback>,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let refusal = if event_mode_used {
        Some(format!(
            "eventModeUsed = true, but {} has no event mode in Co-Simulation (hasEventMode = \
             false): its stops are located within each step",
            M::INFO.identifier
        ))
    } else if n_required_intermediate > 0 {
        Some(format!(
            "nRequiredIntermediateVariables = {n_required_intermediate}, but no variable of {} \
             has intermediateUpdate = true",
            M::INFO.identifier
        ))
    } else {
        None
    };
    if let Some(why) = refusal {
        let function = "fmi3InstantiateCoSimulation";
        // SAFETY: the importer's string (the standard's contract).
        unsafe { refuse_instance::<M>(function, instance_name, logging_on, env, log, &why) };
        return ptr::null_mut();
    }
    let how = Interface::CoSimulation;
    // SAFETY: the importer's strings (the standard's contract).
    unsafe {
        instantiate::<M>(
            how,
            instance_name,
            token,
            resource_path,
            logging_on,
            env,
            log,
        )
    }
}

/// An instance for `how`, with the checks both interfaces share.
///
/// # Safety
/// The strings are NULL or NUL-terminated.
unsafe fn instantiate<M: Model>(
    how: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: Option<Callback>,
) -> fmi3Instance {
    let function = match how {
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
    };
    let made = catch_unwind(|| {
        // SAFETY: NULL or a NUL-terminated string, as the standard says.
        let name = unsafe { rust_string(instance_name) }.unwrap_or_default();
        let shown = if name.trim().is_empty() {
            "(no name)"
        } else {
            &name
        };
        let mut inst = Instance::<M>::new(shown, Box::new(Fmi3Logger::new(env, log)), logging_on);
        inst.standard = Standard::Fmi3;
        // FMI 3.0: loggingOn = false means no message at all.
        inst.sink.categories_on = [logging_on; CATEGORIES.len()];
        inst.model_exchange = how == Interface::ModelExchange;
        let refuse = |inst: Instance<M>, why: String| {
            inst.log(
                crate::logging::ERROR,
                Status::Error,
                &format!("{function}: {why}"),
            );
            ptr::null_mut()
        };
        if name.trim().is_empty() {
            return refuse(inst, "instanceName must be a non-empty string".into());
        }
        let expected = guid::<M>();
        // SAFETY: as for the instance name.
        match unsafe { rust_string(token) } {
            None => return refuse(inst, "instantiationToken is NULL".into()),
            Some(t) if t != expected => {
                return refuse(
                    inst,
                    format!(
                        "instantiationToken \"{t}\" does not match this binary's, \
                         \"{expected}\" (modelDescription.xml and the binary come from \
                         different builds)"
                    ),
                )
            }
            Some(_) => {}
        }
        // SAFETY: as for the instance name.
        if let Some(path) = unsafe { rust_string(resource_path) }.filter(|p| !p.is_empty()) {
            if let Err(why) = inst.set_resources(path.into()) {
                return refuse(inst, why);
            }
        }
        Box::into_raw(Box::new(inst)) as fmi3Instance
    });
    made.unwrap_or(ptr::null_mut())
}

/// Frees the instance and every FMU state it still owns.
pub unsafe fn free_instance<M: Model>(instance: fmi3Instance) {
    if instance.is_null() {
        return;
    }
    // SAFETY: made by fmi3InstantiateCoSimulation of this model and freed once, as the
    // standard says.
    let _ = catch_unwind(|| drop(unsafe { Box::from_raw(instance as *mut Instance<M>) }));
}

pub unsafe fn set_debug_logging<M: Model>(
    instance: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, |inst| {
        inst.call_plain("fmi3SetDebugLogging", state::SET_DEBUG_LOGGING, |inst| {
            // SAFETY: categories[] has n entries (the standard's contract).
            let cats = unsafe { slice(categories, n) }.ok_or_else(|| null("categories[]"))?;
            let names = cats
                .iter()
                .map(|&p| {
                    // SAFETY: each entry is NULL or a NUL-terminated string (the standard's
                    // contract).
                    unsafe { rust_string(p) }.ok_or_else(|| null("an entry of categories[]"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            inst.set_debug_logging(logging_on, &names)
                .map_err(Refusal::Error)
        })
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(
    instance: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, |inst| {
        inst.fmi3_enter_initialization_mode(
            tolerance_defined.then_some(tolerance),
            start_time,
            stop_time_defined.then_some(stop_time),
        )
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, Instance::fmi3_exit_initialization_mode)
}

pub unsafe fn terminate<M: Model>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, Instance::fmi3_terminate)
}

pub unsafe fn reset<M: Model>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, Instance::fmi3_reset)
}

/// A function the FMU does not offer: fmi3Error, and `why` in the log.
pub unsafe fn not_offered<M: Model>(
    instance: fmi3Instance,
    function: &str,
    why: &str,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, |inst| inst.fmi3_not_offered(function, why))
}

/// A value function of a type the model has no variable of: nothing to do for no value
/// references, else the first one is unknown.
pub unsafe fn no_variables_of<M: Model>(
    instance: fmi3Instance,
    function: &str,
    element: &str,
    vrs: *const fmi3ValueReference,
    n: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, |inst| {
        let allowed = state::ANY_BUT_FATAL;
        inst.call_plain(function, allowed, |_| {
            // SAFETY: valueReferences[] has n entries (the standard's contract).
            let vrs = unsafe { slice(vrs, n) }.ok_or_else(|| null("valueReferences[]"))?;
            match vrs.first() {
                None => Ok(()),
                Some(vr) => Err(Refusal::Error(format!(
                    "unknown value reference {vr}: {} has no {element} variable",
                    M::INFO.identifier
                ))),
            }
        })
    })
}

/// fmi3Get{Int32, Boolean}.
#[inline]
pub unsafe fn get<M: Model, T: FmiType>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    out: *mut T::C,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: valueReferences[] has n_vr and values[] n_values elements that the importer
    // does not use during the call (the standard's contract); NULL with n > 0 is refused.
    let (vrs, values) = unsafe { (slice(vr, n_vr), slice_mut(out, n_values)) };
    on(c, |inst| inst.fmi3_get::<T>(vrs, values))
}

/// fmi3GetFloat64 (which may name `time`).
#[inline]
pub unsafe fn get_float64<M: Model>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    out: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: as in `get`.
    let (vrs, values) = unsafe { (slice(vr, n_vr), slice_mut(out, n_values)) };
    on(c, |inst| inst.fmi3_get_float64(vrs, values))
}

/// fmi3Set{Float64, Int32, Boolean}.
#[inline]
pub unsafe fn set<M: Model, T: FmiType>(
    instance: fmi3Instance,
    vr: *const fmi3ValueReference,
    n_vr: usize,
    input: *const T::C,
    n_values: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: valueReferences[] has n_vr and values[] n_values elements (the standard's
    // contract); NULL with n > 0 is refused.
    let (vrs, values) = unsafe { (slice(vr, n_vr), slice(input, n_values)) };
    on(c, |inst| inst.fmi3_set::<T>(vrs, values))
}

// The FMU-state functions are FMI 2.0's (crate::api), which name themselves by the instance's
// standard: the two headers' types are the same pointers and byte arrays.

pub unsafe fn get_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them.
    unsafe { crate::api::get_fmu_state::<M>(instance, state) as fmi3Status }
}

pub unsafe fn set_fmu_state<M: Model>(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them.
    unsafe { crate::api::set_fmu_state::<M>(instance, state) as fmi3Status }
}

pub unsafe fn free_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them.
    unsafe { crate::api::free_fmu_state::<M>(instance, state) as fmi3Status }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them.
    unsafe { crate::api::serialized_fmu_state_size::<M>(instance, state, size) as fmi3Status }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    state: fmi3FMUState,
    out: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them (bytes either way).
    unsafe { crate::api::serialize_fmu_state::<M>(instance, state, out.cast(), size) as fmi3Status }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    instance: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the importer's arguments, as FMI 2.0's function takes them (bytes either way).
    unsafe {
        crate::api::deserialize_fmu_state::<M>(instance, bytes.cast(), size, state) as fmi3Status
    }
}

/// fmi3GetDirectionalDerivative (`adjoint` false) and fmi3GetAdjointDerivative (true).
#[allow(clippy::too_many_arguments)] // the header's
pub unsafe fn derivative<M: Model>(
    adjoint: bool,
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: arrays of the given lengths (the standard's contract); sensitivity[] is not
    // used by the importer during the call; NULL with n > 0 is refused.
    let (u, k, s, out) = unsafe {
        (
            slice(unknowns, n_unknowns),
            slice(knowns, n_knowns),
            slice(seed, n_seed),
            slice_mut(sensitivity, n_sensitivity),
        )
    };
    on(c, |inst| {
        if adjoint {
            inst.fmi3_adjoint_derivative(u, k, s, out)
        } else {
            inst.fmi3_directional_derivative(u, k, s, out)
        }
    })
}

#[allow(clippy::too_many_arguments)] // the header's
pub unsafe fn do_step<M: Model>(
    instance: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    let all_given = !(event_handling_needed.is_null()
        || terminate_simulation.is_null()
        || early_return.is_null()
        || last_successful_time.is_null());
    let mut report = StepReport::default();
    let s = on(c, |inst| {
        inst.fmi3_do_step(t, h, all_given.then_some(&mut report))
    });
    if all_given {
        // SAFETY: non-null, and the importer's (the standard's contract).
        unsafe {
            *event_handling_needed = report.event_handling_needed;
            *terminate_simulation = report.terminate_simulation;
            *early_return = report.early_return;
            *last_successful_time = report.last_successful_time;
        }
    }
    s
}

pub unsafe fn enter_event_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, Instance::fmi3_enter_event_mode)
}

#[allow(clippy::too_many_arguments)] // the header's
pub unsafe fn update_discrete_states<M: Model>(
    instance: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    let all_given = ![
        discrete_states_need_update,
        terminate_simulation,
        nominals_changed,
        values_changed,
        next_event_time_defined,
    ]
    .iter()
    .any(|p| p.is_null())
        && !next_event_time.is_null();
    let mut report = DiscreteStates::default();
    let s = on(c, |inst| {
        inst.fmi3_update_discrete_states(all_given.then_some(&mut report))
    });
    if all_given {
        // SAFETY: non-null, and the importer's (the standard's contract).
        unsafe {
            *discrete_states_need_update = report.discrete_states_need_update;
            *terminate_simulation = report.terminate_simulation;
            *nominals_changed = report.nominals_of_continuous_states_changed;
            *values_changed = report.values_of_continuous_states_changed;
            *next_event_time_defined = report.next_event_time_defined;
            *next_event_time = report.next_event_time;
        }
    }
    s
}

pub unsafe fn enter_continuous_time_mode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, Instance::fmi3_enter_continuous_time_mode)
}

pub unsafe fn completed_integrator_step<M: Model>(
    instance: fmi3Instance,
    _no_set_fmu_state_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: NULL or the importer's (the standard's contract); NULL is refused.
    let flags = unsafe { enter_event_mode.as_mut().zip(terminate_simulation.as_mut()) };
    on(c, |inst| inst.fmi3_completed_integrator_step(flags))
}

pub unsafe fn set_time<M: Model>(instance: fmi3Instance, t: fmi3Float64) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    on(c, |inst| inst.fmi3_set_time(t))
}

pub unsafe fn set_continuous_states<M: Model>(
    instance: fmi3Instance,
    x: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: an array of n elements (the standard's contract); NULL with n > 0 is refused.
    let x = unsafe { slice(x, n) };
    on(c, |inst| inst.fmi3_set_continuous_states(x))
}

/// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates and
/// fmi3GetNominalsOfContinuousStates: `n` values of `what` into `out`.
pub unsafe fn get_continuous<M: Model>(
    instance: fmi3Instance,
    what: Continuous,
    out: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: an array of n elements the importer does not use during the call (the
    // standard's contract); NULL with n > 0 is refused.
    let out = unsafe { slice_mut(out, n) };
    on(c, |inst| inst.fmi3_get_continuous(what, out))
}

/// fmi3GetNumberOfContinuousStates (`states`) and fmi3GetNumberOfEventIndicators.
pub unsafe fn get_number_of<M: Model>(
    instance: fmi3Instance,
    states: bool,
    n: *mut usize,
) -> fmi3Status {
    // SAFETY: the importer's instance (the standard's contract).
    let c = unsafe { component::<M>(instance) };
    // SAFETY: NULL or the importer's (the standard's contract); NULL is refused.
    let n = unsafe { n.as_mut() };
    on(c, |inst| inst.fmi3_get_number_of(states, n))
}
