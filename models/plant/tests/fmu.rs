//! HeliPlant through the FMI C entry points.

use fmi_export::fmi_sys::fmi2::*;
use fmi_export::testing::Instance;
use heli_plant::HeliPlant;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const U_R: u32 = 50;
const U_S: u32 = 51;
const PHI_H: u32 = 60;
const PHI_V: u32 = 61;
const OMEGA_H: u32 = 62;
const OMEGA_R: u32 = 64;
const I_S: u32 = 69;
const OVERCURRENT: u32 = 70;
const THETA_R: u32 = 8;
const PHI_MAXH: u32 = 26;
const PHISTART_H: u32 = 40;
const TOLERANCE: u32 = 45;
const LINEAR: u32 = 90;
const U_R_EQ: u32 = 80;
const U_S_EQ: u32 = 81;

fn plant(name: &str) -> Instance<HeliPlant> {
    let i = Instance::<HeliPlant>::new(name);
    i.initialize();
    i
}

/// Steps `i` from `t0` to `t1` with step `h` (the last one shortened); returns the end time.
fn run(i: &Instance<HeliPlant>, t0: f64, t1: f64, h: f64) -> f64 {
    let mut t = t0;
    while t < t1 - 1e-12 {
        let step = h.min(t1 - t);
        assert_eq!(i.do_step(t, step), OK, "{}", i.last_line());
        t += step;
    }
    t
}

