//! The design report: every figure Tasks 4-8 ask for, the chosen design and its verdicts.
#![allow(non_snake_case)]

use anyhow::anyhow;

use crate::closed_loop::{self, NonlinearRun, SIGN_PHI, SIGN_PSI};
use crate::freq::{self, Margins, Nyquist, StepFigures};
use crate::lead::Lead;
use crate::linear::{self, LinearAnalysis};
use crate::search::{self, Candidate, Spec, PHI_SPEC, PSI_SPEC};
use crate::tf::{roots_text, Zpk};
use heli_plant::physics::Params;
use nalgebra::Complex;
use serde::Serialize;
use std::fmt::Write;

fn pairs(v: &[Complex<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|z| [z.re, z.im]).collect()
}

/// One G_ij: as ss2tf gives it and reduced to third order.
#[derive(Debug, Clone, Serialize)]
pub struct TransferEntry {
    pub numerator: Vec<f64>,
    pub denominator: Vec<f64>,
    pub zeros: Vec<[f64; 2]>,
    pub poles: Vec<[f64; 2]>,
    /// The minreal tolerance that leaves third order.
    pub tolerance: Option<f64>,
    pub reduced: Option<Zpk>,
    /// (pole, zero) pairs that the reduction cancelled.
    pub cancelled: Vec<[[f64; 2]; 2]>,
}

/// Task 4/5.
#[derive(Debug, Clone, Serialize)]
pub struct LinearReport {
    pub A: Vec<Vec<f64>>,
    pub B: Vec<Vec<f64>>,
    pub C: Vec<Vec<f64>>,
    pub D: Vec<Vec<f64>>,
    pub jacobian_deviation: f64,
    pub directional_derivative_deviation: f64,
    pub eigenvalues: Vec<[f64; 2]>,
    pub controllability_rank: usize,
    pub controllable: bool,
    pub observability_rank: usize,
    pub observable: bool,
    pub G: Vec<Vec<TransferEntry>>,
    /// The unstable pole that the reduction cancels from G22 (with a zero next to it).
    pub g22_cancelled_unstable_pole: Option<[f64; 2]>,
}

/// One SISO loop of a design.
#[derive(Debug, Clone, Serialize)]
pub struct LoopReport {
    pub lead: Lead,
    /// The compensator's pole -omega_E/alpha (Tasks 6.3).
    pub compensator_pole: f64,
    pub margins: Margins,
    pub nyquist: Nyquist,
    pub closed_loop_poles: Vec<[f64; 2]>,
    pub step: StepFigures,
    /// A unit reference step through the closed loop, against the reference.
    pub reference_step: ReferenceStep,
    /// Task 7: the gain factors around 1 that keep the loop stable.
    pub stable_gain_range: Option<(f64, f64)>,
}

/// A unit reference step through a closed SISO loop T = L/(1 + L): where it settles and what
/// would remove its error. The manual's specifications (crossover, phase margin) say nothing
/// of it, and a loop without an integrator settles at T(0), not at the reference.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceStep {
    /// T(0): where a unit reference step settles.
    pub dc_gain: f64,
    /// 1 - T(0): the steady-state error of a unit reference step.
    pub steady_state_error: f64,
    /// The peak over the reference, (peak - 1) [%] (0 when the response stays below it).
    pub overshoot_over_reference_percent: f64,
    /// 1/T(0): the reference prefilter (a gain on the reference before the controller) that
    /// makes the loop settle at the reference.
    pub prefilter: f64,
}

impl ReferenceStep {
    fn of(response: &[(f64, f64)], dc_gain: f64) -> ReferenceStep {
        let peak = response.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        ReferenceStep {
            dc_gain,
            steady_state_error: 1.0 - dc_gain,
            overshoot_over_reference_percent: ((peak - 1.0) * 100.0).max(0.0),
            prefilter: 1.0 / dc_gain,
        }
    }
}

/// A pair of designs and the three verdicts.
#[derive(Debug, Clone, Serialize)]
pub struct PairReport {
    pub phi: LoopReport,
    pub psi: LoopReport,
    pub siso_specs_met: bool,
    pub coupled_poles: Vec<[f64; 2]>,
    /// The largest real part of the coupled closed-loop poles.
    pub coupled_abscissa: f64,
    pub coupled_stable: bool,
    pub nonlinear: NonlinearRun,
}

