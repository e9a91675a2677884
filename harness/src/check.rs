//! `heli check`: a result against a reference CSV, by tolerance or by the cross-check band.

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
) -> Result<Option<Violation>, String> {
    if result.time.is_empty() || reference.time.is_empty() {
        return Err("a table has no rows".into());
    }
    for (i, name) in reference.columns.iter().enumerate() {
        let Some(got) = result.column(name) else {
            return Err(format!("the result has no column \"{name}\""));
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
                    let v = interpolate(&result.time, got, t);
                    // Written so that NaN fails.
                    let within = (v - ry[k]).abs() <= abs + rel * ry[k].abs();
                    if !within {
                        return Ok(Some(Violation {
                            variable: name.clone(),
                            time: t,
                            value: v,
                            reference: ry[k],
                            allowed: format!("abs {abs:e} + rel {rel:e}"),
                        }));
                    }
                }
            }
            Method::Band { abs, rel, time_rel } => {
                let range = ry.iter().fold(f64::MIN, |a, &b| a.max(b))
                    - ry.iter().fold(f64::MAX, |a, &b| a.min(b));
                let dy = abs + rel * range;
                let dt = time_rel * (rt[rt.len() - 1] - rt[0]);
                for (k, &t) in result.time.iter().enumerate() {
                    let lo_i = rt.partition_point(|&x| x < t - dt);
                    let hi_i = rt.partition_point(|&x| x <= t + dt);
                    let mut lo = interpolate(rt, ry, t - dt).min(interpolate(rt, ry, t + dt));
                    let mut hi = interpolate(rt, ry, t - dt).max(interpolate(rt, ry, t + dt));
                    for &y in &ry[lo_i..hi_i] {
                        lo = lo.min(y);
                        hi = hi.max(y);
                    }
                    let v = got[k];
                    let within = v >= lo - dy && v <= hi + dy;
                    if !within {
                        return Ok(Some(Violation {
                            variable: name.clone(),
                            time: t,
                            value: v,
                            reference: interpolate(rt, ry, t),
                            allowed: format!("band [{:.6e}, {:.6e}]", lo - dy, hi + dy),
                        }));
                    }
                }
            }
        }
    }
    Ok(None)
}
