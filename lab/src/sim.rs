//! The lab's simulation, without HTTP: a system of HeliPlant.fmu, HeliController.fmu and the
//! lab's [`Panel`] (linked in-process), run by the harness's master at h = 1 ms: the same
//! exchange, initialization and recording as `heli run`. The page's controls are the panel's
//! inputs, set between steps; what is left here is the lab's pacing and bookkeeping (Tasks
//! 10-15). `heli lab` loads the FMUs; the static lab ([`Lab::linked`]) links their models in,
//! called through the same FMI functions.
#![allow(non_snake_case)]

use crate::panel::{self, Panel};
use crate::rows::Rows;
use anyhow::anyhow;
use harness::described::Described;
use harness::description::Description;
use harness::in_process::{self, InProcess};
use harness::master::System;
use harness::plan::VarRef;
use harness::scenario::Scenario;
use harness::summary::{AxisFigures, StepResponse};
use harness::unit::Unit;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// The lab's step: the real-time target and Heli_data_log.m sample at 1 ms.
pub const H: f64 = 1e-3;
/// The live views keep this many seconds.
pub const HISTORY: f64 = 20.0;
/// One sample of the live views every this many steps (10 ms).
pub const SAMPLE_EVERY: u64 = 10;
/// The simulated motor bridge switches a motor off after this long over i_max: long enough
/// for Task 9.2's start (its voltage saturates for about 60 ms), short enough that a motor held
/// at 16 V from standstill trips.
pub const T_TRIP: f64 = 0.1;
/// Manual mode: full joystick deflection adds this much to U_FF (main, rear rotor).
pub const MANUAL_VOLTS: [f64; 2] = [10.0, 8.0];
/// The reference filter of the lab's shipped design \[s\]: it keeps the currents of a
/// reference step below the motor bridge's trip.
pub const T_REF: f64 = 0.3;
/// Control Variables add at most this to U_R and U_S \[V\]: the bridge's limits.
pub const CONTROL_VARIABLE_LIMITS: [f64; 2] = [16.0, 8.0];
/// Reference tracking: full joystick deflection is this reference (phi, psi) \[rad\].
pub const JOYSTICK_RANGE: [f64; 2] = [
    45.0 * std::f64::consts::PI / 180.0,
    std::f64::consts::PI / 2.0,
];

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Neither Automatic nor Manual: both rotor voltages 0.
    Idle,
    /// The controller drives the rotors.
    Automatic,
    /// The joystick sets the rotor voltages (around U_FF).
    Manual,
}

/// The parameters of the Controller page, by the controller FMU's names, with the manual's
/// limits (Task 8: K <= 30; a lead needs 0 < alpha < 1).
pub const PARAMETERS: [(&str, f64, f64); 11] = [
    ("K_phi", 0.0, 30.0),
    ("K_psi", 0.0, 30.0),
    ("U_FF_phi", -16.0, 16.0),
    ("U_FF_psi", -8.0, 8.0),
    ("omega_E_phi", 1e-3, 1e3),
    ("alpha_phi", 0.0, 1.0),
    ("omega_E_psi", 1e-3, 1e3),
    ("alpha_psi", 0.0, 1.0),
    ("T_ref", 0.0, 10.0),
    ("V_phi", 0.0, 10.0),
    ("V_psi", 0.0, 10.0),
];

/// What the page asks for.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum Command {
    /// START: the experiment runs from the start state, in the chosen mode.
    Start,
    /// STOP or the space bar: idle, and the experiment stops.
    Stop,
    SetMode {
        mode: Mode,
    },
    /// A Controller page parameter, applied while running.
    SetParameter {
        name: String,
        value: f64,
    },
    /// The shipped design (the controller FMU's start values) on the Controller page.
    LoadDesign,
    /// The Phi or Psi field of Reference Tracking \[rad\]; axis 0 is phi, 1 psi.
    SetReference {
        axis: usize,
        value: f64,
    },
    /// Control Variables: what is added to U_R (axis 0) or U_S (axis 1) in Automatic and
    /// Manual \[V\] (Task 14.2).
    SetControlVariable {
        axis: usize,
        value: f64,
    },
    /// The Joystick button of an axis in Reference Tracking.
    JoystickTracking {
        axis: usize,
        on: bool,
    },
    /// The joystick deflection, each in [-1, 1]: x (left-right: psi, rear rotor), y
    /// (forward-back: phi, main rotor).
    Joystick {
        x: f64,
        y: f64,
    },
    ClearError,
    Record {
        on: bool,
    },
    /// Settings: the start angle phi_H of the next START \[rad\] (the real helicopter starts on
    /// its lower stop).
    SetStartAngle {
        value: f64,
    },
}

