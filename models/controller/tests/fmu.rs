//! HeliController through the FMI C entry points, against the analytic responses of (2.8), (2.9).

use fmi_export::fmi_sys::fmi2::*;
use fmi_export::testing::Instance;
use heli_controller::HeliController;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const Y_H: u32 = 1;
const Y_V: u32 = 2;
const PHI_REF: u32 = 3;
const PSI_REF: u32 = 4;
const U_R: u32 = 10;
const U_S: u32 = 11;
const E_PHI: u32 = 12;
const E_PSI: u32 = 13;
const K_PHI: u32 = 20;
const OMEGA_E_PHI: u32 = 21;
const ALPHA_PHI: u32 = 22;
const K_PSI: u32 = 23;
const OMEGA_E_PSI: u32 = 24;
const ALPHA_PSI: u32 = 25;
const U_FF_PHI: u32 = 26;
const U_FF_PSI: u32 = 27;
const SIGN_PSI: u32 = 29;
const T_REF: u32 = 32;

/// Step response of K (s/w + 1)/(a s/w + 1).
fn lead_step(k: f64, w: f64, a: f64, t: f64) -> f64 {
    k * (1.0 + (1.0 / a - 1.0) * (-w * t / a).exp())
}

/// Step response of K ((s/w + 1)/(a s/w + 1))^2, by partial fractions with p = w/a.
fn double_lead_step(k: f64, w: f64, a: f64, t: f64) -> f64 {
    let p = w / a;
    k * (1.0 + (1.0 / (a * a) - 1.0) * (-p * t).exp()
        - (w - p).powi(2) / (a * a * p) * t * (-p * t).exp())
}

fn controller(name: &str, params: &[(u32, f64)]) -> Instance<HeliController> {
    let i = Instance::<HeliController>::new(name);
    let (vr, v): (Vec<u32>, Vec<f64>) = params.iter().copied().unzip();
    assert_eq!(i.set_real(&vr, &v), OK, "{}", i.last_line());
    i.initialize();
    i
}

const DESIGN: [(u32, f64); 8] = [
    (K_PHI, 12.0),
    (OMEGA_E_PHI, 3.0),
    (ALPHA_PHI, 0.2),
    (K_PSI, 2.5),
    (OMEGA_E_PSI, 1.5),
    (ALPHA_PSI, 0.3),
    (U_FF_PHI, 7.0),
    (U_FF_PSI, 4.0),
];

#[test]
fn step_responses_are_the_analytic_ones_for_any_steps() {
    for steps in [&[1e-3f64][..], &[0.1], &[1e-5, 0.37, 0.02], &[1.0]] {
        let i = controller("steps", &DESIGN);
        // Unit steps of the errors: y_H = -1 V gives e_phi = +1 V; y_V = -1 V gives e_psi = +1 V.
        assert_eq!(i.set_real(&[Y_H, Y_V], &[-1.0, -1.0]), OK);
        let mut t = 0.0;
        let mut k = 0;
        while t < 3.0 - 1e-12 {
            let phi = 7.0 - double_lead_step(12.0, 3.0, 0.2, t); // sign_phi = -1
            let psi = 4.0 + lead_step(2.5, 1.5, 0.3, t);
            let (s, v) = i.get_real(&[U_R, U_S, E_PHI, E_PSI]);
            assert_eq!(s, OK);
            assert!(
                (v[0] - phi).abs() < 1e-12 * phi.abs().max(1.0),
                "{steps:?} t = {t}: U_R {} vs {phi}",
                v[0]
            );
            assert!(
                (v[1] - psi).abs() < 1e-12 * psi.abs().max(1.0),
                "{steps:?} t = {t}: U_S {} vs {psi}",
                v[1]
            );
            assert_eq!((v[2], v[3]), (1.0, 1.0));
            let h = steps[k % steps.len()].min(3.0 - t);
            assert_eq!(i.do_step(t, h), OK);
            t += h;
            k += 1;
        }
    }
}

#[test]
fn the_reference_filter_is_a_first_order_lag() {
    let i = controller(
        "filter",
        &[
            (T_REF, 0.5),
            (K_PSI, 1.0),
            (ALPHA_PSI, 1.0),
            (U_FF_PSI, 0.0),
        ],
    );
    // With alpha = 1 the lead is the constant K = 1: U_S = k_messV * psi_ref filtered.
    assert_eq!(i.set_real(&[PSI_REF], &[0.2]), OK);
    let mut t = 0.0;
    while t < 2.0 - 1e-12 {
        assert_eq!(i.do_step(t, 0.01), OK);
        t += 0.01;
        let expected = 3.36 * 0.2 * (1.0 - (-t / 0.5).exp());
        assert!(
            (i.real(U_S) - expected).abs() < 1e-12,
            "t = {t}: {} vs {expected}",
            i.real(U_S)
        );
    }
    // The error uses the filtered reference.
    assert!((i.real(E_PSI) - i.real(U_S)).abs() < 1e-12);
}

