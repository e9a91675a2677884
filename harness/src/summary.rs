//! The summary of a run: per axis rise time, overshoot, settling time (2 %) and steady-state
//! error; per limited signal its peak and the time beyond the limit; per flag the time it is true.
use anyhow::anyhow;

use crate::results::Run;
use crate::scenario::SummarySpec;
use serde::{Deserialize, Serialize};

/// The figures of one controlled axis.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct AxisFigures {
    pub name: String,
    pub initial: f64,
    pub target: f64,
    /// From 10 % to 90 % of the way from the initial value to the target \[s\].
    pub rise_time: Option<f64>,
    /// Beyond the target, relative to the distance travelled [%].
    pub overshoot_percent: Option<f64>,
    /// Last time the output is outside 2 % of the distance (or of the initial error) \[s\].
    pub settling_time: Option<f64>,
    /// target - output at the end.
    pub steady_state_error: f64,
    /// The output's unit ("" for none).
    pub unit: String,
}

/// The figures of one limited signal.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LimitFigures {
    pub signal: String,
    pub limit: f64,
    pub peak: f64,
    pub time_beyond: f64,
    /// The signal's unit ("" for none).
    pub unit: String,
}

/// The whole summary.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct Summary {
    pub axes: Vec<AxisFigures>,
    pub limits: Vec<LimitFigures>,
    /// Each flag and how long it is true.
    pub flags: Vec<FlagFigures>,
}

/// How long one flag is true.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FlagFigures {
    pub signal: String,
    /// \[s\]
    pub time_true: f64,
}

fn col(run: &Run, name: &str) -> anyhow::Result<Vec<f64>> {
    run.column(name)
        .ok_or_else(|| anyhow!("summary: \"{name}\" is not recorded (add it to record)"))
}

/// Time spent where `pred` holds, by the recorded intervals.
fn time_where(t: &[f64], y: &[f64], pred: impl Fn(f64) -> bool) -> f64 {
    // `+ 0.0`: an empty float sum is -0.0.
    t.windows(2)
        .zip(y)
        .filter(|(_, &v)| pred(v))
        .map(|(w, _)| w[1] - w[0])
        .sum::<f64>()
        + 0.0
}

/// Computes the summary of `run`.
pub fn summarize(run: &Run, spec: &SummarySpec) -> anyhow::Result<Summary> {
    let t = run.times();
    let mut s = Summary::default();
    for a in &spec.axis {
        let y = col(run, &a.output)?;
        let target = match (&a.reference, a.reference_value) {
            (Some(r), _) => *col(run, r)?.last().expect("rows"),
            (None, Some(v)) => v,
            (None, None) => 0.0,
        };
        let y0 = y[0];
        let dist = target - y0;
        let end = *y.last().expect("rows");
        let (mut rise, mut overshoot) = (None, None);
        let band = if dist.abs() > 1e-12 {
            0.02 * dist.abs()
        } else {
            0.02 * y.iter().map(|v| (v - target).abs()).fold(0.0, f64::max)
        };
        if dist.abs() > 1e-12 {
            let frac = |v: f64| (v - y0) / dist;
            let t10 = t
                .iter()
                .zip(&y)
                .find(|(_, &v)| frac(v) >= 0.1)
                .map(|(t, _)| *t);
            let t90 = t
                .iter()
                .zip(&y)
                .find(|(_, &v)| frac(v) >= 0.9)
                .map(|(t, _)| *t);
            rise = t10.zip(t90).map(|(a, b)| b - a);
            overshoot =
                Some((y.iter().map(|&v| frac(v)).fold(f64::MIN, f64::max) - 1.0).max(0.0) * 100.0);
        }
        let outside = y.iter().rposition(|v| (v - target).abs() > band);
        let settling = match outside {
            None => Some(t[0]),
            Some(i) if i + 1 < t.len() => Some(t[i + 1]),
            Some(_) => None,
        };
        s.axes.push(AxisFigures {
            name: a.name.clone(),
            initial: y0,
            target,
            rise_time: rise,
            overshoot_percent: overshoot,
            settling_time: settling,
            steady_state_error: target - end,
            unit: run.unit_of(&a.output).to_string(),
        });
    }
    for l in &spec.limit {
        let y = col(run, &l.signal)?;
        s.limits.push(LimitFigures {
            signal: l.signal.clone(),
            limit: l.limit,
            peak: y.iter().fold(0.0f64, |m, v| m.max(v.abs())),
            time_beyond: time_where(&t, &y, |v| v.abs() > l.limit),
            unit: run.unit_of(&l.signal).to_string(),
        });
    }
    for f in &spec.flag {
        let y = col(run, f)?;
        s.flags.push(FlagFigures {
            signal: f.clone(),
            time_true: time_where(&t, &y, |v| v != 0.0),
        });
    }
    Ok(s)
}

