//! The lab's compensators (2.8) and (2.9) as transfer functions (their state-space form is
//! HeliController's, see `closed_loop::compensators`).
#![allow(non_snake_case)]

use crate::tf::Zpk;
use nalgebra::Complex;
use serde::Serialize;

/// K ((s/omega_E + 1)/(alpha s/omega_E + 1))^order: order 1 is (2.8), order 2 is (2.9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lead {
    pub K: f64,
    pub omega_E: f64,
    pub alpha: f64,
    pub order: u32,
}

impl Lead {
    /// As a transfer function: gain K/alpha^n, zeros -omega_E, poles -omega_E/alpha.
    pub fn zpk(&self) -> Zpk {
        let n = self.order as usize;
        Zpk {
            k: self.K / self.alpha.powi(self.order as i32),
            zeros: vec![Complex::new(-self.omega_E, 0.0); n],
            poles: vec![Complex::new(-self.pole_magnitude(), 0.0); n],
        }
    }

    /// |pole| = omega_E/alpha: the compensator's pole is at -omega_E/alpha (Task 6.3).
    pub fn pole_magnitude(&self) -> f64 {
        self.omega_E / self.alpha
    }
}
