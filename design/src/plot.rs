//! SVG plots of the design: Bode diagrams (Task 6.1/6.2/7), Nyquist (Task 8.1), step responses.

use anyhow::anyhow;

use crate::freq;
use crate::report::Report;
use crate::tf::Zpk;
use nalgebra::Complex;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type Series<'a> = (&'a str, Vec<(f64, f64)>, RGBColor);

fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    log_x: bool,
    legend: SeriesLabelPosition,
    series: &[Series],
) -> anyhow::Result<()> {
    let all = series.iter().flat_map(|s| s.1.iter());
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

/// Writes bode_psi_magnitude.svg, bode_psi_phase.svg, nyquist_phi.svg, steps.svg and
/// compensator_steps.svg into `dir`.
pub fn write_plots(r: &Report, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow!("cannot create {}: {e}", dir.display()))?;
    let (g11, g22) = &r.plants;
    let grid = freq::log_grid(1e-2, 1e2, 400);
    let gr_psi = r.chosen.psi.lead.zpk();
    let loop_psi = gr_psi.series(g22);
    let bode = |g: &Zpk| freq::bode(g, &grid);
    let (b_g, b_c, b_l) = (bode(g22), bode(&gr_psi), bode(&loop_psi));
    let mag = |b: &[freq::BodePoint]| b.iter().map(|p| (p.w, p.magnitude_db)).collect::<Vec<_>>();
    let ph = |b: &[freq::BodePoint]| b.iter().map(|p| (p.w, p.phase_deg)).collect::<Vec<_>>();
    let mut written = vec![];
    let p = dir.join("bode_psi_magnitude.svg");
    lines(
        &p,
        "Bode magnitude: G22, Gr_psi, loop",
        "omega [rad/s]",
        "|G| [dB]",
        true,
        SeriesLabelPosition::LowerLeft,
        &[
            ("G22", mag(&b_g), BLUE),
            ("Gr_psi", mag(&b_c), GREEN),
            ("Gr_psi*G22", mag(&b_l), RED),
        ],
    )?;
    written.push(p);
    let p = dir.join("bode_psi_phase.svg");
    lines(
        &p,
        "Bode phase: G22, Gr_psi, loop",
        "omega [rad/s]",
        "arg G [deg]",
        true,
        SeriesLabelPosition::LowerLeft,
        &[
            ("G22", ph(&b_g), BLUE),
            ("Gr_psi", ph(&b_c), GREEN),
            ("Gr_psi*G22", ph(&b_l), RED),
        ],
    )?;
    written.push(p);
    // Nyquist of -G11 and of the chosen phi loop, for w > 0 and its mirror.
    let ny = |g: &Zpk| {
        let w = freq::log_grid(1e-3, 1e3, 2000);
        let mut pts: Vec<(f64, f64)> = w
            .iter()
            .rev()
            .map(|&w| g.eval(Complex::new(0.0, -w)))
            .map(|z| (z.re, z.im))
            .collect();
        pts.extend(
            w.iter()
                .map(|&w| g.eval(Complex::new(0.0, w)))
                .map(|z| (z.re, z.im)),
        );
        pts
    };
    let l_phi = r.chosen.phi.lead.zpk().series(g11).scaled(-1.0);
    let mut clip = ny(&l_phi);
    clip.retain(|p| p.0.abs() < 20.0 && p.1.abs() < 20.0);
    let p = dir.join("nyquist_phi.svg");
    lines(
        &p,
        "Nyquist: -G11 and -Gr_phi*G11 (unity feedback; -1 marked)",
        "Re",
        "Im",
        false,
        SeriesLabelPosition::UpperLeft,
        &[
            ("-G11", ny(&g11.scaled(-1.0)), BLUE),
            ("-Gr_phi*G11", clip, RED),
            ("-1", vec![(-1.05, 0.0), (-0.95, 0.0)], BLACK),
        ],
    )?;
    written.push(p);
    // Closed-loop step responses of both SISO loops.
    let step = |l: &Zpk| {
        let (num, den) = l.to_tf();
        freq::step_response(&num, &den.add(&num), 5e-3, 10.0)
    };
    let p = dir.join("steps.svg");
    lines(
        &p,
        "Closed-loop step responses (SISO)",
        "t [s]",
        "y",
        false,
        SeriesLabelPosition::LowerRight,
        &[
            ("phi loop", step(&l_phi), RED),
            ("psi loop", step(&loop_psi), BLUE),
        ],
    )?;
    written.push(p);
    // Task 6.4: the compensators' own step responses.
    let own = |g: &Zpk| {
        let (num, den) = g.to_tf();
        freq::step_response(&num, &den, 1e-3, 3.0)
    };
    let p = dir.join("compensator_steps.svg");
    lines(
        &p,
        "Step responses of the compensators Gr_phi (2.9) and Gr_psi (2.8)",
        "t [s]",
        "u",
        false,
        SeriesLabelPosition::UpperRight,
        &[
            ("Gr_phi", own(&r.chosen.phi.lead.zpk()), RED),
            ("Gr_psi", own(&gr_psi), BLUE),
        ],
    )?;
    written.push(p);
    Ok(written)
}
