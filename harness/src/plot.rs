//! An SVG of the recorded signals: one panel per unit (angles in degrees), time on the x
//! axis, the limits drawn, the legend beside the curves.

use crate::results::Run;
use anyhow::anyhow;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

const COLORS: [RGBColor; 6] = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];

/// The plot's width in pixels, and so the columns a curve can have.
const PIXEL_COLUMNS: usize = 1000;

/// The points of the curve (t, y) as drawn in `columns` pixel columns: all of them when they
/// are few; else, per column, the first, the smallest, the largest and the last point, in time
/// order, so that the drawn curve looks the same (every peak stays) and the SVG stays small
/// whatever the number of rows.
pub fn decimated(t: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    if t.len() <= 4 * columns || t.len() < 2 {
        return t.iter().copied().zip(y.iter().copied()).collect();
    }
    let (t0, span) = (t[0], t[t.len() - 1] - t[0]);
    let column = |x: f64| (((x - t0) / span) * columns as f64).min(columns as f64 - 1.0) as usize;
    let mut out = Vec::with_capacity(4 * columns);
    let mut start = 0;
    while start < t.len() {
        let c = column(t[start]);
        let mut end = start;
        while end < t.len() && column(t[end]) == c {
            end += 1;
        }
        let range = start..end;
        let by = |a: &usize, b: &usize| y[*a].total_cmp(&y[*b]);
        let lo = range.clone().min_by(by).expect("non-empty");
        let hi = range.clone().max_by(by).expect("non-empty");
        let mut keep = [start, lo, hi, end - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for i in keep {
            if i != last {
                out.push((t[i], y[i]));
                last = i;
            }
        }
        start = end;
    }
    out
}

/// Of `points`, those that change the drawn line at the pixels `pixel` maps them to: a point on
/// the pixel of the last point kept, or inside a run along one pixel row (time only grows),
/// adds nothing to the line (flat stretches, a constant reference, a flag that stays false);
/// the first and the last point, and every point with a non-finite value, are kept.
pub fn visible(
    points: &[(f64, f64)],
    pixel: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<(f64, f64)> {
    let Some(last) = points.len().checked_sub(1) else {
        return Vec::new();
    };
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut kept = vec![points[0]];
    let mut kept_pixel = finite(&points[0]).then(|| pixel(&points[0]));
    for i in 1..last {
        let (p, next) = (points[i], points[i + 1]);
        if let (Some(k), true, true) = (kept_pixel, finite(&p), finite(&next)) {
            let (at, then) = (pixel(&p), pixel(&next));
            if at == k || (at.1 == k.1 && then.1 == at.1) {
                continue;
            }
        }
        kept.push(p);
        kept_pixel = finite(&p).then(|| pixel(&p));
    }
    if last > 0 {
        kept.push(points[last]);
    }
    kept
}

/// How a unit is shown: angles in degrees (the lab speaks degrees), the rest as they are; the
/// factor from the unit to the one shown.
pub fn shown_unit(unit: &str) -> (f64, String) {
    match unit {
        "rad" => (180.0 / std::f64::consts::PI, "deg".into()),
        u => (1.0, u.into()),
    }
}

/// `x` with at most three decimals and no trailing zeros.
pub fn short(x: f64) -> String {
    let text = format!("{x:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// A limit a signal should stay within (|signal| <= limit): drawn as dashed lines at +-limit,
/// and the signal's panel shows the limits' span, not a peak far beyond them.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    pub signal: String,
    pub limit: f64,
}

/// Plots every column of `run`, grouped into panels by `units[i]` (the unit of column i;
/// angles in degrees), with the `limits`.
pub fn write_svg(run: &Run, units: &[String], title: &str, path: &Path) -> anyhow::Result<()> {
    let svg = svg(run, units, &[], title)?;
    crate::results::write_atomically(path, |w| w.write_all(svg.as_bytes()))
}

/// The SVG text of [`write_svg`], with `limits`.
pub fn svg(run: &Run, units: &[String], limits: &[Limit], title: &str) -> anyhow::Result<String> {
    let mut panels: Vec<(String, Vec<usize>)> = Vec::new();
    // String columns ("text") have no curve.
    for (i, u) in units.iter().enumerate().filter(|(_, u)| *u != "text") {
        let shown = shown_unit(u).1;
        match panels.iter_mut().find(|(pu, _)| *pu == shown) {
            Some((_, cols)) => cols.push(i),
            None => panels.push((shown, vec![i])),
        }
    }
    let mut svg = String::new();
    draw(run, units, &panels, limits, title, &mut svg)?;
    Ok(svg)
}

/// The width of the legend beside each panel, in pixels.
const LEGEND_WIDTH: u32 = 260;

/// Draws the panels into `svg`.
fn draw(
    run: &Run,
    units: &[String],
    panels: &[(String, Vec<usize>)],
    limits: &[Limit],
    title: &str,
    svg: &mut String,
) -> anyhow::Result<()> {
    let t = run.times();
    let root =
        SVGBackend::with_string(svg, (1000 + LEGEND_WIDTH, 300 * panels.len().max(1) as u32))
            .into_drawing_area();
    root.fill(&WHITE).map_err(anyhow::Error::from)?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(anyhow::Error::from)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let err = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow!(e.to_string());
    for ((unit, cols), area) in panels.iter().zip(areas) {
        let series: Vec<Vec<f64>> = cols
            .iter()
            .map(|&c| {
                let scale = shown_unit(&units[c]).0;
                let y = run.column(&run.columns[c]).expect("own column");
                if scale == 1.0 {
                    y
                } else {
                    y.into_iter().map(|v| v * scale).collect()
                }
            })
            .collect();
        let panel_limits: Vec<&Limit> = limits
            .iter()
            .filter(|l| cols.iter().any(|&c| run.columns[c] == l.signal))
            .collect();
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for y in series.iter().flatten().filter(|v| v.is_finite()) {
            lo = lo.min(*y);
            hi = hi.max(*y);
        }
        // A panel with limits spans them and a quarter beyond: a peak far past them would
        // squash every other curve.
        if let Some(widest) = panel_limits.iter().map(|l| l.limit).reduce(f64::max) {
            let reach = 1.25 * widest;
            lo = lo.max(-reach).min(-widest);
            hi = hi.min(reach).max(widest);
        }
        let pad = 0.05 * (hi - lo).max(1e-9);
        let (lo, hi) = (lo - pad, hi + pad);
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .margin_right(LEGEND_WIDTH as i32)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(t[0]..*t.last().expect("rows"), lo..hi)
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
        let mut legend: Vec<(String, ShapeStyle, bool)> = Vec::new();
        for (k, (&c, y)) in cols.iter().zip(&series).enumerate() {
            let color = COLORS[k % COLORS.len()];
            let clipped: Vec<f64> = y.iter().map(|v| v.clamp(lo, hi)).collect();
            let points = decimated(&t, &clipped, PIXEL_COLUMNS);
            let points = visible(&points, |p| chart.backend_coord(p));
            let peak = y
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let label = if y.iter().any(|v| *v < lo || *v > hi) {
                format!("{} (peak {} {unit}, cut)", run.columns[c], short(peak))
            } else {
                run.columns[c].clone()
            };
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(err)?;
            legend.push((label, color.stroke_width(2), false));
        }
        for &&Limit { ref signal, limit } in &panel_limits {
            let (t0, t1) = (t[0], *t.last().expect("rows"));
            for (i, y) in [limit, -limit].into_iter().enumerate() {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(t0, y), (t1, y)],
                        8,
                        5,
                        BLACK.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
                if i == 0 {
                    let text = format!("{signal}'s limits +-{} {unit}", short(limit));
                    legend.push((text, BLACK.mix(0.6).stroke_width(1), true));
                }
            }
        }
        // The legend beside the chart, where it hides no curve.
        let x = area.dim_in_pixel().0 as i32 - LEGEND_WIDTH as i32 + 10;
        for (i, (text, style, dashed)) in legend.into_iter().enumerate() {
            let y = 20 + 18 * i as i32;
            if dashed {
                for dx in [0, 12] {
                    area.draw(&PathElement::new(vec![(x + dx, y), (x + dx + 7, y)], style))
                        .map_err(err)?;
                }
            } else {
                area.draw(&PathElement::new(vec![(x, y), (x + 20, y)], style))
                    .map_err(err)?;
            }
            area.draw(&Text::new(text, (x + 26, y - 6), ("sans-serif", 13)))
                .map_err(err)?;
        }
    }
    root.present().map_err(anyhow::Error::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_are_drawn_in_degrees_and_a_voltage_far_past_its_limit_is_cut_at_the_limits_span() {
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let mut rows = Vec::new();
        for &x in &t {
            let asked = if x < 0.05 { 146.8 } else { 5.0 };
            rows.extend([x, 0.1745, asked, asked.min(16.0)]);
        }
        let run = Run {
            columns: vec![
                "plant.phi_H".into(),
                "controller.U_R".into(),
                "plant.U_R_applied".into(),
            ],
            units: vec![],
            rows,
            text_columns: vec![],
            texts: vec![],
            end: crate::master::End::Complete,
        };
        let units = ["rad", "V", "V"].map(String::from);
        let limit = Limit {
            signal: "controller.U_R".into(),
            limit: 16.0,
        };
        let svg = svg(&run, &units, &[limit], "t").unwrap();
        assert!(
            svg.contains("[deg]") && !svg.contains("[rad]"),
            "angles in degrees"
        );
        assert!(
            svg.contains("controller.U_R (peak 146.8 V, cut)"),
            "the cut peak is named"
        );
        assert!(svg.contains("\ncontroller.U_R&apos;s limits +-16 V\n"));
        assert!(svg.contains("\nplant.U_R_applied\n"));
        // The voltage axis ends a quarter beyond the limit (20 V, padded), not at 146.8 V.
        assert!(
            svg.contains("\n20.0\n") && !svg.contains("\n140.0\n"),
            "{svg}"
        );
    }

    #[test]
    fn a_long_curve_keeps_its_peaks_in_a_few_points_per_pixel_column() {
        let n = 1_000_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let mut y: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        y[123_457] = 50.0; // a one-sample spike
        let d = decimated(&t, &y, 1000);
        assert!(d.len() <= 4000, "{}", d.len());
        assert!(d.iter().any(|&(x, v)| v == 50.0 && x == t[123_457]));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
        assert_eq!(
            (d[0], *d.last().unwrap()),
            ((t[0], y[0]), (t[n - 1], y[n - 1]))
        );
        // Few points are drawn as they are.
        assert_eq!(decimated(&t[..100], &y[..100], 1000).len(), 100);
    }

    #[test]
    fn only_points_that_change_the_drawn_line_are_kept() {
        // Pixels of 0.01 s by 0.1 (y up), as a chart maps them.
        let pixel = |&(t, y): &(f64, f64)| ((t * 100.0).floor() as i32, (-y * 10.0).floor() as i32);
        let t: Vec<f64> = (0..1001).map(|k| k as f64 * 1e-3).collect();
        let flat: Vec<(f64, f64)> = t.iter().map(|&x| (x, 0.0)).collect();
        assert_eq!(visible(&flat, pixel), vec![flat[0], flat[1000]]);
        let step: Vec<(f64, f64)> = t
            .iter()
            .map(|&x| (x, if x < 0.5 { 0.0 } else { 1.0 }))
            .collect();
        assert_eq!(
            visible(&step, pixel),
            vec![step[0], step[499], step[500], step[1000]]
        );
        assert!(visible(&[], pixel).is_empty());
        assert_eq!(visible(&flat[..1], pixel), vec![flat[0]]);
        // A wandering curve: every point dropped lies on the pixel of the point kept before it,
        // or on the pixel row from it to the next point kept; NaN stays.
        let mut wander: Vec<(f64, f64)> = t
            .iter()
            .map(|&x| {
                (
                    x,
                    ((x * 37.0).sin() * 3.0).round() / 10.0 + ((x * 5.0).cos() * 0.3),
                )
            })
            .collect();
        wander[700].1 = f64::NAN;
        let kept = visible(&wander, pixel);
        assert!(
            kept.len() < wander.len() / 2,
            "{} of {}",
            kept.len(),
            wander.len()
        );
        assert!(kept.iter().any(|p| p.1.is_nan()));
        let mut k = 0;
        for p in &wander {
            if kept.get(k).is_some_and(|q| q.0 == p.0) {
                k += 1;
                continue;
            }
            let (before, after) = (pixel(&kept[k - 1]), pixel(&kept[k]));
            let at = pixel(p);
            assert!(
                at == before
                    || (at.1 == before.1
                        && at.1 == after.1
                        && (before.0..=after.0).contains(&at.0)),
                "{p:?} at {at:?} is off the line {before:?} -> {after:?}"
            );
        }
        assert_eq!(k, kept.len());
    }
}
