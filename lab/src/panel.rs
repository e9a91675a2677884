//! The lab's control panel as a model of the system: the mode switch and the joystick of the
//! real lab's Simulink model (Tasks 10-15). It takes the controller's voltages and the page's
//! controls (inputs the page sets between steps) and gives the plant its voltages and the
//! controller its references, so the signal path is the system's connections, run by the
//! harness's master like any other member (linked in-process: it ships as no FMU).
#![allow(non_snake_case)]

use fmi_model::{field, Access, DefaultExperiment, Model, ModelError, ModelInfo, StepContext};
use fmi_model::{StepError, Variable};

/// The mode switch.
pub const IDLE: i32 = 0;
pub const AUTOMATIC: i32 = 1;
pub const MANUAL: i32 = 2;

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// 0 Idle (both voltages 0), 1 Automatic (the controller's), 2 Manual (the joystick's).
    pub mode: i32,
    /// The joystick deflection, each in [-1, 1]: x left-right (psi, rear rotor), y
    /// forward-back (phi, main rotor).
    pub joystick_x: f64,
    pub joystick_y: f64,
    /// The Phi and Psi fields of Reference Tracking \[rad\].
    pub phi_field: f64,
    pub psi_field: f64,
    /// The Joystick buttons of Reference Tracking: the axis follows the joystick.
    pub joystick_phi: bool,
    pub joystick_psi: bool,
    /// The plant's angles \[rad\]: the references outside Automatic, so that the controller
    /// tracks the helicopter at zero error and Automatic takes over from where it is.
    pub phi_H: f64,
    pub phi_V: f64,
    /// The controller's voltages.
    pub U_R_controller: f64,
    pub U_S_controller: f64,
    /// The Controller page's U_FF (manual mode deflects around it).
    pub U_FF_phi: f64,
    pub U_FF_psi: f64,
    /// Full joystick deflection in manual mode adds this much \[V\].
    pub manual_R: f64,
    pub manual_S: f64,
    /// Full joystick deflection in Reference Tracking is this reference \[rad\].
    pub range_phi: f64,
    pub range_psi: f64,
    /// What Control Variables adds to each voltage in Automatic and Manual (Task 14.2) \[V\].
    pub U_R_trim: f64,
    pub U_S_trim: f64,
}

impl Default for Panel {
    fn default() -> Self {
        Panel {
            mode: IDLE,
            joystick_x: 0.0,
            joystick_y: 0.0,
            phi_field: 0.0,
            psi_field: 0.0,
            joystick_phi: false,
            joystick_psi: false,
            phi_H: 0.0,
            phi_V: 0.0,
            U_R_controller: 0.0,
            U_S_controller: 0.0,
            U_FF_phi: 0.0,
            U_FF_psi: 0.0,
            manual_R: 10.0,
            manual_S: 8.0,
            range_phi: 45f64.to_radians(),
            range_psi: std::f64::consts::FRAC_PI_2,
            U_R_trim: 0.0,
            U_S_trim: 0.0,
        }
    }
}

impl Panel {
    /// What Reference Tracking asks for: the field, or the joystick.
    fn phi_desired(&self) -> f64 {
        if self.joystick_phi {
            self.joystick_y * self.range_phi
        } else {
            self.phi_field
        }
    }

    fn psi_desired(&self) -> f64 {
        if self.joystick_psi {
            self.joystick_x * self.range_psi
        } else {
            self.psi_field
        }
    }

    fn phi_ref(&self) -> f64 {
        if self.mode == AUTOMATIC {
            self.phi_desired()
        } else {
            self.phi_H
        }
    }

    fn psi_ref(&self) -> f64 {
        if self.mode == AUTOMATIC {
            self.psi_desired()
        } else {
            self.phi_V
        }
    }

    fn U_R(&self) -> f64 {
        match self.mode {
            AUTOMATIC => self.U_R_controller + self.U_R_trim,
            MANUAL => self.U_FF_phi + self.manual_R * self.joystick_y + self.U_R_trim,
            _ => 0.0,
        }
    }

    fn U_S(&self) -> f64 {
        match self.mode {
            AUTOMATIC => self.U_S_controller + self.U_S_trim,
            MANUAL => self.U_FF_psi + self.manual_S * self.joystick_x + self.U_S_trim,
            _ => 0.0,
        }
    }
}

const INFO: ModelInfo = ModelInfo {
    identifier: "HeliLabPanel",
    description:
        "The lab's mode switch and joystick: the plant's voltages and the controller's references",
    version: env!("CARGO_PKG_VERSION"),
    author: "heli-fmu contributors",
    default_experiment: DefaultExperiment {
        start_time: Some(0.0),
        stop_time: None,
        tolerance: None,
        step_size: Some(1e-3),
    },
};

type V = Variable<Panel>;

