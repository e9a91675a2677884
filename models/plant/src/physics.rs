//! The helicopter's physics, in the lab manual's own terms: the parameters of Helipar.m, the
//! differential equations (1.1)-(1.10), the equilibrium (2.1) and the linear model of
//! section 2.1. Nothing here knows of FMI.
#![allow(non_snake_case)] // the names are Helipar.m's

use crate::dual::Number;
pub use crate::trig::SinCos;
use std::ops::{Add, Mul};

/// Every parameter of Helipar.m, under its Helipar.m name, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub r_V: f64,
    pub r_H: f64,
    pub r_G: f64,
    pub r_R: f64,
    pub r_S: f64,
    pub m_G: f64,
    pub g: f64,
    pub theta_R: f64,
    pub c_muR: f64,
    pub k_MR: f64,
    pub c_MR: f64,
    pub c_GR: f64,
    pub R_R: f64,
    pub i_max: f64,
    pub u_max_phi: f64,
    pub theta_S: f64,
    pub c_muS: f64,
    pub k_MS: f64,
    pub c_MS: f64,
    pub c_GS: f64,
    pub R_S: f64,
    pub u_max_psi: f64,
    pub theta_H: f64,
    pub c_muH: f64,
    pub k_FR: f64,
    pub phi_maxH: f64,
    pub phi_minH: f64,
    pub theta_V1: f64,
    pub theta_V2: f64,
    pub theta_zyl: f64,
    pub c_muV: f64,
    pub k_FS: f64,
    pub phi_maxV: f64,
    pub phi_minV: f64,
    pub k_messH: f64,
    pub k_messV: f64,
}

impl Default for Params {
    /// The values of Helipar.m.
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Params {
            r_V: 0.0298,
            r_H: 0.0157,
            r_G: 0.0953,
            r_R: 0.1995,
            r_S: 0.1743,
            m_G: 1.19,
            g: 9.81,
            theta_R: 4.8e-4,
            c_muR: 1e-5,
            k_MR: 1e-6,
            c_MR: 0.028,
            c_GR: 0.028,
            R_R: 0.9,
            i_max: 10.0,
            u_max_phi: 16.0,
            theta_S: 3.2e-5,
            c_muS: 1e-5,
            k_MS: 1e-7,
            c_MS: 0.0091,
            c_GS: 0.0091,
            R_S: 1.2,
            u_max_psi: 8.0,
            theta_H: 0.027,
            c_muH: 5e-3,
            k_FR: 2.4e-5,
            phi_maxH: 60.0 * deg,
            phi_minH: -60.0 * deg,
            theta_V1: 0.027,
            theta_V2: 2.0e-4,
            theta_zyl: 1e-5,
            c_muV: 5e-2,
            k_FS: 2.7e-6,
            phi_maxV: 170.0 * deg,
            phi_minV: -170.0 * deg,
            k_messH: 3.29,
            k_messV: 3.36,
        }
    }
}

/// The state of the nonlinear model, in the order of the manual's x (2.7), absolute values:
/// `[omega_R, phi_H, omega_H, omega_S, phi_V, omega_V]`.
pub type State = [f64; 6];

/// Index of each state in [`State`].
pub mod ix {
    pub const OMEGA_R: usize = 0;
    pub const PHI_H: usize = 1;
    pub const OMEGA_H: usize = 2;
    pub const OMEGA_S: usize = 3;
    pub const PHI_V: usize = 4;
    pub const OMEGA_V: usize = 5;
}

/// sat(x) of (1.10).
pub fn sat<T: Number>(x: T, u_max: f64) -> T {
    x.clamp(-u_max, u_max)
}

/// sign(w)*w^2: the propeller's quadratic drag and lift (B.13, B.14).
#[inline(always)]
fn sq<T: Number>(w: T) -> T {
    w * w.abs()
}

/// Constant groups of the equations, computed once per parameter set so that the right-hand
/// side needs no division but one and few multiplications.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Coefficients {
    kR: f64,  // c_MR/R_R
    kRG: f64, // c_MR*c_GR/R_R
    kS: f64,  // c_MS/R_S
    kSG: f64, // c_MS*c_GS/R_S
    /// Linear drag of each rotor: back-EMF damping plus friction, kRG + c_muR and kSG + c_muS.
    dR: f64,
    dS: f64,
    /// Lift moment of the main rotor, k_FR*r_R.
    kFR_rR: f64,
    /// Weight of the arm, m_G*g.
    mg: f64,
    inv_theta_R: f64,
    inv_theta_S: f64,
    inv_theta_H: f64,
}

