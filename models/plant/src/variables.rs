//! HeliPlant's variable table: every variable with its value reference, causality, unit,
//! bounds and access. modelDescription.xml, the documentation and the GUID are made from it.

use crate::plant::HeliPlant;
use fmi2_export::{
    Access, Causality, DefaultExperiment, Dependencies, Initial, ModelInfo, Variability, Variable,
};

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

const INF: Option<f64> = None;

/// A fixed parameter: `param!(field, vr, unit, min, max, exclusive_min, "text")` for a field of
/// Helipar.m's `Params`, or `param!(self field, ...)` for a field of the plant itself.
macro_rules! param {
    (self $field:ident, $vr:expr, $unit:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            ..Variable::new(
                stringify!($field),
                $vr,
                Causality::Parameter,
                Variability::Fixed,
                Access::Real {
                    get: |m: &HeliPlant| m.$field,
                    set: Some(|m: &mut HeliPlant, x| m.$field = x),
                },
            )
        }
    };
    ($field:ident, $vr:expr, $unit:expr, $min:expr, $max:expr, $excl:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            min: $min,
            max: $max,
            min_exclusive: $excl,
            ..Variable::new(
                stringify!($field),
                $vr,
                Causality::Parameter,
                Variability::Fixed,
                Access::Real {
                    get: |m: &HeliPlant| m.p.$field,
                    set: Some(|m: &mut HeliPlant, x| m.p.$field = x),
                },
            )
        }
    };
}

/// An output computed from the state (and, where named, the inputs).
macro_rules! output {
    ($name:expr, $vr:expr, $unit:expr, $deps:expr, $get:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            initial: Some(Initial::Calculated),
            dependencies: $deps,
            ..Variable::new(
                $name,
                $vr,
                Causality::Output,
                Variability::Continuous,
                Access::Real {
                    get: $get,
                    set: None,
                },
            )
        }
    };
}

/// A parameter computed from the others at initialization.
macro_rules! calculated {
    ($name:expr, $vr:expr, $unit:expr, $get:expr, $desc:expr) => {
        Variable {
            description: $desc,
            unit: $unit,
            initial: Some(Initial::Calculated),
            ..Variable::new(
                $name,
                $vr,
                Causality::CalculatedParameter,
                Variability::Fixed,
                Access::Real {
                    get: $get,
                    set: None,
                },
            )
        }
    };
}

const POS: Option<f64> = Some(0.0);
const PI: f64 = std::f64::consts::PI;

