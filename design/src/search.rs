//! Tasks 6 and 8: searches over (K, omega_E, alpha) for the specifications of the manual, and
//! the choice among the SISO-feasible designs by the coupled and the nonlinear loop.

#![allow(non_snake_case)] // K and omega_E are the manual's names

use crate::freq::{self, Margins, Nyquist};
use crate::lead::Lead;
use crate::tf::Zpk;
use serde::Serialize;

/// The specification of one loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spec {
    pub crossover_min: f64,
    pub crossover_max: f64,
    pub phase_margin_min: f64,
    pub phase_margin_max: f64,
    /// alpha >= alpha_min, or alpha > alpha_min when `alpha_strict`.
    pub alpha_min: f64,
    pub alpha_strict: bool,
    pub gain_max: f64,
}

/// Task 6.2: crossover <= 5 rad/s, phase margin >= 40 deg, alpha >= 0.1.
pub const PSI_SPEC: Spec = Spec {
    crossover_min: 0.0,
    crossover_max: 5.0,
    phase_margin_min: 40.0,
    phase_margin_max: 180.0,
    alpha_min: 0.1,
    alpha_strict: false,
    gain_max: f64::INFINITY,
};

/// Task 8.2: crossover 2-15 rad/s, phase margin 20-40 deg, alpha > 0.1, K <= 30.
pub const PHI_SPEC: Spec = Spec {
    crossover_min: 2.0,
    crossover_max: 15.0,
    phase_margin_min: 20.0,
    phase_margin_max: 40.0,
    alpha_min: 0.1,
    alpha_strict: true,
    gain_max: 30.0,
};

/// A design of one loop and its SISO figures.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub lead: Lead,
    pub margins: Margins,
    pub nyquist: Nyquist,
    /// The largest real part of the SISO closed-loop poles.
    pub abscissa: f64,
}

impl Spec {
    /// Whether `c` meets the specification and its SISO loop is stable (by Nyquist, and the
    /// closed-loop poles agree).
    pub fn admits(&self, c: &Candidate) -> bool {
        let l = &c.lead;
        let alpha_ok = if self.alpha_strict {
            l.alpha > self.alpha_min
        } else {
            l.alpha >= self.alpha_min
        };
        let (Some(wc), Some(pm)) = (c.margins.crossover, c.margins.phase_margin) else {
            return false;
        };
        alpha_ok
            && l.K <= self.gain_max
            && (self.crossover_min..=self.crossover_max).contains(&wc)
            && (self.phase_margin_min..=self.phase_margin_max).contains(&pm)
            && c.nyquist.stable
            && c.abscissa < 0.0
    }
}

/// The loop L = sign * Gr * G and its figures, margins scanned at `scan` frequencies.
pub fn evaluate(plant: &Zpk, sign: f64, lead: Lead, scan: usize) -> Candidate {
    let l = lead.zpk().series(plant).scaled(sign);
    Candidate {
        lead,
        margins: freq::margins_scanned(&l, scan),
        nyquist: freq::nyquist(&l),
        abscissa: crate::closed_loop::spectral_abscissa(&freq::closed_loop_poles(&l)),
    }
}

/// Frequencies scanned for the margins during a search (100 per decade).
const SCAN: usize = 600;

/// The grid of one search.
#[derive(Debug, Clone, Serialize)]
pub struct Grid {
    pub gains: Vec<f64>,
    pub corners: Vec<f64>,
    pub alphas: Vec<f64>,
}

/// Every design of the grid that meets `spec`, for the loop sign * Gr * plant.
pub fn search(
    plant: &Zpk,
    sign: f64,
    order: u32,
    grid: &Grid,
    spec: &Spec,
) -> (usize, Vec<Candidate>) {
    let mut tried = 0;
    let mut found = Vec::new();
    for &K in &grid.gains {
        for &omega_E in &grid.corners {
            for &alpha in &grid.alphas {
                tried += 1;
                let lead = Lead {
                    K,
                    omega_E,
                    alpha,
                    order,
                };
                // Cheap margins first; the Nyquist count only for those that pass.
                let l = lead.zpk().series(plant).scaled(sign);
                let margins = freq::margins_scanned(&l, SCAN);
                let (Some(wc), Some(pm)) = (margins.crossover, margins.phase_margin) else {
                    continue;
                };
                if !(spec.crossover_min..=spec.crossover_max).contains(&wc)
                    || !(spec.phase_margin_min..=spec.phase_margin_max).contains(&pm)
                {
                    continue;
                }
                let c = evaluate(plant, sign, lead, SCAN);
                if spec.admits(&c) {
                    found.push(c);
                }
            }
        }
    }
    (tried, found)
}

/// The default grids: gains, corner frequencies on log scales, and the alphas of the manual's range.
pub fn psi_grid() -> Grid {
    Grid {
        gains: freq::log_grid(0.1, 20.0, 40),
        corners: freq::log_grid(0.1, 10.0, 33),
        alphas: vec![0.1, 0.12, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5],
    }
}

pub fn phi_grid() -> Grid {
    Grid {
        gains: freq::log_grid(1.0, 30.0, 35),
        corners: freq::log_grid(0.5, 20.0, 33),
        alphas: vec![0.11, 0.12, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5],
    }
}

/// At most `n` candidates spread over the list sorted by `key` (descending).
pub fn spread(
    mut list: Vec<Candidate>,
    n: usize,
    key: impl Fn(&Candidate) -> f64,
) -> Vec<Candidate> {
    list.sort_by(|a, b| key(b).total_cmp(&key(a)));
    if list.len() <= n {
        return list;
    }
    let step = list.len() as f64 / n as f64;
    (0..n)
        .map(|i| list[(i as f64 * step) as usize].clone())
        .collect()
}