#[rustfmt::skip]
static VARIABLES: &[V] = &[
    V::input("mode", 1, field!(int: mode)).range(0.0, 2.0).text("0 Idle (both voltages 0), 1 Automatic (the controller's), 2 Manual (U_FF plus the joystick's)"),
    V::input("joystick_x", 2, field!(joystick_x)).unit("1").range(-1.0, 1.0).text("Joystick left-right: the rear rotor (psi)"),
    V::input("joystick_y", 3, field!(joystick_y)).unit("1").range(-1.0, 1.0).text("Joystick forward-back: the main rotor (phi)"),
    V::input("phi_field", 4, field!(phi_field)).unit("rad").text("The Phi field of Reference Tracking"),
    V::input("psi_field", 5, field!(psi_field)).unit("rad").text("The Psi field of Reference Tracking"),
    V::input("joystick_phi", 8, field!(bool: joystick_phi)).text("Reference Tracking's Joystick button of phi: phi_ref follows joystick_y"),
    V::input("joystick_psi", 9, field!(bool: joystick_psi)).text("Reference Tracking's Joystick button of psi: psi_ref follows joystick_x"),
    V::input("phi_H", 16, field!(phi_H)).unit("rad").text("The plant's phi_H: phi_ref outside Automatic (bumpless engagement)"),
    V::input("phi_V", 17, field!(phi_V)).unit("rad").text("The plant's phi_V: psi_ref outside Automatic"),
    V::input("U_R_controller", 6, field!(U_R_controller)).unit("V").text("The controller's main rotor voltage"),
    V::input("U_S_controller", 7, field!(U_S_controller)).unit("V").text("The controller's rear rotor voltage"),
    V::input("U_R_trim", 26, field!(U_R_trim)).unit("V").text("Control Variables: added to the main rotor voltage in Automatic and Manual"),
    V::input("U_S_trim", 27, field!(U_S_trim)).unit("V").text("Control Variables: added to the rear rotor voltage in Automatic and Manual"),
    V::parameter("U_FF_phi", 10, field!(U_FF_phi)).tunable().unit("V").text("The Controller page's U_FF,Phi: manual mode deflects around it"),
    V::parameter("U_FF_psi", 11, field!(U_FF_psi)).tunable().unit("V").text("The Controller page's U_FF,Psi: manual mode deflects around it"),
    V::parameter("manual_R", 12, field!(manual_R)).unit("V").text("Manual mode: full joystick deflection adds this to U_FF,Phi"),
    V::parameter("manual_S", 13, field!(manual_S)).unit("V").text("Manual mode: full joystick deflection adds this to U_FF,Psi"),
    V::parameter("range_phi", 14, field!(range_phi)).unit("rad").text("Reference Tracking: full joystick deflection is this phi_ref"),
    V::parameter("range_psi", 15, field!(range_psi)).unit("rad").text("Reference Tracking: full joystick deflection is this psi_ref"),
    V::output("phi_desired", 24, Access::real(Panel::phi_desired)).unit("rad").depends_on(&["joystick_y", "phi_field", "joystick_phi"]).text("Reference Tracking's phi: the Phi field or the joystick (Heli_data_log.m's PHI_desired)"),
    V::output("psi_desired", 25, Access::real(Panel::psi_desired)).unit("rad").depends_on(&["joystick_x", "psi_field", "joystick_psi"]).text("Reference Tracking's psi: the Psi field or the joystick"),
    V::output("phi_ref", 20, Access::real(Panel::phi_ref)).unit("rad").depends_on(&["mode", "joystick_y", "phi_field", "joystick_phi", "phi_H"]).text("The controller's reference of phi_H: phi_desired in Automatic, else phi_H"),
    V::output("psi_ref", 21, Access::real(Panel::psi_ref)).unit("rad").depends_on(&["mode", "joystick_x", "psi_field", "joystick_psi", "phi_V"]).text("The controller's reference of phi_V: psi_desired in Automatic, else phi_V"),
    V::output("U_R", 22, Access::real(Panel::U_R)).unit("V").depends_on(&["mode", "U_R_controller", "joystick_y", "U_R_trim"]).text("The main rotor voltage applied"),
    V::output("U_S", 23, Access::real(Panel::U_S)).unit("V").depends_on(&["mode", "U_S_controller", "joystick_x", "U_S_trim"]).text("The rear rotor voltage applied"),
];

impl Model for Panel {
    const INFO: ModelInfo = INFO;

    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }

    fn update(&mut self) -> Result<(), ModelError> {
        Ok(())
    }

    fn start(&mut self, _start_time: f64) {}

    /// The panel has no state: its outputs are its inputs' now.
    fn do_step(&mut self, _t: f64, _h: f64, _ctx: &mut StepContext) -> Result<(), StepError> {
        Ok(())
    }

    fn save_internal(&self, _out: &mut Vec<f64>) {}

    fn load_internal(&mut self, _data: &[f64]) -> Result<(), ModelError> {
        Ok(())
    }
}
