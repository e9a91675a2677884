//! The lab's motor bridge: a motor over i_max for t_trip is switched off until clear_error
//! rises.

use super::*;

/// The motor bridge's state: per motor how long its current has exceeded i_max, and whether it
/// is switched off; and the last value of `clear_error`, for its rising edge.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Bridge {
    pub(super) over: [f64; 2],
    pub(super) tripped: [bool; 2],
    pub(super) clear_seen: bool,
}

impl HeliPlant {
    /// Whether the bridge has switched off the main and the rear motor.
    pub fn tripped(&self) -> [bool; 2] {
        self.bridge.tripped
    }

    /// The bridge at a communication point: a rising edge of clear_error switches the motors
    /// on again; a motor whose current has exceeded i_max for t_trip is switched off.
    pub(super) fn run_bridge(&mut self, t: f64, h: f64, events: &mut dyn FnMut(&str)) {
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
    pub(super) fn clear_bridge(&mut self, t: f64, events: &mut dyn FnMut(&str)) {
        if self.clear_error && !self.bridge.clear_seen && self.bridge.tripped != [false; 2] {
            events(&format!("t = {t:.9}: Clear Error: the motors are on again"));
            self.bridge.tripped = [false; 2];
            self.bridge.over = [0.0; 2];
        }
        self.bridge.clear_seen = self.clear_error;
    }
}
