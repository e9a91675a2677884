//! Random FMI call sequences with random arguments against a model, through the C entry points
//! an importer calls, checking after every call what the standard and this layer promise:
//! - the status is one of the five FMI statuses, and fmi2Error leaves state Error (or Fatal);
//! - a refused call (fmi2Error) changes no variable's value;
//! - after fmi2DoStep returns fmi2OK every Real output is finite;
//! - for a model with continuous states, half the instances are model-exchange ones, and the
//!   model-exchange functions and directional derivatives are called too;
//! - no call aborts the process (a panic inside becomes fmi2Fatal, which is counted).
//!
//! A seeded generator (xorshift), so that a failing sequence can be replayed from its seed.

use crate::api;
use crate::model::{Access, Causality, Model};
use crate::state::State;
use crate::testing::{forget_lines, instantiate, Instance};
use fmi_sys::fmi2::*;

/// What a run of the fuzzer did.
#[derive(Debug, Default, Clone)]
pub struct Report {
    pub calls: u64,
    /// Calls per status: OK, Warning, Discard, Error, Fatal.
    pub by_status: [u64; 5],
    /// Instances made (one is freed and replaced now and then, or after a fatal error).
    pub instances: u64,
}

/// xorshift64*: small, seeded, good enough to pick calls and arguments.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
    pub(crate) fn chance(&mut self, one_in: u64) -> bool {
        self.below(one_in) == 0
    }
    /// A Real an importer might pass: ordinary, huge, tiny, negative, zero, NaN, infinite.
    pub(crate) fn real(&mut self) -> f64 {
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => 1e308 * if self.chance(2) { -1.0 } else { 1.0 },
            5 => 5e-324,
            6 => f64::from_bits(self.next()),
            _ => (self.below(2_000_000) as f64 - 1_000_000.0) * 1e-5,
        }
    }
    pub(crate) fn integer(&mut self) -> i32 {
        match self.below(4) {
            0 => i32::MIN,
            1 => i32::MAX,
            _ => self.below(21) as i32 - 10,
        }
    }
}

/// Every variable's value of `m` as bits, to see whether a call changed anything.
pub(crate) fn values<M: Model>(m: &M) -> Vec<u64> {
    M::variables()
        .iter()
        .map(|v| match v.access {
            Access::Real { get, .. } => get(m).to_bits(),
            Access::Integer { get, .. } => get(m) as u64,
            Access::Boolean { get, .. } => get(m) as u64,
        })
        .collect()
}

fn value_references<M: Model>(rng: &mut Rng, of: fn(&Access<M>) -> bool) -> Vec<u32> {
    let vars: Vec<u32> = M::variables()
        .iter()
        .filter(|v| of(&v.access))
        .map(|v| v.value_reference)
        .collect();
    let n = rng.below(4) as usize;
    (0..n)
        .map(|_| {
            if vars.is_empty() || rng.chance(8) {
                rng.below(1000) as u32 // probably unknown
            } else {
                vars[rng.below(vars.len() as u64) as usize]
            }
        })
        .collect()
}