/// A search of one axis.
#[derive(Debug, Clone, Serialize)]
pub struct SearchReport {
    pub spec: Spec,
    pub tried: usize,
    pub feasible: usize,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub linear: LinearReport,
    /// Task 8.1: Nyquist of sign_phi * G11 under unity feedback, no controller.
    pub g11_nyquist: Nyquist,
    pub psi_search: SearchReport,
    pub phi_search: SearchReport,
    /// Pairs of SISO-feasible designs checked on the coupled loop, and how many were unstable there.
    pub pairs_checked: usize,
    pub pairs_coupled_unstable: usize,
    /// The design chosen: SISO specifications met, coupled and nonlinear loops stable, with
    /// the largest coupled margin.
    pub chosen: PairReport,
    /// The design with the best SISO phase margins, whatever the coupled loop does.
    pub best_siso_margin: PairReport,
    #[serde(skip)]
    pub plants: (Zpk, Zpk),
}

fn matrix(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn linear_report(a: &LinearAnalysis) -> LinearReport {
    let G = (0..2)
        .map(|i| {
            (0..2)
                .map(|j| {
                    let (num, den) = &a.g[i][j];
                    let full = Zpk::from_tf(num, den);
                    let red = &a.reduced[i][j];
                    TransferEntry {
                        numerator: num.0.clone(),
                        denominator: den.0.clone(),
                        zeros: pairs(&full.zeros),
                        poles: pairs(&full.poles),
                        tolerance: red.as_ref().map(|r| r.tolerance),
                        reduced: red.as_ref().map(|r| r.reduced.clone()),
                        cancelled: red.as_ref().map_or(vec![], |r| {
                            r.cancelled
                                .iter()
                                .map(|c| [[c.pole.re, c.pole.im], [c.zero.re, c.zero.im]])
                                .collect()
                        }),
                    }
                })
                .collect()
        })
        .collect();
    let g22_cancelled_unstable_pole = a.reduced[1][1].as_ref().and_then(|r| {
        r.cancelled
            .iter()
            .find(|c| c.pole.re > 0.0)
            .map(|c| [c.pole.re, c.pole.im])
    });
    LinearReport {
        A: matrix(&a.A),
        B: matrix(&a.B),
        C: matrix(&a.C),
        D: vec![vec![0.0; 2]; 2],
        jacobian_deviation: a.jacobian_deviation,
        directional_derivative_deviation: a.directional_derivative_deviation,
        eigenvalues: pairs(&a.eigenvalues),
        controllability_rank: a.controllability_rank,
        controllable: a.controllability_rank == 6,
        observability_rank: a.observability_rank,
        observable: a.observability_rank == 6,
        G,
        g22_cancelled_unstable_pole,
    }
}

/// The report of one loop sign * Gr * plant.
pub fn loop_report(plant: &Zpk, sign: f64, lead: Lead) -> LoopReport {
    let c = search::evaluate(plant, sign, lead, 6000);
    let l = lead.zpk().series(plant).scaled(sign);
    let (num, den) = l.to_tf();
    let den_cl = den.add(&num);
    let final_value = num.eval(Complex::new(0.0, 0.0)).re / den_cl.eval(Complex::new(0.0, 0.0)).re;
    let response = freq::step_response(&num, &den_cl, 2e-3, 20.0);
    LoopReport {
        lead,
        compensator_pole: -lead.pole_magnitude(),
        margins: c.margins,
        nyquist: c.nyquist,
        closed_loop_poles: pairs(&freq::closed_loop_poles(&l)),
        step: freq::step_figures(&response, final_value),
        reference_step: ReferenceStep::of(&response, final_value),
        stable_gain_range: freq::stable_gain_range(&l),
    }
}

fn pair_report(
    p: &Params,
    a: &LinearAnalysis,
    g11: &Zpk,
    g22: &Zpk,
    phi: Lead,
    psi: Lead,
) -> anyhow::Result<PairReport> {
    let design = closed_loop::controller_design(p, &phi, &psi)?;
    let poles = closed_loop::coupled_poles(&a.A, &a.B, &a.C, &design);
    let abscissa = closed_loop::spectral_abscissa(&poles);
    let (phi_r, psi_r) = (
        loop_report(g11, SIGN_PHI, phi),
        loop_report(g22, SIGN_PSI, psi),
    );
    let siso = PHI_SPEC.admits(&search::evaluate(g11, SIGN_PHI, phi, 6000))
        && PSI_SPEC.admits(&search::evaluate(g22, SIGN_PSI, psi, 6000));
    Ok(PairReport {
        phi: phi_r,
        psi: psi_r,
        siso_specs_met: siso,
        coupled_poles: pairs(&poles),
        coupled_abscissa: abscissa,
        coupled_stable: abscissa < 0.0,
        nonlinear: closed_loop::nonlinear_closed_loop(p, &design, 10f64.to_radians(), 15.0, 1e-3)?,
    })
}

/// Runs the whole workflow for the parameters `p` (Helipar.m's by default).
pub fn design(p: &Params) -> anyhow::Result<Report> {
    design_with_progress(p, &mut |_| {})
}

/// [`design`], telling `progress` each stage as it begins (a few seconds in all).
pub fn design_with_progress(p: &Params, progress: &mut dyn FnMut(&str)) -> anyhow::Result<Report> {
    progress("Tasks 4-5: the linear model, G(s) reduced to third order");
    let a = linear::analyse(p)?;
    let reduced = |i: usize| {
        a.reduced[i][i]
            .as_ref()
            .map(|r| r.reduced.clone())
            .ok_or_else(|| anyhow!("G{0}{0} cannot be reduced to third order", i + 1))
    };
    let (g11, g22) = (reduced(0)?, reduced(1)?);
    progress("Task 6: searching the lead on psi");
    let (psi_tried, psi_ok) = search::search(&g22, SIGN_PSI, 1, &search::psi_grid(), &PSI_SPEC);
    progress("Task 8: searching the double lead on phi");
    let (phi_tried, phi_ok) = search::search(&g11, SIGN_PHI, 2, &search::phi_grid(), &PHI_SPEC);
    if psi_ok.is_empty() || phi_ok.is_empty() {
        return Err(anyhow!(
            "no design meets the specifications ({} for psi, {} for phi)",
            psi_ok.len(),
            phi_ok.len()
        ));
    }
    let pm = |c: &Candidate| c.margins.phase_margin.unwrap_or(0.0);
    let best_psi = psi_ok
        .iter()
        .max_by(|x, y| pm(x).total_cmp(&pm(y)))
        .expect("non-empty")
        .lead;
    let best_phi = phi_ok
        .iter()
        .max_by(|x, y| pm(x).total_cmp(&pm(y)))
        .expect("non-empty")
        .lead;
    // Screen pairs on the coupled loop, then check the most stable ones on the nonlinear loop.
    let wc = |c: &Candidate| c.margins.crossover.unwrap_or(0.0);
    let psis = search::spread(psi_ok.clone(), 30, wc);
    let phis = search::spread(phi_ok.clone(), 30, pm);
    progress("the pairs on the coupled 6-state loop");
    let mut ranked: Vec<(f64, Lead, Lead)> = Vec::new();
    for f in &phis {
        for s in &psis {
            let design = closed_loop::controller_design(p, &f.lead, &s.lead)?;
            let poles = closed_loop::coupled_poles(&a.A, &a.B, &a.C, &design);
            ranked.push((closed_loop::spectral_abscissa(&poles), f.lead, s.lead));
        }
    }
    let pairs_checked = ranked.len();
    let pairs_coupled_unstable = ranked.iter().filter(|r| r.0 >= 0.0).count();
    ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
    progress("the most stable pairs on the nonlinear loop");
    let mut chosen = None;
    for (abscissa, f, s) in ranked.iter().take(40) {
        if *abscissa >= 0.0 {
            break;
        }
        let design = closed_loop::controller_design(p, f, s)?;
        let run = closed_loop::nonlinear_closed_loop(p, &design, 10f64.to_radians(), 15.0, 1e-3)?;
        if run.converged {
            chosen = Some((*f, *s));
            break;
        }
    }
    let (f, s) = chosen.ok_or_else(|| {
        anyhow!("no SISO-feasible pair is stable on both the coupled and the nonlinear loop")
    })?;
    progress("the report of the chosen design and of the best SISO margins");
    Ok(Report {
        linear: linear_report(&a),
        g11_nyquist: freq::nyquist(&g11.scaled(SIGN_PHI)),
        psi_search: SearchReport {
            spec: PSI_SPEC,
            tried: psi_tried,
            feasible: psi_ok.len(),
        },
        phi_search: SearchReport {
            spec: PHI_SPEC,
            tried: phi_tried,
            feasible: phi_ok.len(),
        },
        pairs_checked,
        pairs_coupled_unstable,
        chosen: pair_report(p, &a, &g11, &g22, f, s)?,
        best_siso_margin: pair_report(p, &a, &g11, &g22, best_phi, best_psi)?,
        plants: (g11, g22),
    })
}

fn opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("none".into(), |v| format!("{v:.4} {unit}"))
}

