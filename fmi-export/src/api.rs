//! The C entry points of FMI 2.0 (common and co-simulation functions), generic over the model:
//! a thin shim that turns the importer's pointers into Rust values, calls the safe methods of
//! [`Instance`] (in [`crate::calls`]), and turns their [`Refusal`] into a status and a log
//! line. The [`crate::export_fmi2!`] macro exports them under their C names; tests call them
//! directly.
//!
//! Every function checks the call sequence, logs why it fails, and catches panics so that
//! none crosses the C ABI (a panic becomes fmi2Fatal).

#![allow(clippy::missing_safety_doc)] // the safety contract is the FMI 2.0 standard's

use crate::c_logger::{rust_string, CLogger};
use crate::calls::{Outcome, Refusal};
use crate::description::guid;
use crate::functions::{self, null};
use crate::instance::{Instance, Standard};
use crate::model::Model;
use crate::snapshot::Snapshot;
use crate::state::{self, Allowed};
use crate::status::Status;
use crate::values::{self, FmiType};
use fmi_sys::fmi2::*;
use std::ffi::c_char;
use std::panic::catch_unwind;
use std::ptr;

const ERROR: fmi2Status = fmi2Status_fmi2Error;

// The safe core's numbers are the header's.
const _: () = {
    assert!(Status::Ok as fmi2Status == fmi2Status_fmi2OK);
    assert!(Status::Warning as fmi2Status == fmi2Status_fmi2Warning);
    assert!(Status::Discard as fmi2Status == fmi2Status_fmi2Discard);
    assert!(Status::Error as fmi2Status == fmi2Status_fmi2Error);
    assert!(Status::Fatal as fmi2Status == fmi2Status_fmi2Fatal);
    assert!(Status::Pending as fmi2Status == fmi2Status_fmi2Pending);
    assert!(values::FMI2_TRUE == fmi2True as fmi2Boolean);
    assert!(values::FMI2_FALSE == fmi2False as fmi2Boolean);
    assert!(functions::DO_STEP_STATUS == fmi2StatusKind_fmi2DoStepStatus);
    assert!(functions::PENDING_STATUS == fmi2StatusKind_fmi2PendingStatus);
    assert!(functions::LAST_SUCCESSFUL_TIME == fmi2StatusKind_fmi2LastSuccessfulTime);
    assert!(functions::TERMINATED == fmi2StatusKind_fmi2Terminated);
};

/// The header's status of the core's.
#[inline(always)]
fn status(status: Status) -> fmi2Status {
    status as fmi2Status
}

/// An fmi2Component as an entry point receives it: NULL, or an instance of `M` that
/// fmi2Instantiate returned and fmi2FreeInstance has not freed. Made once per call by an
/// entry point, which is where the importer's promise is taken; everything after it is safe.
pub(crate) struct Component<M: Model>(*mut Instance<M>);

impl<M: Model> Component<M> {
    /// # Safety
    /// `c` is NULL or an fmi2Component that fmi2Instantiate of this model returned and
    /// fmi2FreeInstance has not freed, and no other call on it runs at the same time (the
    /// standard's contract for every function but fmi2Instantiate).
    #[inline(always)]
    pub(crate) unsafe fn new(c: fmi2Component) -> Self {
        Component(c as *mut Instance<M>)
    }

    /// The instance, or None for NULL.
    #[inline(always)]
    pub(crate) fn instance(&mut self) -> Option<&mut Instance<M>> {
        // SAFETY: a non-null pointer is a live instance that nothing else refers to during
        // this call (the contract of Component::new).
        unsafe { self.0.as_mut() }
    }
}

/// Runs `body` on the instance behind `c` as [`Instance::call`] does; NULL is fmi2Error
/// (there is no instance, so no logger to say why).
fn with<M: Model>(
    c: Component<M>,
    function: &str,
    allowed: Allowed,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    with_args(c, function, allowed, String::new, body)
}

/// [`with`], logging the call with `args()` (only evaluated when logCalls is on).
#[inline]
fn with_args<M: Model>(
    c: Component<M>,
    function: &str,
    allowed: Allowed,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    on(c, |inst| inst.call(function, allowed, args, body))
}

/// The status of `f` on the instance behind `c`; NULL is fmi2Error.
#[inline(always)]
fn on<M: Model>(mut c: Component<M>, f: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    match c.instance() {
        Some(inst) => status(f(inst)),
        None => ERROR,
    }
}

