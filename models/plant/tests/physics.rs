//! The plant's physics against values computed by hand from the manual.
#![allow(non_snake_case)]

use heli_plant::physics::*;

#[test]
fn right_hand_side_matches_the_manual_at_an_off_equilibrium_state() {
    let p = Params::default();
    let c = Coefficients::new(&p);
    let x = [190.0, 0.2, -0.3, 310.0, 0.5, 0.4];
    // (1.1)-(1.7) evaluated by hand (in Python, term by term as the manual prints them).
    let expected = [
        62.12962962962964,
        -0.3,
        3.4620714916528144,
        -117.78906249999984,
        0.4,
        -1.8600244912226507,
    ];
    let got = rhs(&p, &c, &x, 7.5, 4.0, SinCos::of(x[1]));
    for i in 0..6 {
        assert!(
            (got[i] - expected[i]).abs() <= 1e-12 * expected[i].abs().max(1.0),
            "dx[{i}] = {} != {}",
            got[i],
            expected[i]
        );
    }
}

#[test]
fn the_right_hand_side_changes_with_the_voltages_as_rhs_change_says() {
    let p = Params::default();
    let c = Coefficients::new(&p);
    for x in [
        [190.0, 0.2, -0.3, 310.0, 0.5, 0.4],
        [-40.0, -0.9, 2.0, -150.0, -2.5, -1.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ] {
        let trig = SinCos::of(x[1]);
        for (u, v) in [((7.5, 4.0), (-3.0, 6.5)), ((16.0, -8.0), (16.0, 8.0))] {
            let before = rhs(&p, &c, &x, u.0, u.1, trig);
            let after = rhs(&p, &c, &x, v.0, v.1, trig);
            let change = rhs_change(&c, &Attitude::new(&p, trig), v.0 - u.0, v.1 - u.1);
            for i in 0..6 {
                let scale = before[i].abs().max(after[i].abs()).max(1.0);
                assert!(
                    (before[i] + change[i] - after[i]).abs() <= 4e-15 * scale,
                    "x = {x:?}, {u:?} -> {v:?}: dx[{i}] {} + {} != {}",
                    before[i],
                    change[i],
                    after[i]
                );
            }
        }
    }
}

#[test]
fn saturation_and_sign_of_the_quadratic_terms() {
    assert_eq!(sat(20.0, 16.0), 16.0);
    assert_eq!(sat(-9.0, 8.0), -8.0);
    assert_eq!(sat(3.0, 8.0), 3.0);
    // A rotor spinning backwards feels drag the other way: (1.1) is odd in omega_R at U = 0.
    let p = Params::default();
    let c = Coefficients::new(&p);
    let fwd = rhs(
        &p,
        &c,
        &[100.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        0.0,
        0.0,
        SinCos::of(0.0),
    )[0];
    let back = rhs(
        &p,
        &c,
        &[-100.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        0.0,
        0.0,
        SinCos::of(0.0),
    )[0];
    assert_eq!(fwd, -back);
}

#[test]
fn equilibrium_reproduces_the_manual() {
    let eq = equilibrium(&Params::default()).unwrap();
    let r4 = |x: f64| (x * 1e4).round() / 1e4;
    assert_eq!(r4(eq.U_R), 7.0331);
    assert_eq!(r4(eq.U_S), 4.3432);
    assert_eq!(r4(eq.omega_R), 202.0147);
    assert_eq!(r4(eq.omega_S), 301.6782);
    // And it is an equilibrium of the full nonlinear model.
    let p = Params::default();
    let d = rhs(
        &p,
        &Coefficients::new(&p),
        &[eq.omega_R, 0.0, 0.0, eq.omega_S, 0.0, 0.0],
        eq.U_R,
        eq.U_S,
        SinCos::of(0.0),
    );
    assert!(d.iter().all(|v| v.abs() < 1e-10), "{d:?}");
}

#[test]
fn no_equilibrium_is_an_error() {
    let p = Params {
        k_FR: 1e-30,
        ..Params::default()
    };
    assert!(equilibrium(&p).unwrap_err().contains("no equilibrium"));
}

#[test]
fn linear_model_is_the_jacobian_of_the_nonlinear_one() {
    let p = Params::default();
    let c = Coefficients::new(&p);
    let eq = equilibrium(&p).unwrap();
    let lin = linear_model(&p, &eq);
    let x0 = [eq.omega_R, 0.0, 0.0, eq.omega_S, 0.0, 0.0];
    let u0 = [eq.U_R, eq.U_S];
    let f = |x: &State, u: [f64; 2]| rhs(&p, &c, x, u[0], u[1], SinCos::of(x[1]));
    // Central differences, steps scaled to each variable.
    let scale = [eq.omega_R, 1.0, 1.0, eq.omega_S, 1.0, 1.0];
    for j in 0..6 {
        let d = 1e-6 * scale[j];
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += d;
        xm[j] -= d;
        let (fp, fm) = (f(&xp, u0), f(&xm, u0));
        for i in 0..6 {
            let fd = (fp[i] - fm[i]) / (2.0 * d);
            let a = lin.A[i][j];
            assert!(
                (fd - a).abs() <= 1e-6 * a.abs().max(1e-3),
                "A[{i}][{j}] = {a}, finite difference {fd}"
            );
        }
    }
    for j in 0..2 {
        let d = 1e-6;
        let (mut up, mut um) = (u0, u0);
        up[j] += d;
        um[j] -= d;
        let (fp, fm) = (f(&x0, up), f(&x0, um));
        for i in 0..6 {
            let fd = (fp[i] - fm[i]) / (2.0 * d);
            let b = lin.B[i][j];
            assert!(
                (fd - b).abs() <= 1e-6 * b.abs().max(1e-3),
                "B[{i}][{j}] = {b}, finite difference {fd}"
            );
        }
    }
    assert_eq!(lin.C[0][1], p.k_messH);
    assert_eq!(lin.C[1][4], p.k_messV);
}
