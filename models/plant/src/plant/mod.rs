//! The helicopter plant as a model for the FMI layer: parameters, inputs, state, and a step
//! that integrates (1.1)-(1.10) with the mechanical stops located as events.
#![allow(non_snake_case)]

use crate::dual::{Dual, Number};
use crate::ode;
use crate::physics::{self, ix, Attitude, Coefficients, Equilibrium, LinearModel, Params, State};
use crate::trig::Anchor;
use fmi_model::cpu::Cpu;
use fmi_model::{ModelError, StepContext, StepError};

/// `plant.method::<LINEAR>(args)` with the plant's `linear` as the compile-time `LINEAR`, so
/// that the integrator's stages never test it.
macro_rules! for_model {
    ($plant:expr, $method:ident($($arg:expr),* $(,)?)) => {
        if $plant.linear {
            $plant.$method::<true>($($arg),*)
        } else {
            $plant.$method::<false>($($arg),*)
        }
    };
}

mod bridge;
mod carried;
mod contact;
mod flight;
mod model;
mod saved;
#[cfg(test)]
mod tests;

use bridge::*;
use carried::*;
pub use contact::Contact;
use contact::*;
use saved::*;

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
        for_model!(self, derivative(&self.contact, &self.x, u_r, u_s, &near))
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
        for (name, start, stops, (min, max)) in [
            (
                "phistart_H",
                self.phistart_H,
                "phi_minH, phi_maxH",
                (p.phi_minH, p.phi_maxH),
            ),
            (
                "phistart_V",
                self.phistart_V,
                "phi_minV, phi_maxV",
                (p.phi_minV, p.phi_maxV),
            ),
        ] {
            if !(min..=max).contains(&start) {
                return err(start_outside_stops(name, start, stops, min, max));
            }
        }
        if p.phi_maxH.abs() >= std::f64::consts::FRAC_PI_2
            || p.phi_minH.abs() >= std::f64::consts::FRAC_PI_2
        {
            return err("the stops of the horizontal axis must lie within (-pi/2, pi/2)".into());
        }
        Ok(())
    }
}

/// Why a start angle is refused: in rad and deg, with the stops, and what to give instead.
fn start_outside_stops(name: &str, start: f64, stops: &str, min: f64, max: f64) -> String {
    format!(
        "{name} = {start} rad ({:.1} deg) is outside the stops [{stops}] = [{min:.6}, {max:.6}] rad \
         ([{:.1}, {:.1}] deg): give a start angle in rad between them",
        start.to_degrees(),
        min.to_degrees(),
        max.to_degrees()
    )
}
