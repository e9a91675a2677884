//! The transfer-function, reduction, margin, Nyquist and step code on systems with known answers.

use heli_design::closed_loop;
use heli_design::freq::{self, all_stable, closed_loop_poles, margins, nyquist, stable_gain_range};
use heli_design::lead::Lead;
use heli_design::tf::{char_poly, Poly, Zpk};
use nalgebra::{Complex, DMatrix};

fn c(re: f64) -> Complex<f64> {
    Complex::new(re, 0.0)
}

fn zpk(k: f64, zeros: &[f64], poles: &[f64]) -> Zpk {
    Zpk {
        k,
        zeros: zeros.iter().map(|&z| c(z)).collect(),
        poles: poles.iter().map(|&p| c(p)).collect(),
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn polynomials() {
    let p = Poly::from_roots(&[c(-1.0), c(-2.0)]);
    assert_eq!(p.0, vec![1.0, 3.0, 2.0]);
    let mut r: Vec<f64> = p.roots().iter().map(|z| z.re).collect();
    r.sort_by(f64::total_cmp);
    assert!(close(r[0], -2.0, 1e-12) && close(r[1], -1.0, 1e-12));
    assert_eq!(Poly(vec![1e-20, 0.0, 1.0, 2.0]).reduce().0, vec![1.0, 2.0]);
    assert_eq!(
        char_poly(&DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0])).0,
        vec![1.0, 3.0, 2.0]
    );
}

#[test]
fn ss2tf_of_a_mass_spring_damper() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let (num, den) = Zpk::ss2tf(&a, &b, &cm, 0, 0);
    assert_eq!(num.0, vec![1.0]);
    assert_eq!(den.0, vec![1.0, 3.0, 2.0]);
}

#[test]
fn minreal_cancels_close_pairs_only() {
    let g = zpk(2.0, &[-1.0, -5.0], &[-1.001, -2.0, -3.0]);
    let (r, cancelled) = g.minreal(0.01);
    assert_eq!(r.poles.len(), 2);
    assert_eq!(cancelled.len(), 1);
    assert!(close(cancelled[0].pole.re, -1.001, 1e-15));
    let r = g.reduce_to_order(2).unwrap();
    assert!(
        r.tolerance > 0.001 && r.tolerance < 0.0011 && r.reduced.order() == 2,
        "{}",
        r.tolerance
    );
    assert!(g.reduce_to_order(0).is_none());
}

#[test]
fn margins_of_textbook_loops() {
    // 1/(s(s+1)): crossover sqrt((sqrt(5)-1)/2), PM = 180 - 90 - atan(wc), no phase crossover.
    let m = margins(&zpk(1.0, &[], &[0.0, -1.0]));
    let wc = ((5f64.sqrt() - 1.0) / 2.0).sqrt();
    assert!(close(m.crossover.unwrap(), wc, 1e-9));
    assert!(close(
        m.phase_margin.unwrap(),
        90.0 - wc.atan().to_degrees(),
        1e-6
    ));
    assert!(m.gain_margin_db.is_none());
    assert!(close(
        m.delay_margin.unwrap(),
        m.phase_margin.unwrap().to_radians() / wc,
        1e-12
    ));
    // 4/(s+1)^3: phase crossover at sqrt(3) with |L| = 1/2 -> GM 6.0206 dB.
    let m = margins(&zpk(4.0, &[], &[-1.0, -1.0, -1.0]));
    assert!(close(m.phase_crossover.unwrap(), 3f64.sqrt(), 1e-8));
    assert!(close(m.gain_margin_db.unwrap(), 20.0 * 2f64.log10(), 1e-8));
    let wc = (4f64.powf(2.0 / 3.0) - 1.0).sqrt();
    assert!(close(m.crossover.unwrap(), wc, 1e-9));
    assert!(close(
        m.phase_margin.unwrap(),
        180.0 - 3.0 * wc.atan().to_degrees(),
        1e-6
    ));
}

