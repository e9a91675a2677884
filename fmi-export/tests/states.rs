//! FMU states belong to the instance that made them, and Boolean values are fmi2True or
//! fmi2False only.

mod common;

use common::*;
use fmi_export::fmi_sys::fmi2::*;
use fmi_export::testing::Instance;
use fmi_export::*;
use std::sync::atomic::{AtomicIsize, Ordering};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

#[test]
fn a_state_the_instance_did_not_make_is_refused_without_being_read() {
    let a = Instance::<Lag>::new("states-a");
    let b = Instance::<Lag>::new("states-b");
    a.initialize();
    b.initialize();
    let (_, of_b) = b.get_fmu_state();
    // Another instance's state, a pointer to something else, a freed state: all refused, and
    // the instance goes on (fmi2Reset works).
    let mut stray = [0u64; 2];
    let stray_ptr = stray.as_mut_ptr() as fmi2FMUstate;
    let (_, freed) = a.get_fmu_state();
    assert_eq!(a.free_fmu_state(freed), OK);
    for (what, st) in [("b's", of_b), ("stray", stray_ptr), ("freed", freed)] {
        assert_eq!(a.set_fmu_state(st), ERROR, "{what}");
        assert!(
            a.last_line()
                .contains("not a live FMU state of this instance"),
            "{what}: {}",
            a.last_line()
        );
        assert_eq!(a.serialize(st).0, ERROR, "{what}");
        assert_eq!(a.free_fmu_state(st), ERROR, "{what}");
        assert_eq!(a.reset(), OK);
        a.initialize();
    }
    assert_eq!(stray, [0, 0], "the stray memory was not written");
    // Its own state still works in b.
    assert_eq!(b.set_fmu_state(of_b), OK);
    assert_eq!(b.free_fmu_state(of_b), OK);
}

#[test]
fn boolean_values_other_than_true_and_false_are_refused() {
    let i = Instance::<Lag>::new("booleans");
    for bad in [2, -1, 255] {
        // SAFETY: the instance is live, the pointers are to values that outlive the call.
        let s = unsafe { api::set_boolean::<Lag>(i.c, &HOLD, 1, &bad) };
        assert_eq!(s, ERROR);
        assert!(
            i.last_line().contains(&format!(
                "hold = {bad} is not allowed; allowed values are fmi2True (1) and fmi2False (0)"
            )),
            "{}",
            i.last_line()
        );
        assert_eq!(i.reset(), OK);
    }
    assert_eq!(i.set_boolean(&[HOLD], &[true]), OK);
    assert!(i.model().hold);
}

#[test]
fn a_communication_point_must_be_the_fmus_time_to_rounding_on_any_time_scale() {
    for (start, h) in [(0.0, 1e-3), (1e15, 1.0), (-5e9, 1e-6)] {
        let i = Instance::<Lag>::new("clock");
        assert_eq!(i.setup(None, start, None), OK);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        // A master that counts t_k = start + k h, and one that adds h up: both agree.
        let mut t = start;
        for k in 1..=100 {
            assert_eq!(i.do_step(t, h), OK, "step {k} from {t}: {}", i.last_line());
            t = if k % 2 == 0 {
                start + k as f64 * h
            } else {
                t + h
            };
        }
        // A point off by more than a few ulps and a thousandth of the step is not its time.
        assert_eq!(
            i.do_step(t + 1e-3 * h + 8.0 * f64::EPSILON * t.abs(), h),
            ERROR
        );
        assert!(
            i.last_line().contains("currentCommunicationPoint"),
            "{}",
            i.last_line()
        );
    }
    // At t = 1e15 a point 10^6 s off is refused (it was within 1e-9 |t|).
    let i = Instance::<Lag>::new("far");
    assert_eq!(i.setup(None, 1e15, None), OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.do_step(1e15 + 1e6, 1.0), ERROR);
}

/// How many `Tally` models exist: each FMU state holds one.
static LIVE: AtomicIsize = AtomicIsize::new(0);

/// A model that counts its copies.
struct Tally {
    _x: f64,
}

impl Default for Tally {
    fn default() -> Self {
        LIVE.fetch_add(1, Ordering::SeqCst);
        Tally { _x: 0.0 }
    }
}

impl Clone for Tally {
    fn clone(&self) -> Self {
        Tally::default()
    }
}

impl Drop for Tally {
    fn drop(&mut self) {
        LIVE.fetch_sub(1, Ordering::SeqCst);
    }
}

static NO_VARIABLES: &[Variable<Tally>] = &[];

impl Model for Tally {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Tally",
        description: "counts its copies",
        version: "1",
        author: "tests",
        default_experiment: DefaultExperiment {
            start_time: None,
            stop_time: None,
            tolerance: None,
            step_size: None,
        },
    };
    fn variables() -> &'static [Variable<Self>] {
        NO_VARIABLES
    }
    fn update(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
    fn start(&mut self, _start_time: f64) {}
    fn do_step(&mut self, _: f64, _: f64, _: &mut StepContext) -> Result<(), StepError> {
        Ok(())
    }
    fn save_internal(&self, _: &mut Vec<f64>) {}
    fn load_internal(&mut self, _: &[f64]) -> Result<(), ModelError> {
        Ok(())
    }
}

