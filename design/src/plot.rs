//! SVG plots of the design: Bode diagrams (Task 6.1/6.2/7), Nyquist (Task 8.1), step responses.

use anyhow::anyhow;

use crate::freq;
use crate::report::Report;
use crate::tf::Zpk;
use nalgebra::Complex;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type Series<'a> = (&'a str, Vec<(f64, f64)>, RGBColor);

/// A dashed line that marks a figure (a crossover, a margin, a reference, a band), named in
/// the legend with its value.
struct Mark {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
}

fn mark(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Mark {
    Mark {
        label: label.into(),
        points,
        color,
    }
}

/// Draws `series` and `marks` into an SVG at `path`.
#[allow(clippy::too_many_arguments)]
fn marked(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    log_x: bool,
    legend: SeriesLabelPosition,
    series: &[Series],
    marks: &[Mark],
) -> anyhow::Result<()> {
    let all = series
        .iter()
        .flat_map(|s| s.1.iter())
        .chain(marks.iter().flat_map(|m| m.points.iter()));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let pad = 0.05 * (y1 - y0).max(1e-9);
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(anyhow::Error::from)?;
    let err = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow!(e.to_string());
    let mut b = ChartBuilder::on(&root);
    b.caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60);
    let y = (y0 - pad)..(y1 + pad);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw()
                .map_err(err)?;
            for (name, pts, color) in series {
                let c = *color;
                chart
                    .draw_series(LineSeries::new(
                        pts.iter()
                            .copied()
                            .filter(|p| p.0.is_finite() && p.1.is_finite()),
                        c.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label(*name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            for m in marks {
                let c = m.color;
                let mut labelled = false;
                for pair in m.points.chunks(2).filter(|p| p.len() == 2) {
                    let series = chart
                        .draw_series(DashedLineSeries::new(
                            pair.iter().copied(),
                            6,
                            4,
                            c.stroke_width(1),
                        ))
                        .map_err(err)?;
                    if !labelled {
                        series.label(m.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(1))
                        });
                        labelled = true;
                    }
                }
            }
            chart
                .configure_series_labels()
                .position(legend.clone())
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }};
    }
    if log_x {
        draw!(b.build_cartesian_2d((x0..x1).log_scale(), y).map_err(err)?);
    } else {
        draw!(b.build_cartesian_2d(x0..x1, y).map_err(err)?);
    }
    root.present().map_err(anyhow::Error::from)
}

/// The y span of `points` (the finite ones).
fn span(points: &[(f64, f64)]) -> (f64, f64) {
    points
        .iter()
        .map(|p| p.1)
        .filter(|y| y.is_finite())
        .fold((f64::MAX, f64::MIN), |(lo, hi), y| (lo.min(y), hi.max(y)))
}

/// The Bode diagrams (magnitude, phase) of one loop: the plant, the compensator and the loop,
/// with the loop's crossover, phase margin and gain margin marked.
#[allow(clippy::too_many_arguments)]
fn bode_plots(
    dir: &Path,
    axis: &str,
    plant_name: &str,
    plant: &Zpk,
    compensator_name: &str,
    compensator: &Zpk,
    open_loop: &Zpk,
    margins: &freq::Margins,
) -> anyhow::Result<Vec<PathBuf>> {
    let grid = freq::log_grid(1e-2, 1e2, 400);
    let (b_g, b_c, b_l) = (
        freq::bode(plant, &grid),
        freq::bode(compensator, &grid),
        freq::bode(open_loop, &grid),
    );
    let mag = |b: &[freq::BodePoint]| b.iter().map(|p| (p.w, p.magnitude_db)).collect::<Vec<_>>();
    let ph = |b: &[freq::BodePoint]| b.iter().map(|p| (p.w, p.phase_deg)).collect::<Vec<_>>();
    let loop_name = format!("{compensator_name}*{plant_name}");
    let (mags, phases) = (
        [mag(&b_g), mag(&b_c), mag(&b_l)],
        [ph(&b_g), ph(&b_c), ph(&b_l)],
    );
    let (m_lo, m_hi) = span(&mags.concat());
    let (p_lo, p_hi) = span(&phases.concat());
    let (w0, w1) = (grid[0], grid[grid.len() - 1]);
    let mut mag_marks = vec![mark("0 dB", vec![(w0, 0.0), (w1, 0.0)], BLACK)];
    let mut phase_marks = Vec::new();
    // The loop's phase where it is drawn (its branch of -180 deg + k 360 deg).
    let loop_phase = |w: f64| {
        let at = b_l
            .iter()
            .min_by(|a, b| {
                (a.w.ln() - w.ln())
                    .abs()
                    .total_cmp(&(b.w.ln() - w.ln()).abs())
            })
            .map_or(0.0, |p| p.phase_deg);
        let minus_180 = -180.0 + 360.0 * ((at + 180.0) / 360.0).round();
        (at, minus_180)
    };
    if let (Some(wc), Some(pm)) = (margins.crossover, margins.phase_margin) {
        let (at, minus_180) = loop_phase(wc);
        mag_marks.push(mark(
            format!("crossover {wc:.3} rad/s"),
            vec![(wc, m_lo), (wc, m_hi)],
            RED,
        ));
        phase_marks.push(mark(
            format!("{minus_180:.0} deg"),
            vec![(w0, minus_180), (w1, minus_180)],
            BLACK,
        ));
        phase_marks.push(mark(
            format!("phase margin {pm:.1} deg at {wc:.3} rad/s"),
            vec![
                (wc, minus_180),
                (wc, at),
                (wc, p_hi.max(at)),
                (wc, p_lo.min(minus_180)),
            ],
            RED,
        ));
    }
    if let (Some(wp), Some(gm)) = (margins.phase_crossover, margins.gain_margin_db) {
        mag_marks.push(mark(
            format!("gain margin {gm:.1} dB at {wp:.3} rad/s"),
            vec![(wp, 0.0), (wp, -gm)],
            MAGENTA,
        ));
    }
    let names = [plant_name, compensator_name, loop_name.as_str()];
    let colors = [BLUE, GREEN, RED];
    let mut written = Vec::new();
    for (what, curves, marks, y_label) in [
        ("magnitude", &mags, &mag_marks, "|G| [dB]"),
        ("phase", &phases, &phase_marks, "arg G [deg]"),
    ] {
        let series: Vec<Series> = names
            .iter()
            .zip(curves.iter())
            .zip(colors)
            .map(|((n, c), color)| (*n, c.clone(), color))
            .collect();
        let p = dir.join(format!("bode_{axis}_{what}.svg"));
        marked(
            &p,
            &format!("Bode {what}: {}", names.join(", ")),
            "omega [rad/s]",
            y_label,
            true,
            SeriesLabelPosition::LowerLeft,
            &series,
            marks,
        )?;
        written.push(p);
    }
    Ok(written)
}