#[test]
fn nyquist_counts_match_the_closed_loop_poles() {
    let cases = [
        (zpk(2.0, &[], &[1.0]), true),                  // pole 1 - K = -1
        (zpk(0.5, &[], &[1.0]), false),                 // pole 0.5
        (zpk(1.0, &[], &[0.0, -1.0]), true),            // pole at the origin: indentation
        (zpk(10.0, &[], &[0.0, -1.0, -2.0]), false),    // s^3 + 3s^2 + 2s + 10: two RHP roots
        (zpk(10.0, &[-1.0], &[1.0, -2.0, -3.0]), true), // s^3 + 4s^2 + 11s + 4
        (zpk(5.0, &[-1.0], &[1.0, -2.0, -3.0]), false), // s^3 + 4s^2 + 6s - 1
    ];
    for (l, stable) in cases {
        let n = nyquist(&l);
        let poles = closed_loop_poles(&l);
        let rhp = poles.iter().filter(|p| p.re > 0.0).count() as i64;
        assert_eq!(n.stable, stable, "{l:?}: {n:?}");
        assert_eq!(
            n.closed_loop_unstable_poles, rhp,
            "{l:?}: {n:?} vs poles {poles:?}"
        );
        assert_eq!(all_stable(&poles), stable);
    }
    assert_eq!(
        nyquist(&zpk(10.0, &[], &[0.0, -1.0, -2.0])).closed_loop_unstable_poles,
        2
    );
}

#[test]
fn stable_gain_range_of_a_triple_lag() {
    // 1/(s+1)^3 is stable for gains below 8 (and every positive gain below).
    let (lo, hi) = stable_gain_range(&zpk(1.0, &[], &[-1.0, -1.0, -1.0])).unwrap();
    assert!(close(hi, 8.0, 1e-6), "{hi}");
    assert!(close(lo, 1e-3, 1e-12), "{lo}");
    assert!(stable_gain_range(&zpk(0.5, &[], &[1.0])).is_none());
}

#[test]
fn step_figures_of_first_and_second_order_systems() {
    let r = freq::step_response(&Poly(vec![1.0]), &Poly(vec![1.0, 1.0]), 1e-4, 10.0);
    let f = freq::step_figures(&r, 1.0);
    assert!(close(f.rise_time.unwrap(), 9f64.ln(), 2e-4));
    assert!(close(f.settling_time.unwrap(), 50f64.ln(), 2e-4));
    assert_eq!(f.overshoot_percent, 0.0);
    // wn = 1, zeta = 0.5: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) = 16.30 %.
    let r = freq::step_response(&Poly(vec![1.0]), &Poly(vec![1.0, 1.0, 1.0]), 1e-4, 20.0);
    let f = freq::step_figures(&r, 1.0);
    let expected = (-std::f64::consts::PI * 0.5 / 0.75f64.sqrt()).exp() * 100.0;
    assert!(
        close(f.overshoot_percent, expected, 1e-3),
        "{}",
        f.overshoot_percent
    );
    // The exact discretization is exact: y(t) = 1 - e^-t at every sample.
    let r = freq::step_response(&Poly(vec![1.0]), &Poly(vec![1.0, 1.0]), 0.5, 5.0);
    assert!(r.iter().all(|(t, y)| close(*y, 1.0 - (-t).exp(), 1e-14)));
}

#[test]
fn the_controllers_compensators_have_the_leads_transfer_functions() {
    let phi = Lead {
        K: 7.0,
        omega_E: 1.5,
        alpha: 0.3,
        order: 2,
    };
    let psi = Lead {
        K: 3.0,
        omega_E: 2.0,
        alpha: 0.2,
        order: 1,
    };
    let p = heli_plant::physics::Params::default();
    let design = closed_loop::controller_design(&p, &phi, &psi).unwrap();
    let (a, b, cm, d) = closed_loop::compensators(&design);
    for w in [0.0, 0.3, 2.0, 11.0] {
        let s = Complex::new(0.0, w);
        let n = a.nrows();
        let mut m = DMatrix::<Complex<f64>>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = if i == j { s } else { c(0.0) } - a[(i, j)];
            }
        }
        let g = cm.map(c) * m.try_inverse().unwrap() * b.map(c) + d.map(c);
        // The error is e = -y at reference 0: u_phi = -Gr_phi{y_H}, u_psi = -Gr_psi{y_V}, and
        // neither compensator sees the other axis.
        for (i, lead) in [phi, psi].iter().enumerate() {
            let expected = -lead.zpk().eval(s);
            assert!(
                (g[(i, i)] - expected).norm() < 1e-12 * expected.norm(),
                "{lead:?} at {w}: {} vs {expected}",
                g[(i, i)]
            );
            assert_eq!(g[(i, 1 - i)], c(0.0));
        }
    }
    for lead in [phi, psi] {
        // Pole -omega_E/alpha, DC gain K, high-frequency gain K/alpha^n.
        assert!(close(lead.zpk().dc_gain(), lead.K, 1e-12));
        assert_eq!(lead.zpk().poles[0].re, -lead.omega_E / lead.alpha);
    }
    assert!(closed_loop::controller_design(&p, &psi, &phi).is_err());
}