#[test]
fn the_table_is_valid_fmi_and_names_every_helipar_parameter() {
    let md = fmi_export::model_description::<HeliPlant>("2026-01-01T00:00:00Z").unwrap();
    assert!(
        model_description::problems(&md).is_empty(),
        "{:?}",
        model_description::problems(&md)
    );
    for name in [
        "r_V",
        "r_H",
        "r_G",
        "r_R",
        "r_S",
        "m_G",
        "g",
        "theta_R",
        "c_muR",
        "k_MR",
        "c_MR",
        "c_GR",
        "R_R",
        "i_max",
        "u_max_phi",
        "theta_S",
        "c_muS",
        "k_MS",
        "c_MS",
        "c_GS",
        "R_S",
        "u_max_psi",
        "theta_H",
        "c_muH",
        "k_FR",
        "phi_maxH",
        "phi_minH",
        "theta_V1",
        "theta_V2",
        "theta_zyl",
        "c_muV",
        "k_FS",
        "phi_maxV",
        "phi_minV",
        "k_messH",
        "k_messV",
        "phistart_H",
        "phistart_V",
    ] {
        let v = md
            .variable(name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(
            (v.causality.as_str(), v.variability.as_str()),
            ("parameter", "fixed"),
            "{name}"
        );
    }
    assert_eq!(
        md.variable("theta_R").unwrap().start.as_deref(),
        Some("0.00048")
    );
    let u_r: f64 = md
        .variable("U_R")
        .unwrap()
        .start
        .as_deref()
        .unwrap()
        .parse()
        .unwrap();
    assert!((u_r - 7.0331).abs() < 5e-5, "{u_r}");
    // i_R depends directly on U_R; the angles on the states only.
    let idx = |n: &str| md.index_of(n).unwrap();
    let deps = |n: &str| {
        md.model_structure
            .outputs
            .iter()
            .find(|u| u.index == idx(n))
            .unwrap()
            .dependencies
            .clone()
    };
    assert_eq!(deps("i_R"), Some(vec![idx("U_R")]));
    assert_eq!(deps("phi_H"), Some(vec![]));
}

#[test]
fn holds_the_equilibrium() {
    let i = plant("hold");
    assert!((i.real(U_R_EQ) - 7.0331).abs() < 5e-5 && (i.real(U_S_EQ) - 4.3432).abs() < 5e-5);
    run(&i, 0.0, 1.0, 1e-3);
    assert!(i.real(PHI_H).abs() < 1e-12 && i.real(PHI_V).abs() < 1e-12);
    assert!((i.real(OMEGA_R) - 202.0147).abs() < 1e-4);
}

#[test]
fn the_result_does_not_depend_on_the_communication_step() {
    // A small step on the main rotor: smooth, far from the stops.
    let at = |steps: &[f64]| {
        let i = plant("steps");
        assert_eq!(i.set_real(&[U_R], &[7.2]), OK);
        let mut t = 0.0;
        for &h in steps.iter().cycle() {
            if t >= 1.0 - 1e-12 {
                break;
            }
            let h = h.min(1.0 - t);
            assert_eq!(i.do_step(t, h), OK);
            t += h;
        }
        (i.real(PHI_H), i.real(PHI_V))
    };
    let fine = at(&[1e-3]);
    assert!(
        fine.0.abs() > 1e-3,
        "the step must move the helicopter: {fine:?}"
    );
    for steps in [&[1e-5, 3e-3][..], &[0.1], &[1.0], &[0.013, 0.25, 0.002]] {
        let other = at(steps);
        assert!(
            (other.0 - fine.0).abs() < 1e-8 && (other.1 - fine.1).abs() < 1e-8,
            "{steps:?}: {other:?} vs {fine:?}"
        );
    }
}

#[test]
fn the_stop_holds_the_axis_and_its_contact_is_located_inside_the_step() {
    // Task 3: 10 V on the rear rotor pushes phi_H onto its upper stop.
    let contact_time = |h: f64| {
        let i = Instance::<HeliPlant>::new(&format!("stop-{h}"));
        let cats = [c"logEvents".as_ptr()];
        assert_eq!(
            // SAFETY: the instance is live, the categories are live C strings.
            unsafe { fmi_export::api::set_debug_logging::<HeliPlant>(i.c, 1, 1, cats.as_ptr()) },
            OK
        );
        i.initialize();
        assert_eq!(i.set_real(&[U_S], &[10.0]), OK);
        run(&i, 0.0, 2.0, h);
        let max = i.real(PHI_MAXH);
        assert_eq!(i.real(PHI_H), max, "at the stop the angle is the limit");
        assert_eq!(i.real(OMEGA_H), 0.0, "at the stop the axis does not move");
        let line = i
            .lines()
            .into_iter()
            .find(|l| l.contains("phi_H hits its upper stop"))
            .expect("contact logged");
        line.trim_start_matches("t = ")
            .split(':')
            .next()
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let fine = contact_time(1e-3);
    let coarse = contact_time(1.0);
    assert!(fine > 0.0 && fine < 1.0, "{fine}");
    assert!(
        (fine - coarse).abs() < 1e-8,
        "contact at {fine} with h = 1 ms, {coarse} with h = 1 s"
    );
}

#[test]
fn the_axis_leaves_the_stop_when_the_torque_reverses() {
    let i = plant("leave");
    assert_eq!(i.set_real(&[U_S], &[10.0]), OK);
    run(&i, 0.0, 2.0, 1e-2);
    assert_eq!(i.real(OMEGA_H), 0.0);
    // At 60 deg the weight's lever r_V sin(phi) still pushes up: only more lift of the main
    // rotor (and no rear rotor torque) turns the torque and pulls the nose off the stop.
    assert_eq!(i.set_real(&[U_S, U_R], &[0.0, 16.0]), OK);
    run(&i, 2.0, 2.25, 1e-2);
    assert!(i.real(PHI_H) < i.real(PHI_MAXH) - 1e-3 && i.real(OMEGA_H) < 0.0);
}

#[test]
fn spun_down_rotors_come_to_zero_not_to_subnormal_numbers() {
    // Rotors off, resting on the lower stop: the speeds decay exponentially. Left alone they
    // would pass through subnormal numbers (every operation on them ~100 times slower).
    let i = Instance::<HeliPlant>::new("spun down");
    let lowest = -60f64.to_radians(); // phi_minH of Helipar.m
    assert_eq!(i.set_real(&[PHISTART_H, U_R, U_S], &[lowest, 0.0, 0.0]), OK);
    i.initialize();
    run(&i, 0.0, 60.0, 1.0);
    assert!(i.real(OMEGA_R) > 0.0 && i.real(OMEGA_R) < 1e-20);
    run(&i, 60.0, 1500.0, 10.0);
    assert_eq!(i.real(OMEGA_R), 0.0);
    assert_eq!(i.real(PHI_H), lowest);
    let (status, all) = i.get_real(&(60..=67).collect::<Vec<u32>>());
    assert_eq!(status, OK);
    assert!(all.iter().all(|v| *v == 0.0 || v.is_normal()), "{all:?}");
}

#[test]
fn currents_and_overcurrent() {
    let i = plant("current");
    assert_eq!(i.get_boolean(&[OVERCURRENT]), (OK, vec![false]));
    // A jump to 16 V on the rear rotor: (8 V saturated - c_GS*omega_S)/R_S is below 10 A, but
    // 16 V on the main rotor from rest draws (16 - 0.028*202)/0.9 = 11.5 A.
    assert_eq!(i.set_real(&[U_R], &[16.0]), OK);
    assert_eq!(i.get_boolean(&[OVERCURRENT]), (OK, vec![true]));
    assert_eq!(i.set_real(&[U_S], &[100.0]), OK);
    let expected = (8.0 - 0.0091 * i.real(65)) / 1.2;
    assert!((i.real(I_S) - expected).abs() < 1e-12);
}

#[test]
fn linear_mode_matches_the_nonlinear_model_for_small_deviations() {
    let deflect = |linear: bool| {
        let i = Instance::<HeliPlant>::new(&format!("lin-{linear}"));
        assert_eq!(i.set_boolean(&[LINEAR], &[linear]), OK);
        assert_eq!(i.set_real(&[PHISTART_H], &[1e-4]), OK);
        i.initialize();
        assert!(
            (i.real(OMEGA_R) - 202.0147).abs() < 1e-4,
            "outputs are absolute in both modes"
        );
        run(&i, 0.0, 0.2, 1e-3);
        i.real(PHI_H)
    };
    let (lin, nonlin) = (deflect(true), deflect(false));
    assert!(
        (lin - nonlin).abs() < 1e-3 * nonlin.abs(),
        "{lin} vs {nonlin}"
    );
}

#[test]
fn bad_parameters_are_refused_with_their_range() {
    let i = Instance::<HeliPlant>::new("neg");
    assert_eq!(i.set_real(&[THETA_R], &[-1.0]), ERROR);
    assert!(
        i.last_line().contains("theta_R = -1 kg.m2 is not allowed")
            && i.last_line().contains("(0, inf) kg.m2"),
        "{}",
        i.last_line()
    );
    let i = Instance::<HeliPlant>::new("start");
    assert_eq!(i.set_real(&[PHISTART_H], &[1.2]), OK);
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), ERROR);
    assert!(
        i.last_line().contains(
            "phistart_H = 1.2 rad (68.8 deg) is outside the stops [phi_minH, phi_maxH] = \
             [-1.047198, 1.047198] rad ([-60.0, 60.0] deg): give a start angle in rad"
        ),
        "{}",
        i.last_line()
    );
    let i = plant("nan");
    assert_eq!(i.set_real(&[U_R], &[f64::NAN]), ERROR);
    assert!(i.last_line().contains("U_R = NaN"), "{}", i.last_line());
}

