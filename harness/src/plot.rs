//! An SVG of the recorded signals: one panel per unit, time on the x axis.

use crate::results::Run;
use anyhow::anyhow;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

const COLORS: [RGBColor; 6] = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];

/// Plots every column of `run`, grouped into panels by `units[i]` (the unit of column i).
pub fn write_svg(run: &Run, units: &[String], title: &str, path: &Path) -> anyhow::Result<()> {
    let mut panels: Vec<(String, Vec<usize>)> = Vec::new();
    // String columns ("text") have no curve.
    for (i, u) in units.iter().enumerate().filter(|(_, u)| *u != "text") {
        match panels.iter_mut().find(|(pu, _)| pu == u) {
            Some((_, cols)) => cols.push(i),
            None => panels.push((u.clone(), vec![i])),
        }
    }
    let mut svg = String::new();
    draw(run, &panels, title, &mut svg)?;
    crate::results::write_atomically(path, |w| w.write_all(svg.as_bytes()))
}

/// Draws the panels into `svg`.
fn draw(
    run: &Run,
    panels: &[(String, Vec<usize>)],
    title: &str,
    svg: &mut String,
) -> anyhow::Result<()> {
    let t = run.times();
    let root =
        SVGBackend::with_string(svg, (1000, 300 * panels.len().max(1) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(anyhow::Error::from)?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(anyhow::Error::from)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let err = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow!(e.to_string());
    for ((unit, cols), area) in panels.iter().zip(areas) {
        let series: Vec<Vec<f64>> = cols
            .iter()
            .map(|&c| run.column(&run.columns[c]).expect("own column"))
            .collect();
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for y in series.iter().flatten().filter(|v| v.is_finite()) {
            lo = lo.min(*y);
            hi = hi.max(*y);
        }
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(t[0]..*t.last().expect("rows"), (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(if unit.is_empty() {
                "1".to_string()
            } else {
                format!("[{unit}]")
            })
            .draw()
            .map_err(err)?;
        for (k, (&c, y)) in cols.iter().zip(&series).enumerate() {
            let color = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(y.iter().copied()),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(run.columns[c].clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(anyhow::Error::from)
}
