//! Scenario files (TOML): which FMUs, their parameters, connections, external input signals,
//! timing, what to record and what to summarize.
use anyhow::anyhow;

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A value given to a parameter or start value, as the TOML file types it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Integer(i64),
    Float(f64),
    Text(String),
}

/// A value checked against the type of the variable it is for.
#[derive(Debug, Clone, PartialEq)]
pub enum Given {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x:?}"),
            Value::Text(t) => write!(f, "{t:?}"),
        }
    }
}

impl Value {
    /// The value for a variable of type `kind`, or why it cannot be: a Real takes a number, an
    /// Integer a whole number in the Int32 range, a Boolean true or false, a String a string.
    pub fn for_type(&self, kind: model_description::VariableType) -> anyhow::Result<Given> {
        use model_description::VariableType as T;
        let given = match (kind, self) {
            (T::Real, Value::Float(x)) => Some(Given::Real(*x)),
            (T::Real, Value::Integer(i)) => Some(Given::Real(*i as f64)),
            (T::Integer | T::Enumeration, Value::Integer(i)) => {
                i32::try_from(*i).ok().map(Given::Integer)
            }
            (T::Integer | T::Enumeration, Value::Float(x)) => {
                (x.fract() == 0.0 && *x >= i32::MIN as f64 && *x <= i32::MAX as f64)
                    .then_some(Given::Integer(*x as i32))
            }
            (T::Boolean, Value::Bool(b)) => Some(Given::Boolean(*b)),
            (T::String, Value::Text(t)) => Some(Given::Text(t.clone())),
            _ => None,
        };
        given.ok_or_else(|| {
            let wanted = match kind {
                T::Real => "a number",
                T::Integer | T::Enumeration => "a whole number from -2147483648 to 2147483647",
                T::Boolean => "true or false",
                T::String => "a string",
            };
            let name = kind.element();
            let a = if name.starts_with(['E', 'I']) {
                "an"
            } else {
                "a"
            };
            anyhow!("{a} {name} variable takes {wanted}, not {self}")
        })
    }
}

/// One FMU instance of the system.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSpec {
    /// The instance name, unique in the scenario.
    pub name: String,
    /// The .fmu file, relative to the scenario file.
    pub path: PathBuf,
    /// Parameters and start values, set before initialization.
    #[serde(default)]
    pub parameters: BTreeMap<String, Value>,
}

/// `from = "plant.y_H"`, `to = "controller.y_H"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    pub from: String,
    pub to: String,
}

pub use heli_signal::spec::{Interpolation, Spec as Signal};

/// `to = "controller.phi_ref"` driven by `signal`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Input {
    pub to: String,
    pub signal: Signal,
}

/// What to do with an algebraic loop among the connections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum LoopPolicy {
    /// Report it by name and stop.
    #[default]
    Error,
    /// Solve it by fixed-point iteration at each communication point.
    Iterate,
}

/// A controlled axis for the summary: its output, and its reference (a variable or a value).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSummary {
    pub name: String,
    pub output: String,
    #[serde(default)]
    pub reference: Option<String>,
    #[serde(default)]
    pub reference_value: Option<f64>,
    /// What its step response must do to meet the specification (a sweep's table says, per
    /// run, whether it does).
    #[serde(default)]
    pub spec: crate::summary::Specification,
}

/// A signal with a limit for the summary: its peak and the time it spends beyond the limit.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitSummary {
    pub signal: String,
    pub limit: f64,
}

/// What the summary reports.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SummarySpec {
    #[serde(default)]
    pub axis: Vec<AxisSummary>,
    #[serde(default)]
    pub limit: Vec<LimitSummary>,
    /// Boolean signals whose time true is reported (e.g. plant.overcurrent).
    #[serde(default)]
    pub flag: Vec<String>,
}

/// The lab's heli_record.csv (Task 15, Heli_data_log.m): PHI_desired, PHI_actual, PSI_desired,
/// PSI_actual and the time, one row per output interval.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabRecord {
    pub path: PathBuf,
    pub phi_desired: String,
    pub phi_actual: String,
    pub psi_desired: String,
    pub psi_actual: String,
}

