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
    /// The least and the greatest value the output took.
    pub output_range: [f64; 2],
}

impl AxisFigures {
    /// Whether the target lies beyond every value the output took (by more than the settling
    /// band's 2 % of the distance): a reference beyond a stop, or one the run never reached.
    pub fn target_beyond_output(&self) -> bool {
        let band = 0.02 * (self.target - self.initial).abs();
        let [lo, hi] = self.output_range;
        self.target > hi + band || self.target < lo - band
    }
}

/// The bounds a step response must keep to meet the specification. The manual states its
/// specifications in the frequency domain (Tasks 6 and 8: crossover 2-15 rad/s, phase margin
/// 20-40 deg on phi, at most 5 rad/s and at least 40 deg on psi); the defaults are their
/// counterparts for a step: a phase margin of 40 deg is a damping of about 0.4, i.e. 25-30 %
/// overshoot, and a crossover of 2 rad/s at that damping settles within 2 % in 4/(0.4 * 2) =
/// 5 s; the steady-state error is held to 1 deg.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Specification {
    /// The settling time (2 % band) at most \[s\].
    pub settling_time: f64,
    /// The overshoot at most \[%\].
    pub overshoot_percent: f64,
    /// |target - output| at the end at most, in the output's unit.
    pub steady_state_error: f64,
}

impl Default for Specification {
    fn default() -> Self {
        Specification {
            settling_time: 5.0,
            overshoot_percent: 30.0,
            steady_state_error: 1.0f64.to_radians(),
        }
    }
}

impl Specification {
    /// Whether an axis with these figures meets it: settled within the time, overshoot (where
    /// the axis steps) and steady-state error within their bounds.
    pub fn met_by(&self, a: &AxisFigures) -> bool {
        a.settling_time.is_some_and(|t| t <= self.settling_time)
            && a.overshoot_percent
                .is_none_or(|o| o <= self.overshoot_percent)
            && a.steady_state_error.abs() <= self.steady_state_error
    }

    /// The bounds in words, the error in `unit` (and in degrees where it is rad).
    pub fn text(&self, unit: &str) -> String {
        format!(
            "settling (2 %) <= {} s, overshoot <= {} %, |steady-state error| <= {}",
            self.settling_time,
            self.overshoot_percent,
            with_unit_short(self.steady_state_error, unit)
        )
    }

    /// Why it is not a specification (a bound negative or not a number), if it is not.
    pub fn problem(&self) -> Option<String> {
        [
            ("settling_time", self.settling_time),
            ("overshoot_percent", self.overshoot_percent),
            ("steady_state_error", self.steady_state_error),
        ]
        .into_iter()
        .find(|(_, x)| x.is_nan() || *x < 0.0)
        .map(|(name, x)| format!("{name} = {x} must be a number of at least 0"))
    }
}

/// `x` in `unit`, shortly; in degrees where the unit is rad.
fn with_unit_short(x: f64, unit: &str) -> String {
    match unit {
        "" => format!("{x}"),
        "rad" => format!("{} deg", rounded(x.to_degrees(), 2)),
        u => format!("{x} {u}"),
    }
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
    /// The least and the greatest output so far.
    range: [f64; 2],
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
            range: [y0, y0],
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
        self.range = [self.range[0].min(y), self.range[1].max(y)];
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
            output_range: self.range,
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
pub fn with_unit(x: f64, digits: usize, unit: &str) -> String {
    let shown = rounded(x, digits);
    match unit {
        "" => shown,
        "rad" => format!("{shown} rad ({} deg)", rounded(x.to_degrees(), 2)),
        u => format!("{shown} {u}"),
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
            if a.target_beyond_output() {
                out.push_str(&format!(
                    "{}: NOTE: the target {} lies beyond every value the output took ({} to {}): \
                     beyond a stop, or never reached\n",
                    a.name,
                    with_unit(a.target, 6, &a.unit),
                    with_unit(a.output_range[0], 6, &a.unit),
                    with_unit(a.output_range[1], 6, &a.unit)
                ));
            }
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
                output_range: [-2e-4, 0.17453292519943295],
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

#[cfg(test)]
mod beyond_tests {
    use super::*;

    #[test]
    fn a_target_beyond_every_value_the_output_took_is_noted_in_the_summary() {
        // A 70 deg reference on an axis that stops at 60 deg.
        let mut step = StepResponse::new(0.0, 0.0, 70f64.to_radians());
        for k in 1..=100 {
            step.push(k as f64 * 0.1, (k as f64 * 0.6).min(60.0).to_radians());
        }
        let stopped = step.figures("phi", "rad");
        assert_eq!(stopped.output_range, [0.0, 60f64.to_radians()]);
        assert!(stopped.target_beyond_output());
        let text = Summary {
            axes: vec![stopped],
            ..Summary::default()
        }
        .text();
        assert!(
            text.contains(
                "phi: NOTE: the target 1.221730 rad (70.00 deg) lies beyond every value the \
                 output took (0.000000 rad (0.00 deg) to 1.047198 rad (60.00 deg)): beyond a \
                 stop, or never reached"
            ),
            "{text}"
        );
        // One that overshoots and settles back is no note.
        let mut step = StepResponse::new(0.0, 0.0, 1.0);
        for (k, y) in [0.5, 1.2, 1.0, 1.0].into_iter().enumerate() {
            step.push(k as f64 + 1.0, y);
        }
        assert!(!step.figures("phi", "").target_beyond_output());
    }
}

#[cfg(test)]
mod specification_tests {
    use super::*;

    fn axis(settling: Option<f64>, overshoot: Option<f64>, error: f64) -> AxisFigures {
        AxisFigures {
            name: "phi".into(),
            initial: 0.17,
            target: 0.0,
            rise_time: None,
            overshoot_percent: overshoot,
            settling_time: settling,
            steady_state_error: error,
            unit: "rad".into(),
            output_range: [0.0, 0.17],
        }
    }

    #[test]
    fn an_axis_meets_the_specification_only_settled_in_time_within_its_overshoot_and_error() {
        let spec = Specification::default();
        assert!(spec.met_by(&axis(Some(2.0), Some(10.0), 1e-3)));
        assert!(
            spec.met_by(&axis(Some(5.0), None, -0.017)),
            "no step, no overshoot"
        );
        assert!(!spec.met_by(&axis(None, Some(0.0), 0.0)), "never settled");
        assert!(!spec.met_by(&axis(Some(5.1), Some(0.0), 0.0)), "too slow");
        assert!(
            !spec.met_by(&axis(Some(2.0), Some(30.5), 0.0)),
            "overshoots"
        );
        assert!(
            !spec.met_by(&axis(Some(2.0), Some(0.0), -0.0175)),
            "the error beyond 1 deg"
        );
        assert!(!spec.met_by(&axis(Some(2.0), Some(0.0), f64::NAN)));
        assert_eq!(
            spec.text("rad"),
            "settling (2 %) <= 5 s, overshoot <= 30 %, |steady-state error| <= 1.00 deg"
        );
        let bad = Specification {
            overshoot_percent: f64::NAN,
            ..spec
        };
        assert_eq!(
            bad.problem().as_deref(),
            Some("overshoot_percent = NaN must be a number of at least 0")
        );
    }
}
