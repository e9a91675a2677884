//! The helicopter plant as a model for the FMI layer: parameters, inputs, state, and a step
//! that integrates (1.1)-(1.10) with the mechanical stops located as events.
#![allow(non_snake_case)]

use crate::dual::{Dual, Number};
use crate::ode;
use crate::physics::{self, ix, Attitude, Coefficients, Equilibrium, LinearModel, Params, State};
use crate::trig::Anchor;
use fmi_model::cpu::Cpu;
use fmi_model::{ModelError, StepContext, StepError, Unknown};

/// The relative tolerance when the importer gives none to fmi2SetupExperiment (the parameter
/// `tolerance`): Runge-Kutta 4(3), one step per millisecond, the angles within 1e-9 rad of an
/// exact solution at every communication step from 1e-5 s to 1 s (tests/test_plant.py).
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// Below this relative tolerance the plant steps with Dormand-Prince 5(4), from it up with
/// Runge-Kutta 4(3): there the fourth-order pair still takes one step per millisecond, with
/// five right-hand sides instead of seven (docs/benchmarks.md).
pub const FIFTH_ORDER_BELOW: f64 = 1e-11;

/// The method for the relative tolerance `rtol`.
pub fn method_for(rtol: f64) -> ode::Method {
    if rtol < FIFTH_ORDER_BELOW {
        ode::Method::DormandPrince54
    } else {
        ode::Method::RungeKutta43
    }
}

/// Whether an axis rests against one of its mechanical stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    Free = 0,
    AtMin = 1,
    AtMax = 2,
}

/// The two axes, as indices into [`HeliPlant::contact`].
const AXES: [Axis; 2] = [
    Axis {
        name: "phi_H",
        phi: ix::PHI_H,
        omega: ix::OMEGA_H,
    },
    Axis {
        name: "phi_V",
        phi: ix::PHI_V,
        omega: ix::OMEGA_V,
    },
];

struct Axis {
    name: &'static str,
    phi: usize,
    omega: usize,
}

/// `dx` with the angle's and the velocity's derivative 0 on each axis at rest on a stop.
#[inline(always)]
fn held_at_stops(mut dx: State, contact: &[Contact; 2]) -> State {
    for (axis, c) in AXES.iter().zip(contact) {
        if *c != Contact::Free {
            dx[axis.phi] = 0.0;
            dx[axis.omega] = 0.0;
        }
    }
    dx
}

/// Event functions: per axis the upper and the lower stop, then the zero crossings of
/// omega_R and omega_S, where sign(w)*w^2 has a kink.
const N_EVENTS: usize = 6;

/// States this close to zero are zero: far below any physical meaning (a rotor that has
/// spun down for minutes), and it keeps the arithmetic out of subnormal numbers, which make
/// every operation about a hundred times slower.
const TINY: f64 = 1e-150;

#[inline(always)]
fn flush_tiny(x: State) -> State {
    x.map(|v| if v.abs() < TINY { 0.0 } else { v })
}

/// The plant during one doStep for the integrator: the voltages held, the contact modes, and
/// where the stop contacts are reported. `LINEAR` is the plant's `linear`, fixed for the
/// step, so that the stages do not test it.
struct Flight<'a, const LINEAR: bool> {
    plant: &'a HeliPlant,
    contact: [Contact; 2],
    u_r: f64,
    u_s: f64,
    events: &'a mut dyn FnMut(&str),
}

impl<const LINEAR: bool> ode::Hybrid<6, N_EVENTS> for Flight<'_, LINEAR> {
    type Local = Anchor;

    #[inline(always)]
    fn local(&self, x: &State) -> Anchor {
        Anchor::new(x[ix::PHI_H])
    }

    #[inline(always)]
    fn local_after(&self, previous: &Anchor, x: &State) -> Anchor {
        previous.kept_near(x[ix::PHI_H])
    }

    #[inline(always)]
    fn derivative(&self, near: &Anchor, x: &State) -> State {
        self.plant
            .derivative::<LINEAR>(&self.contact, x, self.u_r, self.u_s, near)
    }

    #[inline(always)]
    fn events(&self, x: &State) -> [f64; N_EVENTS] {
        self.plant
            .event_values::<LINEAR>(&self.contact, x, self.u_r, self.u_s)
    }

    #[inline(always)]
    fn after_step(&self, x: State) -> State {
        flush_tiny(x)
    }

    fn on_event(&mut self, t: f64, x: &mut State) {
        self.plant
            .settle(t, &mut self.contact, x, self.u_r, self.u_s, self.events);
    }
}

/// The motor bridge's state: per motor how long its current has exceeded i_max, and whether it
/// is switched off; and the last value of `clear_error`, for its rising edge.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Bridge {
    over: [f64; 2],
    tripped: [bool; 2],
    clear_seen: bool,
}