#[test]
fn freeing_the_instance_frees_the_states_it_still_owns() {
    {
        let i = Instance::<Tally>::new("tally");
        i.initialize();
        let before = LIVE.load(Ordering::SeqCst);
        for _ in 0..3 {
            assert_eq!(i.get_fmu_state().0, OK);
        }
        assert_eq!(LIVE.load(Ordering::SeqCst), before + 3);
    } // fmi2FreeInstance, with three states never freed
    assert_eq!(LIVE.load(Ordering::SeqCst), 0);
}

/// x' = 0, but each step multiplies x by u: large u makes y = x overflow.
#[derive(Clone)]
struct Blowup {
    u: f64,
    x: f64,
}

impl Default for Blowup {
    fn default() -> Self {
        Blowup { u: 1.0, x: 1.0 }
    }
}

#[rustfmt::skip]
static BLOWUP: &[Variable<Blowup>] = &[
    Variable::input("u", 1, field!(u)),
    Variable::output("y", 2, Access::real(|m| m.x)),
    Variable::parameter("x0", 3, field!(x)),
];

impl Model for Blowup {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Blowup",
        description: "overflows on request",
        version: "1",
        author: "tests",
        default_experiment: DefaultExperiment {
            start_time: None,
            stop_time: None,
            tolerance: None,
            step_size: None,
        },
    };
    fn variables() -> &'static [Variable<Self>] {
        BLOWUP
    }
    fn update(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
    fn start(&mut self, _start_time: f64) {}
    fn do_step(&mut self, _: f64, _: f64, _: &mut StepContext) -> Result<(), StepError> {
        self.x *= self.u;
        Ok(())
    }
    fn save_internal(&self, _: &mut Vec<f64>) {}
    fn load_internal(&mut self, _: &[f64]) -> Result<(), ModelError> {
        Ok(())
    }
}

#[test]
fn a_step_never_returns_ok_with_an_output_that_is_not_finite() {
    let i = Instance::<Blowup>::new("blowup");
    i.initialize();
    assert_eq!(i.set_real(&[1], &[1e200]), OK);
    assert_eq!(i.do_step(0.0, 1.0), OK);
    assert_eq!(i.do_step(1.0, 1.0), ERROR);
    assert!(
        i.last_line()
            .contains("fmi2DoStep: the step from t = 1 with h = 1 made y = inf"),
        "{}",
        i.last_line()
    );
}

#[test]
fn parameters_that_make_a_value_non_finite_are_refused_naming_them() {
    // x0 = 1e308 is finite; 1e308 * 10 is not, but only after a step. A start value that is
    // not finite cannot be set at all; here the output at initialization is fine.
    let i = Instance::<Blowup>::new("blowup-init");
    assert_eq!(i.set_real(&[3], &[1e308]), OK);
    i.initialize();
    // A crafted serialized state that makes the output infinite is refused too.
    let (_, st) = i.get_fmu_state();
    let (_, mut bytes) = i.serialize(st);
    // The settable Reals are u, x0 (table order) after the header; put inf into x0 and fix
    // the checksum.
    let n = bytes.len();
    let x0_at = bytes
        .windows(8)
        .rposition(|w| w == 1e308f64.to_le_bytes())
        .unwrap();
    bytes[x0_at..x0_at + 8].copy_from_slice(&f64::INFINITY.to_le_bytes());
    let crc = crc32fast::hash(&bytes[..n - 4]);
    bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    let (s, _) = i.deserialize(&bytes);
    assert_eq!(s, ERROR);
    assert!(i.last_line().contains("x0 = inf"), "{}", i.last_line());
    assert_eq!(i.reset(), OK);
}

#[test]
fn a_crafted_state_in_a_state_no_fmu_state_can_have_is_refused_and_the_instance_goes_on() {
    let i = Instance::<Lag>::new("crafted");
    i.initialize();
    let (_, st) = i.get_fmu_state();
    let (_, bytes) = i.serialize(st);
    // The FMI state byte follows the magic, the version and the GUID.
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let at = 16 + guid_len;
    for bad in [
        fmi_export::state::State::Fatal,
        fmi_export::state::State::StepCanceled,
    ] {
        let mut b = bytes.clone();
        b[at] = bad.index();
        let n = b.len();
        let crc = crc32fast::hash(&b[..n - 4]);
        b[n - 4..].copy_from_slice(&crc.to_le_bytes());
        let (s, _) = i.deserialize(&b);
        assert_eq!(s, ERROR);
        assert!(
            i.last_line()
                .contains(&format!("in state {bad:?}, which no FMU state")),
            "{}",
            i.last_line()
        );
        assert_eq!(i.reset(), OK, "the instance is not stuck");
        i.initialize();
    }
}
