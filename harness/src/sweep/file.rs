//! The sweep file: its format, and the check of each `[[vary]]` entry.
use anyhow::anyhow;

use crate::scenario::Scenario;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub scenario: PathBuf,
    #[serde(default = "one")]
    pub samples: usize,
    #[serde(default)]
    pub seed: u64,
    #[serde(default, rename = "vary")]
    pub vary: Vec<Vary>,
    /// Boolean signals whose time true is added to the table (and to the base scenario's
    /// record and summary for the sweep), e.g. "plant.at_stop_H".
    #[serde(default)]
    pub flag: Vec<String>,
    /// Bounds of the specification per summary axis, over the scenario's (whose defaults are
    /// [`crate::summary::Specification`]'s).
    #[serde(default)]
    pub specification: Vec<AxisSpecification>,
    /// The folder of the sweep file.
    #[serde(skip)]
    pub dir: PathBuf,
}

fn one() -> usize {
    1
}

/// The bounds of one axis' specification that the sweep states.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpecification {
    /// The summary axis, by its name ("phi").
    pub axis: String,
    pub settling_time: Option<f64>,
    pub overshoot_percent: Option<f64>,
    pub steady_state_error: Option<f64>,
}

/// One varied parameter.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// "instance.parameter".
    pub parameter: String,
    pub values: Option<Vec<f64>>,
    pub grid: Option<Grid>,
    pub uniform: Option<Range>,
    pub log_uniform: Option<Range>,
    pub normal: Option<Normal>,
    /// The numbers are factors of the parameter's base value (the scenario's, else the FMU's
    /// start value).
    #[serde(default)]
    pub relative: bool,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    pub from: f64,
    pub to: f64,
    pub count: usize,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub low: f64,
    pub high: f64,
}

/// A normal distribution, cut to [low, high] when given (draws outside are drawn again).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normal {
    pub mean: f64,
    pub sd: f64,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

/// How a parameter varies.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Kind {
    Listed(Vec<f64>),
    Uniform(f64, f64),
    LogUniform(f64, f64),
    Normal {
        mean: f64,
        sd: f64,
        low: f64,
        high: f64,
    },
}

impl SweepFile {
    /// The base scenario with the sweep's flags recorded and summarized and its
    /// specification's bounds on the summary axes.
    pub fn base_of(&self, base: &Scenario) -> anyhow::Result<Scenario> {
        let mut s = base.clone();
        for (i, given) in self.specification.iter().enumerate() {
            let Some(axis) = s.summary.axis.iter_mut().find(|a| a.name == given.axis) else {
                return Err(anyhow!(
                    "[[specification]] {}: the scenario's summary has no axis \"{}\"{}",
                    i + 1,
                    given.axis,
                    crate::names::did_you_mean(
                        &given.axis,
                        base.summary.axis.iter().map(|a| a.name.as_str())
                    )
                ));
            };
            let spec = &mut axis.spec;
            for (bound, value) in [
                (&mut spec.settling_time, given.settling_time),
                (&mut spec.overshoot_percent, given.overshoot_percent),
                (&mut spec.steady_state_error, given.steady_state_error),
            ] {
                if let Some(v) = value {
                    *bound = v;
                }
            }
            if let Some(why) = spec.problem() {
                return Err(anyhow!(
                    "[[specification]] {} (axis {}): {why}",
                    i + 1,
                    given.axis
                ));
            }
        }
        for f in &self.flag {
            if !s.summary.flag.contains(f) {
                s.summary.flag.push(f.clone());
            }
            if !s.record.is_empty() && !s.record.contains(f) {
                s.record.push(f.clone());
            }
        }
        Ok(s)
    }

    pub fn load(path: &Path) -> anyhow::Result<SweepFile> {
        let text = crate::input::read_text(path, crate::input::MAX_TEXT)?;
        let mut s: SweepFile =
            toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        s.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        if s.samples == 0 {
            return Err(anyhow!("{}: samples = 0: nothing to run", path.display()));
        }
        Ok(s)
    }
}

impl Vary {
    /// How this entry (the `i`-th) varies, its numbers checked and scaled by its base value
    /// (`base(name)`, asked only for a relative entry).
    pub(super) fn kind(
        &self,
        i: usize,
        base: &impl Fn(&str) -> anyhow::Result<f64>,
    ) -> anyhow::Result<Kind> {
        let what = format!("[[vary]] {} ({})", i + 1, self.parameter);
        let given = [
            self.values.is_some(),
            self.grid.is_some(),
            self.uniform.is_some(),
            self.log_uniform.is_some(),
            self.normal.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(anyhow!(
                "{what}: give exactly one of values, grid, uniform, log_uniform, normal"
            ));
        }
        let scale = if self.relative {
            base(&self.parameter)?
        } else {
            1.0
        };
        let finite = |x: f64, name: &str| {
            if x.is_finite() {
                Ok(x)
            } else {
                Err(anyhow!("{what}: {name} = {x} is not a finite number"))
            }
        };
        Ok(if let Some(values) = &self.values {
            if values.is_empty() {
                return Err(anyhow!("{what}: values is empty"));
            }
            let scaled = values
                .iter()
                .map(|x| finite(*x, "a value").map(|x| x * scale))
                .collect::<anyhow::Result<Vec<_>>>()?;
            Kind::Listed(scaled)
        } else if let Some(g) = self.grid {
            finite(g.from, "from")?;
            finite(g.to, "to")?;
            if g.count == 0 {
                return Err(anyhow!("{what}: grid count = 0"));
            }
            let n = g.count;
            Kind::Listed(
                (0..n)
                    .map(|k| {
                        let x = if n == 1 {
                            g.from
                        } else {
                            g.from + (g.to - g.from) * k as f64 / (n - 1) as f64
                        };
                        x * scale
                    })
                    .collect(),
            )
        } else if let Some(r) = self.uniform.or(self.log_uniform) {
            let (lo, hi) = (
                finite(r.low, "low")? * scale,
                finite(r.high, "high")? * scale,
            );
            if lo >= hi {
                return Err(anyhow!("{what}: low must be below high"));
            }
            if self.log_uniform.is_some() {
                if lo <= 0.0 {
                    return Err(anyhow!("{what}: log_uniform needs low > 0"));
                }
                Kind::LogUniform(lo, hi)
            } else {
                Kind::Uniform(lo, hi)
            }
        } else {
            let n = self.normal.expect("one is given");
            let (mean, sd) = (finite(n.mean, "mean")? * scale, finite(n.sd, "sd")? * scale);
            if sd <= 0.0 {
                return Err(anyhow!("{what}: sd must be > 0"));
            }
            let low = n.low.map_or(f64::NEG_INFINITY, |x| x * scale);
            let high = n.high.map_or(f64::INFINITY, |x| x * scale);
            if low >= high || mean < low || mean > high {
                return Err(anyhow!("{what}: the mean must lie in [low, high]"));
            }
            Kind::Normal {
                mean,
                sd,
                low,
                high,
            }
        })
    }
}
