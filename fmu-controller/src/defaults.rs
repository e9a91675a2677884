//! The default parameters: the design that `heli design` chooses (a test checks that they agree).
#![allow(non_snake_case)]

use crate::lead::Design;

/// The chosen design of Tasks 6 and 8, screened on the coupled MIMO loop and the nonlinear loop.
pub const DESIGN: Design = Design {
    K_phi: 23.5,
    omega_E_phi: 5.0,
    alpha_phi: 0.11,
    K_psi: 3.3747,
    omega_E_psi: 2.2,
    alpha_psi: 0.1,
    k_messH: 3.29,
    k_messV: 3.36,
    T_ref: 0.0,
};

/// The simulation equilibrium (2.1): the feed-forward voltages of the simulation.
pub const U_FF_PHI: f64 = 7.0331;
pub const U_FF_PSI: f64 = 4.3432;