/// The nonlinear 2-DoF helicopter of the IfA lab (or, with `linear`, its linearization).
#[derive(Debug, Clone)]
pub struct HeliPlant {
    /// Helipar.m.
    pub p: Params,
    pub phistart_H: f64,
    pub phistart_V: f64,
    pub omegastart_R: f64,
    pub omegastart_S: f64,
    /// Start the rotors at the equilibrium speeds of the current parameters instead of
    /// `omegastart_R`, `omegastart_S`.
    pub rotors_start_at_equilibrium: bool,
    /// Integrate the linear model of section 2.1 instead of (1.1)-(1.10).
    pub linear: bool,
    /// Rotor voltages as given (before the saturation (1.8), (1.9)).
    pub U_R: f64,
    pub U_S: f64,
    /// The lab's motor bridge: a motor whose current exceeds i_max for `t_trip` is switched
    /// off until `clear_error` rises.
    pub motor_bridge: bool,
    pub t_trip: f64,
    /// The relative tolerance of the integration when the importer gives none to
    /// fmi2SetupExperiment.
    pub tolerance: f64,
    /// Input: a rising edge clears tripped motors.
    pub clear_error: bool,
    bridge: Bridge,
    coefficients: Coefficients,
    /// [`output_bound`] of the parameters.
    output_bound: f64,
    /// The equilibrium (2.1) of the current parameters.
    pub eq: Equilibrium,
    /// The linear model of the current parameters at `eq`.
    pub lin: LinearModel,
    /// The state: absolute values for the nonlinear model; for the linear one, deviations
    /// from the equilibrium as in (2.7).
    x: State,
    contact: [Contact; 2],
    /// The step size the integrator proposes for its next step.
    h_next: f64,
    /// An angle near phi_H with its sin and cos, from which every stage's sin and cos follow
    /// by angle addition: kept from step to step while phi_H stays within [`crate::trig::KEEP`] of
    /// it, so that most steps need no libm sincos. Saved with the FMU state.
    anchor: Anchor,
    /// The derivative where the last doStep ended, the next one's first stage.
    carried: Option<Carried>,
    /// The parameters and model the carried derivative is of.
    carried_params: (Params, bool),
    /// The CPU's features, asked once when the instance is made (see [`Cpu`]).
    cpu: Cpu,
}

/// The derivative at the end of a doStep and what it holds for: that state and contact mode,
/// those saturated voltages, the current parameters (a change of one clears it). The next
/// doStep starts from it, corrected for its voltages ([`physics::rhs_change`]), instead of
/// evaluating the right-hand side once more: one stage in five of Runge-Kutta 4(3) at one step
/// per doStep. Saved with the FMU state, so that a restored state continues bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Carried {
    x: State,
    contact: [Contact; 2],
    u_r: f64,
    u_s: f64,
    dx: State,
    /// The anchor the next doStep starts from, and the attitude of `x` by it: the voltage
    /// correction's, computed where a doStep ends so that the next one does not wait for them.
    near: Anchor,
    attitude: Attitude,
}

impl Carried {
    /// Whether it is of this state (bit for bit) and contact mode.
    #[inline]
    fn holds_at(&self, x: &State, contact: &[Contact; 2]) -> bool {
        self.x
            .iter()
            .zip(x)
            .all(|(a, b)| a.to_bits() == b.to_bits())
            && self.contact == *contact
    }
}

/// The values [`Carried`] adds to the saved FMU state (the state and contact are saved anyway).
const CARRIED_VALUES: usize = 9;
/// The other internal values of the saved FMU state (the last: the anchor's angle).
const INTERNAL_VALUES: usize = 15;

/// How large the state's magnitudes may be with every output surely finite, whatever the
/// voltages: up to it the sensor voltages k_mess*phi and the currents (U - c_G*omega)/R, with
/// |U| <= u_max, stay below 1e300. 0 where the parameters allow no bound of at least 1.
fn output_bound(p: &Params) -> f64 {
    let gains = [
        p.k_messH.abs(),
        p.k_messV.abs(),
        (p.u_max_phi.abs() + p.c_GR.abs()) / p.R_R.abs(),
        (p.u_max_psi.abs() + p.c_GS.abs()) / p.R_S.abs(),
    ];
    // For |x| <= bound with bound >= 1: |U - c_G x| / R <= (u_max + |c_G|) bound / R. A NaN
    // gain (0/0) makes the bound NaN, and so 0.
    let largest = gains
        .iter()
        .fold(1.0_f64, |m, &g| if g > m || g.is_nan() { g } else { m });
    let bound = 1e300 / largest;
    if bound >= 1.0 {
        bound
    } else {
        0.0
    }
}

impl Default for HeliPlant {
    /// Helipar.m's parameters, inputs and rotor speeds at the equilibrium, at rest at 0 rad.
    fn default() -> Self {
        let p = Params::default();
        let eq = physics::equilibrium(&p).expect("Helipar.m has an equilibrium");
        let mut plant = HeliPlant {
            p,
            phistart_H: 0.0,
            phistart_V: 0.0,
            omegastart_R: eq.omega_R,
            omegastart_S: eq.omega_S,
            rotors_start_at_equilibrium: true,
            linear: false,
            U_R: eq.U_R,
            U_S: eq.U_S,
            motor_bridge: false,
            t_trip: 0.01,
            tolerance: DEFAULT_TOLERANCE,
            clear_error: false,
            bridge: Bridge::default(),
            coefficients: Coefficients::new(&p),
            output_bound: output_bound(&p),
            eq,
            lin: physics::linear_model(&p, &eq),
            x: [0.0; 6],
            contact: [Contact::Free; 2],
            h_next: 1e-3,
            anchor: Anchor::new(0.0),
            carried: None,
            carried_params: (p, false),
            cpu: Cpu::detect(),
        };
        fmi_model::Model::start(&mut plant, 0.0);
        plant
    }
}

