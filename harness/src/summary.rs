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

/// The figures of a step response, sample by sample: what [`summarize`] says of an axis,
/// kept up to date while a run goes on (the lab's figures after each reference change).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResponse {
    initial: f64,
    target: f64,
    /// The settling band: within it of the target the output has settled.
    band: f64,
    t10: Option<f64>,
    t90: Option<f64>,
    /// The largest fraction of the way travelled so far.
    most: f64,
    /// The first time after the last sample outside the band (None while outside).
    settled_at: Option<f64>,
    last: f64,
}

impl StepResponse {
    /// A step from `y0` at `t0` to `target`, settled within 2 % of the distance.
    pub fn new(t0: f64, y0: f64, target: f64) -> StepResponse {
        StepResponse::with_band(t0, y0, target, 0.02 * (target - y0).abs())
    }

    /// A step with this settling band.
    pub fn with_band(t0: f64, y0: f64, target: f64, band: f64) -> StepResponse {
        let mut s = StepResponse {
            initial: y0,
            target,
            band,
            t10: None,
            t90: None,
            most: f64::MIN,
            settled_at: Some(t0),
            last: y0,
        };
        s.push(t0, y0);
        s
    }

    /// Whether the target is a step away from the initial value (else rise and overshoot are
    /// undefined).
    fn moves(&self) -> bool {
        (self.target - self.initial).abs() > 1e-12
    }

    /// The output `y` at time `t`, after every earlier sample.
    pub fn push(&mut self, t: f64, y: f64) {
        if self.moves() {
            let fraction = (y - self.initial) / (self.target - self.initial);
            if self.t10.is_none() && fraction >= 0.1 {
                self.t10 = Some(t);
            }
            if self.t90.is_none() && fraction >= 0.9 {
                self.t90 = Some(t);
            }
            self.most = self.most.max(fraction);
        }
        if (y - self.target).abs() > self.band {
            self.settled_at = None;
        } else if self.settled_at.is_none() {
            self.settled_at = Some(t);
        }
        self.last = y;
    }

    /// The target of the step.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// The figures so far, for the axis `name` in `unit`.
    pub fn figures(&self, name: &str, unit: &str) -> AxisFigures {
        let moves = self.moves();
        AxisFigures {
            name: name.to_string(),
            initial: self.initial,
            target: self.target,
            rise_time: self.t10.zip(self.t90).map(|(a, b)| b - a),
            overshoot_percent: moves.then(|| (self.most - 1.0).max(0.0) * 100.0),
            settling_time: self.settled_at,
            steady_state_error: self.target - self.last,
            unit: unit.to_string(),
        }
    }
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
        let (y0, dist) = (y[0], target - y[0]);
        let mut step = if dist.abs() > 1e-12 {
            StepResponse::new(t[0], y0, target)
        } else {
            // No step: settled within 2 % of the largest deviation.
            let band = 0.02 * y.iter().map(|v| (v - target).abs()).fold(0.0, f64::max);
            StepResponse::with_band(t[0], y0, target, band)
        };
        for (t, y) in t.iter().zip(&y).skip(1) {
            step.push(*t, *y);
        }
        s.axes.push(step.figures(&a.name, run.unit_of(&a.output)));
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
