//! The mechanical stops: an axis rests on one or is free; the event functions that locate
//! the contacts, and the inelastic contact itself.

use super::*;

/// Whether an axis rests against one of its mechanical stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    Free = 0,
    AtMin = 1,
    AtMax = 2,
}

/// The two axes, as indices into [`HeliPlant::contact`].
pub(super) const AXES: [Axis; 2] = [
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

pub(super) struct Axis {
    pub(super) name: &'static str,
    pub(super) phi: usize,
    pub(super) omega: usize,
}

/// `dx` with the angle's and the velocity's derivative 0 on each axis at rest on a stop.
#[inline(always)]
pub(super) fn held_at_stops(mut dx: State, contact: &[Contact; 2]) -> State {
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
pub(super) const N_EVENTS: usize = 6;

impl HeliPlant {
    pub(super) fn limits(&self, axis: usize) -> (f64, f64) {
        if axis == 0 {
            (self.p.phi_minH, self.p.phi_maxH)
        } else {
            (self.p.phi_minV, self.p.phi_maxV)
        }
    }

    /// The event functions; an event is a sign change of one of them. `LINEAR` is the plant's
    /// `linear`.
    #[inline(always)]
    pub(super) fn event_values<const LINEAR: bool>(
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
    pub(super) fn settle(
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
}