impl Command {
    /// Why the command cannot be applied, before anything changes.
    pub fn check(&self) -> Result<(), String> {
        let finite = |what: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(format!("{what} = {x} is not a number"))
            }
        };
        match self {
            Command::SetParameter { name, value } => {
                let Some((_, lo, hi)) = PARAMETERS.iter().find(|(n, _, _)| n == name) else {
                    let names: Vec<_> = PARAMETERS.iter().map(|(n, _, _)| *n).collect();
                    return Err(format!(
                        "no controller parameter \"{name}\" (the parameters are {})",
                        names.join(", ")
                    ));
                };
                finite(name, *value)?;
                let open = name.starts_with("alpha") || name.starts_with("omega");
                let inside = if open {
                    *value > *lo && *value < *hi
                } else {
                    *value >= *lo && *value <= *hi
                };
                if !inside {
                    let (a, b) = if open { ('(', ')') } else { ('[', ']') };
                    return Err(format!(
                        "{name} = {value} is outside the allowed values {a}{lo}, {hi}{b}"
                    ));
                }
                Ok(())
            }
            Command::SetReference { axis, value } => {
                if *axis > 1 {
                    return Err(format!("axis {axis}: the axes are 0 (phi) and 1 (psi)"));
                }
                finite("the reference", *value)?;
                let limit = JOYSTICK_RANGE[*axis] * 2.0;
                if value.abs() > limit {
                    return Err(format!(
                        "the reference {value} rad is beyond +-{limit:.3} rad"
                    ));
                }
                Ok(())
            }
            Command::SetControlVariable { axis, value } => {
                let Some(limit) = CONTROL_VARIABLE_LIMITS.get(*axis) else {
                    return Err(format!("axis {axis}: the axes are 0 (U_R) and 1 (U_S)"));
                };
                finite("the Control Variable", *value)?;
                if value.abs() > *limit {
                    return Err(format!(
                        "{} + {value} V: the Control Variable is within +-{limit} V",
                        ["U_R", "U_S"][*axis]
                    ));
                }
                Ok(())
            }
            Command::JoystickTracking { axis, .. } if *axis > 1 => {
                Err(format!("axis {axis}: the axes are 0 (phi) and 1 (psi)"))
            }
            Command::Joystick { x, y } => {
                finite("joystick x", *x)?;
                finite("joystick y", *y)?;
                if x.abs() > 1.0 || y.abs() > 1.0 {
                    return Err(format!("joystick ({x}, {y}) is outside [-1, 1]"));
                }
                Ok(())
            }
            Command::SetStartAngle { value } => {
                finite("the start angle", *value)?;
                let limit = 60f64.to_radians();
                if value.abs() > limit {
                    return Err(format!(
                        "the start angle {value} rad is beyond the stops (+-{limit:.4} rad)"
                    ));
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

/// One point of the live views.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub phi_desired: f64,
    pub phi: f64,
    pub psi_desired: f64,
    pub psi: f64,
    /// The voltages asked for (the controller's in Automatic, U_FF and the joystick's in
    /// Manual) and the ones the motors see (after saturation and the bridge).
    pub U_R: f64,
    pub U_S: f64,
    pub U_R_applied: f64,
    pub U_S_applied: f64,
    pub i_R: f64,
    pub i_S: f64,
}

/// One message of the live stream (the server's events, the static lab's worker): the status,
/// the samples the page has not seen, and whether they start over (START: the page drops its
/// history).
#[derive(Debug, Serialize)]
pub struct Event<'a> {
    pub status: Option<&'a Status>,
    pub samples: Vec<&'a Sample>,
    pub reset: bool,
}

/// What the page shows besides the samples.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Status {
    pub running: bool,
    pub mode: Mode,
    pub t: f64,
    pub parameters: Vec<(String, f64)>,
    pub reference: [f64; 2],
    pub joystick_tracking: [bool; 2],
    pub joystick: [f64; 2],
    /// Control Variables: what is added to U_R and U_S \[V\].
    pub control_variables: [f64; 2],
    /// What full joystick deflection is: the phi and psi references \[rad\] in Reference
    /// Tracking, the U_R and U_S added to U_FF \[V\] in Manual.
    pub joystick_range: [f64; 4],
    /// Over Current Error of the main and the rear motor.
    pub tripped: [bool; 2],
    /// When each motor's Over Current Error began \[s since START\] (None while it runs).
    pub tripped_at: [Option<f64>; 2],
    /// The figures of each axis (phi, psi) since its reference last changed in Automatic.
    pub figures: [Option<StepFigures>; 2],
    pub recording: bool,
    pub recorded_rows: usize,
    /// How many things of this session its replay (session.toml) does not reproduce.
    pub replay_differs: usize,
    pub start_angle: f64,
    /// The last rows' angles and voltages, for the drawing and Control Variables.
    pub now: Option<Sample>,
    /// Simulated seconds per wall-clock second over the last second, and the steps dropped
    /// because the simulation fell behind.
    pub real_time_factor: f64,
    pub overruns: u64,
    pub message: String,
}