fn loop_text(out: &mut String, name: &str, l: &LoopReport) {
    let d = &l.lead;
    let _ = writeln!(
        out,
        "  {name}: K = {:.4}, omega_E = {:.4} rad/s, alpha = {:.4}; compensator pole {:.4} rad/s",
        d.K, d.omega_E, d.alpha, l.compensator_pole
    );
    let m = &l.margins;
    let _ = writeln!(
        out,
        "    crossover {}, phase margin {}, gain margin {} at {}, delay margin {}",
        opt(m.crossover, "rad/s"),
        opt(m.phase_margin, "deg"),
        opt(m.gain_margin_db, "dB"),
        opt(m.phase_crossover, "rad/s"),
        opt(m.delay_margin, "s")
    );
    let n = &l.nyquist;
    let _ = writeln!(
        out,
        "    Nyquist: P = {}, N = {} (ccw around -1), Z = {} -> {}",
        n.open_loop_unstable_poles,
        n.encirclements_ccw,
        n.closed_loop_unstable_poles,
        if n.stable { "stable" } else { "unstable" }
    );
    let poles: Vec<Complex<f64>> = l
        .closed_loop_poles
        .iter()
        .map(|p| Complex::new(p[0], p[1]))
        .collect();
    let _ = writeln!(out, "    closed-loop poles: {}", roots_text(&poles));
    let s = &l.step;
    let _ = writeln!(
        out,
        "    step: final {:.4}, rise {}, overshoot {:.1} %, settling (2 %) {}",
        s.final_value,
        opt(s.rise_time, "s"),
        s.overshoot_percent,
        opt(s.settling_time, "s")
    );
    let r = &l.reference_step;
    let _ = writeln!(
        out,
        "    reference step: T(0) = {:.4}, so a unit reference settles at {:.4} (steady-state error {:.1} %{}){}",
        r.dc_gain,
        r.dc_gain,
        100.0 * r.steady_state_error,
        if r.overshoot_over_reference_percent > 0.0 {
            format!(", peak {:.1} % over the reference", r.overshoot_over_reference_percent)
        } else {
            String::new()
        },
        if r.steady_state_error.abs() > 0.02 {
            format!(
                "; a prefilter of 1/T(0) = {:.4} on the reference removes the error (HeliController's V_phi or V_psi, 1 by default as in the lab: without it a 10 deg reference settles at {:.1} deg on the linear loop)",
                r.prefilter,
                10.0 * r.dc_gain
            )
        } else {
            String::new()
        }
    );
    if let Some((lo, hi)) = l.stable_gain_range {
        let _ = writeln!(
            out,
            "    stable for gain factors {lo:.4} .. {hi:.4} (scanned 1e-3 .. 1e3)"
        );
    }
}