impl HeliPlant {
    /// Whether every output of the state `x` (the absolute one) is finite, each computed once.
    #[cold]
    #[inline(never)]
    fn each_output_finite(&self, x: &State) -> bool {
        // The currents of this `x` (HeliPlant::currents would make the state once more).
        let (u_r, u_s) = self.saturated_inputs();
        let (i_r, i_s) = physics::currents(&self.p, x, u_r, u_s);
        // v * 0 is 0 for a finite v and NaN otherwise: one sum to test, no branch per value.
        let outputs = [
            self.p.k_messH * x[ix::PHI_H],
            self.p.k_messV * x[ix::PHI_V],
            i_r,
            i_s,
        ];
        x.iter().chain(&outputs).fold(0.0, |sum, v| sum + v * 0.0) == 0.0
    }

    /// The voltages the motors see, (1.8) and (1.9); 0 for a motor the bridge switched off.
    #[inline]
    pub fn saturated_inputs(&self) -> (f64, f64) {
        let [off_r, off_s] = self.bridge.tripped;
        (
            if off_r {
                0.0
            } else {
                physics::sat(self.U_R, self.p.u_max_phi)
            },
            if off_s {
                0.0
            } else {
                physics::sat(self.U_S, self.p.u_max_psi)
            },
        )
    }

    /// Whether the bridge has switched off the main and the rear motor.
    pub fn tripped(&self) -> [bool; 2] {
        self.bridge.tripped
    }

    /// The bridge at a communication point: a rising edge of clear_error switches the motors
    /// on again; a motor whose current has exceeded i_max for t_trip is switched off.
    fn run_bridge(&mut self, t: f64, h: f64, events: &mut dyn FnMut(&str)) {
        if !self.motor_bridge {
            return;
        }
        let (i_r, i_s) = self.currents();
        for (m, i) in [i_r, i_s].into_iter().enumerate() {
            if self.bridge.tripped[m] {
                continue;
            }
            if i.abs() > self.p.i_max {
                self.bridge.over[m] += h;
                if self.bridge.over[m] >= self.t_trip {
                    self.bridge.tripped[m] = true;
                    let motor = ["main", "rear"][m];
                    events(&format!(
                        "t = {t:.9}: Over Current Error: the {motor} motor is switched off \
                         (|i| = {:.3} A > i_max = {} A for {} s)",
                        i.abs(),
                        self.p.i_max,
                        self.bridge.over[m]
                    ));
                }
            } else {
                self.bridge.over[m] = 0.0;
            }
        }
    }

    /// A rising edge of clear_error switches the motors on again.
    fn clear_bridge(&mut self, t: f64, events: &mut dyn FnMut(&str)) {
        if self.clear_error && !self.bridge.clear_seen && self.bridge.tripped != [false; 2] {
            events(&format!("t = {t:.9}: Clear Error: the motors are on again"));
            self.bridge.tripped = [false; 2];
            self.bridge.over = [0.0; 2];
        }
        self.bridge.clear_seen = self.clear_error;
    }

    /// The absolute state [omega_R, phi_H, omega_H, omega_S, phi_V, omega_V], in either mode.
    pub fn state(&self) -> State {
        let mut x = self.x;
        if self.linear {
            x[ix::OMEGA_R] += self.eq.omega_R;
            x[ix::OMEGA_S] += self.eq.omega_S;
        }
        x
    }

    /// The derivative of the absolute state in the current contact mode, at the saturated
    /// inputs (model exchange; the same right-hand side as the steps).
    pub fn state_derivative(&self) -> State {
        let (u_r, u_s) = self.saturated_inputs();
        let near = Anchor::new(self.x[ix::PHI_H]);
        if self.linear {
            self.derivative::<true>(&self.contact, &self.x, u_r, u_s, &near)
        } else {
            self.derivative::<false>(&self.contact, &self.x, u_r, u_s, &near)
        }
    }

    /// The derivatives of the state derivatives along (dx, du_R, du_S), a direction of the
    /// states and of the inputs before saturation: the right-hand side in dual numbers.
    fn derivative_along(&self, dx: &State, du_r: f64, du_s: f64) -> (State, f64, f64) {
        let voltage = |off: bool, u: f64, du: f64, u_max: f64| {
            if off {
                Dual::constant(0.0)
            } else {
                physics::sat(Dual::new(u, du), u_max)
            }
        };
        let [off_r, off_s] = self.bridge.tripped;
        let u_r = voltage(off_r, self.U_R, du_r, self.p.u_max_phi);
        let u_s = voltage(off_s, self.U_S, du_s, self.p.u_max_psi);
        if self.linear {
            return (self.lin.rhs(dx, [u_r.d, u_s.d]), u_r.d, u_s.d);
        }
        let x: [Dual; 6] = std::array::from_fn(|i| Dual::new(self.x[i], dx[i]));
        let trig = physics::SinCos::of_number(x[ix::PHI_H]);
        let rhs = physics::rhs(&self.p, &self.coefficients, &x, u_r, u_s, trig);
        let d = held_at_stops(rhs.map(|v| v.d), &self.contact);
        debug_assert!(rhs
            .iter()
            .zip(self.state_derivative())
            .all(|(a, b)| { a.value() == b || (a.value() - b).abs() <= 1e-12 * b.abs().max(1.0) }));
        (d, u_r.d, u_s.d)
    }