/// The step response of one axis since its reference changed, with the figures of `heli
/// run`'s summary (rise, overshoot, settling time, steady-state error).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StepFigures {
    /// When the reference changed \[s since START\]; the settling time counts from START too.
    pub since: f64,
    #[serde(flatten)]
    pub figures: AxisFigures,
}

/// The lab's system runs at most this long per START (a day); FMI needs no stop time, but a
/// scenario has one.
const SESSION: f64 = 86400.0;

/// The recorded variables, one row per step: what the live views, Record and the session
/// take.
const RECORDED: [&str; 10] = [
    "panel.phi_desired",
    "plant.phi_H",
    "panel.psi_desired",
    "plant.phi_V",
    "panel.U_R",
    "panel.U_S",
    "plant.U_R_applied",
    "plant.U_S_applied",
    "plant.i_R",
    "plant.i_S",
];

/// The system's variables the lab sets or reads besides the recorded ones.
struct Controls {
    mode: VarRef,
    joystick: [VarRef; 2],
    field: [VarRef; 2],
    tracking: [VarRef; 2],
    trims: [VarRef; 2],
    clear_error: VarRef,
    tripped: [VarRef; 2],
    /// Each Controller page parameter in the controller (by PARAMETERS' order).
    parameters: Vec<VarRef>,
    /// U_FF_phi and U_FF_psi of the panel.
    panel_uff: [VarRef; 2],
    /// The plant's phi_H and phi_V.
    angles: [VarRef; 2],
}

impl Controls {
    fn of(d: &Described) -> anyhow::Result<Controls> {
        let v = |name: &str| d.lookup(name);
        Ok(Controls {
            mode: v("panel.mode")?,
            joystick: [v("panel.joystick_x")?, v("panel.joystick_y")?],
            field: [v("panel.phi_field")?, v("panel.psi_field")?],
            tracking: [v("panel.joystick_phi")?, v("panel.joystick_psi")?],
            trims: [v("panel.U_R_trim")?, v("panel.U_S_trim")?],
            clear_error: v("plant.clear_error")?,
            tripped: [v("plant.tripped_R")?, v("plant.tripped_S")?],
            parameters: PARAMETERS
                .iter()
                .map(|(n, _, _)| v(&format!("controller.{n}")))
                .collect::<anyhow::Result<_>>()?,
            panel_uff: [v("panel.U_FF_phi")?, v("panel.U_FF_psi")?],
            angles: [v("plant.phi_H")?, v("plant.phi_V")?],
        })
    }
}

/// The lab's system as a scenario: the closed loop through the panel.
fn scenario(plant: &Path, controller: &Path) -> anyhow::Result<Scenario> {
    let record: Vec<String> = RECORDED.iter().map(|r| format!("{r:?}")).collect();
    let text = format!(
        "stop = {SESSION:?}\nstep = {H:?}\noutput_interval = {SESSION:?}\nrecord = [{record}]\n\n\
         [[fmu]]\nname = \"plant\"\npath = {plant:?}\nparameters = {{ motor_bridge = true, t_trip = {T_TRIP:?} }}\n\n\
         [[fmu]]\nname = \"controller\"\npath = {controller:?}\n\n\
         [[fmu]]\nname = \"panel\"\npath = \"{panel}\"\n\n\
         [[connection]]\nfrom = \"plant.y_H\"\nto = \"controller.y_H\"\n\n\
         [[connection]]\nfrom = \"plant.y_V\"\nto = \"controller.y_V\"\n\n\
         [[connection]]\nfrom = \"plant.phi_H\"\nto = \"panel.phi_H\"\n\n\
         [[connection]]\nfrom = \"plant.phi_V\"\nto = \"panel.phi_V\"\n\n\
         [[connection]]\nfrom = \"panel.phi_ref\"\nto = \"controller.phi_ref\"\n\n\
         [[connection]]\nfrom = \"panel.psi_ref\"\nto = \"controller.psi_ref\"\n\n\
         [[connection]]\nfrom = \"controller.U_R\"\nto = \"panel.U_R_controller\"\n\n\
         [[connection]]\nfrom = \"controller.U_S\"\nto = \"panel.U_S_controller\"\n\n\
         [[connection]]\nfrom = \"panel.U_R\"\nto = \"plant.U_R\"\n\n\
         [[connection]]\nfrom = \"panel.U_S\"\nto = \"plant.U_S\"\n",
        record = record.join(", "),
        plant = plant.display().to_string(),
        controller = controller.display().to_string(),
        panel = <Panel as fmi_model::Model>::INFO.identifier,
    );
    Scenario::from_toml(&text, PathBuf::new())
}

