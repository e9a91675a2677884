//! HeliController's variable table.

use crate::controller::HeliController;
use fmi2_export::{field, Access, DefaultExperiment, ModelInfo, Variable};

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
    V::input("phi_ref", 3, field!(phi_ref)).unit("rad").text("Reference of the horizontal angle phi_H"),
    V::input("psi_ref", 4, field!(psi_ref)).unit("rad").text("Reference of the vertical angle phi_V"),
    V::output("U_R", 10, Access::real(|m| m.output(0))).unit("V").depends_on(&["y_H", "phi_ref"]).text("Main rotor voltage U_FF_phi + sign_phi*Gr_phi{e_phi}"),
    V::output("U_S", 11, Access::real(|m| m.output(1))).unit("V").depends_on(&["y_V", "psi_ref"]).text("Rear rotor voltage U_FF_psi + sign_psi*Gr_psi{e_psi}"),
    V::output("e_phi", 12, Access::real(|m| m.output(2))).unit("V").depends_on(&["y_H", "phi_ref"]).text("Error of the horizontal axis k_messH*phi_ref - y_H"),
    V::output("e_psi", 13, Access::real(|m| m.output(3))).unit("V").depends_on(&["y_V", "psi_ref"]).text("Error of the vertical axis k_messV*psi_ref - y_V"),
    V::parameter("K_phi", 20, field!(design.K_phi)).unit("1").text("Gain of the double lead (2.9) on phi"),
    V::parameter("omega_E_phi", 21, field!(design.omega_E_phi)).unit("rad/s").above(0.0).text("Corner frequency omega_E of the double lead (2.9)"),
    V::parameter("alpha_phi", 22, field!(design.alpha_phi)).unit("1").above(0.0).text("alpha of the double lead (2.9); the pole is at -omega_E_phi/alpha_phi"),
    V::parameter("K_psi", 23, field!(design.K_psi)).unit("1").text("Gain of the lead (2.8) on psi"),
    V::parameter("omega_E_psi", 24, field!(design.omega_E_psi)).unit("rad/s").above(0.0).text("Corner frequency omega_E of the lead (2.8)"),
    V::parameter("alpha_psi", 25, field!(design.alpha_psi)).unit("1").above(0.0).text("alpha of the lead (2.8); the pole is at -omega_E_psi/alpha_psi"),
    V::parameter("U_FF_phi", 26, field!(U_FF_phi)).unit("V").text("Feed-forward main rotor voltage: the simulation equilibrium 7.0331 V (measured on the lab helicopter: 6.8 V)"),
    V::parameter("U_FF_psi", 27, field!(U_FF_psi)).unit("V").text("Feed-forward rear rotor voltage: the simulation equilibrium 4.3432 V (measured on the lab helicopter: 3.6 V)"),
    V::parameter("sign_phi", 28, field!(sign_phi)).unit("1").range(-1.0, 1.0).text("Sign on the phi loop: the manual's factor -1 (G11 has a negative gain); -1 or +1"),
    V::parameter("sign_psi", 29, field!(sign_psi)).unit("1").range(-1.0, 1.0).text("Sign on the psi loop; -1 or +1"),
    V::parameter("k_messH", 30, field!(design.k_messH)).unit("V/rad").above(0.0).text("Horizontal angle sensor gain, to turn phi_ref into volts"),
    V::parameter("k_messV", 31, field!(design.k_messV)).unit("V/rad").above(0.0).text("Vertical angle sensor gain, to turn psi_ref into volts"),
    V::parameter("T_ref", 32, field!(design.T_ref)).unit("s").at_least(0.0).text("Time constant of the first-order low-pass on both references (the joystick filter); 0 = off"),
];