fn pair_text(out: &mut String, title: &str, p: &PairReport) {
    let _ = writeln!(out, "{title}");
    loop_text(out, "phi (double lead, sign -1)", &p.phi);
    loop_text(out, "psi (lead, sign +1)", &p.psi);
    let n = &p.nonlinear;
    let _ = writeln!(
        out,
        "  verdicts: the SISO specifications of Tasks 6 and 8 (crossover, phase margin, alpha, K; not the steady-state error) {}; coupled 6-state loop {} (largest real part {:.4}); nonlinear loop from phi_H(0) = 10 deg to a reference of 0 {}",
        if p.siso_specs_met { "met" } else { "NOT met" },
        if p.coupled_stable { "stable" } else { "UNSTABLE" },
        p.coupled_abscissa,
        if n.converged { "converges" } else { "does NOT converge" }
    );
    let _ = writeln!(
        out,
        "  nonlinear: final phi_H {:.4} deg, phi_V {:.4} deg, peak requested U_R {:.2} V, U_S {:.2} V (before saturation), saturated {:.3} s, settling of phi_H (0.2 deg) {}, stop reached: {}",
        n.final_phi_H_deg,
        n.final_phi_V_deg,
        n.peak_U_R,
        n.peak_U_S,
        n.time_saturated,
        opt(n.settling_time_phi_H, "s"),
        n.reached_a_stop
    );
}