    /// Sets the absolute state (model exchange).
    fn set_state(&mut self, mut x: State) {
        if self.linear {
            x[ix::OMEGA_R] -= self.eq.omega_R;
            x[ix::OMEGA_S] -= self.eq.omega_S;
        }
        self.x = x;
    }

    /// The contact state of the horizontal and the vertical axis.
    pub fn contacts(&self) -> [Contact; 2] {
        self.contact
    }

    /// The motor currents (B.15), (B.16) at the saturated voltages.
    pub fn currents(&self) -> (f64, f64) {
        let (u_r, u_s) = self.saturated_inputs();
        physics::currents(&self.p, &self.state(), u_r, u_s)
    }

    /// Whether either motor current exceeds i_max.
    pub fn overcurrent(&self) -> bool {
        let (i_r, i_s) = self.currents();
        i_r.abs() > self.p.i_max || i_s.abs() > self.p.i_max
    }

    fn limits(&self, axis: usize) -> (f64, f64) {
        if axis == 0 {
            (self.p.phi_minH, self.p.phi_maxH)
        } else {
            (self.p.phi_minV, self.p.phi_maxV)
        }
    }

    /// The derivative of the state in the current contact mode; sin and cos of phi_H come
    /// from `near`, an anchor close to x's phi_H; `LINEAR` is the plant's `linear`. Inlined into
    /// the integrator's stages.
    #[inline(always)]
    fn derivative<const LINEAR: bool>(
        &self,
        contact: &[Contact; 2],
        x: &State,
        u_r: f64,
        u_s: f64,
        near: &Anchor,
    ) -> State {
        if LINEAR {
            return self.lin.rhs(x, [u_r - self.eq.U_R, u_s - self.eq.U_S]);
        }
        let trig = near.sin_cos(x[ix::PHI_H]);
        let dx = physics::rhs(&self.p, &self.coefficients, x, u_r, u_s, trig);
        held_at_stops(dx, contact)
    }

    /// Never inlined: only an axis at rest on a stop needs them, and LLVM, which takes libm's
    /// sin and cos for cheap, would otherwise compute them ahead of that test in every event
    /// function evaluation.
    #[inline(never)]
    fn torques(&self, x: &State, u_r: f64, u_s: f64) -> [f64; 2] {
        let trig = physics::SinCos::of(x[ix::PHI_H]);
        let t = physics::axis_torques(&self.p, &self.coefficients, x, u_r, u_s, trig);
        [t.M_H, t.M_V]
    }

    /// The event functions; an event is a sign change of one of them. `LINEAR` is the plant's
    /// `linear`.
    #[inline(always)]
    fn event_values<const LINEAR: bool>(
        &self,
        contact: &[Contact; 2],
        x: &State,
        u_r: f64,
        u_s: f64,
    ) -> [f64; N_EVENTS] {
        let mut g = [-1.0; N_EVENTS];
        if LINEAR {
            return g; // the linear model of Task 9.1 has neither stops nor kinks
        }
        // The torques matter only for an axis at rest on a stop.
        let mut torque = None;
        for (a, axis) in AXES.iter().enumerate() {
            let (lo, hi) = self.limits(a);
            match contact[a] {
                Contact::Free => {
                    g[2 * a] = x[axis.phi] - hi;
                    g[2 * a + 1] = lo - x[axis.phi];
                }
                // Resting on a stop: the event is the torque turning away from it.
                Contact::AtMax => {
                    g[2 * a] = -torque.get_or_insert_with(|| self.torques(x, u_r, u_s))[a]
                }
                Contact::AtMin => {
                    g[2 * a + 1] = torque.get_or_insert_with(|| self.torques(x, u_r, u_s))[a]
                }
            }
        }
        g[4] = x[ix::OMEGA_R];
        g[5] = x[ix::OMEGA_S];
        g
    }

    /// Makes the contact modes consistent with the state at time `t`: an axis at or past a
    /// stop rests there (angle at the limit, velocity 0) while its torque pushes into it, and
    /// leaves when the torque turns away. Reports each change through `events`.
    fn settle(
        &self,
        t: f64,
        contact: &mut [Contact; 2],
        x: &mut State,
        u_r: f64,
        u_s: f64,
        events: &mut dyn FnMut(&str),
    ) {
        if self.linear {
            return;
        }
        for (a, axis) in AXES.iter().enumerate() {
            let (lo, hi) = self.limits(a);
            let before = contact[a];
            if contact[a] == Contact::Free && (x[axis.phi] >= hi || x[axis.phi] <= lo) {
                let at_max = x[axis.phi] >= hi;
                x[axis.phi] = if at_max { hi } else { lo };
                x[axis.omega] = 0.0; // the stop is inelastic
                let torque = self.torques(x, u_r, u_s)[a];
                let pushes_in = if at_max { torque > 0.0 } else { torque < 0.0 };
                if pushes_in {
                    contact[a] = if at_max {
                        Contact::AtMax
                    } else {
                        Contact::AtMin
                    };
                }
                let side = if at_max { "upper" } else { "lower" };
                events(&format!(
                    "t = {t:.9}: {} hits its {side} stop at {} rad{}",
                    axis.name,
                    x[axis.phi],
                    if pushes_in {
                        " and rests there"
                    } else {
                        " and leaves it at once"
                    }
                ));
            } else if before != Contact::Free {
                let torque = self.torques(x, u_r, u_s)[a];
                let leaves = if before == Contact::AtMax {
                    torque < 0.0
                } else {
                    torque > 0.0
                };
                if leaves {
                    contact[a] = Contact::Free;
                    events(&format!(
                        "t = {t:.9}: {} leaves its stop (torque {torque:.6} N m)",
                        axis.name
                    ));
                }
            }
        }
    }