/// Every variable of HeliPlant.
pub static VARIABLES: &[Variable<HeliPlant>] = &[
    // Inputs
    Variable {
        description: "Main rotor voltage U_R (saturated to +-u_max_phi, (1.9))",
        unit: "V",
        ..Variable::new(
            "U_R",
            50,
            Causality::Input,
            Variability::Continuous,
            Access::Real {
                get: |m| m.U_R,
                set: Some(|m, x| m.U_R = x),
            },
        )
    },
    Variable {
        description: "Rear rotor voltage U_S (saturated to +-u_max_psi, (1.8))",
        unit: "V",
        ..Variable::new(
            "U_S",
            51,
            Causality::Input,
            Variability::Continuous,
            Access::Real {
                get: |m| m.U_S,
                set: Some(|m, x| m.U_S = x),
            },
        )
    },
    // Outputs
    output!(
        "phi_H",
        60,
        "rad",
        Dependencies::StatesOnly,
        |m| m.state()[1],
        "Horizontal angle phi_H (pitch, the lab's phi)"
    ),
    output!(
        "phi_V",
        61,
        "rad",
        Dependencies::StatesOnly,
        |m| m.state()[4],
        "Vertical angle phi_V (yaw, the lab's psi)"
    ),
    output!(
        "omega_H",
        62,
        "rad/s",
        Dependencies::StatesOnly,
        |m| m.state()[2],
        "Angular velocity about the horizontal axis"
    ),
    output!(
        "omega_V",
        63,
        "rad/s",
        Dependencies::StatesOnly,
        |m| m.state()[5],
        "Angular velocity about the vertical axis"
    ),
    output!(
        "omega_R",
        64,
        "rad/s",
        Dependencies::StatesOnly,
        |m| m.state()[0],
        "Main rotor speed"
    ),
    output!(
        "omega_S",
        65,
        "rad/s",
        Dependencies::StatesOnly,
        |m| m.state()[3],
        "Rear rotor speed"
    ),
    output!(
        "y_H",
        66,
        "V",
        Dependencies::StatesOnly,
        |m| m.p.k_messH * m.state()[1],
        "Horizontal angle sensor voltage k_messH*phi_H"
    ),
    output!(
        "y_V",
        67,
        "V",
        Dependencies::StatesOnly,
        |m| m.p.k_messV * m.state()[4],
        "Vertical angle sensor voltage k_messV*phi_V"
    ),
    output!(
        "i_R",
        68,
        "A",
        Dependencies::Inputs(&["U_R"]),
        |m| m.currents().0,
        "Main motor current (U~_R - c_GR*omega_R)/R_R, (B.15)"
    ),
    output!(
        "i_S",
        69,
        "A",
        Dependencies::Inputs(&["U_S"]),
        |m| m.currents().1,
        "Rear motor current (U~_S - c_GS*omega_S)/R_S, (B.16)"
    ),
    Variable {
        description: "True while |i_R| or |i_S| exceeds i_max",
        initial: Some(Initial::Calculated),
        dependencies: Dependencies::Inputs(&["U_R", "U_S"]),
        ..Variable::new(
            "overcurrent",
            70,
            Causality::Output,
            Variability::Discrete,
            Access::Boolean {
                get: |m| m.overcurrent(),
                set: None,
            },
        )
    },
    // Parameters of Helipar.m
    param!(
        r_V,
        1,
        "m",
        Some(-1.0),
        Some(1.0),
        false,
        "Distance to the horizontal axis"
    ),
    param!(
        r_H,
        2,
        "m",
        Some(-1.0),
        Some(1.0),
        false,
        "Distance to the centre of gravity"
    ),
    param!(
        r_G,
        3,
        "m",
        POS,
        Some(2.0),
        false,
        "Distance of the counterweight"
    ),
    param!(
        r_R,
        4,
        "m",
        POS,
        Some(2.0),
        true,
        "Distance to the main rotor"
    ),
    param!(
        r_S,
        5,
        "m",
        POS,
        Some(2.0),
        true,
        "Distance to the rear rotor"
    ),
    param!(m_G, 6, "kg", POS, INF, true, "Total mass of the helicopter"),
    param!(g, 7, "m/s2", POS, INF, false, "Gravitational acceleration"),
    param!(theta_R, 8, "kg.m2", POS, INF, true, "Main rotor inertia"),
    param!(
        c_muR,
        9,
        "N.m.s",
        POS,
        INF,
        false,
        "Main rotor friction constant"
    ),
    param!(
        k_MR,
        10,
        "N.m.s2",
        POS,
        INF,
        false,
        "Main rotor propeller drag constant"
    ),
    param!(
        c_MR,
        11,
        "N.m/A",
        POS,
        INF,
        true,
        "Main motor torque constant"
    ),
    param!(
        c_GR,
        12,
        "V.s",
        POS,
        INF,
        false,
        "Main generator (back-EMF) constant"
    ),
    param!(R_R, 13, "Ohm", POS, INF, true, "Main motor resistance"),
    param!(
        i_max,
        14,
        "A",
        POS,
        INF,
        true,
        "Maximum motor current (both motors; sets overcurrent)"
    ),
    param!(
        u_max_phi,
        15,
        "V",
        POS,
        INF,
        true,
        "Maximum main rotor voltage (saturation (1.9))"
    ),
    param!(theta_S, 16, "kg.m2", POS, INF, true, "Rear rotor inertia"),
    param!(
        c_muS,
        17,
        "N.m.s",
        POS,
        INF,
        false,
        "Rear rotor friction constant"
    ),
    param!(
        k_MS,
        18,
        "N.m.s2",
        POS,
        INF,
        false,
        "Rear rotor propeller drag constant"
    ),
    param!(
        c_MS,
        19,
        "N.m/A",
        POS,
        INF,
        true,
        "Rear motor torque constant"
    ),
    param!(
        c_GS,
        20,
        "V.s",
        POS,
        INF,
        false,
        "Rear generator (back-EMF) constant"
    ),
    param!(R_S, 21, "Ohm", POS, INF, true, "Rear motor resistance"),
    param!(
        u_max_psi,
        22,
        "V",
        POS,
        INF,
        true,
        "Maximum rear rotor voltage (saturation (1.8))"
    ),
    param!(
        theta_H,
        23,
        "kg.m2",
        POS,
        INF,
        true,
        "Inertia about the horizontal axis"
    ),
    param!(
        c_muH,
        24,
        "N.m.s",
        POS,
        INF,
        false,
        "Friction of the horizontal axis (bearing and cable)"
    ),
    param!(k_FR, 25, "N.s2", POS, INF, true, "Main rotor lift constant"),
    param!(
        phi_maxH,
        26,
        "rad",
        Some(-PI / 2.0),
        Some(PI / 2.0),
        false,
        "Upper stop of the horizontal axis"
    ),
    param!(
        phi_minH,
        27,
        "rad",
        Some(-PI / 2.0),
        Some(PI / 2.0),
        false,
        "Lower stop of the horizontal axis"
    ),
    param!(
        theta_V1,
        28,
        "kg.m2",
        POS,
        INF,
        false,
        "Inertia about the vertical axis, part 1"
    ),
    param!(
        theta_V2,
        29,
        "kg.m2",
        POS,
        INF,
        false,
        "Inertia about the vertical axis, part 2 (rod)"
    ),
    param!(
        theta_zyl,
        30,
        "kg.m2",
        POS,
        INF,
        false,
        "Inertia of the cylindrical stand"
    ),
    param!(
        c_muV,
        31,
        "N.m.s",
        POS,
        INF,
        false,
        "Friction of the vertical axis (bearing and cable)"
    ),
    param!(
        k_FS,
        32,
        "N.s2",
        POS,
        INF,
        true,
        "Rear rotor thrust constant"
    ),
    param!(
        phi_maxV,
        33,
        "rad",
        Some(-2.0 * PI),
        Some(2.0 * PI),
        false,
        "Upper stop of the vertical axis"
    ),
    param!(
        phi_minV,
        34,
        "rad",
        Some(-2.0 * PI),
        Some(2.0 * PI),
        false,
        "Lower stop of the vertical axis"
    ),
    param!(
        k_messH,
        35,
        "V/rad",
        POS,
        INF,
        true,
        "Horizontal angle sensor gain"
    ),
    param!(
        k_messV,
        36,
        "V/rad",
        POS,
        INF,
        true,
        "Vertical angle sensor gain"
    ),
    // Initial state
    param!(self phistart_H, 40, "rad", "Initial horizontal angle (Helipar.m phistart_H)"),
    param!(self phistart_V, 41, "rad", "Initial vertical angle (Helipar.m phistart_V)"),
    param!(self omegastart_R, 42, "rad/s", "Initial main rotor speed, used when rotors_start_at_equilibrium is false"),
    param!(self omegastart_S, 43, "rad/s", "Initial rear rotor speed, used when rotors_start_at_equilibrium is false"),
    Variable {
        description: "Start both rotors at the equilibrium speeds of the current parameters \
                      (omega_R_eq, omega_S_eq) instead of omegastart_R, omegastart_S",
        ..Variable::new(
            "rotors_start_at_equilibrium",
            91,
            Causality::Parameter,
            Variability::Fixed,
            Access::Boolean {
                get: |m| m.rotors_start_at_equilibrium,
                set: Some(|m, b| m.rotors_start_at_equilibrium = b),
            },
        )
    },
    Variable {
        description: "Integrate the linear model of section 2.1 around the equilibrium (Task 9.1) \
                      instead of the nonlinear one; no stops",
        ..Variable::new(
            "linear",
            90,
            Causality::Parameter,
            Variability::Fixed,
            Access::Boolean {
                get: |m| m.linear,
                set: Some(|m, b| m.linear = b),
            },
        )
    },
    // The equilibrium (2.1) of the current parameters
    calculated!(
        "U_R_eq",
        80,
        "V",
        |m| m.eq.U_R,
        "Equilibrium main rotor voltage (2.1) (Helipar.m phi_FF)"
    ),
    calculated!(
        "U_S_eq",
        81,
        "V",
        |m| m.eq.U_S,
        "Equilibrium rear rotor voltage (2.1) (Helipar.m psi_FF)"
    ),
    calculated!(
        "omega_R_eq",
        82,
        "rad/s",
        |m| m.eq.omega_R,
        "Equilibrium main rotor speed (2.1) (Helipar.m omega_R_b)"
    ),
    calculated!(
        "omega_S_eq",
        83,
        "rad/s",
        |m| m.eq.omega_S,
        "Equilibrium rear rotor speed (2.1) (Helipar.m omega_S_b)"
    ),
];
