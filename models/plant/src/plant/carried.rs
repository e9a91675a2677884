//! The derivative carried from the end of one doStep to the start of the next.

use super::*;

/// The derivative at the end of a doStep and what it holds for: that state and contact mode,
/// those saturated voltages, the current parameters (a change of one clears it). The next
/// doStep starts from it, corrected for its voltages ([`physics::rhs_change`]), instead of
/// evaluating the right-hand side once more: one stage in five of Runge-Kutta 4(3) at one step
/// per doStep. Saved with the FMU state, so that a restored state continues bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Carried {
    pub(super) x: State,
    pub(super) contact: [Contact; 2],
    pub(super) u_r: f64,
    pub(super) u_s: f64,
    pub(super) dx: State,
    /// The anchor the next doStep starts from, and the attitude of `x` by it: the voltage
    /// correction's, computed where a doStep ends so that the next one does not wait for them.
    pub(super) near: Anchor,
    pub(super) attitude: Attitude,
}

impl Carried {
    /// Whether it is of this state (bit for bit) and contact mode.
    #[inline]
    pub(super) fn holds_at(&self, x: &State, contact: &[Contact; 2]) -> bool {
        self.x
            .iter()
            .zip(x)
            .all(|(a, b)| a.to_bits() == b.to_bits())
            && self.contact == *contact
    }
}

impl HeliPlant {
    /// The attitude of `x` with its sin and cos from `near`, as the stages have them.
    #[inline(always)]
    pub(super) fn attitude(&self, near: &Anchor, x: &State) -> Attitude {
        Attitude::new(&self.p, near.sin_cos(x[ix::PHI_H]))
    }

    /// The derivative at `x` for the saturated voltages `u_r`, `u_s`, from the last doStep's
    /// if that ended here in this contact mode (`near`: the anchor the stages use); None if it
    /// is to be evaluated.
    #[inline(always)]
    pub(super) fn first_stage(&self, near: &Anchor, u_r: f64, u_s: f64) -> Option<State> {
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
}
