//! The checks beyond the manual: the coupled 2x2 loop on the full 6-state linear plant, and the
//! nonlinear loop from phi_H(0) = 10 deg with voltage saturation and stops.
#![allow(non_snake_case)]

use crate::lead::Lead;
use fmi2_export::{Model, StepContext};
use heli_plant::physics::Params;
use heli_plant::plant::Contact;
use heli_plant::HeliPlant;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

/// The signs of the two loops: the manual's -1 on phi, +1 on psi.
pub const SIGN_PHI: f64 = -1.0;
pub const SIGN_PSI: f64 = 1.0;

/// The poles of the coupled closed loop: plant (A, B, C) with u_R = sign_phi Gr_phi{-y_H},
/// u_S = sign_psi Gr_psi{-y_V} (deviations, reference 0).
pub fn coupled_poles(
    A: &DMatrix<f64>,
    B: &DMatrix<f64>,
    C: &DMatrix<f64>,
    phi: &Lead,
    psi: &Lead,
) -> Vec<Complex<f64>> {
    let (a1, b1, c1, d1) = phi.state_space();
    let (a2, b2, c2, d2) = psi.state_space();
    let (n1, n2) = (a1.nrows(), a2.nrows());
    let n = 6 + n1 + n2;
    let mut m = DMatrix::<f64>::zeros(n, n);
    m.view_mut((0, 0), (6, 6)).copy_from(A);
    // u_R = s1 (c1 xc1 - d1 C_H x), u_S = s2 (c2 xc2 - d2 C_V x)
    let (bh, bv) = (B.column(0), B.column(1));
    let (ch, cv) = (C.row(0), C.row(1));
    let plant_from_x = bh * ch * (-SIGN_PHI * d1) + bv * cv * (-SIGN_PSI * d2);
    let mut top_left = m.view_mut((0, 0), (6, 6));
    top_left += plant_from_x;
    m.view_mut((0, 6), (6, n1))
        .copy_from(&(bh * &c1 * SIGN_PHI));
    m.view_mut((0, 6 + n1), (6, n2))
        .copy_from(&(bv * &c2 * SIGN_PSI));
    m.view_mut((6, 0), (n1, 6)).copy_from(&(&b1 * ch * -1.0));
    m.view_mut((6, 6), (n1, n1)).copy_from(&a1);
    m.view_mut((6 + n1, 0), (n2, 6))
        .copy_from(&(&b2 * cv * -1.0));
    m.view_mut((6 + n1, 6 + n1), (n2, n2)).copy_from(&a2);
    crate::freq::eigenvalues(&m)
}

/// The largest real part of a set of poles (negative: stable, with that margin).
pub fn spectral_abscissa(poles: &[Complex<f64>]) -> f64 {
    poles.iter().map(|p| p.re).fold(f64::MIN, f64::max)
}

/// A compensator sampled with the exact zero-order hold at step h.
struct Sampled {
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
    c: DMatrix<f64>,
    d: f64,
    x: DVector<f64>,
}

impl Sampled {
    fn new(lead: &Lead, h: f64) -> Self {
        let (a, b, c, d) = lead.state_space();
        let n = a.nrows();
        let mut m = DMatrix::<f64>::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&(a * h));
        m.view_mut((0, n), (n, 1)).copy_from(&(b * h));
        let e = m.exp();
        Sampled {
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma: e.view((0, n), (n, 1)).column(0).into_owned(),
            c,
            d,
            x: DVector::zeros(n),
        }
    }
    fn output(&self, e: f64) -> f64 {
        (&self.c * &self.x)[(0, 0)] + self.d * e
    }
    fn step(&mut self, e: f64) {
        self.x = &self.phi * &self.x + &self.gamma * e;
    }
}

/// What the nonlinear closed loop did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NonlinearRun {
    /// Both angles within 0.5 deg of 0 over the last second, and no stop reached.
    pub converged: bool,
    pub reached_a_stop: bool,
    pub final_phi_H_deg: f64,
    pub final_phi_V_deg: f64,
    pub peak_U_R: f64,
    pub peak_U_S: f64,
    /// Time during which either voltage exceeded its limit [s].
    pub time_saturated: f64,
    /// Last time |phi_H| exceeded 0.2 deg (2 % of the initial 10 deg) [s].
    pub settling_time_phi_H: Option<f64>,
}

/// Runs HeliPlant (its own model: stops, saturation) in closed loop with the compensators from
/// phi_H(0) = `phi0`, reference 0, feed-forward at the equilibrium, as a co-simulation master
/// does: outputs at t_k from the plant's outputs at t_k, then both advance by h.
pub fn nonlinear_closed_loop(
    p: &Params,
    phi: &Lead,
    psi: &Lead,
    phi0: f64,
    t_end: f64,
    h: f64,
) -> Result<NonlinearRun, String> {
    let mut plant = HeliPlant::default();
    plant.p = *p;
    plant.phistart_H = phi0;
    plant.update().map_err(|e| e.0)?;
    plant.start();
    let (U_FF_phi, U_FF_psi) = (plant.eq.U_R, plant.eq.U_S);
    let (mut c_phi, mut c_psi) = (Sampled::new(phi, h), Sampled::new(psi, h));
    let mut run = NonlinearRun {
        converged: false,
        reached_a_stop: false,
        final_phi_H_deg: 0.0,
        final_phi_V_deg: 0.0,
        peak_U_R: 0.0,
        peak_U_S: 0.0,
        time_saturated: 0.0,
        settling_time_phi_H: None,
    };
    let steps = (t_end / h).round() as usize;
    let mut worst_last_second = 0.0f64;
    let mut last_outside = None;
    for k in 0..steps {
        let t = k as f64 * h;
        let x = plant.state();
        let (e_phi, e_psi) = (-p.k_messH * x[1], -p.k_messV * x[4]);
        let U_R = U_FF_phi + SIGN_PHI * c_phi.output(e_phi);
        let U_S = U_FF_psi + SIGN_PSI * c_psi.output(e_psi);
        run.peak_U_R = run.peak_U_R.max(U_R.abs());
        run.peak_U_S = run.peak_U_S.max(U_S.abs());
        if U_R.abs() > p.u_max_phi || U_S.abs() > p.u_max_psi {
            run.time_saturated += h;
        }
        plant.U_R = U_R;
        plant.U_S = U_S;
        plant
            .do_step(
                t,
                h,
                &mut StepContext {
                    tolerance: None,
                    events: &mut |_| {},
                },
            )
            .map_err(|e| format!("{e:?}"))?;
        c_phi.step(e_phi);
        c_psi.step(e_psi);
        run.reached_a_stop |= plant.contacts() != [Contact::Free; 2];
        let x = plant.state();
        if x[1].abs() > 0.2f64.to_radians() {
            last_outside = Some(t + h);
        }
        if t + h > t_end - 1.0 {
            worst_last_second = worst_last_second.max(x[1].abs()).max(x[4].abs());
        }
        if !x.iter().all(|v| v.is_finite()) || x[0].abs() > 1e5 {
            break;
        }
    }
    let x = plant.state();
    run.final_phi_H_deg = x[1].to_degrees();
    run.final_phi_V_deg = x[4].to_degrees();
    run.converged = !run.reached_a_stop && worst_last_second < 0.5f64.to_radians();
    run.settling_time_phi_H = if run.converged {
        Some(last_outside.unwrap_or(0.0))
    } else {
        None
    };
    Ok(run)
}
