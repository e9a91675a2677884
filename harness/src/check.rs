//! `heli check`: a result against a reference CSV, by tolerance or by the cross-check band.
use anyhow::anyhow;

use crate::results::Table;

/// How values are compared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// |r - ref| <= abs + rel*|ref| at every reference time (result interpolated linearly).
    Tolerance { abs: f64, rel: f64 },
    /// The result must stay in a tube around the reference: at each time t, between the
    /// reference's minimum and maximum over [t - dt, t + dt], widened by rel * (range of the
    /// reference) and abs. `dt` is `time_rel` times the duration.
    Band { abs: f64, rel: f64, time_rel: f64 },
}

impl Method {
    /// Why the method's numbers cannot be tolerances, if they cannot: each must be a finite
    /// number >= 0 (and the band's time fraction below 1).
    pub fn problem(&self) -> Option<String> {
        let (abs, rel, time_rel) = match *self {
            Method::Tolerance { abs, rel } => (abs, rel, None),
            Method::Band { abs, rel, time_rel } => (abs, rel, Some(time_rel)),
        };
        let bad = |name: &str, x: f64| {
            (!(x.is_finite() && x >= 0.0))
                .then(|| format!("{name} = {x}: a tolerance must be a finite number >= 0"))
        };
        bad("abs", abs).or_else(|| bad("rel", rel)).or_else(|| {
            time_rel.and_then(|t| {
                bad("band", t).or_else(|| {
                    (t >= 1.0).then(|| {
                        format!("band = {t}: the band's half-width is a fraction of the duration, below 1")
                    })
                })
            })
        })
    }
}

/// The first value that breaks the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub variable: String,
    pub time: f64,
    pub value: f64,
    pub reference: f64,
    pub allowed: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} at t = {}: {} but the reference is {} ({})",
            self.variable, self.time, self.value, self.reference, self.allowed
        )
    }
}

/// The result's value at `at`, and whether it is interpolated between two of its rows (and
/// which) rather than one of them.
fn value_at(t: &[f64], y: &[f64], at: f64) -> (f64, Option<(f64, f64)>) {
    let i = t.partition_point(|&x| x < at);
    if i < t.len() && t[i] == at {
        return (y[i], None);
    }
    let v = interpolate(t, y, at);
    let rows = (i > 0 && i < t.len()).then(|| (t[i - 1], t[i]));
    (v, rows)
}

/// How a value was read, for the message.
fn read_as(rows: Option<(f64, f64)>) -> String {
    match rows {
        Some((a, b)) => format!("; interpolated between the result's rows at t = {a} and {b}"),
        None => String::new(),
    }
}

/// The result must span the reference: its first and last rows within half an output
/// interval of the reference's.
fn check_span(result: &Table, reference: &Table) -> anyhow::Result<()> {
    let (rt, t) = (&reference.time, &result.time);
    let interval = |t: &[f64], at_end: bool| -> f64 {
        if t.len() < 2 {
            return 0.0;
        }
        if at_end {
            t[t.len() - 1] - t[t.len() - 2]
        } else {
            t[1] - t[0]
        }
    };
    let span = (rt[rt.len() - 1] - rt[0]).abs();
    let slack = |at_end| 0.5 * interval(t, at_end).max(interval(rt, at_end)) + 1e-9 * span;
    let (first, last) = (t[0], t[t.len() - 1]);
    if first > rt[0] + slack(false) || last < rt[rt.len() - 1] - slack(true) {
        return Err(anyhow!(
            "the result covers t = {first} to {last} ({} rows), but the reference runs from t = {} to {}: \
             the result is incomplete",
            t.len(),
            rt[0],
            rt[rt.len() - 1]
        ));
    }
    Ok(())
}

fn interpolate(t: &[f64], y: &[f64], at: f64) -> f64 {
    let i = t.partition_point(|&x| x <= at);
    if i == 0 {
        return y[0];
    }
    if i == t.len() {
        return y[i - 1];
    }
    let (t0, t1) = (t[i - 1], t[i]);
    if t1 == t0 {
        return y[i];
    }
    y[i - 1] + (y[i] - y[i - 1]) * (at - t0) / (t1 - t0)
}