impl Report {
    /// The report as text for people.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let l = &self.linear;
        let _ = writeln!(
            out,
            "Task 4.1/5: linear model (section 2.1) at the equilibrium"
        );
        for (name, m) in [("A", &l.A[..]), ("B", &l.B[..])] {
            let _ = writeln!(out, "  {name} (rows):");
            for r in m {
                let row: Vec<String> = r.iter().map(|v| format!("{v:12.5}")).collect();
                let _ = writeln!(out, "    {}", row.join(" "));
            }
        }
        let _ = writeln!(
            out,
            "  C = [0 {} 0 0 0 0; 0 0 0 0 {} 0], D = 0",
            l.C[0][1], l.C[1][4]
        );
        let _ = writeln!(
            out,
            "  largest relative deviation from the finite-difference Jacobian: {:.2e}",
            l.jacobian_deviation
        );
        let _ = writeln!(
            out,
            "  largest relative deviation from HeliPlant.fmu's directional derivatives (A, B, C): {:.2e}",
            l.directional_derivative_deviation
        );
        let eig: Vec<Complex<f64>> = l
            .eigenvalues
            .iter()
            .map(|p| Complex::new(p[0], p[1]))
            .collect();
        let _ = writeln!(out, "  eigenvalues: {}", roots_text(&eig));
        let _ = writeln!(
            out,
            "  controllability matrix rank {} of 6: {}; observability matrix rank {} of 6: {}",
            l.controllability_rank,
            if l.controllable {
                "controllable"
            } else {
                "NOT controllable"
            },
            l.observability_rank,
            if l.observable {
                "observable"
            } else {
                "NOT observable"
            }
        );
        let _ = writeln!(
            out,
            "\nTask 4.2: G(s) from ss2tf + reduce.m, reduced to third order by minreal"
        );
        for (i, row) in l.G.iter().enumerate() {
            for (j, g) in row.iter().enumerate() {
                let red = g.reduced.as_ref();
                let _ = writeln!(
                    out,
                    "  G{}{}: order {} -> 3 with tolerance {}: gain {:.4}, zeros [{}], poles [{}]",
                    i + 1,
                    j + 1,
                    g.poles.len(),
                    g.tolerance.map_or("none".into(), |t| format!("{t:.3e}")),
                    red.map_or(0.0, |r| r.k),
                    red.map_or(String::new(), |r| roots_text(&r.zeros)),
                    red.map_or(String::new(), |r| roots_text(&r.poles))
                );
            }
        }
        if let Some(p) = l.g22_cancelled_unstable_pole {
            let _ = writeln!(
                out,
                "  the reduction cancels G22's unstable pole at s = {:.4} (a zero lies next to it)",
                p[0]
            );
        }
        let n = &self.g11_nyquist;
        let _ = writeln!(
            out,
            "\nTask 8.1: Nyquist of -G11 under unity feedback: P = {}, N = {}, Z = {}: {}",
            n.open_loop_unstable_poles,
            n.encirclements_ccw,
            n.closed_loop_unstable_poles,
            if n.stable { "stable" } else { "unstable" }
        );
        let _ = writeln!(
            out,
            "\nTasks 6 and 8: searches: psi {} of {} grid points meet the specification, phi {} of {}",
            self.psi_search.feasible, self.psi_search.tried, self.phi_search.feasible, self.phi_search.tried
        );
        let _ = writeln!(
            out,
            "Coupled check: {} of {} SISO-feasible pairs are UNSTABLE on the coupled 6-state loop\n",
            self.pairs_coupled_unstable, self.pairs_checked
        );
        pair_text(
            &mut out,
            "Chosen design (HeliController's defaults):",
            &self.chosen,
        );
        out.push('\n');
        pair_text(
            &mut out,
            "Design with the best SISO phase margins:",
            &self.best_siso_margin,
        );
        out
    }
}