#[test]
fn the_filter_starts_at_the_reference() {
    let i = Instance::<HeliController>::new("start");
    assert_eq!(
        i.set_real(&[T_REF, PHI_REF, Y_H], &[0.5, 0.1, 3.29 * 0.1]),
        OK
    );
    i.initialize();
    assert!(i.real(E_PHI).abs() < 1e-15);
}

#[test]
fn the_table_is_valid_fmi_with_direct_feedthrough() {
    let md = fmi_export::model_description::<HeliController>("2026-01-01T00:00:00Z").unwrap();
    assert!(
        model_description::problems(&md).is_empty(),
        "{:?}",
        model_description::problems(&md)
    );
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
    assert_eq!(deps("U_R"), Some(vec![idx("y_H"), idx("phi_ref")]));
    assert_eq!(deps("U_S"), Some(vec![idx("y_V"), idx("psi_ref")]));
    assert_eq!(
        md.variable("sign_phi").unwrap().start.as_deref(),
        Some("-1.0")
    );
}

#[test]
fn bad_parameters_are_refused() {
    for (vr, value, needle) in [
        (OMEGA_E_PHI, 0.0, "omega_E_phi = 0 rad/s is not allowed; allowed values are finite numbers in (0, inf) rad/s"),
        (ALPHA_PSI, -0.1, "alpha_psi = -0.1 is not allowed"),
        (K_PHI, f64::INFINITY, "K_phi = inf is not allowed"),
        (T_REF, -1.0, "T_ref = -1 s is not allowed"),
    ] {
        let i = Instance::<HeliController>::new("bad");
        assert_eq!(i.set_real(&[vr], &[value]), ERROR);
        assert!(
            i.last_line().contains(needle),
            "{needle}: {}",
            i.last_line()
        );
    }
    let i = Instance::<HeliController>::new("sign");
    assert_eq!(i.set_real(&[SIGN_PSI], &[0.5]), OK);
    assert_eq!(i.setup(None, 0.0, None), OK);
    assert_eq!(i.enter_init(), ERROR);
    assert!(
        i.last_line()
            .contains("sign_psi = 0.5 is not allowed; allowed values are -1 and +1"),
        "{}",
        i.last_line()
    );
}

#[test]
fn serialized_state_continues_bit_identically() {
    let i = controller("ser", &DESIGN);
    assert_eq!(i.set_real(&[Y_H, Y_V], &[-0.3, 0.2]), OK);
    for k in 0..50 {
        assert_eq!(i.do_step(k as f64 * 1e-2, 1e-2), OK);
    }
    let (_, st) = i.get_fmu_state();
    let (_, bytes) = i.serialize(st);
    i.free_fmu_state(st);
    for k in 50..100 {
        assert_eq!(i.do_step(k as f64 * 1e-2, 1e-2), OK);
    }
    let j = Instance::<HeliController>::new("ser2");
    let (s, st) = j.deserialize(&bytes);
    assert_eq!(s, OK, "{}", j.last_line());
    assert_eq!(j.set_fmu_state(st), OK);
    j.free_fmu_state(st);
    assert_eq!(j.set_real(&[Y_H, Y_V], &[-0.3, 0.2]), OK);
    for k in 50..100 {
        assert_eq!(j.do_step(k as f64 * 1e-2, 1e-2), OK);
    }
    assert_eq!(i.get_real(&[U_R, U_S]).1, j.get_real(&[U_R, U_S]).1);
}

#[test]
fn gains_and_corners_that_make_the_outputs_non_finite_are_refused_naming_them() {
    for (vr, value, name) in [
        (K_PHI, 1e308, "K_phi = 1e308"),
        (ALPHA_PHI, 5e-324, "alpha_phi = 5e-324"),
    ] {
        let i = Instance::<HeliController>::new("non-finite");
        assert_eq!(i.set_real(&[vr], &[value]), OK);
        assert_eq!(i.setup(None, 0.0, None), OK);
        assert_eq!(i.enter_init(), ERROR);
        let line = i.last_line();
        assert!(
            line.contains("with these values") && line.contains(name),
            "{line}"
        );
    }
}

#[test]
fn a_step_that_makes_an_output_overflow_is_an_error_naming_it_and_one_just_below_is_not() {
    let i = Instance::<HeliController>::new("overflow");
    assert_eq!(i.set_real(&[K_PHI], &[1e300]), OK);
    i.initialize();
    // Small inputs: the outputs' bound says they are finite.
    assert_eq!(i.set_real(&[Y_H], &[1e-6]), OK);
    assert_eq!(i.do_step(0.0, 1e-3), OK, "{}", i.last_line());
    // Large ones: over the bound, the outputs computed are finite (about 1e301 V).
    assert_eq!(i.set_real(&[Y_H], &[10.0]), OK);
    assert_eq!(i.do_step(1e-3, 1e-3), OK, "{}", i.last_line());
    let u = i.real(U_R);
    assert!(u.is_finite() && u.abs() > 1e300, "{u}");
    // And beyond: U_R overflows (inf - inf there: NaN).
    assert_eq!(i.set_real(&[Y_H], &[1e10]), OK);
    assert_eq!(i.do_step(2e-3, 1e-3), ERROR);
    let line = i.last_line();
    assert!(line.contains("made U_R = "), "{line}");
}