    /// The attitude of `x` with its sin and cos from `near`, as the stages have them.
    #[inline(always)]
    fn attitude(&self, near: &Anchor, x: &State) -> Attitude {
        Attitude::new(&self.p, near.sin_cos(x[ix::PHI_H]))
    }

    /// The derivative at `x` for the saturated voltages `u_r`, `u_s`, from the last doStep's
    /// if that ended here in this contact mode (`near`: the anchor the stages use); None if it
    /// is to be evaluated.
    #[inline(always)]
    fn first_stage(&self, near: &Anchor, u_r: f64, u_s: f64) -> Option<State> {
        let c = self.carried.as_ref()?;
        if !c.holds_at(&self.x, &self.contact) {
            return None;
        }
        let (du_r, du_s) = (u_r - c.u_r, u_s - c.u_s);
        if du_r == 0.0 && du_s == 0.0 {
            return Some(c.dx);
        }
        let change = if self.linear {
            let b = &self.lin.B;
            std::array::from_fn(|i| b[i][0] * du_r + b[i][1] * du_s)
        } else {
            let attitude = if c.near == *near {
                c.attitude
            } else {
                self.attitude(near, &self.x)
            };
            physics::rhs_change(&self.coefficients, &attitude, du_r, du_s)
        };
        let dx: State = std::array::from_fn(|i| c.dx[i] + change[i]);
        Some(held_at_stops(dx, &self.contact))
    }

    /// The integration of [`HeliPlant::integrate`] as a [`Flight`]; where it ended, and the
    /// contact modes there.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fly<const LINEAR: bool>(
        &self,
        t0: f64,
        t_end: f64,
        start: ode::Start<6, Anchor>,
        control: &ode::Control<6>,
        u_r: f64,
        u_s: f64,
        events: &mut dyn FnMut(&str),
    ) -> (
        Result<ode::Integrated<6, Anchor>, ode::Failure<6>>,
        [Contact; 2],
    ) {
        let mut flight = Flight::<LINEAR> {
            plant: self,
            contact: self.contact,
            u_r,
            u_s,
            events,
        };
        let end = ode::integrate(&mut flight, t0, t_end, start, control);
        (end, flight.contact)
    }

    /// Integrates from `t0` to `t_end` with the inputs held; on failure nothing changes.
    #[inline(always)]
    fn integrate(
        &mut self,
        t0: f64,
        t_end: f64,
        rtol: f64,
        events: &mut dyn FnMut(&str),
    ) -> Result<(), StepError> {
        let (u_r, u_s) = self.saturated_inputs();
        let nominal_R = self.eq.omega_R.abs().max(1.0);
        let nominal_S = self.eq.omega_S.abs().max(1.0);
        let control = ode::Control {
            method: method_for(rtol),
            rtol,
            atol: [rtol * nominal_R, rtol, rtol, rtol * nominal_S, rtol, rtol],
            h: self.h_next,
        };
        let near = self.anchor.kept_near(self.x[ix::PHI_H]);
        let derivative = self.first_stage(&near, u_r, u_s);
        let start = ode::Start {
            x: self.x,
            local: near,
            derivative,
        };
        let (end, contact) = if self.linear {
            self.fly::<true>(t0, t_end, start, &control, u_r, u_s, events)
        } else {
            self.fly::<false>(t0, t_end, start, &control, u_r, u_s, events)
        };
        let end = end.map_err(|f| StepError::Discard(f.to_string()))?;
        self.contact = contact;
        self.x = end.x;
        self.h_next = end.h_next;
        self.anchor = end.local;
        self.carried = Some(Carried {
            x: end.x,
            contact: self.contact,
            u_r,
            u_s,
            dx: end.derivative,
            near: end.local,
            attitude: self.attitude(&end.local, &end.x),
        });
        Ok(())
    }

    /// Advances from `t` to `t + h` with the inputs held, at the relative tolerance `rtol`
    /// (default: the parameter `tolerance`), telling `events` of each stop contact; on failure
    /// nothing changes.
    #[inline]
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        rtol: Option<f64>,
        events: &mut dyn FnMut(&str),
    ) -> Result<(), StepError> {
        let rtol = rtol.unwrap_or(self.tolerance).max(1e-13);
        self.integrate_on(self.cpu, t, t + h, rtol, events)
    }

    fmi_model::avx_multiversion! {
        /// [`HeliPlant::integrate`] in the build for `cpu`.
        fn integrate_on(
            &mut self,
            cpu,
            t0: f64,
            t_end: f64,
            rtol: f64,
            events: &mut dyn FnMut(&str),
        ) -> Result<(), StepError> = integrate, portable integrate_portable, avx integrate_avx;
    }

    /// Checks what no single variable's range can express.
    fn check(&self) -> Result<(), ModelError> {
        let p = &self.p;
        let err = |m: String| Err(ModelError(m));
        if p.phi_minH >= p.phi_maxH {
            return err(format!(
                "phi_minH = {} must be less than phi_maxH = {}",
                p.phi_minH, p.phi_maxH
            ));
        }
        if p.phi_minV >= p.phi_maxV {
            return err(format!(
                "phi_minV = {} must be less than phi_maxV = {}",
                p.phi_minV, p.phi_maxV
            ));
        }
        if !(p.phi_minH..=p.phi_maxH).contains(&self.phistart_H) {
            return err(format!(
                "phistart_H = {} is outside the stops [phi_minH, phi_maxH] = [{}, {}]",
                self.phistart_H, p.phi_minH, p.phi_maxH
            ));
        }
        if !(p.phi_minV..=p.phi_maxV).contains(&self.phistart_V) {
            return err(format!(
                "phistart_V = {} is outside the stops [phi_minV, phi_maxV] = [{}, {}]",
                self.phistart_V, p.phi_minV, p.phi_maxV
            ));
        }
        if p.phi_maxH.abs() >= std::f64::consts::FRAC_PI_2
            || p.phi_minH.abs() >= std::f64::consts::FRAC_PI_2
        {
            return err("the stops of the horizontal axis must lie within (-pi/2, pi/2)".into());
        }
        Ok(())
    }
}