fn opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("-".into(), |v| format!("{v:.4} {unit}"))
}

/// `x` with its unit, and in degrees too where the unit is rad (the lab speaks degrees).
fn with_unit(x: f64, digits: usize, unit: &str) -> String {
    match unit {
        "" => format!("{x:.digits$}"),
        "rad" => format!("{x:.digits$} rad ({} deg)", rounded(x.to_degrees(), 2)),
        u => format!("{x:.digits$} {u}"),
    }
}

/// `x` with `digits` decimals, without the sign of a value that rounds to 0.
fn rounded(x: f64, digits: usize) -> String {
    let text = format!("{x:.digits$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

impl Summary {
    /// The summary as text, with each figure's unit.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for a in &self.axes {
            let error = match a.unit.as_str() {
                "" => format!("{:.3e}", a.steady_state_error),
                "rad" => format!(
                    "{:.3e} rad ({} deg)",
                    a.steady_state_error,
                    rounded(a.steady_state_error.to_degrees(), 3)
                ),
                u => format!("{:.3e} {u}", a.steady_state_error),
            };
            out.push_str(&format!(
                "{}: {} -> {}: rise {}, overshoot {}, settling (2 %) {}, steady-state error {error}\n",
                a.name,
                with_unit(a.initial, 6, &a.unit),
                with_unit(a.target, 6, &a.unit),
                opt(a.rise_time, "s"),
                a.overshoot_percent.map_or("-".into(), |v| format!("{v:.2} %")),
                opt(a.settling_time, "s"),
            ));
        }
        for l in &self.limits {
            let u = if l.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", l.unit)
            };
            out.push_str(&format!(
                "{}: peak {:.4}{u}, beyond {}{u} for {:.4} s\n",
                l.signal, l.peak, l.limit, l.time_beyond
            ));
        }
        for f in &self.flags {
            out.push_str(&format!("{}: true for {:.4} s\n", f.signal, f.time_true));
        }
        out
    }
}

#[cfg(test)]
mod text_tests {
    use super::*;

    #[test]
    fn the_summary_says_each_figure_s_unit_and_angles_in_degrees_too() {
        let s = Summary {
            axes: vec![AxisFigures {
                name: "phi".into(),
                initial: 0.17453292519943295,
                target: 0.0,
                rise_time: Some(0.88),
                overshoot_percent: Some(0.13),
                settling_time: Some(2.01),
                steady_state_error: -8.6e-7,
                unit: "rad".into(),
            }],
            limits: vec![LimitFigures {
                signal: "controller.U_R".into(),
                limit: 16.0,
                peak: 146.8151,
                time_beyond: 0.06,
                unit: "V".into(),
            }],
            flags: vec![FlagFigures {
                signal: "plant.overcurrent".into(),
                time_true: 0.06,
            }],
        };
        let text = s.text();
        assert!(
            text.starts_with(
                "phi: 0.174533 rad (10.00 deg) -> 0.000000 rad (0.00 deg): rise 0.8800 s"
            ),
            "{text}"
        );
        assert!(
            text.contains("steady-state error -8.600e-7 rad (0.000 deg)"),
            "{text}"
        );
        assert!(
            text.contains("controller.U_R: peak 146.8151 V, beyond 16 V for 0.0600 s"),
            "{text}"
        );
        let plain = Summary {
            axes: vec![AxisFigures {
                unit: String::new(),
                ..s.axes[0].clone()
            }],
            ..Summary::default()
        };
        assert!(
            plain.text().starts_with("phi: 0.174533 -> 0.000000: rise"),
            "{}",
            plain.text()
        );
    }
}