/// [`with_args`] for a model-exchange function: a co-simulation instance, or a model without
/// continuous states, is told that first; then the state machine as usual.
fn with_me<M: Model>(
    c: Component<M>,
    function: &'static str,
    allowed: Allowed,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    let mut state_status = None;
    let status = with_args(
        c,
        function,
        state::ANY_BUT_FATAL,
        args,
        |inst: &mut Instance<M>| {
            inst.model_exchange(function)?;
            if let Err(s) = inst.check_state(function, allowed) {
                state_status = Some(status(s));
                return Ok(());
            }
            body(inst)
        },
    );
    state_status.unwrap_or(status)
}

/// An importer's array of `n` elements; `None` if the pointer is NULL and n > 0.
///
/// # Safety
/// A non-null `p` points to `n` initialized elements that live for `'a`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes an array of n elements (the caller's contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// An importer's writable array of `n` elements; `None` if the pointer is NULL and n > 0.
///
/// # Safety
/// As [`slice`], and nothing else refers to the array while it is written.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the importer passes an array of n elements it does not use during the call.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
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
    resource_location: fmi2String,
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
        // SAFETY: NULL or a NUL-terminated string, as the standard says.
        let name = unsafe { rust_string(instance_name) }.unwrap_or_default();
        let shown = if name.is_empty() { "(no name)" } else { &name };
        let c_logger = CLogger::new(shown, f.componentEnvironment, logger);
        let mut inst = Instance::<M>::new(shown, Box::new(c_logger), logging_on != 0);
        let refuse = |inst: Instance<M>, why: String| {
            inst.log(
                crate::logging::ERROR,
                Status::Error,
                &format!("fmi2Instantiate: {why}"),
            );
            ptr::null_mut()
        };
        if name.is_empty() {
            return refuse(inst, "instanceName must be a non-empty string".into());
        }
        let me = crate::model::has_model_exchange::<M>();
        if fmu_type != fmi2Type_fmi2CoSimulation && !(me && fmu_type == fmi2Type_fmi2ModelExchange)
        {
            let why = if me {
                format!(
                    "fmuType {fmu_type} is not allowed; allowed values are \
                     fmi2ModelExchange = {fmi2Type_fmi2ModelExchange} and \
                     fmi2CoSimulation = {fmi2Type_fmi2CoSimulation}"
                )
            } else {
                format!(
                    "fmuType {fmu_type} is not supported: {} implements Co-Simulation only (fmi2CoSimulation = {})",
                    M::INFO.identifier,
                    fmi2Type_fmi2CoSimulation
                )
            };
            return refuse(inst, why);
        }
        let expected = guid::<M>();
        // SAFETY: as for the instance name.
        match unsafe { rust_string(fmu_guid) } {
            None => return refuse(inst, "fmuGUID is NULL".into()),
            Some(g) if g != expected => {
                return refuse(
                    inst,
                    format!(
                        "fmuGUID \"{g}\" does not match the GUID of this binary, \"{expected}\" \
                     (modelDescription.xml and the binary come from different builds)"
                    ),
                )
            }
            Some(_) => {}
        }
        inst.model_exchange = fmu_type == fmi2Type_fmi2ModelExchange;
        // SAFETY: as for the instance name.
        if let Some(folder) = unsafe { rust_string(resource_location) }
            .as_deref()
            .and_then(crate::resources::folder_of)
        {
            if let Err(why) = inst.set_resources(folder) {
                return refuse(inst, why);
            }
        }
        Box::into_raw(Box::new(inst)) as fmi2Component
    });
    made.unwrap_or(ptr::null_mut())
}

/// Frees the instance and every FMU state it still owns.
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
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(c, "fmi2SetDebugLogging", state::SET_DEBUG_LOGGING, |inst| {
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
        inst.set_debug_logging(logging_on != 0, &names)
            .map_err(Refusal::Error)
    })
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        inst.fmi2_setup_experiment(
            tolerance_defined != 0,
            tolerance,
            start_time,
            stop_time_defined != 0,
            stop_time,
        )
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, Instance::fmi2_enter_initialization_mode)
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, Instance::fmi2_exit_initialization_mode)
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, Instance::fmi2_terminate)
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, Instance::fmi2_reset)
}

/// fmi2Get{Real, Integer, Boolean, String}.
#[inline]
unsafe fn get<M: Model, T: FmiType>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T::C,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    // SAFETY: vr[] has n elements and value[] n elements that the importer does not use
    // during the call (the standard's contract); NULL with n > 0 is refused.
    let (vrs, values) = unsafe { (slice(vr, n), slice_mut(out, n)) };
    on(c, |inst| inst.fmi2_get::<T>(vrs, values))
}

