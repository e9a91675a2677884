//! HeliPlant's variable table: every variable with its value reference, causality, unit,
//! bounds and access. modelDescription.xml, the documentation and the GUID are made from it.

use crate::physics::ix::{OMEGA_H, OMEGA_R, OMEGA_S, OMEGA_V, PHI_H, PHI_V};
use crate::plant::HeliPlant;
use fmi_model::{field, Access, DefaultExperiment, ModelInfo, Variable};

/// Who the plant is.
pub const INFO: ModelInfo = ModelInfo {
    identifier: "HeliPlant",
    description: "Nonlinear 2-DoF helicopter on a stick (IfA Fachpraktikum 2.6), \
                  equations (1.1)-(1.10) of the lab manual, with voltage saturation and mechanical stops",
    version: env!("CARGO_PKG_VERSION"),
    author: "heli-fmu contributors",
    default_experiment: DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(10.0),
        tolerance: None,
        step_size: Some(1e-3),
    },
};

type V = Variable<HeliPlant>;

const PI: f64 = std::f64::consts::PI;

/// Every variable of HeliPlant, one per row.
#[rustfmt::skip]
pub static VARIABLES: &[V] = &[
    // Inputs
    V::input("U_R", 50, field!(U_R)).unit("V").text("Main rotor voltage U_R (saturated to +-u_max_phi, (1.9))"),
    V::input("U_S", 51, field!(U_S)).unit("V").text("Rear rotor voltage U_S (saturated to +-u_max_psi, (1.8))"),
    // The lab's Clear Error, a tunable parameter among the inputs
    V::parameter("clear_error", 52, field!(bool: clear_error)).tunable().text("The lab's Clear Error: a rising edge switches the motors that the bridge switched off on again (with motor_bridge); a tunable parameter, so that masters that give every input a signal, or set every input as Real, need not know it"),
    // Outputs
    V::output("phi_H", 60, Access::real(|m| m.state()[PHI_H])).unit("rad").text("Horizontal angle phi_H (pitch, the lab's phi)"),
    V::output("phi_V", 61, Access::real(|m| m.state()[PHI_V])).unit("rad").text("Vertical angle phi_V (yaw, the lab's psi)"),
    V::output("omega_H", 62, Access::real(|m| m.state()[OMEGA_H])).unit("rad/s").text("Angular velocity about the horizontal axis"),
    V::output("omega_V", 63, Access::real(|m| m.state()[OMEGA_V])).unit("rad/s").text("Angular velocity about the vertical axis"),
    V::output("omega_R", 64, Access::real(|m| m.state()[OMEGA_R])).unit("rad/s").nominal(200.0).text("Main rotor speed"),
    V::output("omega_S", 65, Access::real(|m| m.state()[OMEGA_S])).unit("rad/s").nominal(300.0).text("Rear rotor speed"),
    V::output("y_H", 66, Access::real(|m| m.p.k_messH * m.state()[PHI_H])).unit("V").text("Horizontal angle sensor voltage k_messH*phi_H"),
    V::output("y_V", 67, Access::real(|m| m.p.k_messV * m.state()[PHI_V])).unit("V").text("Vertical angle sensor voltage k_messV*phi_V"),
    V::output("i_R", 68, Access::real(|m| m.currents().0)).unit("A").depends_on(&["U_R"]).text("Main motor current (U~_R - c_GR*omega_R)/R_R, (B.15)"),
    V::output("i_S", 69, Access::real(|m| m.currents().1)).unit("A").depends_on(&["U_S"]).text("Rear motor current (U~_S - c_GS*omega_S)/R_S, (B.16)"),
    V::output("U_R_applied", 75, Access::real(|m| m.saturated_inputs().0)).unit("V").depends_on(&["U_R"]).text("Main motor voltage applied, U~_R: U_R saturated at +-u_max_phi, 0 while the bridge has it off"),
    V::output("U_S_applied", 76, Access::real(|m| m.saturated_inputs().1)).unit("V").depends_on(&["U_S"]).text("Rear motor voltage applied, U~_S: U_S saturated at +-u_max_psi, 0 while the bridge has it off"),
    V::output("overcurrent", 70, Access::boolean(|m| m.overcurrent())).depends_on(&["U_R", "U_S"]).text("True while |i_R| or |i_S| exceeds i_max"),
    V::output("tripped_R", 71, Access::boolean(|m| m.tripped()[0])).text("Over Current Error of the main motor: the bridge has switched it off (U~_R = 0) until clear_error rises"),
    V::output("at_stop_H", 73, Access::boolean(|m| m.contacts()[0] != crate::plant::Contact::Free)).text("True while the horizontal axis rests on one of its stops"),
    V::output("at_stop_V", 74, Access::boolean(|m| m.contacts()[1] != crate::plant::Contact::Free)).text("True while the vertical axis rests on one of its stops"),
    V::output("tripped_S", 72, Access::boolean(|m| m.tripped()[1])).text("Over Current Error of the rear motor: the bridge has switched it off (U~_S = 0) until clear_error rises"),
    // The state derivatives (model exchange), in the manual's order of the states
    V::derivative("der(omega_R)", 100, "omega_R", Access::real(|m| m.state_derivative()[OMEGA_R])).unit("rad/s2").depends_on(&["omega_R", "U_R"]).text("(1.1): main rotor acceleration"),
    V::derivative("der(phi_H)", 101, "phi_H", Access::real(|m| m.state_derivative()[PHI_H])).unit("rad/s").depends_on(&["omega_H"]).text("(1.3): omega_H, or 0 while the axis rests on a stop"),
    V::derivative("der(omega_H)", 102, "omega_H", Access::real(|m| m.state_derivative()[OMEGA_H])).unit("rad/s2").depends_on(&["omega_R", "phi_H", "omega_H", "omega_S", "omega_V", "U_S"]).text("(1.4): horizontal angular acceleration M_H/theta_H, or 0 on a stop"),
    V::derivative("der(omega_S)", 103, "omega_S", Access::real(|m| m.state_derivative()[OMEGA_S])).unit("rad/s2").depends_on(&["omega_S", "U_S"]).text("(1.2): rear rotor acceleration"),
    V::derivative("der(phi_V)", 104, "phi_V", Access::real(|m| m.state_derivative()[PHI_V])).unit("rad/s").depends_on(&["omega_V"]).text("(1.5): omega_V, or 0 while the axis rests on a stop"),
    V::derivative("der(omega_V)", 105, "omega_V", Access::real(|m| m.state_derivative()[OMEGA_V])).unit("rad/s2").depends_on(&["omega_R", "phi_H", "omega_H", "omega_S", "omega_V", "U_R"]).text("(1.6): vertical angular acceleration M_V/theta_V, or 0 on a stop"),
    // Parameters of Helipar.m
    V::parameter("r_V", 1, field!(p.r_V)).unit("m").range(-1.0, 1.0).text("Distance to the horizontal axis"),
    V::parameter("r_H", 2, field!(p.r_H)).unit("m").range(-1.0, 1.0).text("Distance to the centre of gravity"),
    V::parameter("r_G", 3, field!(p.r_G)).unit("m").range(0.0, 2.0).text("Distance of the counterweight"),
    V::parameter("r_R", 4, field!(p.r_R)).unit("m").above_to(0.0, 2.0).text("Distance to the main rotor"),
    V::parameter("r_S", 5, field!(p.r_S)).unit("m").above_to(0.0, 2.0).text("Distance to the rear rotor"),
    V::parameter("m_G", 6, field!(p.m_G)).unit("kg").above(0.0).text("Total mass of the helicopter"),
    V::parameter("g", 7, field!(p.g)).unit("m/s2").at_least(0.0).text("Gravitational acceleration"),
    V::parameter("theta_R", 8, field!(p.theta_R)).unit("kg.m2").above(0.0).text("Main rotor inertia"),
    V::parameter("c_muR", 9, field!(p.c_muR)).unit("N.m.s").at_least(0.0).text("Main rotor friction constant"),
    V::parameter("k_MR", 10, field!(p.k_MR)).unit("N.m.s2").at_least(0.0).text("Main rotor propeller drag constant"),
    V::parameter("c_MR", 11, field!(p.c_MR)).unit("N.m/A").above(0.0).text("Main motor torque constant"),
    V::parameter("c_GR", 12, field!(p.c_GR)).unit("V.s").at_least(0.0).text("Main generator (back-EMF) constant"),
    V::parameter("R_R", 13, field!(p.R_R)).unit("Ohm").above(0.0).text("Main motor resistance"),
    V::parameter("i_max", 14, field!(p.i_max)).unit("A").above(0.0).text("Maximum motor current (both motors; sets overcurrent)"),
    V::parameter("u_max_phi", 15, field!(p.u_max_phi)).unit("V").above(0.0).text("Maximum main rotor voltage (saturation (1.9))"),
    V::parameter("theta_S", 16, field!(p.theta_S)).unit("kg.m2").above(0.0).text("Rear rotor inertia"),
    V::parameter("c_muS", 17, field!(p.c_muS)).unit("N.m.s").at_least(0.0).text("Rear rotor friction constant"),
    V::parameter("k_MS", 18, field!(p.k_MS)).unit("N.m.s2").at_least(0.0).text("Rear rotor propeller drag constant"),
    V::parameter("c_MS", 19, field!(p.c_MS)).unit("N.m/A").above(0.0).text("Rear motor torque constant"),
    V::parameter("c_GS", 20, field!(p.c_GS)).unit("V.s").at_least(0.0).text("Rear generator (back-EMF) constant"),
    V::parameter("R_S", 21, field!(p.R_S)).unit("Ohm").above(0.0).text("Rear motor resistance"),
    V::parameter("u_max_psi", 22, field!(p.u_max_psi)).unit("V").above(0.0).text("Maximum rear rotor voltage (saturation (1.8))"),
    V::parameter("theta_H", 23, field!(p.theta_H)).unit("kg.m2").above(0.0).text("Inertia about the horizontal axis"),
    V::parameter("c_muH", 24, field!(p.c_muH)).unit("N.m.s").at_least(0.0).text("Friction of the horizontal axis (bearing and cable)"),
    V::parameter("k_FR", 25, field!(p.k_FR)).unit("N.s2").above(0.0).text("Main rotor lift constant"),
    V::parameter("phi_maxH", 26, field!(p.phi_maxH)).unit("rad").range(-PI / 2.0, PI / 2.0).text("Upper stop of the horizontal axis"),
    V::parameter("phi_minH", 27, field!(p.phi_minH)).unit("rad").range(-PI / 2.0, PI / 2.0).text("Lower stop of the horizontal axis"),
    V::parameter("theta_V1", 28, field!(p.theta_V1)).unit("kg.m2").at_least(0.0).text("Inertia about the vertical axis, part 1"),
    V::parameter("theta_V2", 29, field!(p.theta_V2)).unit("kg.m2").at_least(0.0).text("Inertia about the vertical axis, part 2 (rod)"),
    V::parameter("theta_zyl", 30, field!(p.theta_zyl)).unit("kg.m2").at_least(0.0).text("Inertia of the cylindrical stand"),
    V::parameter("c_muV", 31, field!(p.c_muV)).unit("N.m.s").at_least(0.0).text("Friction of the vertical axis (bearing and cable)"),
    V::parameter("k_FS", 32, field!(p.k_FS)).unit("N.s2").above(0.0).text("Rear rotor thrust constant"),
    V::parameter("phi_maxV", 33, field!(p.phi_maxV)).unit("rad").range(-2.0 * PI, 2.0 * PI).text("Upper stop of the vertical axis"),
    V::parameter("phi_minV", 34, field!(p.phi_minV)).unit("rad").range(-2.0 * PI, 2.0 * PI).text("Lower stop of the vertical axis"),
    V::parameter("k_messH", 35, field!(p.k_messH)).unit("V/rad").above(0.0).text("Horizontal angle sensor gain"),
    V::parameter("k_messV", 36, field!(p.k_messV)).unit("V/rad").above(0.0).text("Vertical angle sensor gain"),
    // Initial state
    V::parameter("phistart_H", 40, field!(phistart_H)).unit("rad").text("Initial horizontal angle (Helipar.m phistart_H)"),
    V::parameter("phistart_V", 41, field!(phistart_V)).unit("rad").text("Initial vertical angle (Helipar.m phistart_V)"),
    V::parameter("omegastart_R", 42, field!(omegastart_R)).unit("rad/s").text("Initial main rotor speed, used when rotors_start_at_equilibrium is false"),
    V::parameter("omegastart_S", 43, field!(omegastart_S)).unit("rad/s").text("Initial rear rotor speed, used when rotors_start_at_equilibrium is false"),
    V::parameter("rotors_start_at_equilibrium", 91, field!(bool: rotors_start_at_equilibrium)).text("Start both rotors at the equilibrium speeds of the current parameters (omega_R_eq, omega_S_eq) instead of omegastart_R, omegastart_S"),
    V::parameter("motor_bridge", 92, field!(bool: motor_bridge)).text("The lab's motor bridge: a motor whose current exceeds i_max for t_trip is switched off until clear_error rises (checked at each communication point; off: the currents are only reported)"),
    V::parameter("t_trip", 44, field!(t_trip)).unit("s").at_least(0.0).text("How long a motor current may exceed i_max before the bridge switches the motor off"),
    V::parameter("tolerance", 45, field!(tolerance)).above_to(0.0, 1e-2).text("Relative tolerance of the integration when the importer gives none to fmi2SetupExperiment: from 1e-11 up Runge-Kutta 4(3) (at the default 1e-10 one step per millisecond, the angles within 4e-10 rad of an exact solution), below 1e-11 Dormand-Prince 5(4)"),
    V::parameter("linear", 90, field!(bool: linear)).text("Integrate the linear model of section 2.1 around the equilibrium (Task 9.1) instead of the nonlinear one; no stops"),
    // The equilibrium (2.1) of the current parameters
    V::calculated("U_R_eq", 80, Access::real(|m| m.eq.U_R)).unit("V").text("Equilibrium main rotor voltage (2.1) (Helipar.m phi_FF)"),
    V::calculated("U_S_eq", 81, Access::real(|m| m.eq.U_S)).unit("V").text("Equilibrium rear rotor voltage (2.1) (Helipar.m psi_FF)"),
    V::calculated("omega_R_eq", 82, Access::real(|m| m.eq.omega_R)).unit("rad/s").text("Equilibrium main rotor speed (2.1) (Helipar.m omega_R_b)"),
    V::calculated("omega_S_eq", 83, Access::real(|m| m.eq.omega_S)).unit("rad/s").text("Equilibrium rear rotor speed (2.1) (Helipar.m omega_S_b)"),
];