/// Compares every column of `reference` (or those named in `only`) with `result`.
/// `per_variable` overrides the method for single columns.
pub fn compare(
    result: &Table,
    reference: &Table,
    method: Method,
    per_variable: &[(String, Method)],
) -> anyhow::Result<Option<Violation>> {
    if result.time.is_empty() || reference.time.is_empty() {
        return Err(anyhow!("a table has no rows"));
    }
    if let Some(why) = method.problem() {
        return Err(anyhow!(why));
    }
    for (name, m) in per_variable {
        if let Some(why) = m.problem() {
            return Err(anyhow!("{name}: {why}"));
        }
    }
    check_span(result, reference)?;
    for (i, name) in reference.columns.iter().enumerate() {
        let Some(got) = result.column(name) else {
            return Err(anyhow!("the result has no column \"{name}\""));
        };
        let m = per_variable
            .iter()
            .find(|(n, _)| n == name)
            .map_or(method, |(_, m)| *m);
        let rt = &reference.time;
        let ry = &reference.values[i];
        match m {
            Method::Tolerance { abs, rel } => {
                for (k, &t) in rt.iter().enumerate() {
                    let (v, rows) = value_at(&result.time, got, t);
                    // Written so that NaN fails.
                    let within = (v - ry[k]).abs() <= abs + rel * ry[k].abs();
                    if !within {
                        return Ok(Some(Violation {
                            variable: name.clone(),
                            time: t,
                            value: v,
                            reference: ry[k],
                            allowed: format!("abs {abs:e} + rel {rel:e}{}", read_as(rows)),
                        }));
                    }
                }
            }
            Method::Band { abs, rel, time_rel } => {
                let range = ry.iter().fold(f64::MIN, |a, &b| a.max(b))
                    - ry.iter().fold(f64::MAX, |a, &b| a.min(b));
                let dy = abs + rel * range;
                let dt = time_rel * (rt[rt.len() - 1] - rt[0]);
                // At the result's rows, and at the reference's (where a sparse result is
                // interpolated), so that neither can skip the other's points.
                let band = |t: f64| {
                    let lo_i = rt.partition_point(|&x| x < t - dt);
                    let hi_i = rt.partition_point(|&x| x <= t + dt);
                    let mut lo = interpolate(rt, ry, t - dt).min(interpolate(rt, ry, t + dt));
                    let mut hi = interpolate(rt, ry, t - dt).max(interpolate(rt, ry, t + dt));
                    for &y in &ry[lo_i..hi_i] {
                        lo = lo.min(y);
                        hi = hi.max(y);
                    }
                    (lo - dy, hi + dy)
                };
                let points = result
                    .time
                    .iter()
                    .zip(got)
                    .map(|(&t, &v)| (t, v, None))
                    .chain(rt.iter().map(|&t| {
                        let (v, rows) = value_at(&result.time, got, t);
                        (t, v, rows)
                    }));
                for (t, v, rows) in points {
                    let (lo, hi) = band(t);
                    if !(v >= lo && v <= hi) {
                        return Ok(Some(Violation {
                            variable: name.clone(),
                            time: t,
                            value: v,
                            reference: interpolate(rt, ry, t),
                            allowed: format!("band [{lo:.6e}, {hi:.6e}]{}", read_as(rows)),
                        }));
                    }
                }
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(time: &[f64], y: &[f64]) -> Table {
        Table {
            columns: vec!["y".into()],
            time: time.to_vec(),
            values: vec![y.to_vec()],
            text_columns: vec![],
        }
    }

    const TOL: Method = Method::Tolerance {
        abs: 1e-9,
        rel: 0.0,
    };
    const BAND: Method = Method::Band {
        abs: 1e-9,
        rel: 0.0,
        time_rel: 0.01,
    };

    #[test]
    fn a_result_that_does_not_span_the_reference_fails_whatever_its_values() {
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let flat = vec![1.0; t.len()];
        let reference = table(&t, &flat);
        for method in [TOL, BAND] {
            // One row, and the first quarter: the values agree, the span does not.
            for n in [1, 26] {
                let e = compare(&table(&t[..n], &flat[..n]), &reference, method, &[])
                    .unwrap_err()
                    .to_string();
                assert!(e.contains("the result is incomplete"), "{e}");
            }
            // Starting late.
            let e = compare(&table(&t[5..], &flat[5..]), &reference, method, &[])
                .unwrap_err()
                .to_string();
            assert!(e.contains("the result covers t = 0.5 to 10"), "{e}");
            assert_eq!(compare(&reference, &reference, method, &[]).unwrap(), None);
        }
    }

    #[test]
    fn a_negative_nan_or_infinite_tolerance_is_refused_and_nothing_panics() {
        let t = table(&[0.0, 1.0], &[0.0, 0.0]);
        for (method, why) in [
            (
                Method::Tolerance {
                    abs: -1.0,
                    rel: 0.0,
                },
                "abs = -1",
            ),
            (
                Method::Tolerance {
                    abs: 0.0,
                    rel: f64::NAN,
                },
                "rel = NaN",
            ),
            (
                Method::Band {
                    abs: 0.0,
                    rel: 0.0,
                    time_rel: -1.0,
                },
                "band = -1",
            ),
            (
                Method::Band {
                    abs: 0.0,
                    rel: 0.0,
                    time_rel: f64::INFINITY,
                },
                "band = inf",
            ),
            (
                Method::Band {
                    abs: 0.0,
                    rel: 0.0,
                    time_rel: 1.0,
                },
                "band = 1",
            ),
        ] {
            let e = compare(&t, &t, method, &[]).unwrap_err().to_string();
            assert!(e.contains(why), "{e}");
            let e = compare(&t, &t, TOL, &[("y".into(), method)])
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("y: ") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn the_band_is_checked_at_the_references_points_too() {
        // The reference has a spike at t = 5 that a result sampled at 0 and 10 would skip.
        let rt: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let mut ry = vec![0.0; 11];
        ry[5] = 1.0;
        let reference = table(&rt, &ry);
        let sparse = table(&[0.0, 10.0], &[0.0, 0.0]);
        let v = compare(&sparse, &reference, BAND, &[]).unwrap().unwrap();
        assert_eq!(v.time, 5.0);
    }

    #[test]
    fn an_interpolated_value_is_reported_as_interpolated() {
        let reference = table(&[0.0, 0.5, 1.0], &[0.0, 0.0, 0.0]);
        let result = table(&[0.0, 1.0], &[0.0, 2.0]);
        let v = compare(&result, &reference, TOL, &[]).unwrap().unwrap();
        assert_eq!((v.time, v.value), (0.5, 1.0));
        assert!(
            v.to_string()
                .contains("interpolated between the result's rows at t = 0 and 1"),
            "{v}"
        );
        // A value at one of the result's own rows is reported as it is.
        let v = compare(
            &table(&[0.0, 0.5, 1.0], &[0.0, 3.0, 0.0]),
            &reference,
            TOL,
            &[],
        )
        .unwrap()
        .unwrap();
        assert!(!v.to_string().contains("interpolated"), "{v}");
    }
}