/// fmi2Set{Real, Integer, Boolean, String}.
#[inline]
unsafe fn set<M: Model, T: FmiType>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    input: *const T::C,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    // SAFETY: vr[] and value[] have n elements each (the standard's contract); NULL with
    // n > 0 is refused.
    let (vrs, values) = unsafe { (slice(vr, n), slice(input, n)) };
    on(c, |inst| inst.fmi2_set::<T>(vrs, values))
}

/// The eight value functions, one line each over [`get`] and [`set`].
macro_rules! value_functions {
    ($($get:ident, $set:ident, $t:ty, $c:ty;)*) => {$(
        pub unsafe fn $get<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *mut $c,
        ) -> fmi2Status {
            // SAFETY: the importer's arguments, as `get` takes them (the standard's contract).
            unsafe { get::<M, $t>(c, vr, n, value) }
        }

        pub unsafe fn $set<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *const $c,
        ) -> fmi2Status {
            // SAFETY: the importer's arguments, as `set` takes them (the standard's contract).
            unsafe { set::<M, $t>(c, vr, n, value) }
        }
    )*};
}

value_functions! {
    get_real, set_real, values::Real, fmi2Real;
    get_integer, set_integer, values::Integer, fmi2Integer;
    get_boolean, set_boolean, values::Boolean, fmi2Boolean;
    get_string, set_string, values::FmiString, fmi2String;
}

/// Stores `snapshot` in `*state` (a new FMU state if `*state` is NULL, else the live state it
/// names): fmi2GetFMUstate and fmi2DeSerializeFMUstate.
///
/// # Safety
/// `state` is NULL or points to an fmi2FMUstate the importer owns.
unsafe fn store<M: Model>(
    inst: &mut Instance<M>,
    state: *mut fmi2FMUstate,
    snapshot: impl FnOnce(&Instance<M>) -> Result<Snapshot<M>, Refusal>,
) -> Outcome {
    if state.is_null() {
        return Err(null("FMUstate"));
    }
    // SAFETY: non-null, and the importer's (the caller's contract); only compared below.
    let existing = unsafe { *state } as *const Snapshot<M>;
    let snapshot = snapshot(inst)?;
    let stored = inst.store_state(existing, snapshot)?;
    // SAFETY: as above; the importer reads it back as its FMU state.
    unsafe { *state = stored as fmi2FMUstate };
    Ok(())
}

/// The names of the FMU-state functions and of their state argument in each standard: FMI
/// 2.0 and 3.0 share these functions, which differ only in spelling.
struct StateNames {
    get: &'static str,
    set: &'static str,
    free: &'static str,
    size: &'static str,
    serialize: &'static str,
    deserialize: &'static str,
    argument: &'static str,
}

fn state_names(standard: Standard) -> &'static StateNames {
    match standard {
        Standard::Fmi2 => &StateNames {
            get: "fmi2GetFMUstate",
            set: "fmi2SetFMUstate",
            free: "fmi2FreeFMUstate",
            size: "fmi2SerializedFMUstateSize",
            serialize: "fmi2SerializeFMUstate",
            deserialize: "fmi2DeSerializeFMUstate",
            argument: "FMUstate",
        },
        Standard::Fmi3 => &StateNames {
            get: "fmi3GetFMUState",
            set: "fmi3SetFMUState",
            free: "fmi3FreeFMUState",
            size: "fmi3SerializedFMUStateSize",
            serialize: "fmi3SerializeFMUState",
            deserialize: "fmi3DeserializeFMUState",
            argument: "FMUState",
        },
    }
}

/// fmi2GetFMUstate and fmi3GetFMUState.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.get, state::FMU_STATE, |inst| {
            // SAFETY: state is NULL or the importer's FMU state (the standard's contract).
            unsafe { store(inst, state, |inst| Ok(Snapshot::of(inst))) }
        })
    })
}

/// fmi2SetFMUstate and fmi3SetFMUState.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.set, state::FMU_STATE, |inst| {
            if state.is_null() {
                return Err(null(names.argument));
            }
            let i = inst.state_index(state as *const Snapshot<M>)?;
            inst.restore_state(i)
        })
    })
}