/// The running experiment: the system at time `t`.
struct Flight {
    t: f64,
    steps: u64,
    clear_steps: u32,
}

/// Where the plant and the controller come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Members {
    /// HeliPlant.fmu and HeliController.fmu, loaded.
    #[cfg(feature = "server")]
    Loaded,
    /// Their models, linked in (the same code, through the same FMI functions).
    Linked,
}

/// The lab: the system, the page's settings, the experiment and what it recorded.
pub struct Lab {
    members: Members,
    plant_path: PathBuf,
    controller_path: PathBuf,
    system: System,
    controls: Controls,
    /// The system ran since it was instantiated or reset.
    used: bool,
    row: Vec<f64>,
    flight: Option<Flight>,
    mode: Mode,
    parameters: Vec<(String, f64)>,
    design: Vec<(String, f64)>,
    reference: [f64; 2],
    joystick_tracking: [bool; 2],
    joystick: [f64; 2],
    control_variables: [f64; 2],
    start_angle: f64,
    recording: bool,
    /// Record's rows (heli_record.csv), on disk.
    record: Rows,
    /// The session's references at each step (t, phi_ref, psi_ref), for the replay scenario,
    /// on disk.
    session: Rows,
    /// The parameters and the start angle of this session's START: the replay's.
    session_start: (Vec<(String, f64)>, f64),
    /// What the replay cannot reproduce (it flies Automatic from START with START's
    /// parameters): mode switches, parameters changed in flight, Clear Error, as they came.
    replay_differs: Vec<String>,
    samples: VecDeque<(u64, Sample)>,
    next_sample: u64,
    now: Option<Sample>,
    /// When each motor's Over Current Error began (None while it runs).
    tripped_at: [Option<f64>; 2],
    /// Each axis's step response since its reference changed (Automatic only), and when.
    steps: [Option<(f64, StepResponse)>; 2],
    message: String,
    /// Real-time bookkeeping.
    wall_origin: f64,
    rtf_window: VecDeque<(f64, f64)>,
    overruns: u64,
}

impl Lab {
    /// The lab on these FMUs; the Controller page starts as Task 12.1 says (K Phi, K Psi,
    /// U FF,Phi, U FF,Psi zero; the compensators' corner frequencies and alphas of the shipped
    /// design; the reference filter [`T_REF`]). "Load the shipped design" loads all of them.
    #[cfg(feature = "server")]
    pub fn new(plant: &Path, controller: &Path) -> anyhow::Result<Lab> {
        let read = |p: &Path| Description::read(p);
        let descriptions = [read(plant)?, read(controller)?];
        Lab::of(Members::Loaded, plant, controller, descriptions)
    }

    /// [`Lab::new`] with the models of HeliPlant and HeliController linked in: the static
    /// lab, where there are no files to load. Its replay scenario names HeliPlant.fmu and
    /// HeliController.fmu beside it.
    pub fn linked() -> anyhow::Result<Lab> {
        let descriptions = [
            in_process::description::<heli_plant::HeliPlant>()?,
            in_process::description::<heli_controller::HeliController>()?,
        ];
        let (plant, controller) = (Path::new("HeliPlant.fmu"), Path::new("HeliController.fmu"));
        Lab::of(Members::Linked, plant, controller, descriptions)
    }