impl Coefficients {
    pub fn new(p: &Params) -> Self {
        let kRG = p.c_MR * p.c_GR / p.R_R;
        let kSG = p.c_MS * p.c_GS / p.R_S;
        Coefficients {
            kR: p.c_MR / p.R_R,
            kRG,
            kS: p.c_MS / p.R_S,
            kSG,
            dR: kRG + p.c_muR,
            dS: kSG + p.c_muS,
            kFR_rR: p.k_FR * p.r_R,
            mg: p.m_G * p.g,
            inv_theta_R: 1.0 / p.theta_R,
            inv_theta_S: 1.0 / p.theta_S,
            inv_theta_H: 1.0 / p.theta_H,
        }
    }
}

/// The torques on the two axes (the brackets of (1.3) and (1.6)) and Theta_V (1.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisTorques<T = f64> {
    /// Sum of torques about the horizontal axis [N m].
    pub M_H: T,
    /// Sum of torques about the vertical axis [N m].
    pub M_V: T,
    /// Inertia about the vertical axis, (1.7) [kg m^2].
    pub theta_V: T,
}

/// The brackets of (1.3) and (1.6) for saturated voltages `U_R`, `U_S`, with `trig` the sine
/// and cosine of x's phi_H (`SinCos::of(phi_H)`, or the integrator's from a nearby angle).
#[inline]
pub fn axis_torques<T: Number>(
    p: &Params,
    c: &Coefficients,
    x: &[T; 6],
    U_R: T,
    U_S: T,
    trig: SinCos<T>,
) -> AxisTorques<T>
where
    f64: Mul<T, Output = T> + Add<T, Output = T>,
{
    let [w_R, _, w_H, w_S, _, w_V] = *x;
    let SinCos { sin: s, cos: co } = trig;
    // lever = r_H cos(phi) + r_V sin(phi), arm = r_V cos(phi) - r_H sin(phi). The centrifugal
    // and Coriolis terms share m_G*lever*arm, the gyroscopic ones theta_R*w_R*sin(phi).
    let lever = p.r_H * co + p.r_V * s;
    let arm = p.r_V * co - p.r_H * s;
    let m_lever_arm = p.m_G * lever * arm;
    let gyro = p.theta_R * w_R * s;
    let M_H = -c.kFR_rR * sq(w_R) + c.kS * U_S - c.kSG * w_S + c.mg * lever - p.c_muH * w_H
        + w_V * (gyro - m_lever_arm * w_V);
    let M_V = p.k_FS * sq(w_S) * (p.r_S * co - p.r_V * s) + co * (c.kRG * w_R - c.kR * U_R)
        - p.c_muV * w_V
        + w_H * (gyro + 2.0 * m_lever_arm * w_V);
    let theta_V = theta_V(p, trig, lever);
    AxisTorques { M_H, M_V, theta_V }
}

/// Theta_V of (1.7), with `lever` = r_H cos(phi) + r_V sin(phi).
#[inline(always)]
fn theta_V<T: Number>(p: &Params, trig: SinCos<T>, lever: T) -> T
where
    f64: Mul<T, Output = T> + Add<T, Output = T>,
{
    let SinCos { sin: s, cos: co } = trig;
    p.theta_zyl + p.theta_V1 * co * co + p.theta_V2 * s * s + p.m_G * lever * lever
}

/// What [`rhs_change`] needs of a state: sin and cos of its phi_H (as [`rhs`] had them) and
/// Theta_V (1.7) there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    pub trig: SinCos,
    pub theta_V: f64,
}

impl Attitude {
    #[inline]
    pub fn new(p: &Params, trig: SinCos) -> Self {
        let lever = p.r_H * trig.cos + p.r_V * trig.sin;
        Attitude {
            trig,
            theta_V: theta_V(p, trig, lever),
        }
    }
}