/// Runs `calls` random calls on instances of `M` from `seed`. Panics (with the seed and the
/// call) when an invariant breaks.
pub fn fuzz<M: Model>(seed: u64, calls: u64) -> Report {
    let mut rng = Rng(seed | 1);
    let mut report = Report::default();
    let name = format!("fuzz-{}-{seed}", M::INFO.identifier);
    let me = crate::model::has_model_exchange::<M>();
    let make = |rng: &mut Rng| -> Instance<M> {
        if me && rng.chance(2) {
            let guid = crate::guid::<M>();
            instantiate::<M>(&name, &guid, fmi2Type_fmi2ModelExchange, false)
                .expect("instantiates for model exchange")
        } else {
            Instance::<M>::new(&name)
        }
    };
    let mut inst = make(&mut rng);
    report.instances = 1;
    let mut states: Vec<fmi2FMUstate> = Vec::new();
    let mut saved: Vec<u8> = Vec::new();
    let mut time = 0.0f64;
    for call in 0..calls {
        if call % 1024 == 0 {
            forget_lines(&name);
        }
        if inst.state() == State::Fatal || rng.chance(5000) {
            // A fresh instance: the old one's states go with it (fmi2FreeInstance frees them).
            states.clear();
            inst = make(&mut rng);
            report.instances += 1;
            time = 0.0;
        }
        let before = values(&inst.model());
        let action = rng.below(if me { 32 } else { 24 });
        let mut stepped = false;
        let status = match action {
            0 => {
                let tol = rng.chance(2).then(|| rng.real());
                inst.setup(tol, if rng.chance(4) { rng.real() } else { 0.0 }, None)
            }
            1 => inst.enter_init(),
            2 => inst.exit_init(),
            3 => inst.terminate(),
            4 => {
                time = 0.0;
                inst.reset()
            }
            5..=7 => {
                let t = if rng.chance(6) { rng.real() } else { time };
                let h = match rng.below(5) {
                    0 => rng.real(),
                    1 => 1e-3,
                    2 => 0.1,
                    _ => 1e-2,
                };
                let s = inst.do_step(t, h);
                if s == fmi2Status_fmi2OK {
                    time = t + h;
                    stepped = true;
                }
                s
            }
            8 => {
                let vr = value_references::<M>(&mut rng, |a| matches!(a, Access::Real { .. }));
                inst.get_real(&vr).0
            }
            9..=11 => {
                let vr = value_references::<M>(&mut rng, |a| matches!(a, Access::Real { .. }));
                let v: Vec<f64> = vr.iter().map(|_| rng.real()).collect();
                inst.set_real(&vr, &v)
            }
            12 => {
                let vr = value_references::<M>(&mut rng, |a| matches!(a, Access::Integer { .. }));
                let v: Vec<i32> = vr.iter().map(|_| rng.integer()).collect();
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::set_integer::<M>(inst.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
            }
            13 => {
                let vr = value_references::<M>(&mut rng, |a| matches!(a, Access::Boolean { .. }));
                let v: Vec<fmi2Boolean> = vr.iter().map(|_| rng.integer()).collect();
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::set_boolean::<M>(inst.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
            }
            14 => {
                let vr = value_references::<M>(&mut rng, |a| matches!(a, Access::Boolean { .. }));
                inst.get_boolean(&vr).0
            }
            15 => {
                let (s, st) = inst.get_fmu_state();
                if !st.is_null() {
                    states.push(st);
                }
                s
            }
            16 => match states.len() {
                0 => inst.set_fmu_state(std::ptr::null_mut()),
                n => inst.set_fmu_state(states[rng.below(n as u64) as usize]),
            },
            17 if !states.is_empty() => {
                let i = rng.below(states.len() as u64) as usize;
                let s = inst.free_fmu_state(states[i]);
                if s == fmi2Status_fmi2OK {
                    states.swap_remove(i);
                }
                s
            }
            18 if !states.is_empty() => {
                let (s, bytes) = inst.serialize(states[rng.below(states.len() as u64) as usize]);
                if s == fmi2Status_fmi2OK {
                    saved = bytes;
                }
                s
            }
            19 => {
                // The saved bytes, sometimes with a byte changed.
                let mut b = saved.clone();
                if !b.is_empty() && rng.chance(3) {
                    let i = rng.below(b.len() as u64) as usize;
                    b[i] ^= 1 << rng.below(8);
                }
                let (s, st) = inst.deserialize(&b);
                if !st.is_null() {
                    states.push(st);
                }
                s
            }
            20 => {
                // A pointer that is no FMU state of this instance.
                let mut stray = [0u64; 4];
                inst.set_fmu_state(stray.as_mut_ptr() as fmi2FMUstate)
            }
            21 => {
                let mut v = 0.0;
                let kind = rng.below(6) as fmi2StatusKind;
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::get_real_status::<M>(inst.c, kind, &mut v) }
            }
            22 => {
                let mut b: fmi2Boolean = 0;
                let kind = rng.below(6) as fmi2StatusKind;
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::get_boolean_status::<M>(inst.c, kind, &mut b) }
            }
            23 => {
                // NULL arrays with n > 0.
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::get_real::<M>(inst.c, std::ptr::null(), 2, std::ptr::null_mut()) }
            }
            // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
            // passed (or NULL, which the layer refuses).
            24 => unsafe { api::enter_event_mode::<M>(inst.c) },
            25 => {
                // SAFETY: fmi2EventInfo is plain data: all zeros is a valid value.
                let mut info: fmi2EventInfo = unsafe { std::mem::zeroed() };
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::new_discrete_states::<M>(inst.c, &mut info) }
            }
            // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
            // passed (or NULL, which the layer refuses).
            26 => unsafe { api::enter_continuous_time_mode::<M>(inst.c) },
            27 => {
                let (mut enter, mut stop) = (0, 0);
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::completed_integrator_step::<M>(inst.c, 1, &mut enter, &mut stop) }
            }
            28 => {
                let t = if rng.chance(3) { rng.real() } else { time };
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::set_time::<M>(inst.c, t) }
            }
            29 => {
                let n = crate::model::state_count::<M>() + usize::from(rng.chance(8));
                let x: Vec<f64> = (0..n).map(|_| rng.real()).collect();
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::set_continuous_states::<M>(inst.c, x.as_ptr(), n) }
            }
            30 => {
                let what = [
                    api::Continuous::Derivatives,
                    api::Continuous::EventIndicators,
                    api::Continuous::States,
                    api::Continuous::Nominals,
                ][rng.below(4) as usize];
                let n = match what {
                    api::Continuous::EventIndicators => M::EVENT_INDICATORS,
                    _ => crate::model::state_count::<M>(),
                } + usize::from(rng.chance(8));
                let mut out = vec![0.0; n];
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe { api::get_continuous::<M>(inst.c, what, out.as_mut_ptr(), n) }
            }
            _ => {
                let u = value_references::<M>(&mut rng, |a| matches!(a, Access::Real { .. }));
                let k = value_references::<M>(&mut rng, |a| matches!(a, Access::Real { .. }));
                let seed: Vec<f64> = k.iter().map(|_| rng.real()).collect();
                let mut out = vec![0.0; u.len()];
                // SAFETY: inst.c is live; the pointers are to live buffers of the lengths
                // passed (or NULL, which the layer refuses).
                unsafe {
                    api::get_directional_derivative::<M>(
                        inst.c,
                        u.as_ptr(),
                        u.len(),
                        k.as_ptr(),
                        k.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                }
            }
        };
        report.calls += 1;
        let context = || format!("seed {seed}, call {call}, action {action}");
        assert!(
            (0..=4).contains(&status),
            "status {status} is no FMI status ({})",
            context()
        );
        report.by_status[status as usize] += 1;
        let state = inst.state();
        if status == fmi2Status_fmi2Error {
            assert!(
                matches!(state, State::Error | State::Fatal),
                "fmi2Error left state {state:?} ({})",
                context()
            );
            assert_eq!(
                values(&inst.model()),
                before,
                "a refused call changed a value ({}): {}",
                context(),
                inst.last_line()
            );
        }
        if stepped {
            let m = inst.model();
            for v in M::variables() {
                if let (Causality::Output, Access::Real { get, .. }) = (v.causality, &v.access) {
                    assert!(
                        get(&m).is_finite(),
                        "fmi2DoStep returned fmi2OK with {} = {} ({})",
                        v.name,
                        get(&m),
                        context()
                    );
                }
            }
        }
    }
    forget_lines(&name);
    report
}

/// [`fuzz`] from each of `seeds`, `calls` calls in all (the number `HELI_FUZZ_CALLS` says, when
/// it is set), with the reports added up.
pub fn fuzz_seeds<M: Model>(seeds: &[u64], calls: u64) -> Report {
    seeded(seeds, calls, fuzz::<M>)
}

/// `run` from each of `seeds`, `calls` calls in all (`HELI_FUZZ_CALLS` when set), the reports
/// added up.
pub(crate) fn seeded(seeds: &[u64], calls: u64, run: fn(u64, u64) -> Report) -> Report {
    let calls = std::env::var("HELI_FUZZ_CALLS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(calls);
    let mut total = Report::default();
    for &seed in seeds {
        let r = run(seed, calls / seeds.len() as u64);
        total.calls += r.calls;
        total.instances += r.instances;
        for (t, n) in total.by_status.iter_mut().zip(r.by_status) {
            *t += n;
        }
    }
    total
}
