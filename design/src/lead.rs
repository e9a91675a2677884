//! The lab's compensators (2.8) and (2.9) as transfer functions and as state-space systems.
#![allow(non_snake_case)]

use crate::tf::Zpk;
use nalgebra::{Complex, DMatrix};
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

    /// A state-space realization (A, B, C, D) of the compensator: identical first-order
    /// sections in cascade.
    pub fn state_space(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, f64) {
        let n = self.order as usize;
        let a = -self.pole_magnitude();
        let c = self.omega_E * (self.alpha - 1.0) / (self.alpha * self.alpha);
        let d = 1.0 / self.alpha;
        // Section i: x_i' = a x_i + v_{i-1}, v_i = c x_i + d v_{i-1}, v_0 = e.
        let mut A = DMatrix::<f64>::zeros(n, n);
        let mut B = DMatrix::<f64>::zeros(n, 1);
        let mut C = DMatrix::<f64>::zeros(1, n);
        // v_i = sum_k cv[i][k] x_k + dv[i] e
        let mut cv = vec![0.0; n];
        let mut dv = 1.0;
        for i in 0..n {
            A[(i, i)] = a;
            for k in 0..n {
                A[(i, k)] += cv[k];
            }
            B[(i, 0)] = dv;
            let mut next = vec![0.0; n];
            for k in 0..n {
                next[k] = d * cv[k];
            }
            next[i] += c;
            cv = next;
            dv *= d;
        }
        for k in 0..n {
            C[(0, k)] = self.K * cv[k];
        }
        (A, B, C, self.K * dv)
    }
}