/// A whole scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub start: f64,
    pub stop: f64,
    /// The communication step size.
    pub step: f64,
    /// Recording interval; a multiple of `step`, by default `step`.
    pub output_interval: Option<f64>,
    /// Relative tolerance given to every FMU's fmi2SetupExperiment.
    pub tolerance: Option<f64>,
    #[serde(rename = "fmu")]
    pub fmus: Vec<FmuSpec>,
    #[serde(default, rename = "connection")]
    pub connections: Vec<Connection>,
    #[serde(default, rename = "input")]
    pub inputs: Vec<Input>,
    /// Variables to record, "instance.variable"; empty: every output of every instance.
    #[serde(default)]
    pub record: Vec<String>,
    #[serde(default)]
    pub algebraic_loops: LoopPolicy,
    #[serde(default = "max_iterations")]
    pub max_iterations: usize,
    #[serde(default = "iteration_tolerance")]
    pub iteration_tolerance: f64,
    /// Pass and record NaN and infinite values instead of ending the run at the first.
    #[serde(default)]
    pub allow_non_finite: bool,
    #[serde(default)]
    pub summary: SummarySpec,
    pub lab_record: Option<LabRecord>,
    /// The folder of the scenario file; paths are relative to it.
    #[serde(skip)]
    pub dir: PathBuf,
}

/// The most communication steps a scenario may have (10^4 s at 1 us: hours of run time).
pub const MAX_STEPS: f64 = 1e10;

fn max_iterations() -> usize {
    100
}

