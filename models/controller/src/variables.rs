//! HeliController's variable table.

use crate::controller::HeliController;
use fmi_model::{field, Access, DefaultExperiment, ModelInfo, Variable};
use std::f64::consts::{FRAC_PI_2, PI};

/// Who the controller is.
pub const INFO: ModelInfo = ModelInfo {
    identifier: "HeliController",
    description: "Decoupled lead controllers of the IfA helicopter lab: double lead (2.9) on phi, lead (2.8) on psi",
    version: env!("CARGO_PKG_VERSION"),
    author: "heli-fmu contributors",
    default_experiment: DefaultExperiment { start_time: Some(0.0), stop_time: Some(10.0), tolerance: None, step_size: Some(1e-3) },
};

type V = Variable<HeliController>;

/// Every variable of HeliController, one per row.
#[rustfmt::skip]
pub static VARIABLES: &[V] = &[
    V::input("y_H", 1, field!(y_H)).unit("V").text("Measured horizontal angle sensor voltage (the plant's y_H)"),
    V::input("y_V", 2, field!(y_V)).unit("V").text("Measured vertical angle sensor voltage (the plant's y_V)"),
    V::input("phi_ref", 3, field!(phi_ref)).unit("rad").range(-FRAC_PI_2, FRAC_PI_2).text("Reference of the horizontal angle phi_H, within a quarter turn (the plant's stops lie within it; the lab's are +-60 deg)"),
    V::input("psi_ref", 4, field!(psi_ref)).unit("rad").range(-PI, PI).text("Reference of the vertical angle phi_V, within a half turn (the lab's stops are +-170 deg)"),
    V::output("U_R", 10, Access::real(|m| m.output(0))).unit("V").depends_on(&["y_H", "phi_ref"]).text("Main rotor voltage U_FF_phi + sign_phi*Gr_phi{e_phi}"),
    V::output("U_S", 11, Access::real(|m| m.output(1))).unit("V").depends_on(&["y_V", "psi_ref"]).text("Rear rotor voltage U_FF_psi + sign_psi*Gr_psi{e_psi}"),
    V::output("e_phi", 12, Access::real(|m| m.output(2))).unit("V").depends_on(&["y_H", "phi_ref"]).text("Error of the horizontal axis k_messH*V_phi*phi_ref - y_H"),
    V::output("e_psi", 13, Access::real(|m| m.output(3))).unit("V").depends_on(&["y_V", "psi_ref"]).text("Error of the vertical axis k_messV*V_psi*psi_ref - y_V"),
    // The continuous states (model exchange) and their derivatives: x' = A x + B w of (2.8),
    // (2.9) and the reference filters.
    V::state("phi_ref_filtered", 40, Access::real(|m| m.states()[0])).unit("rad").text("phi_ref after the low-pass 1/(T_ref s + 1) (constant when T_ref = 0)"),
    V::state("psi_ref_filtered", 41, Access::real(|m| m.states()[1])).unit("rad").text("psi_ref after the low-pass 1/(T_ref s + 1) (constant when T_ref = 0)"),
    V::state("x_phi1", 42, Access::real(|m| m.states()[2])).unit("V.s").text("State of the first section of the double lead (2.9)"),
    V::state("x_phi2", 43, Access::real(|m| m.states()[3])).unit("V.s").text("State of the second section of the double lead (2.9)"),
    V::state("x_psi", 44, Access::real(|m| m.states()[4])).unit("V.s").text("State of the lead (2.8)"),
    V::derivative("der(phi_ref_filtered)", 50, "phi_ref_filtered", Access::real(|m| m.state_derivative()[0])).unit("rad/s").depends_on(&["phi_ref_filtered", "phi_ref"]).text("(phi_ref - phi_ref_filtered)/T_ref, or 0 when T_ref = 0"),
    V::derivative("der(psi_ref_filtered)", 51, "psi_ref_filtered", Access::real(|m| m.state_derivative()[1])).unit("rad/s").depends_on(&["psi_ref_filtered", "psi_ref"]).text("(psi_ref - psi_ref_filtered)/T_ref, or 0 when T_ref = 0"),
    V::derivative("der(x_phi1)", 52, "x_phi1", Access::real(|m| m.state_derivative()[2])).unit("V").depends_on(&["x_phi1", "phi_ref_filtered", "phi_ref", "y_H"]).text("First section of (2.9): a x_phi1 + e_phi"),
    V::derivative("der(x_phi2)", 53, "x_phi2", Access::real(|m| m.state_derivative()[3])).unit("V").depends_on(&["x_phi2", "x_phi1", "phi_ref_filtered", "phi_ref", "y_H"]).text("Second section of (2.9), driven by the first"),
    V::derivative("der(x_psi)", 54, "x_psi", Access::real(|m| m.state_derivative()[4])).unit("V").depends_on(&["x_psi", "psi_ref_filtered", "psi_ref", "y_V"]).text("The lead (2.8): a x_psi + e_psi"),
    V::parameter("K_phi", 20, field!(design.K_phi)).tunable().unit("1").text("Gain of the double lead (2.9) on phi"),
    V::parameter("omega_E_phi", 21, field!(design.omega_E_phi)).tunable().unit("rad/s").above(0.0).text("Corner frequency omega_E of the double lead (2.9)"),
    V::parameter("alpha_phi", 22, field!(design.alpha_phi)).tunable().unit("1").above(0.0).text("alpha of the double lead (2.9); the pole is at -omega_E_phi/alpha_phi"),
    V::parameter("K_psi", 23, field!(design.K_psi)).tunable().unit("1").text("Gain of the lead (2.8) on psi"),
    V::parameter("omega_E_psi", 24, field!(design.omega_E_psi)).tunable().unit("rad/s").above(0.0).text("Corner frequency omega_E of the lead (2.8)"),
    V::parameter("alpha_psi", 25, field!(design.alpha_psi)).tunable().unit("1").above(0.0).text("alpha of the lead (2.8); the pole is at -omega_E_psi/alpha_psi"),
    V::parameter("U_FF_phi", 26, field!(U_FF_phi)).tunable().unit("V").text("Feed-forward main rotor voltage: the simulation equilibrium 7.0331 V (measured on the lab helicopter: 6.8 V)"),
    V::parameter("U_FF_psi", 27, field!(U_FF_psi)).tunable().unit("V").text("Feed-forward rear rotor voltage: the simulation equilibrium 4.3432 V (measured on the lab helicopter: 3.6 V)"),
    V::parameter("sign_phi", 28, field!(sign_phi)).unit("1").range(-1.0, 1.0).text("Sign on the phi loop: the manual's factor -1 (G11 has a negative gain); -1 or +1"),
    V::parameter("sign_psi", 29, field!(sign_psi)).unit("1").range(-1.0, 1.0).text("Sign on the psi loop; -1 or +1"),
    V::parameter("k_messH", 30, field!(design.k_messH)).unit("V/rad").above(0.0).text("Horizontal angle sensor gain, to turn phi_ref into volts"),
    V::parameter("k_messV", 31, field!(design.k_messV)).unit("V/rad").above(0.0).text("Vertical angle sensor gain, to turn psi_ref into volts"),
    V::parameter("V_phi", 33, field!(design.V_phi)).tunable().unit("1").text("Prefilter (Vorfilter) on phi_ref: e_phi = k_messH V_phi phi_ref - y_H; 1 = none, as in the lab; 1/T(0) of the phi loop (heli design: 0.5878 for the shipped design) puts the end of a reference step on the reference"),
    V::parameter("V_psi", 34, field!(design.V_psi)).tunable().unit("1").text("Prefilter (Vorfilter) on psi_ref: e_psi = k_messV V_psi psi_ref - y_V; 1 = none"),
    V::parameter("T_ref", 32, field!(design.T_ref)).tunable().unit("s").at_least(0.0).text("Time constant of the first-order low-pass on both references (the joystick filter); 0 = off"),
];