#[test]
fn serialized_state_continues_bit_identically() {
    // Resting on its stop (the contact mode is part of the state), and in free flight, where
    // the sin and cos of the stages come from an angle the steps have left behind.
    for (name, phistart, voltage, until, h) in [
        ("stop", 0.0, 10.0, 1.5, 1e-2),
        ("free", 0.1, 4.4, 0.3, 1e-3),
    ] {
        let i = Instance::<HeliPlant>::new(name);
        assert_eq!(i.set_real(&[PHISTART_H], &[phistart]), OK);
        i.initialize();
        assert_eq!(i.set_real(&[U_S], &[voltage]), OK);
        run(&i, 0.0, until, h);
        let (_, st) = i.get_fmu_state();
        let (s, bytes) = i.serialize(st);
        assert_eq!(s, OK);
        i.free_fmu_state(st);
        run(&i, until, 2.0 * until, h);
        let expected = i.get_real(&[PHI_H, PHI_V, OMEGA_R]).1;
        let j = Instance::<HeliPlant>::new("restored");
        let (s, st) = j.deserialize(&bytes);
        assert_eq!(s, OK, "{}", j.last_line());
        assert_eq!(j.set_fmu_state(st), OK);
        j.free_fmu_state(st);
        run(&j, until, 2.0 * until, h);
        let got = j.get_real(&[PHI_H, PHI_V, OMEGA_R]).1;
        assert_eq!(
            got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            expected.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "{name}"
        );
    }
}

