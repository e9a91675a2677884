//! The lab's compensators as state-space systems, and the controller as one LTI system that
//! is advanced exactly over a step with its inputs held.
#![allow(non_snake_case)]

use nalgebra::{SMatrix, SVector};

/// Number of states: the two reference filters, the double lead (2), the lead (1).
pub const NZ: usize = 5;
/// Inputs w = [phi_ref, psi_ref, y_H, y_V].
pub const NW: usize = 4;
/// Outputs [u_phi, u_psi, e_phi, e_psi]: the compensator outputs before sign and feed-forward.
pub const NY: usize = 4;

/// One first-order lead section (s/omega_E + 1)/(alpha s/omega_E + 1) as x' = a x + e,
/// v = c x + d e.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub a: f64,
    pub c: f64,
    pub d: f64,
}

impl Section {
    /// (s/omega_E + 1)/(alpha s/omega_E + 1) = (1/alpha) (1 + (omega_E - omega_E/alpha)/(s + omega_E/alpha)).
    pub fn new(omega_E: f64, alpha: f64) -> Self {
        Section {
            a: -omega_E / alpha,
            c: omega_E * (alpha - 1.0) / (alpha * alpha),
            d: 1.0 / alpha,
        }
    }
}

/// x' = A x + B w, y = C x + D w.
#[derive(Debug, Clone, PartialEq)]
pub struct Lti {
    pub A: SMatrix<f64, NZ, NZ>,
    pub B: SMatrix<f64, NZ, NW>,
    pub C: SMatrix<f64, NY, NZ>,
    pub D: SMatrix<f64, NY, NW>,
}

/// The gains and corner frequencies of (2.8) and (2.9) and what turns references into volts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    pub K_phi: f64,
    pub omega_E_phi: f64,
    pub alpha_phi: f64,
    pub K_psi: f64,
    pub omega_E_psi: f64,
    pub alpha_psi: f64,
    pub k_messH: f64,
    pub k_messV: f64,
    /// Time constant of the reference low-pass filters; 0 = no filter.
    pub T_ref: f64,
    /// The prefilters (Vorfilter) on the references: e = k_mess V r - y. 1 = none; 1/T(0) of
    /// a loop puts the end of its reference step on the reference.
    pub V_phi: f64,
    pub V_psi: f64,
}

const RF_PHI: usize = 0;
const RF_PSI: usize = 1;
const X_PHI1: usize = 2;
const X_PHI2: usize = 3;
const X_PSI: usize = 4;
/// The states of the compensators (2.9) and (2.8), after the two reference filters' states.
pub const COMPENSATOR_STATES: std::ops::Range<usize> = X_PHI1..X_PSI + 1;
/// The sensor inputs y_H, y_V in w.
pub const SENSOR_INPUTS: std::ops::Range<usize> = 2..4;
/// The compensator outputs u_phi, u_psi in y.
pub const COMPENSATOR_OUTPUTS: std::ops::Range<usize> = 0..2;