/// How [`rhs`] changes when the saturated voltages change by `dU_R`, `dU_S` at the same state
/// (`at`: its attitude): it is affine in them, through the motor torques in (1.1) and (1.4) and
/// their reactions in (1.3) and (1.6). A step's last stage, so corrected, is the next step's
/// first for new voltages.
#[inline]
pub fn rhs_change(c: &Coefficients, at: &Attitude, dU_R: f64, dU_S: f64) -> State {
    [
        c.kR * dU_R * c.inv_theta_R,
        0.0,
        c.kS * dU_S * c.inv_theta_H,
        c.kS * dU_S * c.inv_theta_S,
        0.0,
        -(at.trig.cos * (c.kR * dU_R)) / at.theta_V,
    ]
}

/// d(omega_R)/dt and d(omega_S)/dt, (1.1) and (1.4), for saturated voltages.
pub fn rotor_accelerations<T: Number>(
    p: &Params,
    c: &Coefficients,
    x: &[T; 6],
    U_R: T,
    U_S: T,
) -> (T, T)
where
    f64: Mul<T, Output = T> + Add<T, Output = T>,
{
    let (w_R, w_S) = (x[ix::OMEGA_R], x[ix::OMEGA_S]);
    let a_R = (c.kR * U_R - c.dR * w_R - p.k_MR * sq(w_R)) * c.inv_theta_R;
    let a_S = (c.kS * U_S - c.dS * w_S - p.k_MS * sq(w_S)) * c.inv_theta_S;
    (a_R, a_S)
}

/// The right-hand side of (1.1)-(1.7) for saturated voltages `U_R`, `U_S` (apply [`sat`]
/// first), with `trig` the sine and cosine of x's phi_H (see [`axis_torques`]).
#[inline]
pub fn rhs<T: Number>(
    p: &Params,
    c: &Coefficients,
    x: &[T; 6],
    U_R: T,
    U_S: T,
    trig: SinCos<T>,
) -> [T; 6]
where
    f64: Mul<T, Output = T> + Add<T, Output = T>,
{
    let (a_R, a_S) = rotor_accelerations(p, c, x, U_R, U_S);
    let t = axis_torques(p, c, x, U_R, U_S, trig);
    [
        a_R,
        x[ix::OMEGA_H],
        t.M_H * c.inv_theta_H,
        a_S,
        x[ix::OMEGA_V],
        t.M_V * (T::constant(1.0) / t.theta_V),
    ]
}

/// The motor currents (B.15), (B.16) for the voltages the motors see.
pub fn currents(p: &Params, x: &State, U_R: f64, U_S: f64) -> (f64, f64) {
    (
        (U_R - p.c_GR * x[ix::OMEGA_R]) / p.R_R,
        (U_S - p.c_GS * x[ix::OMEGA_S]) / p.R_S,
    )
}

/// The equilibrium of (2.1) at phi_H = phi_V = 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Equilibrium {
    pub U_R: f64,
    pub U_S: f64,
    pub omega_R: f64,
    pub omega_S: f64,
}

/// Solves (2.1) for positive rotor speeds by Newton's method on (omega_R, omega_S); the voltages
/// follow from the rotor equations. An error if no such equilibrium exists.
pub fn equilibrium(p: &Params) -> Result<Equilibrium, String> {
    // (2.1) rows 1 and 4: the main rotor's drag torque is balanced by the rear rotor's thrust
    // moment; rows 2 and 3: the main rotor's lift balances gravity and the rear motor's torque.
    let f = |w_R: f64, w_S: f64| {
        (
            p.k_FS * p.r_S * w_S * w_S - p.k_MR * w_R * w_R - p.c_muR * w_R,
            p.k_FR * p.r_R * w_R * w_R - p.k_MS * w_S * w_S - p.c_muS * w_S - p.m_G * p.g * p.r_H,
        )
    };
    let mut w_R = (p.m_G * p.g * p.r_H.abs() / (p.k_FR * p.r_R))
        .sqrt()
        .max(1.0);
    let mut w_S = ((p.k_MR * w_R * w_R + p.c_muR * w_R) / (p.k_FS * p.r_S))
        .sqrt()
        .max(1.0);
    let mut converged = false;
    for _ in 0..100 {
        let (f1, f2) = f(w_R, w_S);
        let (j11, j12) = (-2.0 * p.k_MR * w_R - p.c_muR, 2.0 * p.k_FS * p.r_S * w_S);
        let (j21, j22) = (2.0 * p.k_FR * p.r_R * w_R, -2.0 * p.k_MS * w_S - p.c_muS);
        let det = j11 * j22 - j12 * j21;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let d_R = (f1 * j22 - f2 * j12) / det;
        let d_S = (j11 * f2 - j21 * f1) / det;
        w_R -= d_R;
        w_S -= d_S;
        if d_R.abs() <= 1e-14 * w_R.abs() && d_S.abs() <= 1e-14 * w_S.abs() {
            converged = true;
            break;
        }
    }
    if !(converged && w_R > 0.0 && w_S > 0.0) {
        return Err(
            "the parameters admit no equilibrium (2.1) with positive rotor speeds \
             (check k_FR, k_FS, r_R, r_S, r_H, m_G)"
                .into(),
        );
    }
    Ok(Equilibrium {
        U_R: p.c_GR * w_R + p.R_R / p.c_MR * (p.k_MR * w_R * w_R + p.c_muR * w_R),
        U_S: p.c_GS * w_S + p.R_S / p.c_MS * (p.k_MS * w_S * w_S + p.c_muS * w_S),
        omega_R: w_R,
        omega_S: w_S,
    })
}