/// fmi2FreeFMUstate and fmi3FreeFMUState.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.free, state::FREE_FMU_STATE, |inst| {
            if state.is_null() {
                return Ok(()); // nothing to free
            }
            // SAFETY: non-null, and the importer's FMU state (the standard's contract).
            let address = unsafe { *state } as *const Snapshot<M>;
            if address.is_null() {
                return Ok(());
            }
            let i = inst.state_index(address)?;
            inst.free_state(i);
            // SAFETY: as above.
            unsafe { *state = ptr::null_mut() };
            Ok(())
        })
    })
}

/// fmi2SerializedFMUstateSize and fmi3SerializedFMUStateSize.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.size, state::FMU_STATE, |inst| {
            if size.is_null() {
                return Err(null("size"));
            }
            let i = inst.state_index(state as *const Snapshot<M>)?;
            let n = inst.states[i].to_bytes().len();
            // SAFETY: non-null, and the importer's (the standard's contract).
            unsafe { *size = n };
            Ok(())
        })
    })
}

/// fmi2SerializeFMUstate and fmi3SerializeFMUState (whose fmi3Byte is a u8, fmi2Byte a char:
/// the bytes are the same).
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.serialize, state::FMU_STATE, |inst| {
            let i = inst.state_index(state as *const Snapshot<M>)?;
            let bytes = inst.states[i].to_bytes();
            if size < bytes.len() {
                return Err(Refusal::Error(format!(
                    "size = {size} is too small: the state needs {} bytes ({})",
                    bytes.len(),
                    names.size
                )));
            }
            // SAFETY: serializedState[] has `size` >= bytes.len() bytes (the standard's
            // contract), and is the importer's, apart from our bytes.
            let out = unsafe { slice_mut(out as *mut u8, bytes.len()) }
                .ok_or_else(|| null("serializedState[]"))?;
            out.copy_from_slice(&bytes);
            Ok(())
        })
    })
}

/// fmi2DeSerializeFMUstate and fmi3DeserializeFMUState.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        let names = state_names(inst.standard());
        inst.call_plain(names.deserialize, state::FMU_STATE, |inst| {
            // SAFETY: serializedState[] has `size` bytes (the standard's contract).
            let data = unsafe { slice(bytes as *const u8, size) }
                .ok_or_else(|| null("serializedState[]"))?;
            // SAFETY: state is NULL or the importer's FMU state (the standard's contract).
            unsafe {
                store(inst, state, |_| {
                    Snapshot::<M>::from_bytes(data).map_err(Refusal::Error)
                })
            }
        })
    })
}

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknowns: *const fmi2ValueReference,
    n_unknowns: usize,
    knowns: *const fmi2ValueReference,
    n_knowns: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(
        c,
        "fmi2GetDirectionalDerivative",
        state::DIRECTIONAL_DERIVATIVE,
        |inst| {
            // SAFETY: arrays of n_unknowns and n_knowns elements (this and the next three), as
            // the standard says; dvUnknown is not used by the importer during the call.
            let u = unsafe { slice(unknowns, n_unknowns) }.ok_or_else(|| null("vUnknown_ref"))?;
            // SAFETY: see above.
            let k = unsafe { slice(knowns, n_knowns) }.ok_or_else(|| null("vKnown_ref"))?;
            // SAFETY: see above.
            let seed = unsafe { slice(dv_known, n_knowns) }.ok_or_else(|| null("dvKnown"))?;
            // SAFETY: see above.
            let out =
                unsafe { slice_mut(dv_unknown, n_unknowns) }.ok_or_else(|| null("dvUnknown"))?;
            inst.directional_derivative(u, k, seed, out)
        },
    )
}

pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(
        c,
        "fmi2SetRealInputDerivatives",
        state::SET_INPUT_DERIVATIVES,
        |_| {
            Err(Refusal::Error("input derivatives are not supported (canInterpolateInputs = false): inputs are held constant over a step".into()))
        },
    )
}

pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(
        c,
        "fmi2GetRealOutputDerivatives",
        state::GET_OUTPUT_DERIVATIVES,
        |_| {
            Err(Refusal::Error(
                "output derivatives are not provided (maxOutputDerivativeOrder = 0)".into(),
            ))
        },
    )
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    on(c, |inst| {
        inst.fmi2_do_step(t, h, no_set_fmu_state_prior != 0)
    })
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(c, "fmi2CancelStep", state::CANCEL_STEP, |_| Ok(()))
}