/// The Nyquist curves of `loops` (omega from -inf to inf) with arrows in the direction of
/// rising omega on the omega > 0 branch and the critical point -1 marked.
fn nyquist_plot(path: &Path, title: &str, loops: &[(&str, &Zpk, RGBColor)]) -> anyhow::Result<()> {
    let w = freq::log_grid(1e-3, 1e3, 2000);
    // Per loop, the omega < 0 branch (the mirror) and the omega > 0 branch.
    type Branches = (Vec<(f64, f64)>, Vec<(f64, f64)>);
    let curves: Vec<Branches> = loops
        .iter()
        .map(|(_, g, _)| {
            let point = |w: f64| {
                let z = g.eval(Complex::new(0.0, w));
                (z.re, z.im)
            };
            let positive: Vec<(f64, f64)> = w.iter().map(|&w| point(w)).collect();
            let negative: Vec<(f64, f64)> = w.iter().rev().map(|&w| point(-w)).collect();
            (negative, positive)
        })
        .collect();
    // The view: the curves near the critical point (a curve far out is cut at 20).
    let keep = |p: &&(f64, f64)| p.0.abs() < 20.0 && p.1.abs() < 20.0;
    let (mut x0, mut x1, mut y0, mut y1) = (-1.5f64, 0.5f64, -1.0f64, 1.0f64);
    for (n, pz) in &curves {
        for p in n.iter().chain(pz).filter(keep) {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(anyhow::Error::from)?;
    let err = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow!(e.to_string());
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Re")
        .y_desc("Im")
        .draw()
        .map_err(err)?;
    for ((name, _, color), (negative, positive)) in loops.iter().zip(&curves) {
        let c = *color;
        let inside = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
            pts.iter().copied().filter(|p| keep(&p)).collect()
        };
        chart
            .draw_series(LineSeries::new(inside(positive), c.stroke_width(2)))
            .map_err(err)?
            .label(format!("{name} (omega > 0; arrows: omega rising)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                inside(negative),
                5,
                3,
                c.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("{name} (omega < 0, the mirror)"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(1)));
        // Arrowheads along the omega > 0 branch, drawn in pixels so that they keep their shape.
        // Spaced evenly along the drawn length, not by omega (most of the grid is near 0).
        let shown = inside(positive);
        let pixels: Vec<(i32, i32)> = shown.iter().map(|p| chart.backend_coord(p)).collect();
        let mut along = vec![0.0f64];
        for w in pixels.windows(2) {
            let d = ((w[1].0 - w[0].0) as f64).hypot((w[1].1 - w[0].1) as f64);
            along.push(along.last().expect("non-empty") + d);
        }
        let total = *along.last().expect("non-empty");
        for k in 1..6 {
            let i = along.partition_point(|&a| a < total * k as f64 / 6.0);
            if i + 1 >= shown.len() {
                continue;
            }
            let (a, b) = (
                chart.backend_coord(&shown[i]),
                chart.backend_coord(&shown[i + 1]),
            );
            let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
            let len = dx.hypot(dy);
            if len < 1e-9 {
                continue;
            }
            let (ux, uy) = (dx / len, dy / len);
            let tip = (a.0 as f64, a.1 as f64);
            let wing = |side: f64| {
                (
                    (tip.0 - 10.0 * ux + side * 5.0 * uy) as i32,
                    (tip.1 - 10.0 * uy - side * 5.0 * ux) as i32,
                )
            };
            root.draw(&Polygon::new(
                vec![(tip.0 as i32, tip.1 as i32), wing(1.0), wing(-1.0)],
                c.filled(),
            ))
            .map_err(err)?;
        }
    }
    chart
        .draw_series(std::iter::once(Cross::new(
            (-1.0, 0.0),
            7,
            BLACK.stroke_width(2),
        )))
        .map_err(err)?
        .label("the critical point -1")
        .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(anyhow::Error::from)
}

/// Writes into `dir` the Bode diagrams of both loops (bode_phi_*.svg, bode_psi_*.svg) with
/// their margins, the Nyquist diagram of the phi axis (nyquist_phi.svg), the closed loops'
/// reference steps with the reference, its 2 % band and the phi loop with a prefilter
/// (steps.svg), and the compensators' steps (compensator_steps.svg).
pub fn write_plots(r: &Report, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow!("cannot create {}: {e}", dir.display()))?;
    let (g11, g22) = &r.plants;
    let gr_psi = r.chosen.psi.lead.zpk();
    let gr_phi = r.chosen.phi.lead.zpk();
    let loop_psi = gr_psi.series(g22);
    let l_phi = gr_phi.series(g11).scaled(-1.0);
    let mut written = bode_plots(
        dir,
        "phi",
        "-G11",
        &g11.scaled(-1.0),
        "Gr_phi",
        &gr_phi,
        &l_phi,
        &r.chosen.phi.margins,
    )?;
    written.extend(bode_plots(
        dir,
        "psi",
        "G22",
        g22,
        "Gr_psi",
        &gr_psi,
        &loop_psi,
        &r.chosen.psi.margins,
    )?);
    let p = dir.join("nyquist_phi.svg");
    nyquist_plot(
        &p,
        "Nyquist: -G11 and -Gr_phi*G11 (unity feedback)",
        &[
            ("-G11", &g11.scaled(-1.0), BLUE),
            ("-Gr_phi*G11", &l_phi, RED),
        ],
    )?;
    written.push(p);
    // Closed-loop reference steps of both SISO loops, against the reference.
    let step = |l: &Zpk| {
        let (num, den) = l.to_tf();
        freq::step_response(&num, &den.add(&num), 5e-3, 10.0)
    };
    let (phi_step, psi_step) = (step(&l_phi), step(&loop_psi));
    let pre = r.chosen.phi.reference_step.prefilter;
    let prefiltered: Vec<(f64, f64)> = phi_step.iter().map(|&(t, y)| (t, pre * y)).collect();
    let p = dir.join("steps.svg");
    let t1 = 10.0;
    marked(
        &p,
        "Closed-loop reference steps (SISO): where each settles against the reference",
        "t [s]",
        "y for a unit reference",
        false,
        SeriesLabelPosition::UpperRight,
        &[
            (
                &format!(
                    "phi loop: settles at T(0) = {:.3}",
                    r.chosen.phi.reference_step.dc_gain
                ),
                phi_step,
                RED,
            ),
            (
                &format!("phi loop with a prefilter 1/T(0) = {pre:.3}"),
                prefiltered,
                MAGENTA,
            ),
            (
                &format!(
                    "psi loop: settles at T(0) = {:.3}",
                    r.chosen.psi.reference_step.dc_gain
                ),
                psi_step,
                BLUE,
            ),
        ],
        &[
            mark("the reference", vec![(0.0, 1.0), (t1, 1.0)], BLACK),
            mark(
                "2 % band around the reference",
                vec![(0.0, 0.98), (t1, 0.98), (0.0, 1.02), (t1, 1.02)],
                GREEN,
            ),
        ],
    )?;
    written.push(p);
    // Task 6.4: the compensators' own step responses.
    let own = |g: &Zpk| {
        let (num, den) = g.to_tf();
        freq::step_response(&num, &den, 1e-3, 3.0)
    };
    let p = dir.join("compensator_steps.svg");
    marked(
        &p,
        "Step responses of the compensators Gr_phi (2.9) and Gr_psi (2.8)",
        "t [s]",
        "u",
        false,
        SeriesLabelPosition::UpperRight,
        &[
            ("Gr_phi", own(&gr_phi), RED),
            ("Gr_psi", own(&gr_psi), BLUE),
        ],
        &[],
    )?;
    written.push(p);
    Ok(written)
}
