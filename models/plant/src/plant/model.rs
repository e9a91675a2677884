//! HeliPlant as an FMI model: its parameters' checks, start, doStep, outputs, model exchange,
//! directional derivatives and saved state.

use super::*;
use fmi_model::Unknown;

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
        let carried = match &self.carried {
            Some(c) if c.holds_at(&self.x, &self.contact) => Some((c.u_r, c.u_s, c.dx)),
            _ => None,
        };
        Saved {
            x: self.x,
            contact: self.contact,
            h_next: self.h_next,
            bridge: self.bridge,
            anchor: self.anchor.phi(),
            carried,
        }
        .write(out);
    }

    const EVENT_INDICATORS: usize = N_EVENTS;

    /// FMI 3.0's variables of the event indicators: per axis its upper and its lower stop
    /// (the distance to it in flight, the torque into it at rest), then the rotor speeds,
    /// whose sign switches the friction.
    const EVENT_INDICATOR_NAMES: &'static [&'static str] = &[
        "z_phi_H_max",
        "z_phi_H_min",
        "z_phi_V_max",
        "z_phi_V_min",
        "z_omega_R",
        "z_omega_S",
    ];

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
        z.copy_from_slice(&for_model!(self, event_values(contact, x, u_r, u_s)));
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
        let saved = Saved::read(data).map_err(|m| bad(&m))?;
        let (x, contacts) = (saved.x, saved.contact);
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
        let anchor = Anchor::new(saved.anchor);
        self.carried = saved.carried.map(|(u_r, u_s, dx)| Carried {
            x,
            contact: contacts,
            u_r,
            u_s,
            dx,
            near: anchor,
            attitude: self.attitude(&anchor, &x),
        });
        // The parameters were set before: they are those of the saved state.
        self.carried_params = (self.p, self.linear);
        self.x = x;
        self.contact = contacts;
        self.h_next = saved.h_next;
        self.bridge = saved.bridge;
        self.anchor = anchor;
        Ok(())
    }
}