    fn of(
        members: Members,
        plant: &Path,
        controller: &Path,
        [plant_md, controller_md]: [Description; 2],
    ) -> anyhow::Result<Lab> {
        let descriptions = vec![plant_md, controller_md, in_process::description::<Panel>()?];
        let controller_md = descriptions[1].md.clone();
        let described = Described::new(scenario(plant, controller)?, descriptions)?;
        let controls = Controls::of(&described)?;
        let mut design = Vec::new();
        for (name, _, _) in PARAMETERS {
            let start = controller_md
                .variable(name)
                .and_then(|v| v.start.as_deref())
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| anyhow!("the controller's {name} has no numeric start value"))?;
            // The lab's design filters the references (the FMU's T_ref is 0: Task 9.2 has
            // no filter).
            let shipped = if name == "T_ref" { T_REF } else { start };
            design.push((name.to_string(), shipped));
        }
        let parameters = design
            .iter()
            .map(|(n, v)| {
                let v = match n.as_str() {
                    "K_phi" | "K_psi" | "U_FF_phi" | "U_FF_psi" => 0.0,
                    _ => *v,
                };
                (n.clone(), v)
            })
            .collect();
        let system = instantiate(members, described)?;
        Ok(Lab {
            members,
            plant_path: plant.to_path_buf(),
            controller_path: controller.to_path_buf(),
            row: vec![0.0; RECORDED.len()],
            system,
            controls,
            used: false,
            flight: None,
            mode: Mode::Idle,
            parameters,
            design,
            reference: [0.0; 2],
            joystick_tracking: [false; 2],
            joystick: [0.0; 2],
            control_variables: [0.0; 2],
            start_angle: 0.0,
            recording: false,
            record: Rows::new(harness::results::LAB_RECORD_HEADER),
            session: Rows::new("time,phi_ref,psi_ref\n"),
            session_start: (Vec::new(), 0.0),
            replay_differs: Vec::new(),
            samples: VecDeque::new(),
            next_sample: 0,
            now: None,
            tripped_at: [None; 2],
            steps: [None; 2],
            message: String::new(),
            wall_origin: 0.0,
            rtf_window: VecDeque::new(),
            overruns: 0,
        })
    }

    /// The FMUs the lab runs (for the replay scenario).
    pub fn fmu_paths(&self) -> (PathBuf, PathBuf) {
        (self.plant_path.clone(), self.controller_path.clone())
    }

    /// Applies a command from the page at wall-clock time `wall`; an error changes nothing.
    pub fn apply(&mut self, command: Command, wall: f64) -> Result<(), String> {
        command.check()?;
        match command {
            Command::Start => {
                if self.flight.is_none() {
                    let flight = self.take_off().map_err(|e| format!("START: {e:#}"))?;
                    self.flight = Some(flight);
                    self.wall_origin = wall;
                    self.rtf_window.clear();
                    self.samples.clear();
                    self.session.clear();
                    self.session_start = (self.parameters.clone(), self.start_angle);
                    self.replay_differs.clear();
                    if self.mode != Mode::Automatic {
                        self.replay_differs
                            .push(format!("from START: {:?}", self.mode));
                    }
                    for (name, v) in ["U_R", "U_S"].iter().zip(self.control_variables) {
                        if v != 0.0 {
                            self.replay_differs
                                .push(format!("from START: Control Variables {name} + {v} V"));
                        }
                    }
                    self.tripped_at = [None; 2];
                    self.steps = [None; 2];
                    self.message = "START".into();
                }
            }
            Command::Stop => {
                self.mode = Mode::Idle;
                self.flight = None;
                self.recording = false;
                self.message = "STOP: idle".into();
            }
            Command::SetMode { mode } => {
                // Bumpless: outside Automatic the controller tracks the helicopter at zero
                // error (the panel's references are its angles), so Automatic takes over from
                // the present angles, the voltages continuing from U_FF.
                if mode == Mode::Automatic && self.mode != Mode::Automatic && self.flight.is_some()
                {
                    let c = &self.controls;
                    for ((reference, angle), range) in
                        self.reference.iter_mut().zip(&c.angles).zip(JOYSTICK_RANGE)
                    {
                        let angle = self.system.get(angle).map_err(|e| format!("{e:#}"))?;
                        *reference = angle.clamp(-2.0 * range, 2.0 * range);
                    }
                    self.message = format!(
                        "Automatic from the present angles: Phi {:.2} deg, Psi {:.2} deg",
                        self.reference[0].to_degrees(),
                        self.reference[1].to_degrees()
                    );
                }
                if mode != self.mode {
                    self.differs(format!("{mode:?}"));
                }
                self.mode = mode
            }
            Command::SetParameter { name, value } => self.set_parameter(&name, value)?,
            Command::LoadDesign => {
                for (name, value) in self.design.clone() {
                    self.set_parameter(&name, value)?;
                }
            }
            Command::SetReference { axis, value } => self.reference[axis] = value,
            Command::SetControlVariable { axis, value } => {
                if value != self.control_variables[axis] {
                    self.differs(format!(
                        "Control Variables {} + {value} V",
                        ["U_R", "U_S"][axis]
                    ));
                }
                self.control_variables[axis] = value;
            }
            Command::JoystickTracking { axis, on } => self.joystick_tracking[axis] = on,
            Command::Joystick { x, y } => self.joystick = [x, y],
            Command::ClearError => {
                if let Some(f) = &mut self.flight {
                    f.clear_steps = 2; // high for one step, then low: one rising edge
                    self.differs("Clear Error".into());
                }
            }
            Command::Record { on } => {
                if on && !self.recording {
                    self.record.clear();
                }
                self.recording = on && self.flight.is_some();
                if on && self.flight.is_none() {
                    return Err("Record: press START first".into());
                }
            }
            Command::SetStartAngle { value } => self.start_angle = value,
        }
        if self.flight.is_some() {
            self.drive().map_err(|e| format!("{e:#}"))?;
        }
        Ok(())
    }

    /// The panel's inputs from the page's controls: what the page drives, between steps.
    fn drive(&mut self) -> anyhow::Result<()> {
        let c = &self.controls;
        let mode = match self.mode {
            Mode::Idle => panel::IDLE,
            Mode::Automatic => panel::AUTOMATIC,
            Mode::Manual => panel::MANUAL,
        };
        let s = &mut self.system;
        s.set(&c.mode, mode as f64)?;
        s.set(&c.joystick[0], self.joystick[0])?;
        s.set(&c.joystick[1], self.joystick[1])?;
        for a in 0..2 {
            s.set(&c.field[a], self.reference[a])?;
            s.set(&c.tracking[a], self.joystick_tracking[a] as i32 as f64)?;
            s.set(&c.trims[a], self.control_variables[a])?;
        }
        Ok(())
    }

    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), String> {
        let i = PARAMETERS
            .iter()
            .position(|(n, _, _)| *n == name)
            .expect("checked");
        if self.flight.is_some() {
            if self.parameters[i].1 != value {
                self.differs(format!("{name} = {value}"));
            }
            let refused = |e| format!("{name} = {value} was refused: {e}");
            self.system
                .set(&self.controls.parameters[i], value)
                .map_err(refused)?;
            if let Some(a) = ["U_FF_phi", "U_FF_psi"].iter().position(|n| *n == name) {
                self.system
                    .set(&self.controls.panel_uff[a], value)
                    .map_err(refused)?;
            }
        }
        self.parameters[i].1 = value;
        Ok(())
    }

    /// Notes, at the flight's time, what the replay will not reproduce.
    fn differs(&mut self, what: String) {
        if let Some(f) = &self.flight {
            self.replay_differs
                .push(format!("t = {:.3} s: {what}", f.t));
        }
    }

    /// Initializes the system from the start: the plant from the start angle, the controller
    /// (and the panel's U_FF) with the Controller page's parameters, the panel with the
    /// page's controls.
    fn take_off(&mut self) -> anyhow::Result<Flight> {
        // A member that cannot be reset (after a fatal error) is made anew.
        if self.used && self.system.reset().is_err() {
            self.system = instantiate(self.members, self.system.described.clone())?;
        }
        self.used = true;
        let mut names = vec!["plant.phistart_H".to_string()];
        let mut values = vec![self.start_angle];
        for (n, v) in &self.parameters {
            names.push(format!("controller.{n}"));
            values.push(*v);
            if n.starts_with("U_FF") {
                names.push(format!("panel.{n}"));
                values.push(*v);
            }
        }
        self.system.described.set_parameters(&names, &values)?;
        self.drive()?;
        self.system.initialize(None)?;
        Ok(Flight {
            t: 0.0,
            steps: 0,
            clear_steps: 0,
        })
    }

    /// One 1 ms step of the system.
    fn step(&mut self) -> anyhow::Result<()> {
        let f = self.flight.as_mut().expect("running");
        let t = f.t;
        if f.clear_steps > 0 {
            let clear = (f.clear_steps == 2) as i32 as f64;
            f.clear_steps -= 1;
            self.system.set(&self.controls.clear_error, clear)?;
        }
        self.system.exchange_at(t)?;
        self.system.read_recorded(&mut self.row)?;
        let [phi_desired, phi, psi_desired, psi, U_R, U_S, U_R_applied, U_S_applied, i_R, i_S] =
            <[f64; 10]>::try_from(&self.row[..]).expect("the recorded row");
        if self.recording {
            self.record.push(&[phi_desired, phi, psi_desired, psi, t]);
        }
        self.session.push(&[t, phi_desired, psi_desired]);
        for ((step, desired), y) in self
            .steps
            .iter_mut()
            .zip([phi_desired, psi_desired])
            .zip([phi, psi])
        {
            match step {
                _ if self.mode != Mode::Automatic => *step = None,
                Some((_, s)) if s.target() == desired => s.push(t, y),
                _ => *step = Some((t, StepResponse::new(t, y, desired))),
            }
        }
        let sample = Sample {
            t,
            phi_desired,
            phi,
            psi_desired,
            psi,
            U_R,
            U_S,
            U_R_applied,
            U_S_applied,
            i_R,
            i_S,
        };
        let f = self.flight.as_mut().expect("running");
        if f.steps.is_multiple_of(SAMPLE_EVERY) {
            self.samples.push_back((self.next_sample, sample));
            self.next_sample += 1;
            while self.samples.len() as f64 > HISTORY / (H * SAMPLE_EVERY as f64) {
                self.samples.pop_front();
            }
        }
        self.now = Some(sample);
        if t + H > SESSION {
            return Err(anyhow!(
                "the session reached its end, {SESSION} s after START"
            ));
        }
        if let Some(ended) = self.system.step(t, H)? {
            let why = ended.end.message().unwrap_or("the run ended");
            return Err(anyhow!("{why}"));
        }
        f.steps += 1;
        f.t = f.steps as f64 * H;
        let c = &self.controls;
        let now = f.t;
        for (at, tripped) in self.tripped_at.iter_mut().zip(&c.tripped) {
            *at = if self.system.get(tripped)? != 0.0 {
                at.or(Some(now))
            } else {
                None
            };
        }
        Ok(())
    }

    /// Advances the experiment to wall-clock time `wall` (seconds, any origin) in 1 ms steps.
    /// More than `max_behind` seconds behind, the backlog is dropped and counted as an
    /// overrun, so that a stalled machine does not make the simulation race afterwards.
    pub fn advance_to(&mut self, wall: f64, max_behind: f64) -> anyhow::Result<()> {
        let Some(f) = &self.flight else {
            return Ok(());
        };
        let target = wall - self.wall_origin;
        let mut behind = target - f.t;
        if behind > max_behind {
            self.overruns += 1;
            self.wall_origin += behind - max_behind;
            behind = max_behind;
        }
        let steps = (behind / H + 1e-9).floor().max(0.0) as u64;
        for _ in 0..steps {
            if let Err(e) = self.step() {
                // The run cannot go on (a refused call): stop, and say why.
                self.apply(Command::Stop, wall).ok();
                self.message = format!("the simulation stopped: {e:#}");
                return Err(e);
            }
        }
        let t = self.flight.as_ref().map_or(0.0, |f| f.t);
        self.rtf_window.push_back((wall, t));
        while self.rtf_window.front().is_some_and(|(w, _)| wall - w > 1.0) {
            self.rtf_window.pop_front();
        }
        Ok(())
    }

    fn real_time_factor(&self) -> f64 {
        match (self.rtf_window.front(), self.rtf_window.back()) {
            (Some((w0, t0)), Some((w1, t1))) if w1 > w0 => (t1 - t0) / (w1 - w0),
            _ => 0.0,
        }
    }

    /// Whether an experiment runs (between START and STOP).
    pub fn running(&self) -> bool {
        self.flight.is_some()
    }

    /// The page's status.
    pub fn status(&self) -> Status {
        Status {
            running: self.running(),
            mode: self.mode,
            t: self.flight.as_ref().map_or(0.0, |f| f.t),
            parameters: self.parameters.clone(),
            reference: self.reference,
            joystick_tracking: self.joystick_tracking,
            joystick: self.joystick,
            control_variables: self.control_variables,
            joystick_range: [
                JOYSTICK_RANGE[0],
                JOYSTICK_RANGE[1],
                MANUAL_VOLTS[0],
                MANUAL_VOLTS[1],
            ],
            tripped: self.tripped_at.map(|at| at.is_some()),
            tripped_at: self.tripped_at,
            figures: [0, 1].map(|a| {
                self.steps[a].map(|(since, s)| StepFigures {
                    since,
                    figures: s.figures(["phi", "psi"][a], "rad"),
                })
            }),
            recording: self.recording,
            recorded_rows: self.record.len(),
            replay_differs: self.replay_differs.len(),
            start_angle: self.start_angle,
            now: self.now,
            real_time_factor: self.real_time_factor(),
            overruns: self.overruns,
            message: self.message.clone(),
        }
    }

    /// The samples of the live views after sequence number `after` (None: all), with the
    /// number to ask after next time.
    pub fn samples_after(&self, after: Option<u64>) -> (Vec<Sample>, u64) {
        let list = self
            .samples
            .iter()
            .filter(|(n, _)| after.is_none_or(|a| *n > a))
            .map(|(_, s)| *s)
            .collect();
        (list, self.next_sample.saturating_sub(1))
    }

    /// heli_record.csv of the last recording, in the lab's format (Heli_data_log.m, and the
    /// `[lab_record]` of scenarios): PHI_desired, PHI_actual, PSI_desired, PSI_actual and the
    /// time per 1 ms sample.
    pub fn record_csv(&mut self) -> Result<String, String> {
        self.record.text()
    }

    /// [`Lab::record_csv`] as a file to send (None: no recording yet, the header alone).
    #[cfg(feature = "server")]
    pub fn record_file(&mut self) -> Result<Option<std::fs::File>, String> {
        self.record.file()
    }

    /// The session's references (time, phi_ref, psi_ref per 1 ms step since START), a table
    /// for the replay scenario.
    pub fn session_csv(&mut self) -> Result<String, String> {
        self.session.text()
    }

    /// [`Lab::session_csv`] as a file to send (None: no session yet, the header alone).
    #[cfg(feature = "server")]
    pub fn session_file(&mut self) -> Result<Option<std::fs::File>, String> {
        self.session.file()
    }

    /// A scenario that replays the session with `heli run`: the automatic closed loop with
    /// the parameters and the start angle of START and the session's references as table
    /// inputs (session_references.csv next to it). Its header says whether that is the session
    /// (to 1e-12) or what the session had that the replay does not.
    pub fn session_scenario(&self) -> String {
        let (plant, controller) = self.fmu_paths();
        let stop = self.session.last_first().map_or(H, |t| t.max(H));
        let (parameters, start_angle) = &self.session_start;
        let params: Vec<String> = parameters
            .iter()
            .map(|(n, v)| format!("{n} = {v:?}"))
            .collect();
        let verdict = if self.replay_differs.is_empty() {
            "# It reproduces the session: Automatic from START, these parameters throughout.\n"
                .to_string()
        } else {
            const SHOWN: usize = 40;
            let mut lines: Vec<String> = self
                .replay_differs
                .iter()
                .take(SHOWN)
                .map(|d| format!("#   {d}\n"))
                .collect();
            if self.replay_differs.len() > SHOWN {
                lines.push(format!(
                    "#   and {} more\n",
                    self.replay_differs.len() - SHOWN
                ));
            }
            format!(
                "# It is NOT the session, which had what the replay does not (it flies Automatic from\n\
                 # START with START's parameters):\n{}",
                lines.concat()
            )
        };
        format!(
            "# A session of heli lab, replayed: the automatic closed loop with the parameters of its\n\
             # START, the session's references from session_references.csv (downloaded with this file).\n\
             {verdict}\
             description = \"heli lab session\"\n\
             stop = {stop:?}\nstep = 1e-3\noutput_interval = 1e-3\n\
             record = [\"plant.phi_H\", \"plant.phi_V\", \"controller.phi_ref\", \"controller.psi_ref\"]\n\n\
             [lab_record]\npath = \"session_record.csv\"\nphi_desired = \"controller.phi_ref\"\n\
             phi_actual = \"plant.phi_H\"\npsi_desired = \"controller.psi_ref\"\npsi_actual = \"plant.phi_V\"\n\n\
             [[fmu]]\nname = \"plant\"\npath = {plant:?}\nparameters = {{ phistart_H = {start:?}, motor_bridge = true, t_trip = {T_TRIP:?} }}\n\n\
             [[fmu]]\nname = \"controller\"\npath = {controller:?}\nparameters = {{ {params} }}\n\n\
             [[input]]\nto = \"controller.phi_ref\"\nsignal = {{ kind = \"table\", path = \"session_references.csv\", column = \"phi_ref\" }}\n\n\
             [[input]]\nto = \"controller.psi_ref\"\nsignal = {{ kind = \"table\", path = \"session_references.csv\", column = \"psi_ref\" }}\n\n\
             [[connection]]\nfrom = \"plant.y_H\"\nto = \"controller.y_H\"\n\n\
             [[connection]]\nfrom = \"plant.y_V\"\nto = \"controller.y_V\"\n\n\
             [[connection]]\nfrom = \"controller.U_R\"\nto = \"plant.U_R\"\n\n\
             [[connection]]\nfrom = \"controller.U_S\"\nto = \"plant.U_S\"\n",
            plant = plant.display().to_string(),
            controller = controller.display().to_string(),
            start = start_angle,
            params = params.join(", "),
        )
    }
}

/// The lab's system with the panel linked in-process, and the plant and the controller loaded
/// from their FMUs or linked in too.
fn instantiate(members: Members, described: Described) -> anyhow::Result<System> {
    let panel: Box<dyn Unit> = Box::new(InProcess::<Panel>::instantiate("panel", false));
    match members {
        #[cfg(feature = "server")]
        Members::Loaded => System::instantiate_with(described, false, vec![panel]),
        Members::Linked => {
            let plant = InProcess::<heli_plant::HeliPlant>::instantiate("plant", false);
            let controller =
                InProcess::<heli_controller::HeliController>::instantiate("controller", false);
            System::with_units(
                described,
                vec![Box::new(plant), Box::new(controller), panel],
            )
        }
    }
}