impl fmi_model::Model for HeliPlant {
    const INFO: fmi_model::ModelInfo = crate::variables::INFO;

    fn variables() -> &'static [fmi_model::Variable<Self>] {
        crate::variables::VARIABLES
    }

    fn update(&mut self) -> Result<(), ModelError> {
        self.check()?;
        if (self.p, self.linear) != self.carried_params {
            self.carried = None;
        }
        self.carried_params = (self.p, self.linear);
        self.coefficients = Coefficients::new(&self.p);
        self.output_bound = output_bound(&self.p);
        self.eq = physics::equilibrium(&self.p).map_err(ModelError)?;
        self.lin = physics::linear_model(&self.p, &self.eq);
        Ok(())
    }

    fn start(&mut self, _start_time: f64) {
        let (w_R, w_S) = if self.rotors_start_at_equilibrium {
            (self.eq.omega_R, self.eq.omega_S)
        } else {
            (self.omegastart_R, self.omegastart_S)
        };
        self.x = [w_R, self.phistart_H, 0.0, w_S, self.phistart_V, 0.0];
        if self.linear {
            self.x[ix::OMEGA_R] -= self.eq.omega_R;
            self.x[ix::OMEGA_S] -= self.eq.omega_S;
        }
        self.contact = [Contact::Free; 2];
        self.carried = None;
        self.anchor = Anchor::new(self.x[ix::PHI_H]);
        self.h_next = 1e-3;
        self.bridge = Bridge {
            clear_seen: self.clear_error,
            ..Bridge::default()
        };
        let (u_r, u_s) = self.saturated_inputs();
        let (mut contact, mut x) = (self.contact, self.x);
        self.settle(0.0, &mut contact, &mut x, u_r, u_s, &mut |_| {});
        self.contact = contact;
        self.x = x;
    }

    #[inline]
    fn do_step(&mut self, t: f64, h: f64, ctx: &mut StepContext) -> Result<(), StepError> {
        if !self.motor_bridge {
            return self.advance(t, h, ctx.tolerance, ctx.events);
        }
        let before = self.bridge;
        self.clear_bridge(t, ctx.events);
        if let Err(e) = self.advance(t, h, ctx.tolerance, ctx.events) {
            self.bridge = before; // a discarded step changes nothing
            return Err(e);
        }
        self.run_bridge(t + h, h, ctx.events);
        Ok(())
    }

    /// The outputs are the state, the sensor voltages and the currents: within the parameters'
    /// `output_bound` all are finite (a NaN fails the comparison); else each is checked.
    #[inline]
    fn outputs_finite(&self) -> bool {
        let x = self.state();
        if x.iter().all(|v| v.abs() <= self.output_bound) {
            return true;
        }
        self.each_output_finite(&x)
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.x);
        out.extend(self.contact.iter().map(|c| *c as u8 as f64));
        out.push(self.h_next);
        let b = &self.bridge;
        out.extend(b.over);
        out.extend(b.tripped.map(f64::from));
        out.push(f64::from(b.clear_seen));
        out.push(self.anchor.phi());
        match &self.carried {
            Some(c) if c.holds_at(&self.x, &self.contact) => {
                out.extend([1.0, c.u_r, c.u_s]);
                out.extend_from_slice(&c.dx);
            }
            _ => out.extend([0.0; CARRIED_VALUES]),
        }
    }

    const EVENT_INDICATORS: usize = N_EVENTS;

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.state());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.set_state(x.try_into().expect("the layer checks nx"));
    }

    fn derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(&self.state_derivative());
    }

    fn event_indicators(&self, z: &mut [f64]) {
        let (u_r, u_s) = self.saturated_inputs();
        let (contact, x) = (&self.contact, &self.x);
        z.copy_from_slice(&if self.linear {
            self.event_values::<true>(contact, x, u_r, u_s)
        } else {
            self.event_values::<false>(contact, x, u_r, u_s)
        });
    }

    /// The same inelastic contact as in a step: an axis that reached a stop rests there while
    /// its torque pushes into it. The host's event location ends a hair before or after the
    /// crossing; an axis within 1e-9 rad of a stop, moving into it, is taken as there.
    fn event_update(&mut self, t: f64, ctx: &mut StepContext) -> bool {
        let (u_r, u_s) = self.saturated_inputs();
        let (mut contact, mut x) = (self.contact, self.x);
        if !self.linear {
            for (a, axis) in AXES.iter().enumerate() {
                let (lo, hi) = self.limits(a);
                if contact[a] == Contact::Free {
                    if x[axis.phi] > hi - 1e-9 && x[axis.omega] > 0.0 {
                        x[axis.phi] = x[axis.phi].max(hi);
                    } else if x[axis.phi] < lo + 1e-9 && x[axis.omega] < 0.0 {
                        x[axis.phi] = x[axis.phi].min(lo);
                    }
                }
            }
        }
        self.settle(t, &mut contact, &mut x, u_r, u_s, ctx.events);
        let changed = x != self.x;
        self.contact = contact;
        self.x = x;
        changed
    }

    const DIRECTIONAL_DERIVATIVE: bool = true;

    /// Exact: the right-hand side in dual numbers (stops and saturation included).
    fn directional_derivative(
        &self,
        unknowns: &[usize],
        knowns: &[usize],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let (dx, du) = fmi_model::direction::<Self>(knowns, seed, &["U_R", "U_S"])?;
        let dx: State = dx.try_into().expect("six states");
        let (ddx, du_r, du_s) = self.derivative_along(&dx, du[0], du[1]);
        fmi_model::unknowns_along::<Self>(unknowns, out, |u| match u {
            Unknown::Derivative(i) => Some(ddx[i]),
            Unknown::State(i) => Some(dx[i]),
            Unknown::Other("y_H") => Some(self.p.k_messH * dx[ix::PHI_H]),
            Unknown::Other("y_V") => Some(self.p.k_messV * dx[ix::PHI_V]),
            Unknown::Other("i_R") => Some((du_r - self.p.c_GR * dx[ix::OMEGA_R]) / self.p.R_R),
            Unknown::Other("i_S") => Some((du_s - self.p.c_GS * dx[ix::OMEGA_S]) / self.p.R_S),
            Unknown::Other(_) => None,
        })
    }

    fn load_internal(&mut self, data: &[f64]) -> Result<(), ModelError> {
        let bad = |m: &str| ModelError(format!("serialized plant state: {m}"));
        let expected = INTERNAL_VALUES + CARRIED_VALUES;
        if data.len() != expected {
            return Err(bad(&format!(
                "{} internal values, expected {expected}",
                data.len()
            )));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err(bad("non-finite value"));
        }
        let contact = |v: f64| match v {
            0.0 => Ok(Contact::Free),
            1.0 => Ok(Contact::AtMin),
            2.0 => Ok(Contact::AtMax),
            _ => Err(bad("unknown contact mode")),
        };
        if data[8] <= 0.0 {
            return Err(bad("non-positive step size"));
        }
        let x: State = data[..6].try_into().expect("six values");
        let contacts = [contact(data[6])?, contact(data[7])?];
        if !self.linear {
            for (a, axis) in AXES.iter().enumerate() {
                let (lo, hi) = self.limits(a);
                let phi = x[axis.phi];
                let at = match contacts[a] {
                    Contact::Free => (lo..=hi).contains(&phi),
                    Contact::AtMin => phi == lo && x[axis.omega] == 0.0,
                    Contact::AtMax => phi == hi && x[axis.omega] == 0.0,
                };
                if !at {
                    return Err(bad(&format!(
                        "{} = {phi} (rate {}) does not fit its stops [{lo}, {hi}] and contact {:?}",
                        axis.name, x[axis.omega], contacts[a]
                    )));
                }
            }
        }
        let flag = |v: f64| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(bad("a bridge flag is neither 0 nor 1")),
        };
        if data[9] < 0.0 || data[10] < 0.0 {
            return Err(bad("negative overcurrent time"));
        }
        let bridge = Bridge {
            over: [data[9], data[10]],
            tripped: [flag(data[11])?, flag(data[12])?],
            clear_seen: flag(data[13])?,
        };
        let anchor = Anchor::new(data[14]);
        let carried = &data[INTERNAL_VALUES..];
        self.carried = match carried[0] {
            0.0 => None,
            1.0 => Some(Carried {
                x,
                contact: contacts,
                u_r: carried[1],
                u_s: carried[2],
                dx: carried[3..].try_into().expect("six values"),
                near: anchor,
                attitude: self.attitude(&anchor, &x),
            }),
            _ => return Err(bad("the carried derivative's flag is neither 0 nor 1")),
        };
        // The parameters were set before: they are those of the saved state.
        self.carried_params = (self.p, self.linear);
        self.x = x;
        self.contact = contacts;
        self.h_next = data[8];
        self.bridge = bridge;
        self.anchor = anchor;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_model::Model;

    #[test]
    fn outputs_are_finite_exactly_where_every_output_variable_is() {
        let params: [fn(&mut Params); 6] = [
            |_| {},
            |p| p.k_messH = 1e200,
            |p| p.R_R = 1e-300,
            |p| p.c_GS = 1e305,
            |p| (p.u_max_phi, p.c_GR, p.R_R) = (0.0, 0.0, 0.0),
            |p| p.R_S = -2.0,
        ];
        let values = [
            0.0,
            -3.5,
            1e299,
            -1e300,
            1e302,
            1e305,
            1e308,
            -f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut checked = [0, 0];
        for change in params {
            for linear in [false, true] {
                let mut m = HeliPlant {
                    linear,
                    ..HeliPlant::default()
                };
                change(&mut m.p);
                m.output_bound = output_bound(&m.p);
                for i in 0..6 {
                    for &v in &values {
                        m.x = [1.0, 0.1, -0.2, 2.0, 0.3, 0.4];
                        m.x[i] = v;
                        let expected = fmi_model::real_outputs_finite(&m);
                        assert_eq!(m.outputs_finite(), expected, "x = {:?}, {:?}", m.x, m.p);
                        checked[usize::from(expected)] += 1;
                    }
                }
            }
        }
        assert!(checked[0] > 100 && checked[1] > 100, "{checked:?}");
        // Helipar.m's parameters: (u_max_phi + c_GR) / R_R is the largest gain.
        let p = Params::default();
        assert_eq!(output_bound(&p), 1e300 / ((p.u_max_phi + p.c_GR) / p.R_R));
    }

    /// Voltages about the equilibrium's that change every step and push phi_H onto its stops
    /// and off again.
    fn drive(plant: &mut HeliPlant, t: f64) {
        plant.U_R = plant.eq.U_R - 6.0 * (3.0 * t).sin();
        plant.U_S = plant.eq.U_S + 3.0 * (7.0 * t).cos();
    }

    /// The plant stepped 3 s at 1 ms under `drive`'s voltages: the states and contact modes
    /// after each doStep. With `carry` false, each doStep evaluates its first stage.
    fn run(tolerance: f64, carry: bool) -> (Vec<State>, Vec<[Contact; 2]>) {
        let mut plant = HeliPlant {
            tolerance,
            ..HeliPlant::default()
        };
        plant.update().unwrap();
        plant.start(0.0);
        let (mut states, mut contacts) = (Vec::new(), Vec::new());
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            drive(&mut plant, t);
            if !carry {
                plant.carried = None;
            }
            let mut ctx = StepContext {
                tolerance: None,
                events: &mut |_| {},
            };
            plant.do_step(t, 1e-3, &mut ctx).unwrap();
            states.push(plant.state());
            contacts.push(plant.contacts());
        }
        (states, contacts)
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx_build_of_the_steps_gives_the_portable_ones_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx") {
            eprintln!("this CPU has no AVX: only the portable steps run here");
            return;
        }
        for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
            let mut portable = HeliPlant::default();
            portable.update().unwrap();
            portable.start(0.0);
            let mut avx = portable.clone();
            let mut rested = false;
            for k in 0..3000 {
                let t = k as f64 * 1e-3;
                drive(&mut portable, t);
                drive(&mut avx, t);
                portable
                    .integrate(t, t + 1e-3, tolerance, &mut |_| {})
                    .unwrap();
                // SAFETY: the CPU has AVX (tested above).
                unsafe { avx.integrate_avx(t, t + 1e-3, tolerance, &mut |_| {}) }.unwrap();
                let bits = |p: &HeliPlant| p.x.map(f64::to_bits);
                assert_eq!(
                    bits(&avx),
                    bits(&portable),
                    "t = {t}, tolerance {tolerance}"
                );
                assert_eq!(avx.contact, portable.contact);
                rested |= portable.contact != [Contact::Free; 2];
            }
            assert!(rested, "the run rests on a stop too");
        }
    }

    #[test]
    fn an_axis_at_rest_on_its_stop_leaves_it_when_its_torque_turns_with_either_method() {
        // With Dormand-Prince the located root of the torque was exactly 0 here, where the
        // axis does not leave, and the sign change was lost for good.
        for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
            for carry in [true, false] {
                let (_, contacts) = run(tolerance, carry);
                let k = contacts
                    .iter()
                    .position(|c| c[0] == Contact::AtMax)
                    .unwrap();
                let left = k + contacts[k..]
                    .iter()
                    .position(|c| c[0] == Contact::Free)
                    .unwrap();
                assert_eq!((k, left), (803, 1450), "tolerance {tolerance}");
            }
        }
    }

    #[test]
    fn a_do_step_starts_from_the_last_ones_derivative_corrected_for_new_voltages() {
        for tolerance in [DEFAULT_TOLERANCE, 1e-12] {
            let (carried, contacts) = run(tolerance, true);
            let (evaluated, same_contacts) = run(tolerance, false);
            assert_eq!(contacts, same_contacts);
            let mut differ = 0;
            for (a, b) in carried.iter().zip(&evaluated) {
                for i in 0..6 {
                    assert!(
                        (a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0),
                        "{a:?} vs {b:?}"
                    );
                    differ += usize::from(a[i] != b[i]);
                }
            }
            // Rounding only; but there is rounding, so the carried stage was used.
            assert!(differ > 0);
        }
    }
}
