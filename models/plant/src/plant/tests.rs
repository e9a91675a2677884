use super::*;
use fmi_model::Model;

#[test]
fn outputs_are_finite_exactly_where_every_output_variable_is() {
    let params: [fn(&mut Params); 6] = [
        |_| {},
        |p| p.k_messH = 1e200,
        |p| p.R_R = 1e-300,
        |p| p.c_GS = 1e305,
        |p| (p.u_max_phi, p.c_GR, p.R_R) = (0.0, 0.0, 0.0),
        |p| p.R_S = -2.0,
    ];
    let values = [
        0.0,
        -3.5,
        1e299,
        -1e300,
        1e302,
        1e305,
        1e308,
        -f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ];
    let mut checked = [0, 0];
    for change in params {
        for linear in [false, true] {
            let mut m = HeliPlant {
                linear,
                ..HeliPlant::default()
            };
            change(&mut m.p);
            m.output_bound = output_bound(&m.p);
            for i in 0..6 {
                for &v in &values {
                    m.x = [1.0, 0.1, -0.2, 2.0, 0.3, 0.4];
                    m.x[i] = v;
                    let expected = fmi_model::real_outputs_finite(&m);
                    assert_eq!(m.outputs_finite(), expected, "x = {:?}, {:?}", m.x, m.p);
                    checked[usize::from(expected)] += 1;
                }
            }
        }
    }
    assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
    // Helipar.m's parameters: (u_max_phi + c_GR) / R_R is the largest gain.
    let p = Params::default();
    assert_eq!(output_bound(&p), 1e300 / ((p.u_max_phi + p.c_GR) / p.R_R));
}

/// Voltages about the equilibrium's that change every step and push phi_H onto its stops
/// and off again.
fn drive(plant: &mut HeliPlant, t: f64) {
    plant.U_R = plant.eq.U_R - 6.0 * (3.0 * t).sin();
    plant.U_S = plant.eq.U_S + 3.0 * (7.0 * t).cos();
}

/// The plant stepped 3 s at 1 ms under `drive`'s voltages: the states and contact modes
/// after each doStep. With `carry` false, each doStep evaluates its first stage.
fn run(tolerance: f64, carry: bool) -> (Vec<State>, Vec<[Contact; 2]>) {
    let mut plant = HeliPlant {
        tolerance,
        ..HeliPlant::default()
    };
    plant.update().unwrap();
    plant.start(0.0);
    let (mut states, mut contacts) = (Vec::new(), Vec::new());
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        drive(&mut plant, t);
        if !carry {
            plant.carried = None;
        }
        let mut ctx = StepContext {
            tolerance: None,
            events: &mut |_| {},
        };
        plant.do_step(t, 1e-3, &mut ctx).unwrap();
        states.push(plant.state());
        contacts.push(plant.contacts());
    }
    (states, contacts)
}

#[cfg(target_arch = "x86_64")]
#[test]
fn the_avx_build_of_the_steps_gives_the_portable_ones_bit_for_bit() {
    if !std::arch::is_x86_feature_detected!("avx") {
        eprintln!("this CPU has no AVX: only the portable steps run here");
        return;
    }
    for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
        let mut portable = HeliPlant::default();
        portable.update().unwrap();
        portable.start(0.0);
        let mut avx = portable.clone();
        let mut rested = false;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            drive(&mut portable, t);
            drive(&mut avx, t);
            portable
                .integrate(t, t + 1e-3, tolerance, &mut |_| {})
                .unwrap();
            // SAFETY: the CPU has AVX (tested above).
            unsafe { avx.integrate_avx(t, t + 1e-3, tolerance, &mut |_| {}) }.unwrap();
            let bits = |p: &HeliPlant| p.x.map(f64::to_bits);
            assert_eq!(
                bits(&avx),
                bits(&portable),
                "t = {t}, tolerance {tolerance}"
            );
            assert_eq!(avx.contact, portable.contact);
            rested |= portable.contact != [Contact::Free; 2];
        }
        assert!(rested, "the run rests on a stop too");
    }
}

#[test]
fn an_axis_at_rest_on_its_stop_leaves_it_when_its_torque_turns_with_either_method() {
    // With Dormand-Prince the located root of the torque was exactly 0 here, where the
    // axis does not leave, and the sign change was lost for good.
    for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
        for carry in [true, false] {
            let (_, contacts) = run(tolerance, carry);
            let k = contacts
                .iter()
                .position(|c| c[0] == Contact::AtMax)
                .unwrap();
            let left = k + contacts[k..]
                .iter()
                .position(|c| c[0] == Contact::Free)
                .unwrap();
            assert_eq!((k, left), (803, 1450), "tolerance {tolerance}");
        }
    }
}

#[test]
fn a_do_step_starts_from_the_last_ones_derivative_corrected_for_new_voltages() {
    for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
        let (carried, contacts) = run(tolerance, true);
        let (evaluated, same_contacts) = run(tolerance, false);
        assert_eq!(contacts, same_contacts);
        let mut differ = 0;
        for (a, b) in carried.iter().zip(&evaluated) {
            for i in 0..6 {
                assert!(
                    (a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0),
                    "{a:?} vs {b:?}"
                );
                differ += usize::from(a[i] != b[i]);
            }
        }
        // Rounding only; but there is rounding, so the carried stage was used.
        assert!(differ > 0);
    }
}
