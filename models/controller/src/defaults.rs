//! The default parameters: the design that `heli design` chooses (a test checks that they agree).
#![allow(non_snake_case)]

use crate::lead::Design;

/// The chosen design of Tasks 6 and 8, screened on the coupled MIMO loop and the nonlinear loop.
pub const DESIGN: Design = Design {
    K_phi: 5.477225575051661,
    omega_E_phi: 3.548659865141188,
    alpha_phi: 0.15,
    K_psi: 1.0069619843716933,
    omega_E_psi: 2.0535250264571463,
    alpha_psi: 0.15,
    k_messH: 3.29,
    k_messV: 3.36,
    T_ref: 0.0,
    V_phi: 1.0,
    V_psi: 1.0,
};

/// The signs of the two loops: the manual's factor -1 on phi (G11 has a negative gain), +1 on psi.
pub const SIGN_PHI: f64 = -1.0;
pub const SIGN_PSI: f64 = 1.0;

/// The simulation equilibrium (2.1), as HeliPlant computes it: the feed-forward voltages of the
/// simulation (the Python tests check them against HeliPlant's U_R_eq, U_S_eq).
pub const U_FF_PHI: f64 = 7.033092849141929;
pub const U_FF_PSI: f64 = 4.343216972673601;
