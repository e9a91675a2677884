//! The figures of a sweep: the angles' envelope over all runs and the histograms.

use anyhow::anyhow;

use super::collect::Collector;
use super::outcome::Outcome;
use crate::master::End;
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The envelope of the summary axes' outputs over all runs: per recorded time of the longest
/// run, the smallest and the largest value, as a run with columns `<output> min` and `max`.
pub fn envelope(outcomes: &[Outcome], base: &Scenario) -> crate::results::Run {
    let mut e = Envelope::new(base);
    for o in outcomes {
        e.add(o);
    }
    e.run()
}

/// [`envelope`] folded run by run (in the runs' order), so that no run's traces need be kept.
pub struct Envelope {
    columns: Vec<String>,
    /// The times of the longest run so far (of the last, among runs as long).
    times: Vec<f64>,
    /// Per time, the smallest and the largest value of each axis (NaN before any).
    bounds: Vec<f64>,
}

impl Envelope {
    pub fn new(base: &Scenario) -> Envelope {
        let mut columns = Vec::new();
        for a in &base.summary.axis {
            columns.push(format!("{} min", a.output));
            columns.push(format!("{} max", a.output));
        }
        Envelope {
            columns,
            times: Vec::new(),
            bounds: Vec::new(),
        }
    }

    /// Folds in the next run's traces.
    pub fn add(&mut self, o: &Outcome) {
        let width = self.columns.len();
        if o.times.len() >= self.times.len() {
            self.times.clone_from(&o.times);
            self.bounds.resize(self.times.len() * width, f64::NAN);
        }
        for (a, trace) in o.traces.iter().enumerate() {
            for (k, y) in trace.iter().enumerate().filter(|(_, y)| y.is_finite()) {
                let (lo, hi) = (k * width + 2 * a, k * width + 1 + 2 * a);
                self.bounds[lo] = if self.bounds[lo].is_nan() {
                    *y
                } else {
                    self.bounds[lo].min(*y)
                };
                self.bounds[hi] = if self.bounds[hi].is_nan() {
                    *y
                } else {
                    self.bounds[hi].max(*y)
                };
            }
        }
    }

    /// The envelope as a run (see [`envelope`]).
    pub fn run(&self) -> crate::results::Run {
        let width = self.columns.len();
        let mut rows = Vec::with_capacity(self.times.len() * (width + 1));
        for (k, t) in self.times.iter().enumerate() {
            rows.push(*t);
            rows.extend_from_slice(&self.bounds[k * width..(k + 1) * width]);
        }
        crate::results::Run {
            columns: self.columns.clone(),
            units: vec![],
            rows,
            text_columns: vec![],
            texts: vec![],
            end: End::Complete,
        }
    }
}

/// An SVG histogram of `values` (the finite ones) in 30 bins, with a dashed vertical line at
/// each of `marks` (the bounds of a specification).
pub fn write_histogram(
    values: &[f64],
    marks: &[f64],
    label: &str,
    title: &str,
    path: &Path,
) -> anyhow::Result<()> {
    use plotters::prelude::*;
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let (lo, hi) = v
        .iter()
        .chain(marks)
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let (lo, hi) = if v.is_empty() && marks.is_empty() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    };
    let bins = 30usize;
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u32; bins];
    for x in &v {
        counts[(((x - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let mut svg = String::new();
    {
        let err = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow!(e.to_string());
        let root = SVGBackend::with_string(&mut svg, (800, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, 0u32..top + 1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(label)
            .y_desc("runs")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(counts.iter().enumerate().map(|(i, c)| {
                let x0 = lo + i as f64 * width;
                Rectangle::new([(x0, 0), (x0 + width, *c)], BLUE.mix(0.6).filled())
            }))
            .map_err(err)?;
        for &m in marks {
            chart
                .draw_series(DashedLineSeries::new(
                    [(m, 0), (m, top + 1)],
                    6,
                    4,
                    RED.stroke_width(2),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    crate::results::write_atomically(path, |w| {
        use std::io::Write;
        w.write_all(svg.as_bytes())
    })
}

impl Collector {
    /// The figures of the runs so far into `out`, named after `stem`: the envelope of the
    /// summary axes' outputs, and per axis the histograms of the settling time and of the
    /// steady-state error, each titled with how many runs it holds and marked with the
    /// specification's bounds. Their paths.
    pub fn write_figures(&self, out: &Path, stem: &str) -> anyhow::Result<Vec<PathBuf>> {
        let n = self.written;
        let envelope = self.envelope.run();
        let units: Vec<String> = self
            .units
            .iter()
            .flat_map(|u| [u.clone(), u.clone()])
            .collect();
        let envelope_svg = out.join(format!("{stem}.envelope.svg"));
        crate::plot::write_svg(
            &envelope,
            &units,
            &format!("{stem}: the outputs' envelope over {n} runs"),
            &envelope_svg,
        )?;
        let mut written = vec![envelope_svg];
        for (a, axis) in self.base.summary.axis.iter().enumerate() {
            let spec = &axis.spec;
            let path = out.join(format!("{stem}.{}.settling.svg", axis.name));
            let settled = self.settling[a].len();
            write_histogram(
                &self.settling[a],
                &[spec.settling_time],
                &format!("settling time of {} (2 %) [s]", axis.name),
                &format!(
                    "{stem}: {}, {settled} of {n} runs settled (at most {} s meets the specification)",
                    axis.name, spec.settling_time
                ),
                &path,
            )?;
            written.push(path);
            let (scale, unit) = crate::plot::shown_unit(&self.units[a]);
            let errors: Vec<f64> = self.errors[a].iter().map(|e| e * scale).collect();
            let bound = spec.steady_state_error * scale;
            let path = out.join(format!("{stem}.{}.error.svg", axis.name));
            write_histogram(
                &errors,
                &[-bound, bound],
                &format!("steady-state error of {} (target - output at the end) [{unit}]", axis.name),
                &format!(
                    "{stem}: {}, {} of {n} runs, median |error| {} {unit} (within +-{} {unit} meets the specification)",
                    axis.name,
                    errors.len(),
                    median_abs(&errors).map_or("-".into(), |m| format!("{m:.3}")),
                    crate::plot::short(bound)
                ),
                &path,
            )?;
            written.push(path);
        }
        Ok(written)
    }
}

/// The median of |x| over `values`, if there are any.
fn median_abs(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values
        .iter()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => None,
        n if n % 2 == 1 => Some(v[n / 2]),
        n => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}
