//! The checks beyond the manual: the coupled 2x2 loop on the full 6-state linear plant, and the
//! nonlinear loop from phi_H(0) = 10 deg with voltage saturation and stops. Both close the loop
//! with HeliController's own model (its LTI system and exact zero-order hold) and HeliPlant's.
#![allow(non_snake_case)]

use anyhow::anyhow;

use crate::lead::Lead;
use heli_controller::lead::{Design, COMPENSATOR_OUTPUTS, COMPENSATOR_STATES, SENSOR_INPUTS};
use heli_controller::HeliController;
use heli_plant::physics::ix::{OMEGA_R, PHI_H, PHI_V};
use heli_plant::physics::Params;
use heli_plant::plant::Contact;
use heli_plant::HeliPlant;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

pub use heli_controller::defaults::{SIGN_PHI, SIGN_PSI};

/// HeliController's design with the double lead `phi` (2.9) and the lead `psi` (2.8), no
/// reference filter.
pub fn controller_design(p: &Params, phi: &Lead, psi: &Lead) -> anyhow::Result<Design> {
    if phi.order != 2 || psi.order != 1 {
        return Err(anyhow!(
            "HeliController has a double lead on phi and a lead on psi, not orders {} and {}",
            phi.order,
            psi.order
        ));
    }
    Ok(Design {
        K_phi: phi.K,
        omega_E_phi: phi.omega_E,
        alpha_phi: phi.alpha,
        K_psi: psi.K,
        omega_E_psi: psi.omega_E,
        alpha_psi: psi.alpha,
        k_messH: p.k_messH,
        k_messV: p.k_messV,
        T_ref: 0.0,
        V_phi: 1.0,
        V_psi: 1.0,
    })
}

/// The compensators of HeliController as (A, B, C, D) from the sensor voltages [y_H, y_V] to
/// [u_phi, u_psi] (before the signs and the feed-forward), with the reference at 0.
pub fn compensators(design: &Design) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let sys = heli_controller::lead::controller(design);
    let (z, w, y) = (COMPENSATOR_STATES, SENSOR_INPUTS, COMPENSATOR_OUTPUTS);
    let block = |m: &dyn Fn(usize, usize) -> f64,
                 rows: std::ops::Range<usize>,
                 cols: std::ops::Range<usize>| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| {
            m(rows.start + i, cols.start + j)
        })
    };
    (
        block(&|i, j| sys.A[(i, j)], z.clone(), z.clone()),
        block(&|i, j| sys.B[(i, j)], z.clone(), w.clone()),
        block(&|i, j| sys.C[(i, j)], y.clone(), z),
        block(&|i, j| sys.D[(i, j)], y, w),
    )
}

/// The poles of the coupled closed loop: plant (A, B, C) with [u_R, u_S] = S (Cc z + Dc y),
/// z' = Ac z + Bc y, y = C x, S = diag(SIGN_PHI, SIGN_PSI) (deviations, reference 0).
pub fn coupled_poles(
    A: &DMatrix<f64>,
    B: &DMatrix<f64>,
    C: &DMatrix<f64>,
    design: &Design,
) -> Vec<Complex<f64>> {
    let (ac, bc, cc, dc) = compensators(design);
    let signs = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![SIGN_PHI, SIGN_PSI]));
    let (nx, nz) = (A.nrows(), ac.nrows());
    let mut m = DMatrix::<f64>::zeros(nx + nz, nx + nz);
    let bs = B * &signs;
    m.view_mut((0, 0), (nx, nx)).copy_from(&(A + &bs * &dc * C));
    m.view_mut((0, nx), (nx, nz)).copy_from(&(&bs * &cc));
    m.view_mut((nx, 0), (nz, nx)).copy_from(&(&bc * C));
    m.view_mut((nx, nx), (nz, nz)).copy_from(&ac);
    crate::freq::eigenvalues(&m)
}

/// The largest real part of a set of poles (negative: stable, with that margin).
pub fn spectral_abscissa(poles: &[Complex<f64>]) -> f64 {
    poles.iter().map(|p| p.re).fold(f64::MIN, f64::max)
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
    /// Time during which either voltage exceeded its limit \[s\].
    pub time_saturated: f64,
    /// Last time |phi_H| exceeded 0.2 deg (2 % of the initial 10 deg) \[s\].
    pub settling_time_phi_H: Option<f64>,
}

/// Runs HeliPlant (stops, saturation) in closed loop with HeliController from phi_H(0) =
/// `phi0`, reference 0, feed-forward at the equilibrium, as a co-simulation master does:
/// voltages at t_k from the plant's sensor voltages at t_k, then both advance by h.
pub fn nonlinear_closed_loop(
    p: &Params,
    design: &Design,
    phi0: f64,
    t_end: f64,
    h: f64,
) -> anyhow::Result<NonlinearRun> {
    use fmi_model::Model;
    let mut plant = HeliPlant::default();
    plant.p = *p;
    plant.phistart_H = phi0;
    plant.update()?;
    plant.start(0.0);
    let mut controller = HeliController::with_design(*design, plant.eq.U_R, plant.eq.U_S)?;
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
        controller.y_H = p.k_messH * x[PHI_H];
        controller.y_V = p.k_messV * x[PHI_V];
        let (U_R, U_S) = (controller.output(0), controller.output(1));
        run.peak_U_R = run.peak_U_R.max(U_R.abs());
        run.peak_U_S = run.peak_U_S.max(U_S.abs());
        if U_R.abs() > p.u_max_phi || U_S.abs() > p.u_max_psi {
            run.time_saturated += h;
        }
        plant.U_R = U_R;
        plant.U_S = U_S;
        plant
            .advance(t, h, None, &mut |_| {})
            .map_err(|e| anyhow!("{e:?}"))?;
        controller.advance(h).map_err(|e| anyhow!("{e:?}"))?;
        run.reached_a_stop |= plant.contacts() != [Contact::Free; 2];
        let x = plant.state();
        if x[PHI_H].abs() > 0.2f64.to_radians() {
            last_outside = Some(t + h);
        }
        if t + h > t_end - 1.0 {
            worst_last_second = worst_last_second.max(x[PHI_H].abs()).max(x[PHI_V].abs());
        }
        if !x.iter().all(|v| v.is_finite()) || x[OMEGA_R].abs() > 1e5 {
            break;
        }
    }
    let x = plant.state();
    run.final_phi_H_deg = x[PHI_H].to_degrees();
    run.final_phi_V_deg = x[PHI_V].to_degrees();
    run.converged = !run.reached_a_stop && worst_last_second < 0.5f64.to_radians();
    run.settling_time_phi_H = if run.converged {
        Some(last_outside.unwrap_or(0.0))
    } else {
        None
    };
    Ok(run)
}
