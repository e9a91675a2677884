//! An SVG of the recorded signals: one panel per unit, time on the x axis.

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

/// Plots every column of `run`, grouped into panels by `units[i]` (the unit of column i).
pub fn write_svg(run: &Run, units: &[String], title: &str, path: &Path) -> anyhow::Result<()> {
    let svg = svg(run, units, title)?;
    crate::results::write_atomically(path, |w| w.write_all(svg.as_bytes()))
}

/// The SVG text of [`write_svg`].
pub fn svg(run: &Run, units: &[String], title: &str) -> anyhow::Result<String> {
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
    Ok(svg)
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
            let points = decimated(&t, y, PIXEL_COLUMNS);
            let points = visible(&points, |p| chart.backend_coord(p));
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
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

#[cfg(test)]
mod tests {
    use super::*;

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