/// A status function, as [`Instance::fmi2_status`] answers it.
///
/// # Safety
/// `c` as Component::new requires; `value` is NULL or points to a value the importer owns.
unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    function: &'static str,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    // SAFETY: NULL or the importer's value (the standard's contract).
    let value = unsafe { value.as_mut() };
    on(c, |inst| inst.fmi2_status(function, kind, value, answer))
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: the importer's component and value pointer (status_query's contract).
    unsafe { status_query::<M, _>(c, "fmi2GetStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    // SAFETY: NULL or the importer's value (the standard's contract).
    let value = unsafe { value.as_mut() };
    on(c, |inst| inst.fmi2_get_real_status(kind, value))
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: the importer's component and value pointer (status_query's contract).
    unsafe { status_query::<M, _>(c, "fmi2GetIntegerStatus", kind, value, |_, _| None) }
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    // SAFETY: NULL or the importer's value (the standard's contract).
    let value = unsafe { value.as_mut() };
    on(c, |inst| inst.fmi2_get_boolean_status(kind, value))
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the importer's component and value pointer (status_query's contract).
    unsafe { status_query::<M, _>(c, "fmi2GetStringStatus", kind, value, |_, _| None) }
}

pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with_me::<M>(
        c,
        "fmi2EnterEventMode",
        state::ENTER_EVENT_MODE,
        String::new,
        |inst| inst.enter_event_mode(),
    )
}

pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with::<M>(
        c,
        "fmi2NewDiscreteStates",
        state::NEW_DISCRETE_STATES,
        |inst| {
            if info.is_null() {
                return Err(null("eventInfo"));
            }
            let changed = inst.new_discrete_states();
            // SAFETY: non-null, and points to the importer's fmi2EventInfo.
            let info = unsafe { &mut *info };
            let (yes, no) = (fmi2True as fmi2Boolean, fmi2False as fmi2Boolean);
            info.newDiscreteStatesNeeded = no;
            info.terminateSimulation = no;
            info.nominalsOfContinuousStatesChanged = no;
            info.valuesOfContinuousStatesChanged = if changed { yes } else { no };
            info.nextEventTimeDefined = no;
            info.nextEventTime = 0.0;
            Ok(())
        },
    )
}

pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with_me::<M>(
        c,
        "fmi2EnterContinuousTimeMode",
        state::ENTER_CONTINUOUS_TIME_MODE,
        String::new,
        |inst| inst.enter_continuous_time_mode(),
    )
}

pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with_me::<M>(
        c,
        "fmi2CompletedIntegratorStep",
        state::COMPLETED_INTEGRATOR_STEP,
        String::new,
        |_| {
            if enter_event_mode.is_null() {
                return Err(null("enterEventMode"));
            }
            if terminate.is_null() {
                return Err(null("terminateSimulation"));
            }
            // SAFETY: both non-null, and point to the importer's fmi2Booleans.
            unsafe {
                *enter_event_mode = fmi2False as fmi2Boolean;
                *terminate = fmi2False as fmi2Boolean;
            }
            Ok(())
        },
    )
}

pub unsafe fn set_time<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with_me::<M>(
        c,
        "fmi2SetTime",
        state::SET_TIME,
        || format!("time = {t}"),
        |inst| inst.set_time(t),
    )
}

pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    with_me::<M>(
        c,
        "fmi2SetContinuousStates",
        state::SET_CONTINUOUS_STATES,
        String::new,
        |inst| {
            // SAFETY: an array of nx elements, as the standard says.
            let x = unsafe { slice(x, nx) }.ok_or_else(|| null("x"))?;
            inst.set_continuous_states(x)
        },
    )
}

pub use crate::calls::Continuous;

/// fmi2GetDerivatives, fmi2GetEventIndicators, fmi2GetContinuousStates and
/// fmi2GetNominalsOfContinuousStates: `n` values of `what` into `out`.
pub unsafe fn get_continuous<M: Model>(
    c: fmi2Component,
    what: Continuous,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    // SAFETY: the importer's component, as Component::new requires (the standard's contract).
    let c = unsafe { Component::<M>::new(c) };
    let allowed = if what == Continuous::Nominals {
        state::GET_NOMINALS
    } else {
        state::GET_CONTINUOUS
    };
    with_me::<M>(c, what.function(), allowed, String::new, |inst| {
        // SAFETY: an array of n elements, as the standard says.
        let out = unsafe { slice_mut(out, n) }.ok_or_else(|| null(what.argument()))?;
        inst.get_continuous(what, out)
    })
}