fn iteration_tolerance() -> f64 {
    1e-12
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(path: &Path) -> anyhow::Result<Scenario> {
        let text = crate::input::read_text(path, crate::input::MAX_TEXT)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scenario::from_toml(&text, dir).map_err(|e| anyhow!("{}: {e}", path.display()))
    }

    /// The scenario of TOML `text`, checked; its paths are relative to `dir`.
    pub fn from_toml(text: &str, dir: PathBuf) -> anyhow::Result<Scenario> {
        let mut s: Scenario = toml::from_str(text)?;
        s.dir = dir;
        s.check()?;
        Ok(s)
    }

    fn check(&self) -> anyhow::Result<()> {
        let mut seen = std::collections::HashSet::new();
        if let Some(twice) = self.record.iter().find(|r| !seen.insert(r.as_str())) {
            return Err(anyhow!(
                "record names \"{twice}\" twice: each variable is recorded once"
            ));
        }
        for a in &self.summary.axis {
            if let Some(why) = a.spec.problem() {
                return Err(anyhow!("[summary] axis \"{}\": spec: {why}", a.name));
            }
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(anyhow!(
                "step = {} s must be a finite number > 0",
                self.step
            ));
        }
        if !(self.stop.is_finite() && self.stop > self.start) {
            return Err(anyhow!(
                "stop = {} s must be after start = {} s",
                self.stop,
                self.start
            ));
        }
        if self.step > self.stop - self.start {
            return Err(anyhow!(
                "step = {} s is longer than the run, stop - start = {} s: make the step shorter \
                 (a span that is no multiple of the step ends with one shorter step)",
                self.step,
                self.stop - self.start
            ));
        }
        let ratio = self.output_interval.unwrap_or(self.step) / self.step;
        if (ratio - ratio.round()).abs() > 1e-9 || ratio < 0.5 {
            let k = ratio.round().max(1.0);
            return Err(anyhow!(
                "output_interval = {} s must be a whole multiple of step = {} s: give a multiple \
                 (output_interval = {} s records {})",
                self.output_interval.unwrap_or(0.0),
                self.step,
                self.step * k,
                if k == 1.0 {
                    "every step".to_string()
                } else {
                    format!("every {k} steps")
                }
            ));
        }
        let mut names = std::collections::HashSet::new();
        for f in &self.fmus {
            if f.name.is_empty() || f.name.contains('.') {
                return Err(anyhow!(
                    "[[fmu]] name \"{}\" must be non-empty and without '.'",
                    f.name
                ));
            }
            if !names.insert(&f.name) {
                return Err(anyhow!("[[fmu]] name \"{}\" is used twice", f.name));
            }
        }
        if self.fmus.is_empty() {
            return Err(anyhow!("the scenario names no [[fmu]]"));
        }
        let steps = (self.stop - self.start) / self.step;
        if steps.is_nan() || steps > MAX_STEPS {
            return Err(anyhow!(
                "(stop - start) / step = ({} - {}) / {} = {steps:e} communication steps, more than {MAX_STEPS:e}",
                self.stop, self.start, self.step
            ));
        }
        if let Some(lab) = &self.lab_record {
            let text = lab.path.to_string_lossy();
            if crate::input::safe_relative(&text).is_none() {
                return Err(anyhow!(
                    "[lab_record] path = \"{text}\" must be a relative path inside the output folder (no root, no \"..\")"
                ));
            }
        }
        Ok(())
    }

    /// Recording every `record_every` communication steps.
    pub fn record_every(&self) -> usize {
        (self.output_interval.unwrap_or(self.step) / self.step).round() as usize
    }

    /// The number of communication steps.
    pub fn steps(&self) -> usize {
        ((self.stop - self.start) / self.step - 1e-9).ceil() as usize
    }

    /// What a run does with a span that is no multiple of the step, if it is none: the last
    /// step is shorter and ends at the stop time.
    pub fn shorter_last_step(&self) -> Option<String> {
        let last = self.step_size(self.steps() - 1);
        (last < self.step * (1.0 - 1e-9)).then(|| {
            format!(
                "stop - start = {} s is no multiple of step = {} s: the run ends with one \
                 shorter step of {} s, to the stop time",
                self.stop - self.start,
                self.step,
                (last * 1e9).round() / 1e9
            )
        })
    }

    /// The size of step `k` of `0..steps()`: the step, but the last one ends at the stop time.
    pub fn step_size(&self, k: usize) -> f64 {
        self.step_size_of(k, self.steps())
    }

    /// Communication point `k` of `0..=n`, `n` = `steps()` counted once by the caller (a
    /// division and a rounding less at every communication point): the last one is the stop
    /// time.
    #[inline]
    pub fn time_of(&self, k: usize, n: usize) -> f64 {
        if k == n {
            self.stop
        } else {
            self.start + k as f64 * self.step
        }
    }

    /// [`Scenario::step_size`] with `n` = `steps()` already counted.
    #[inline]
    pub fn step_size_of(&self, k: usize, n: usize) -> f64 {
        if k + 1 == n {
            self.stop - self.time_of(k, n)
        } else {
            self.step
        }
    }

    /// The files the scenario reads, each with what it is: its FMUs and its signal tables.
    pub fn input_files(&self) -> Vec<(PathBuf, String)> {
        let fmus = self.fmus.iter().map(|f| {
            (
                self.resolve(&f.path),
                format!("the FMU of instance \"{}\"", f.name),
            )
        });
        let tables = self.inputs.iter().filter_map(|i| match &i.signal {
            Signal::Table { path, .. } => Some((
                self.resolve(path),
                format!("the table of the input to {}", i.to),
            )),
            _ => None,
        });
        fmus.chain(tables).collect()
    }

    /// Refuses outputs (files to be written) that are one of the scenario's own files, before
    /// anything runs: a result written over its input would lose it.
    pub fn refuse_overwriting_inputs(
        &self,
        scenario: &Path,
        outputs: &[PathBuf],
    ) -> anyhow::Result<()> {
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        let mut inputs = self.input_files();
        inputs.push((scenario.to_path_buf(), "the scenario".into()));
        for out in outputs {
            if let Some((_, what)) = inputs.iter().find(|(input, _)| same(out, input)) {
                return Err(anyhow!(
                    "{} would be written over {what}, which this run reads; give another --out",
                    out.display()
                ));
            }
        }
        Ok(())
    }

    /// A path of the scenario, relative to its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }
}

impl Scenario {
    /// Gives `value` to the parameter "instance.parameter" `name`, replacing the scenario's
    /// own value if it has one.
    pub fn set_parameter(&mut self, name: &str, value: Value) -> anyhow::Result<()> {
        let (instance, parameter) = split_name(name)?;
        let spec = self
            .fmus
            .iter_mut()
            .find(|f| f.name == instance)
            .ok_or_else(|| anyhow!("\"{name}\": the scenario has no instance \"{instance}\""))?;
        spec.parameters.insert(parameter.to_string(), value);
        Ok(())
    }
}

/// Splits "instance.variable" at the first '.'.
pub fn split_name(full: &str) -> anyhow::Result<(&str, &str)> {
    full.split_once('.')
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .ok_or_else(|| anyhow!("\"{full}\" is not of the form instance.variable"))
}
