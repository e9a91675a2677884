//! HeliController's variable table.

use crate::controller::HeliController;
use fmi2_export::{
    Access, Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, Variability, Variable,
};

/// Who the controller is.
pub const INFO: ModelInfo = ModelInfo {
    identifier: "HeliController",
    description: "Decoupled lead controllers of the IfA helicopter lab: double lead (2.9) on phi, lead (2.8) on psi",
    version: env!("CARGO_PKG_VERSION"),
    author: "heli-fmu contributors",
    default_experiment: DefaultExperiment { start_time: Some(0.0), stop_time: Some(10.0), tolerance: None, step_size: Some(1e-3) },
};

macro_rules! input {
    ($field:ident, $vr:expr, $unit:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            ..Variable::new(
                stringify!($field),
                $vr,
                Causality::Input,
                Variability::Continuous,
                Access::Real {
                    get: |m: &HeliController| m.$field,
                    set: Some(|m: &mut HeliController, x| m.$field = x),
                },
            )
        }
    };
}

macro_rules! output {
    ($name:expr, $vr:expr, $i:expr, $deps:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: "V",
            initial: Some(Initial::Calculated),
            dependencies: Dependencies::Inputs($deps),
            ..Variable::new(
                $name,
                $vr,
                Causality::Output,
                Variability::Continuous,
                Access::Real {
                    get: |m: &HeliController| m.output($i),
                    set: None,
                },
            )
        }
    };
}

/// A fixed parameter: `param!(path.to.field, "name", vr, unit, min, max, exclusive, "text")`.
macro_rules! param {
    ($($field:ident).+, $name:expr, $vr:expr, $unit:expr, $min:expr, $max:expr, $excl:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            min: $min,
            max: $max,
            min_exclusive: $excl,
            ..Variable::new($name, $vr, Causality::Parameter, Variability::Fixed,
                Access::Real { get: |m: &HeliController| m.$($field).+, set: Some(|m: &mut HeliController, x| m.$($field).+ = x) })
        }
    };
}

const POS: Option<f64> = Some(0.0);

/// Every variable of HeliController.
pub static VARIABLES: &[Variable<HeliController>] = &[
    input!(y_H, 1, "V", "Measured horizontal angle sensor voltage (the plant's y_H)"),
    input!(y_V, 2, "V", "Measured vertical angle sensor voltage (the plant's y_V)"),
    input!(phi_ref, 3, "rad", "Reference of the horizontal angle phi_H"),
    input!(psi_ref, 4, "rad", "Reference of the vertical angle phi_V"),
    output!("U_R", 10, 0, &["y_H", "phi_ref"], "Main rotor voltage U_FF_phi + sign_phi*Gr_phi{e_phi}"),
    output!("U_S", 11, 1, &["y_V", "psi_ref"], "Rear rotor voltage U_FF_psi + sign_psi*Gr_psi{e_psi}"),
    output!("e_phi", 12, 2, &["y_H", "phi_ref"], "Error of the horizontal axis k_messH*phi_ref - y_H"),
    output!("e_psi", 13, 3, &["y_V", "psi_ref"], "Error of the vertical axis k_messV*psi_ref - y_V"),
    param!(design.K_phi, "K_phi", 20, "1", None, None, false, "Gain of the double lead (2.9) on phi"),
    param!(design.omega_E_phi, "omega_E_phi", 21, "rad/s", POS, None, true, "Corner frequency omega_E of the double lead (2.9)"),
    param!(design.alpha_phi, "alpha_phi", 22, "1", POS, None, true, "alpha of the double lead (2.9); the pole is at -omega_E_phi/alpha_phi"),
    param!(design.K_psi, "K_psi", 23, "1", None, None, false, "Gain of the lead (2.8) on psi"),
    param!(design.omega_E_psi, "omega_E_psi", 24, "rad/s", POS, None, true, "Corner frequency omega_E of the lead (2.8)"),
    param!(design.alpha_psi, "alpha_psi", 25, "1", POS, None, true, "alpha of the lead (2.8); the pole is at -omega_E_psi/alpha_psi"),
    param!(U_FF_phi, "U_FF_phi", 26, "V", None, None, false, "Feed-forward main rotor voltage: the simulation equilibrium 7.0331 V (measured on the lab helicopter: 6.8 V)"),
    param!(U_FF_psi, "U_FF_psi", 27, "V", None, None, false, "Feed-forward rear rotor voltage: the simulation equilibrium 4.3432 V (measured on the lab helicopter: 3.6 V)"),
    param!(sign_phi, "sign_phi", 28, "1", Some(-1.0), Some(1.0), false, "Sign on the phi loop: the manual's factor -1 (G11 has a negative gain); -1 or +1"),
    param!(sign_psi, "sign_psi", 29, "1", Some(-1.0), Some(1.0), false, "Sign on the psi loop; -1 or +1"),
    param!(design.k_messH, "k_messH", 30, "V/rad", POS, None, true, "Horizontal angle sensor gain, to turn phi_ref into volts"),
    param!(design.k_messV, "k_messV", 31, "V/rad", POS, None, true, "Vertical angle sensor gain, to turn psi_ref into volts"),
    param!(design.T_ref, "T_ref", 32, "s", POS, None, false, "Time constant of the first-order low-pass on both references (the joystick filter); 0 = off"),
];
