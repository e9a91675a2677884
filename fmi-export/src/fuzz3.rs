//! Random FMI 3.0 call sequences with random arguments against a model, through the C entry
//! points of [`crate::fmi3::api`], with the promises of [`crate::fuzz`]: an FMI status always,
//! fmi3Error leaves the instance Terminated after its error (state Error) or Fatal and changes
//! no variable, every Float64 output is finite after fmi3DoStep returns fmi3OK, and no call
//! aborts the process. For a model with continuous states half the instances are Model
//! Exchange ones, and the Model Exchange functions are called too.

use crate::calls::Continuous;
use crate::fmi3::api;
use crate::fuzz::{values, Report, Rng};
use crate::instance::Instance;
use crate::model::{Access, Causality, Model};
use crate::state::State;
use crate::values::{Boolean3, Float64, Int32};
use fmi_sys::fmi3::*;
use std::ffi::c_void;
use std::ptr;

unsafe extern "C" fn quiet(
    _: fmi3InstanceEnvironment,
    _: fmi3Status,
    _: fmi3String,
    _: fmi3String,
) {
}

/// An instance of `M` with logging on (so every message is formatted), for Model Exchange if
/// `me`, else for Co-Simulation.
fn instantiate<M: Model>(me: bool) -> fmi3Instance {
    let token = std::ffi::CString::new(crate::guid::<M>()).expect("no NUL");
    let env = ptr::null_mut::<c_void>();
    // SAFETY: valid strings and callback; no intermediate variables.
    let i = unsafe {
        if me {
            api::instantiate_model_exchange::<M>(
                c"fuzz3".as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                true,
                env,
                Some(quiet),
            )
        } else {
            api::instantiate_co_simulation::<M>(
                c"fuzz3".as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                true,
                false,
                false,
                ptr::null(),
                0,
                env,
                Some(quiet),
                None,
            )
        }
    };
    assert!(!i.is_null(), "instantiates");
    i
}

/// The instance behind `i`, to read its state and model between calls.
fn look<M: Model>(i: fmi3Instance) -> &'static Instance<M> {
    // SAFETY: `i` is a live instance of `M` made by instantiate_co_simulation, not called
    // while this reference is used.
    unsafe { &*(i as *const Instance<M>) }
}

fn vrs<M: Model>(rng: &mut Rng, of: fn(&Access<M>) -> bool) -> Vec<u32> {
    let time = crate::time_value_reference::<M>();
    let vars: Vec<u32> = M::variables()
        .iter()
        .filter(|v| of(&v.access))
        .map(|v| v.value_reference)
        .collect();
    (0..rng.below(4))
        .map(|_| match rng.below(10) {
            0 => rng.below(1000) as u32,
            1 => time,
            _ if vars.is_empty() => time,
            _ => vars[rng.below(vars.len() as u64) as usize],
        })
        .collect()
}