/// The linear model of section 2.1 (the "Lineares Modell" block of Helipar.m):
/// x' = A x + B u, y = C x, with x = [d_omega_R, phi_H, omega_H, d_omega_S, phi_V, omega_V]
/// and u = [d_U_R, d_U_S] in deviations from the equilibrium, y = [y_H, y_V].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearModel {
    pub A: [[f64; 6]; 6],
    pub B: [[f64; 2]; 6],
    pub C: [[f64; 6]; 2],
}

/// A, B, C of section 2.1 at the equilibrium `eq`: A = inv(THETA)*A0, B = inv(THETA)*B0.
pub fn linear_model(p: &Params, eq: &Equilibrium) -> LinearModel {
    let (w_R, w_S) = (eq.omega_R, eq.omega_S);
    let a11 = -p.c_MR * p.c_GR / p.R_R - 2.0 * p.k_MR * w_R - p.c_muR;
    let a31 = -2.0 * p.k_FR * p.r_R * w_R;
    let a32 = p.m_G * p.g * p.r_V;
    let a33 = -p.c_muH;
    let a34 = -p.c_MS * p.c_GS / p.R_S;
    let a44 = -p.c_MS * p.c_GS / p.R_S - 2.0 * p.k_MS * w_S - p.c_muS;
    let a61 = p.c_MR * p.c_GR / p.R_R;
    let a62 = -p.k_FS * w_S * w_S * p.r_V;
    let a64 = 2.0 * p.k_FS * p.r_S * w_S;
    let a66 = -p.c_muV;
    let A0 = [
        [a11, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [a31, a32, a33, a34, 0.0, 0.0],
        [0.0, 0.0, 0.0, a44, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        [a61, a62, 0.0, a64, 0.0, a66],
    ];
    let B0 = [
        [p.c_MR / p.R_R, 0.0],
        [0.0, 0.0],
        [0.0, p.c_MS / p.R_S],
        [0.0, p.c_MS / p.R_S],
        [0.0, 0.0],
        [-p.c_MR / p.R_R, 0.0],
    ];
    let theta = [
        p.theta_R,
        1.0,
        p.theta_H,
        p.theta_S,
        1.0,
        p.theta_zyl + p.theta_V1 + p.m_G * p.r_H * p.r_H,
    ];
    let mut A = A0;
    let mut B = B0;
    for i in 0..6 {
        for a in A[i].iter_mut() {
            *a /= theta[i];
        }
        for b in B[i].iter_mut() {
            *b /= theta[i];
        }
    }
    let mut C = [[0.0; 6]; 2];
    C[0][ix::PHI_H] = p.k_messH;
    C[1][ix::PHI_V] = p.k_messV;
    LinearModel { A, B, C }
}

impl LinearModel {
    /// A x + B u.
    pub fn rhs(&self, x: &State, u: [f64; 2]) -> State {
        let mut dx = [0.0; 6];
        for (i, d) in dx.iter_mut().enumerate() {
            *d = (0..6).map(|j| self.A[i][j] * x[j]).sum::<f64>()
                + self.B[i][0] * u[0]
                + self.B[i][1] * u[1];
        }
        dx
    }
}