/// The controller without sign and feed-forward: e_phi = k_messH V_phi r_phi - y_H,
/// u_phi = Gr_phi{e_phi} (2.9), e_psi = k_messV r_psi - y_V, u_psi = Gr_psi{e_psi} (2.8), the
/// references r first low-pass filtered with time constant T_ref when T_ref > 0.
pub fn controller(d: &Design) -> Lti {
    let mut A = SMatrix::<f64, NZ, NZ>::zeros();
    let mut B = SMatrix::<f64, NZ, NW>::zeros();
    let mut C = SMatrix::<f64, NY, NZ>::zeros();
    let mut D = SMatrix::<f64, NY, NW>::zeros();
    // e = E_x z + E_w w for each axis, as rows over (z, w).
    let mut e_x = SMatrix::<f64, 2, NZ>::zeros();
    let mut e_w = SMatrix::<f64, 2, NW>::zeros();
    if d.T_ref > 0.0 {
        A[(RF_PHI, RF_PHI)] = -1.0 / d.T_ref;
        A[(RF_PSI, RF_PSI)] = -1.0 / d.T_ref;
        B[(RF_PHI, 0)] = 1.0 / d.T_ref;
        B[(RF_PSI, 1)] = 1.0 / d.T_ref;
        e_x[(0, RF_PHI)] = d.k_messH * d.V_phi;
        e_x[(1, RF_PSI)] = d.k_messV * d.V_psi;
    } else {
        e_w[(0, 0)] = d.k_messH * d.V_phi;
        e_w[(1, 1)] = d.k_messV * d.V_psi;
    }
    e_w[(0, 2)] = -1.0;
    e_w[(1, 3)] = -1.0;
    // Double lead: two identical sections in cascade, then the gain.
    let s = Section::new(d.omega_E_phi, d.alpha_phi);
    A[(X_PHI1, X_PHI1)] = s.a;
    A[(X_PHI2, X_PHI2)] = s.a;
    A[(X_PHI2, X_PHI1)] = s.c; // x2' = a x2 + v1, v1 = c x1 + d e
    let row_e = |i: usize,
                 gain: f64,
                 axis: usize,
                 A: &mut SMatrix<f64, NZ, NZ>,
                 B: &mut SMatrix<f64, NZ, NW>| {
        for j in 0..NZ {
            A[(i, j)] += gain * e_x[(axis, j)];
        }
        for j in 0..NW {
            B[(i, j)] += gain * e_w[(axis, j)];
        }
    };
    row_e(X_PHI1, 1.0, 0, &mut A, &mut B);
    row_e(X_PHI2, s.d, 0, &mut A, &mut B);
    // u_phi = K (c x2 + d (c x1 + d e))
    C[(0, X_PHI2)] = d.K_phi * s.c;
    C[(0, X_PHI1)] = d.K_phi * s.d * s.c;
    let dd = d.K_phi * s.d * s.d;
    // Lead on psi: x' = a x + e, u = K (c x + d e).
    let l = Section::new(d.omega_E_psi, d.alpha_psi);
    A[(X_PSI, X_PSI)] = l.a;
    row_e(X_PSI, 1.0, 1, &mut A, &mut B);
    C[(1, X_PSI)] = d.K_psi * l.c;
    for j in 0..NZ {
        C[(0, j)] += dd * e_x[(0, j)];
        C[(1, j)] += d.K_psi * l.d * e_x[(1, j)];
        C[(2, j)] = e_x[(0, j)];
        C[(3, j)] = e_x[(1, j)];
    }
    for j in 0..NW {
        D[(0, j)] = dd * e_w[(0, j)];
        D[(1, j)] = d.K_psi * l.d * e_w[(1, j)];
        D[(2, j)] = e_w[(0, j)];
        D[(3, j)] = e_w[(1, j)];
    }
    Lti { A, B, C, D }
}

/// The exact zero-order-hold discretization over `h`: z(t+h) = Phi z(t) + Gamma w.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    pub h: f64,
    pub Phi: SMatrix<f64, NZ, NZ>,
    pub Gamma: SMatrix<f64, NZ, NW>,
}

/// exp([[A, B], [0, 0]] h) = [[Phi, Gamma], [0, I]].
pub fn discretize(sys: &Lti, h: f64) -> Discrete {
    let mut m = SMatrix::<f64, { NZ + NW }, { NZ + NW }>::zeros();
    m.fixed_view_mut::<NZ, NZ>(0, 0).copy_from(&(sys.A * h));
    m.fixed_view_mut::<NZ, NW>(0, NZ).copy_from(&(sys.B * h));
    let e = m.exp();
    Discrete {
        h,
        Phi: e.fixed_view::<NZ, NZ>(0, 0).into_owned(),
        Gamma: e.fixed_view::<NZ, NW>(0, NZ).into_owned(),
    }
}

/// Output `i` of [u_phi, u_psi, e_phi, e_psi] for state `z` and inputs `w`: row i of
/// C z + D w, summed in the order of the matrix product (an importer asks for one or two of
/// the outputs per step, not for all four).
pub fn output(sys: &Lti, z: &SVector<f64, NZ>, w: &SVector<f64, NW>, i: usize) -> f64 {
    let cz = (1..NZ).fold(sys.C[(i, 0)] * z[0], |y, j| y + sys.C[(i, j)] * z[j]);
    let dw = (1..NW).fold(sys.D[(i, 0)] * w[0], |y, j| y + sys.D[(i, j)] * w[j]);
    cz + dw
}