/// Runs `calls` random FMI 3.0 calls on instances of `M` from `seed`; panics with the seed
/// and the call when a promise breaks.
pub fn fuzz3<M: Model>(seed: u64, calls: u64) -> Report {
    let mut rng = Rng(seed | 1);
    let mut report = Report::default();
    let me = crate::model::has_model_exchange::<M>();
    let mut inst = instantiate::<M>(me && rng.chance(2));
    report.instances = 1;
    let mut states: Vec<fmi3FMUState> = Vec::new();
    let mut saved: Vec<u8> = Vec::new();
    let mut time = 0.0f64;
    let real = |a: &Access<M>| matches!(a, Access::Real { .. });
    for call in 0..calls {
        if look::<M>(inst).state() == State::Fatal || rng.chance(5000) {
            // SAFETY: a live instance, freed once; its FMU states go with it.
            unsafe { api::free_instance::<M>(inst) };
            states.clear();
            inst = instantiate::<M>(me && rng.chance(2));
            report.instances += 1;
            time = 0.0;
        }
        let before = values(&look::<M>(inst).model);
        let action = rng.below(if me { 32 } else { 24 });
        let mut stepped = false;
        // SAFETY: for every call below, `inst` is live; each pointer is to a live buffer of the
        // length passed, or NULL or a stray pointer on purpose, which the layer must refuse.
        let status = unsafe {
            match action {
                0 => {
                    let tol = rng.chance(2);
                    let start = if rng.chance(4) { rng.real() } else { 0.0 };
                    let stop = rng.chance(4);
                    api::enter_initialization_mode::<M>(
                        inst,
                        tol,
                        rng.real(),
                        start,
                        stop,
                        rng.real(),
                    )
                }
                1 => api::exit_initialization_mode::<M>(inst),
                2 => api::terminate::<M>(inst),
                3 => {
                    time = 0.0;
                    api::reset::<M>(inst)
                }
                4..=6 => {
                    let t = if rng.chance(6) { rng.real() } else { time };
                    let h = [rng.real(), 1e-3, 0.1, 1e-2][rng.below(4) as usize];
                    let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
                    let s = api::do_step::<M>(
                        inst, t, h, false, &mut e, &mut term, &mut early, &mut last,
                    );
                    if s == fmi3Status_fmi3OK {
                        time = t + h;
                        stepped = true;
                    }
                    s
                }
                7 => {
                    let vr = vrs::<M>(&mut rng, real);
                    let n = vr.len() + usize::from(rng.chance(8));
                    let mut out = vec![0.0; n];
                    api::get_float64::<M>(inst, vr.as_ptr(), vr.len(), out.as_mut_ptr(), n)
                }
                8..=10 => {
                    let vr = vrs::<M>(&mut rng, real);
                    let v: Vec<f64> = vr.iter().map(|_| rng.real()).collect();
                    api::set::<M, Float64>(inst, vr.as_ptr(), vr.len(), v.as_ptr(), v.len())
                }
                11 => {
                    let vr = vrs::<M>(&mut rng, |a| matches!(a, Access::Integer { .. }));
                    let v: Vec<i32> = vr.iter().map(|_| rng.integer()).collect();
                    api::set::<M, Int32>(inst, vr.as_ptr(), vr.len(), v.as_ptr(), v.len())
                }
                12 => {
                    let vr = vrs::<M>(&mut rng, |a| matches!(a, Access::Boolean { .. }));
                    let v: Vec<u8> = vr.iter().map(|_| rng.below(3) as u8).collect();
                    api::set::<M, Boolean3>(inst, vr.as_ptr(), vr.len(), v.as_ptr(), v.len())
                }
                13 => {
                    let vr = vrs::<M>(&mut rng, |a| matches!(a, Access::Boolean { .. }));
                    let mut out = vec![0u8; vr.len()];
                    api::get::<M, Boolean3>(
                        inst,
                        vr.as_ptr(),
                        vr.len(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                }
                14 => {
                    let mut st: fmi3FMUState = ptr::null_mut();
                    let s = api::get_fmu_state::<M>(inst, &mut st);
                    if !st.is_null() {
                        states.push(st);
                    }
                    s
                }
                15 => match states.len() {
                    0 => api::set_fmu_state::<M>(inst, ptr::null_mut()),
                    n => api::set_fmu_state::<M>(inst, states[rng.below(n as u64) as usize]),
                },
                16 if !states.is_empty() => {
                    let i = rng.below(states.len() as u64) as usize;
                    let mut st = states[i];
                    let s = api::free_fmu_state::<M>(inst, &mut st);
                    if s == fmi3Status_fmi3OK {
                        states.swap_remove(i);
                    }
                    s
                }
                17 if !states.is_empty() => {
                    let st = states[rng.below(states.len() as u64) as usize];
                    let mut size = 0;
                    let s = api::serialized_fmu_state_size::<M>(inst, st, &mut size);
                    if s != fmi3Status_fmi3OK {
                        s
                    } else {
                        let mut bytes = vec![0u8; size];
                        let s = api::serialize_fmu_state::<M>(inst, st, bytes.as_mut_ptr(), size);
                        if s == fmi3Status_fmi3OK {
                            saved = bytes;
                        }
                        s
                    }
                }
                18 => {
                    let mut b = saved.clone();
                    if !b.is_empty() && rng.chance(3) {
                        let i = rng.below(b.len() as u64) as usize;
                        b[i] ^= 1 << rng.below(8);
                    }
                    let mut st: fmi3FMUState = ptr::null_mut();
                    let s = api::deserialize_fmu_state::<M>(inst, b.as_ptr(), b.len(), &mut st);
                    if !st.is_null() {
                        states.push(st);
                    }
                    s
                }
                19 => {
                    let mut stray = [0u64; 4];
                    api::set_fmu_state::<M>(inst, stray.as_mut_ptr() as fmi3FMUState)
                }
                20 | 21 => {
                    let u = vrs::<M>(&mut rng, real);
                    let k = vrs::<M>(&mut rng, real);
                    let adjoint = action == 21;
                    let n_seed =
                        if adjoint { u.len() } else { k.len() } + usize::from(rng.chance(8));
                    let seed: Vec<f64> = (0..n_seed).map(|_| rng.real()).collect();
                    let n_out = if adjoint { k.len() } else { u.len() };
                    let mut out = vec![0.0; n_out];
                    api::derivative::<M>(
                        adjoint,
                        inst,
                        u.as_ptr(),
                        u.len(),
                        k.as_ptr(),
                        k.len(),
                        seed.as_ptr(),
                        seed.len(),
                        out.as_mut_ptr(),
                        n_out,
                    )
                }
                22 => {
                    let vr = vrs::<M>(&mut rng, real);
                    api::no_variables_of::<M>(
                        inst,
                        "fmi3GetFloat32",
                        "Float32",
                        vr.as_ptr(),
                        vr.len(),
                    )
                }
                23 => api::get_float64::<M>(inst, ptr::null(), 2, ptr::null_mut(), 2),
                24 => api::enter_event_mode::<M>(inst),
                25 => {
                    let mut f = [false; 5];
                    let mut next = 0.0;
                    let [a, b, c, d, e] = &mut f;
                    api::update_discrete_states::<M>(inst, a, b, c, d, e, &mut next)
                }
                26 => api::enter_continuous_time_mode::<M>(inst),
                27 => {
                    let (mut enter, mut stop) = (false, false);
                    api::completed_integrator_step::<M>(inst, true, &mut enter, &mut stop)
                }
                28 => {
                    let t = if rng.chance(3) { rng.real() } else { time };
                    api::set_time::<M>(inst, t)
                }
                29 => {
                    let n = crate::model::state_count::<M>() + usize::from(rng.chance(8));
                    let x: Vec<f64> = (0..n).map(|_| rng.real()).collect();
                    api::set_continuous_states::<M>(inst, x.as_ptr(), n)
                }
                30 => {
                    let what = [
                        Continuous::Derivatives,
                        Continuous::EventIndicators,
                        Continuous::States,
                        Continuous::Nominals,
                    ][rng.below(4) as usize];
                    let n = match what {
                        Continuous::EventIndicators => M::EVENT_INDICATORS,
                        _ => crate::model::state_count::<M>(),
                    } + usize::from(rng.chance(8));
                    let mut out = vec![0.0; n];
                    api::get_continuous::<M>(inst, what, out.as_mut_ptr(), n)
                }
                _ => {
                    let mut n = 0;
                    api::get_number_of::<M>(inst, rng.chance(2), &mut n)
                }
            }
        };
        report.calls += 1;
        let context = || format!("seed {seed}, call {call}, action {action}");
        assert!(
            status <= 4,
            "status {status} is no FMI status ({})",
            context()
        );
        report.by_status[status as usize] += 1;
        let i = look::<M>(inst);
        if status == fmi3Status_fmi3Error {
            assert!(
                matches!(i.state(), State::Error | State::Fatal),
                "fmi3Error left state {:?} ({})",
                i.state(),
                context()
            );
            assert_eq!(
                values(&i.model),
                before,
                "a refused call changed a value ({})",
                context()
            );
        }
        if stepped {
            for v in M::variables() {
                if let (Causality::Output, Access::Real { get, .. }) = (v.causality, &v.access) {
                    assert!(
                        get(&i.model).is_finite(),
                        "fmi3DoStep returned fmi3OK with {} = {} ({})",
                        v.name,
                        get(&i.model),
                        context()
                    );
                }
            }
        }
    }
    // SAFETY: a live instance, freed once.
    unsafe { api::free_instance::<M>(inst) };
    report
}

/// [`fuzz3`] from each of `seeds`, `calls` calls in all (`HELI_FUZZ_CALLS` when set).
pub fn fuzz3_seeds<M: Model>(seeds: &[u64], calls: u64) -> Report {
    crate::fuzz::seeded(seeds, calls, fuzz3::<M>)
}