/// A scenario whose result depends on the instance's index, so that a mix-up would show.
fn scenario(k: usize) -> Vec<u64> {
    let i = Instance::<HeliPlant>::new(&format!("thread-{k}"));
    assert_eq!(i.set_real(&[PHISTART_H], &[0.01 * k as f64 - 0.15]), OK);
    i.initialize();
    assert_eq!(i.set_real(&[U_S], &[4.0 + 0.2 * k as f64]), OK);
    run(&i, 0.0, 1.0, 1e-3);
    i.get_real(&[PHI_H, PHI_V, OMEGA_R, 63])
        .1
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

#[test]
fn thirty_two_instances_on_threads_equal_serial_runs() {
    let serial: Vec<Vec<u64>> = (0..32).map(scenario).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|t| {
                s.spawn(move || {
                    (t * 8..t * 8 + 8)
                        .map(|k| (k, scenario(k)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(usize, Vec<u64>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort();
        all.into_iter().map(|(_, r)| r).collect()
    });
    assert_eq!(serial, parallel);
    assert_ne!(serial[0], serial[31]);
}

#[test]
fn the_tolerance_of_setup_experiment_or_else_the_parameter_decides_the_accuracy() {
    // One 1 s communication step, so that the integrator's own steps decide the accuracy.
    let phi_after = |tolerance: Option<f64>, parameter: Option<f64>| {
        let i = Instance::<HeliPlant>::new("tolerance");
        if let Some(p) = parameter {
            assert_eq!(i.set_real(&[TOLERANCE], &[p]), OK);
        }
        assert_eq!(i.setup(tolerance, 0.0, None), OK);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        assert_eq!(i.set_real(&[U_R], &[7.2]), OK);
        assert_eq!(i.do_step(0.0, 1.0), OK);
        i.real(PHI_H)
    };
    let reference = phi_after(Some(1e-13), None); // Dormand-Prince 5(4)
    let default = phi_after(None, None); // 1e-10: Runge-Kutta 4(3)
    let fifth_order = phi_after(Some(1e-12), None);
    let loose = phi_after(Some(1e-3), None);
    for (got, bound) in [(default, 1e-9), (fifth_order, 1e-11)] {
        assert!((got - reference).abs() < bound, "{got} vs {reference}");
    }
    assert_ne!(default, fifth_order);
    // The parameter stands in for a tolerance fmi2SetupExperiment does not give, and only then.
    assert_eq!(phi_after(None, Some(1e-12)), fifth_order);
    assert_eq!(phi_after(Some(1e-10), Some(1e-12)), default);
    assert!(
        (loose - reference).abs() > 1e-7,
        "a loose tolerance must change the result: {loose} vs {reference}"
    );
    assert!(
        (loose - reference).abs() < 5e-3,
        "but stay within a few times it: {loose} vs {reference}"
    );
    let i = Instance::<HeliPlant>::new("tolerance 0");
    assert_eq!(i.set_real(&[TOLERANCE], &[0.0]), ERROR);
    assert!(i.last_line().contains("tolerance"), "{}", i.last_line());
}

#[test]
fn parameters_that_make_an_output_infinite_are_refused_naming_them() {
    const R_R: u32 = 13;
    let i = Instance::<HeliPlant>::new("tiny-resistance");
    assert_eq!(i.set_real(&[R_R], &[5e-324]), OK); // > 0, as the range says
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), ERROR);
    let line = i.last_line();
    assert!(
        line.contains("fmi2EnterInitializationMode: with these values")
            && line.contains("= inf")
            && line.contains("R_R = 5e-324"),
        "{line}"
    );
    assert_eq!(i.reset(), OK);
    i.initialize();
}

#[test]
fn a_serialized_state_with_an_angle_beyond_its_stop_is_refused() {
    let i = plant("beyond");
    let (_, st) = i.get_fmu_state();
    let (_, mut bytes) = i.serialize(st);
    // The internal state is the last 24 f64 before the checksum: omega_R, phi_H, ... ; put
    // phi_H at 1.2 rad, above phi_maxH, while the contact says free.
    let n = bytes.len();
    let at = n - 4 - 24 * 8 + 8;
    bytes[at..at + 8].copy_from_slice(&1.2f64.to_le_bytes());
    let crc = crc32fast::hash(&bytes[..n - 4]);
    bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
    let (s, _) = i.deserialize(&bytes);
    assert_eq!(s, ERROR);
    assert!(
        i.last_line()
            .contains("phi_H = 1.2 (rate 0) does not fit its stops"),
        "{}",
        i.last_line()
    );
}

const CLEAR_ERROR: u32 = 52;
const TRIPPED_R: u32 = 71;
const TRIPPED_S: u32 = 72;
const I_R: u32 = 68;
const MOTOR_BRIDGE: u32 = 92;
const T_TRIP: u32 = 44;

fn tripped(i: &Instance<HeliPlant>) -> [bool; 2] {
    let (s, b) = i.get_boolean(&[TRIPPED_R, TRIPPED_S]);
    assert_eq!(s, OK);
    [b[0], b[1]]
}

#[test]
fn the_motor_bridge_switches_an_overcurrent_motor_off_until_clear_error_rises() {
    let i = Instance::<HeliPlant>::new("bridge");
    assert_eq!(i.set_boolean(&[MOTOR_BRIDGE], &[true]), OK);
    assert_eq!(i.set_real(&[T_TRIP], &[0.005]), OK);
    i.initialize();
    // 16 V from the equilibrium's 7 V: about 11.5 A > i_max = 10 A.
    assert_eq!(i.set_real(&[U_R], &[16.0]), OK);
    let mut t = run(&i, 0.0, 0.004, 1e-3);
    assert!(i.real(I_R) > 10.0 && tripped(&i) == [false, false]);
    t = run(&i, t, 0.005, 1e-3);
    assert_eq!(tripped(&i), [true, false], "off after t_trip");
    // Off: the voltage the motor sees is zero, so the current is the back-EMF's alone.
    t = run(&i, t, 0.05, 1e-3);
    let w_r = i.real(OMEGA_R);
    assert!((i.real(I_R) - (0.0 - 0.028 * w_r) / 0.9).abs() < 1e-12);
    // Holding clear_error high clears once; the rising edge is what counts.
    assert_eq!(i.set_real(&[U_R], &[7.0]), OK);
    assert_eq!(i.set_boolean(&[CLEAR_ERROR], &[true]), OK);
    t = run(&i, t, 0.051, 1e-3);
    assert_eq!(tripped(&i), [false, false]);
    assert_eq!(i.set_real(&[U_R], &[16.0]), OK);
    t = run(&i, t, 0.07, 1e-3);
    assert_eq!(tripped(&i), [true, false], "trips again");
    t = run(&i, t, 0.08, 1e-3); // clear_error still high: no new edge
    assert_eq!(tripped(&i), [true, false]);
    assert_eq!(i.set_boolean(&[CLEAR_ERROR], &[false]), OK);
    t = run(&i, t, 0.081, 1e-3);
    assert_eq!(i.set_boolean(&[CLEAR_ERROR], &[true]), OK);
    run(&i, t, 0.082, 1e-3);
    assert_eq!(tripped(&i), [false, false]);
}

#[test]
fn without_the_bridge_an_overcurrent_is_only_reported() {
    let i = plant("no-bridge");
    assert_eq!(i.set_real(&[U_R], &[16.0]), OK);
    run(&i, 0.0, 0.1, 1e-3);
    let (_, over) = i.get_boolean(&[OVERCURRENT]);
    assert!(over[0] || i.real(I_R) > 0.0);
    assert_eq!(tripped(&i), [false, false]);
}
