//! Parameter sweeps: many runs of one scenario with varied parameters, on every core, each
//! worker loading the FMUs once and resetting its instances between runs (fmi2Reset), with one
//! table row of summary figures per run.
//!
//! A sweep file:
//! ```toml
//! scenario = "task9_2_nonlinear.toml"   # relative to the sweep file
//! samples = 1000                        # runs per grid point (random entries drawn anew)
//! seed = 7
//! [[vary]]
//! parameter = "plant.theta_R"
//! uniform = { low = 0.8, high = 1.2 }
//! relative = true                       # factors of the base value
//! [[vary]]
//! parameter = "controller.K_phi"
//! values = [10.0, 12.0]                 # or grid = { from = 10.0, to = 14.0, count = 5 }
//! ```
//! Lists and grids make a Cartesian product; each of its points runs `samples` times.
use anyhow::anyhow;

use crate::described::Described;
use crate::master::{End, System};
use crate::scenario::{Scenario, Value};
use crate::summary::{summarize, Summary};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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
    /// The folder of the sweep file.
    #[serde(skip)]
    pub dir: PathBuf,
}

fn one() -> usize {
    1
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
enum Kind {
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
    /// The base scenario with the sweep's flags recorded and summarized.
    pub fn with_flags(&self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        for f in &self.flag {
            if !s.summary.flag.contains(f) {
                s.summary.flag.push(f.clone());
            }
            if !s.record.is_empty() && !s.record.contains(f) {
                s.record.push(f.clone());
            }
        }
        s
    }

    pub fn load(path: &Path) -> anyhow::Result<SweepFile> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("{}: cannot read: {e}", path.display()))?;
        let mut s: SweepFile =
            toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        s.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        if s.samples == 0 {
            return Err(anyhow!("{}: samples = 0: nothing to run", path.display()));
        }
        Ok(s)
    }
}

/// SplitMix64: the sweep's random numbers. Written here (not a crate's generator) because the
/// numbers are part of a sweep file's meaning: the same file must give the same runs with any
/// version of anything.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1) for draw `k` of variation `v` in run `run`: independent of the
/// order and the number of workers.
fn unit(seed: u64, run: usize, v: usize, k: u64) -> f64 {
    let bits = splitmix(splitmix(splitmix(seed ^ run as u64) ^ v as u64) ^ k);
    ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

fn draw(kind: &Kind, seed: u64, run: usize, v: usize) -> f64 {
    match *kind {
        Kind::Listed(_) => unreachable!("listed values are not drawn"),
        Kind::Uniform(lo, hi) => lo + (hi - lo) * unit(seed, run, v, 0),
        Kind::LogUniform(lo, hi) => (lo.ln() + (hi.ln() - lo.ln()) * unit(seed, run, v, 0)).exp(),
        Kind::Normal {
            mean,
            sd,
            low,
            high,
        } => {
            // Box-Muller, drawn again (up to 1000 times) until inside [low, high].
            for k in 0..1000u64 {
                let (u1, u2) = (unit(seed, run, v, 2 * k), unit(seed, run, v, 2 * k + 1));
                let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                let x = mean + sd * z;
                if x >= low && x <= high {
                    return x;
                }
            }
            mean.clamp(low, high)
        }
    }
}

/// The parameter values of every run: one row per run, one value per `[[vary]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub names: Vec<String>,
    pub runs: Vec<Vec<f64>>,
}

/// The values of each run of `sweep`; `base(name)` is a parameter's base value.
pub fn plan(sweep: &SweepFile, base: impl Fn(&str) -> anyhow::Result<f64>) -> anyhow::Result<Plan> {
    let mut kinds = Vec::new();
    for (i, v) in sweep.vary.iter().enumerate() {
        let what = format!("[[vary]] {} ({})", i + 1, v.parameter);
        let given = [
            v.values.is_some(),
            v.grid.is_some(),
            v.uniform.is_some(),
            v.log_uniform.is_some(),
            v.normal.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(anyhow!(
                "{what}: give exactly one of values, grid, uniform, log_uniform, normal"
            ));
        }
        let scale = if v.relative { base(&v.parameter)? } else { 1.0 };
        let finite = |x: f64, name: &str| {
            if x.is_finite() {
                Ok(x)
            } else {
                Err(anyhow!("{what}: {name} = {x} is not a finite number"))
            }
        };
        let kind = if let Some(values) = &v.values {
            if values.is_empty() {
                return Err(anyhow!("{what}: values is empty"));
            }
            let scaled = values
                .iter()
                .map(|x| finite(*x, "a value").map(|x| x * scale))
                .collect::<anyhow::Result<Vec<_>>>()?;
            Kind::Listed(scaled)
        } else if let Some(g) = v.grid {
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
        } else if let Some(r) = v.uniform.or(v.log_uniform) {
            let (lo, hi) = (
                finite(r.low, "low")? * scale,
                finite(r.high, "high")? * scale,
            );
            if lo >= hi {
                return Err(anyhow!("{what}: low must be below high"));
            }
            if v.log_uniform.is_some() {
                if lo <= 0.0 {
                    return Err(anyhow!("{what}: log_uniform needs low > 0"));
                }
                Kind::LogUniform(lo, hi)
            } else {
                Kind::Uniform(lo, hi)
            }
        } else {
            let n = v.normal.expect("one is given");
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
        };
        kinds.push(kind);
    }
    // The grid points: the product of the listed entries, the first varying slowest.
    let listed: Vec<&Vec<f64>> = kinds
        .iter()
        .filter_map(|k| match k {
            Kind::Listed(v) => Some(v),
            _ => None,
        })
        .collect();
    let points: usize = listed.iter().map(|v| v.len()).product();
    let total = points
        .checked_mul(sweep.samples)
        .filter(|n| *n <= 10_000_000)
        .ok_or_else(|| anyhow!("the sweep has more than 10^7 runs"))?;
    let mut runs = Vec::with_capacity(total);
    for run in 0..total {
        let (mut point, mut row) = (run / sweep.samples, Vec::new());
        // Mixed radix over the listed entries, the last fastest.
        let mut digits = vec![0usize; listed.len()];
        for (d, v) in digits.iter_mut().zip(&listed).rev() {
            *d = point % v.len();
            point /= v.len();
        }
        let mut l = 0;
        for (i, k) in kinds.iter().enumerate() {
            row.push(match k {
                Kind::Listed(v) => {
                    l += 1;
                    v[digits[l - 1]]
                }
                other => draw(other, sweep.seed, run, i),
            });
        }
        runs.push(row);
    }
    Ok(Plan {
        names: sweep.vary.iter().map(|v| v.parameter.clone()).collect(),
        runs,
    })
}

/// The scenario of one run: `base` with the run's values.
pub fn scenario_of(base: &Scenario, names: &[String], values: &[f64]) -> anyhow::Result<Scenario> {
    let mut s = base.clone();
    for (name, value) in names.iter().zip(values) {
        s.set_parameter(name, Value::Float(*value))?;
    }
    Ok(s)
}

/// The plan of `sweep` on `base`, relative variations taken from each parameter's base value:
/// the scenario's, else the FMU's start value (from the descriptions; nothing is loaded).
pub fn plan_for(sweep: &SweepFile, base: &Scenario) -> anyhow::Result<Plan> {
    let described = Described::read(base)?;
    plan(sweep, |name| {
        let (instance, parameter) =
            crate::scenario::split_name(name).map_err(|e| anyhow!("[[vary]] {e}"))?;
        let md = described
            .description(instance)
            .ok_or_else(|| anyhow!("[[vary]] \"{name}\": there is no instance \"{instance}\""))?;
        let spec = base.fmus.iter().find(|f| f.name == instance);
        if let Some(Value::Float(x)) = spec.and_then(|f| f.parameters.get(parameter)) {
            return Ok(*x);
        }
        md.variable(parameter)
            .and_then(|v| v.start.as_deref())
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| {
                anyhow!(
                    "[[vary]] \"{name}\" is relative, but the parameter has no numeric start value"
                )
            })
    })
}

/// What one run gave.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The run's index in the plan.
    pub index: usize,
    pub values: Vec<f64>,
    pub summary: Option<Summary>,
    /// complete, terminated, discarded or failed.
    pub status: &'static str,
    pub message: String,
    /// The run completed and every axis settled: over the last 10 % of the time its output
    /// moves by at most 2 % of its largest distance from the target during the run.
    pub converged: bool,
    /// The recorded times and each summary axis' output there, for the envelope.
    pub times: Vec<f64>,
    pub traces: Vec<Vec<f64>>,
}

fn outcome(
    index: usize,
    values: Vec<f64>,
    s: &Scenario,
    result: anyhow::Result<crate::results::Run>,
) -> Outcome {
    let run = match result {
        Ok(run) => run,
        Err(e) => {
            return Outcome {
                index,
                values,
                summary: None,
                status: "failed",
                message: format!("{e:#}"),
                converged: false,
                times: vec![],
                traces: vec![],
            }
        }
    };
    let times = run.times();
    let traces: Vec<Vec<f64>> = s
        .summary
        .axis
        .iter()
        .map(|a| run.column(&a.output).unwrap_or_default())
        .collect();
    let (status, message) = match &run.end {
        End::Complete => ("complete", String::new()),
        End::Terminated(m) => ("terminated", m.clone()),
        End::Discarded(m) => ("discarded", m.clone()),
        End::Failed(m) => ("failed", m.clone()),
    };
    match summarize(&run, &s.summary) {
        Ok(summary) => {
            let converged = status == "complete" && settled(&times, &traces, &summary);
            Outcome {
                index,
                values,
                summary: Some(summary),
                status,
                message,
                converged,
                times,
                traces,
            }
        }
        Err(e) => Outcome {
            index,
            values,
            summary: None,
            status: "failed",
            message: format!("summary: {e:#}"),
            converged: false,
            times,
            traces,
        },
    }
}

/// Whether every axis settled (see [`Outcome::converged`]).
fn settled(times: &[f64], traces: &[Vec<f64>], summary: &Summary) -> bool {
    let (Some(&t0), Some(&t1)) = (times.first(), times.last()) else {
        return false;
    };
    let late = t1 - 0.1 * (t1 - t0);
    traces.iter().zip(&summary.axes).all(|(y, a)| {
        let largest = y.iter().fold(0.0f64, |m, v| m.max((v - a.target).abs()));
        let (lo, hi) = times
            .iter()
            .zip(y)
            .filter(|(t, _)| **t >= late)
            .fold((f64::MAX, f64::MIN), |(lo, hi), (_, v)| {
                (lo.min(*v), hi.max(*v))
            });
        y.iter().all(|v| v.is_finite()) && hi - lo <= 0.02 * largest + 1e-12
    })
}

/// A sweep ready to run: its base scenario, its plan, and one system per worker, kept from one
/// call of [`Sweep::run`] to the next (one extraction and library per FMU file; instances
/// reset between runs with fmi2Reset).
pub struct Sweep {
    pub base: Scenario,
    pub plan: Plan,
    systems: Vec<Option<System>>,
    builds: usize,
}

impl Sweep {
    /// The sweep of `file`: its scenario with the file's flags, and its plan.
    pub fn load(file: &SweepFile, workers: usize) -> anyhow::Result<Sweep> {
        let base = file.with_flags(&Scenario::load(&file.dir.join(&file.scenario))?);
        let plan = plan_for(file, &base)?;
        Ok(Sweep::new(base, plan, workers))
    }

    pub fn new(base: Scenario, plan: Plan, workers: usize) -> Sweep {
        Sweep {
            base,
            plan,
            systems: (0..workers.max(1)).map(|_| None).collect(),
            builds: 0,
        }
    }

    /// How many systems the sweep has built so far (one per worker, unless a run broke its
    /// instances).
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// Runs the plan's runs `which` (indices into `plan.runs`) on the workers' threads; a run
    /// that fails is a row with its message. The outcomes are in the order of `which` whatever
    /// the number of workers. `progress(done)` is called after each run. With `runs_folder`,
    /// each run's recording is written there too, as `run<index>.csv`.
    pub fn run(
        &mut self,
        which: &[usize],
        runs_folder: Option<&Path>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> anyhow::Result<Vec<Outcome>> {
        let Sweep {
            base,
            plan,
            systems,
            ..
        } = self;
        if let Some(i) = which.iter().find(|i| **i >= plan.runs.len()) {
            return Err(anyhow!(
                "run {i}: the sweep has runs 0 to {}",
                plan.runs.len().saturating_sub(1)
            ));
        }
        // The base with every varied parameter, so that building checks their names: each
        // worker's first build refuses a wrong one before it runs anything.
        let template = scenario_of(
            base,
            &plan.names,
            plan.runs.first().map_or(&[][..], |r| r.as_slice()),
        )?;
        let next = AtomicUsize::new(0);
        let done = AtomicUsize::new(0);
        let builds = AtomicUsize::new(0);
        let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; which.len()]);
        let workers = systems.len().min(which.len().max(1));
        let (base, plan, template) = (&*base, &*plan, &template);
        std::thread::scope(|scope| -> anyhow::Result<()> {
            let mut handles = Vec::new();
            for system in systems.iter_mut().take(workers) {
                let (next, done, builds, results) = (&next, &done, &builds, &results);
                handles.push(scope.spawn(move || -> anyhow::Result<()> {
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&i) = which.get(k) else {
                            return Ok(());
                        };
                        let values = plan.runs[i].clone();
                        let s = scenario_of(base, &plan.names, &values)?;
                        let result = match system {
                            Some(sys) => sys.reset().and_then(|()| {
                                sys.described.set_parameters(&plan.names, &values)?;
                                sys.run(|_| {})
                            }),
                            None => {
                                let mut sys = System::build(template, false)
                                    .map_err(|e| anyhow!("the sweep's scenario: {e:#}"))?;
                                builds.fetch_add(1, Ordering::Relaxed);
                                let r = sys
                                    .described
                                    .set_parameters(&plan.names, &values)
                                    .and_then(|()| sys.run(|_| {}));
                                *system = Some(sys);
                                r
                            }
                        };
                        // A run that broke its instances (a failure mid-run) leaves them to be
                        // made anew for the next.
                        if result.as_ref().map_or(true, |r| !r.end.is_complete()) {
                            *system = None;
                        }
                        if let (Some(folder), Ok(r)) = (runs_folder, &result) {
                            crate::results::write_csv(r, &folder.join(format!("run{i}.csv")))?;
                        }
                        let o = outcome(i, values, &s, result);
                        results.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(o);
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    }
                }));
            }
            for h in handles {
                h.join().map_err(|_| anyhow!("a sweep worker panicked"))??;
            }
            Ok(())
        })?;
        self.builds += builds.into_inner();
        Ok(results
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .into_iter()
            .map(|o| o.expect("every run ran"))
            .collect())
    }

    /// Every run's index, for [`Sweep::run`].
    pub fn all(&self) -> Vec<usize> {
        (0..self.plan.runs.len()).collect()
    }
}

/// Runs every run of `plan` on `workers` threads (see [`Sweep::run`]).
pub fn run(
    base: &Scenario,
    plan: &Plan,
    workers: usize,
    runs_folder: Option<&Path>,
    progress: &(dyn Fn(usize) + Sync),
) -> anyhow::Result<Vec<Outcome>> {
    let mut sweep = Sweep::new(base.clone(), plan.clone(), workers);
    let all = sweep.all();
    sweep.run(&all, runs_folder, progress)
}

/// The table of a sweep as CSV: the run, the varied values, the status, then per axis rise
/// time, overshoot, settling time and steady-state error, per limit peak and time beyond, per
/// flag the time it is true, whether it converged, and the message.
pub fn table(plan: &Plan, outcomes: &[Outcome], base: &Scenario) -> String {
    header(plan, base) + &rows(outcomes, base)
}

/// The header line of [`table`].
pub fn header(plan: &Plan, base: &Scenario) -> String {
    columns(plan, base).join(",") + "\n"
}

/// The names of the table's columns.
pub fn columns(plan: &Plan, base: &Scenario) -> Vec<String> {
    let mut header: Vec<String> = vec!["run".into()];
    header.extend(plan.names.iter().cloned());
    header.push("status".into());
    for a in &base.summary.axis {
        for f in [
            "rise_time",
            "overshoot_percent",
            "settling_time",
            "steady_state_error",
        ] {
            header.push(format!("{}.{f}", a.name));
        }
    }
    for l in &base.summary.limit {
        header.push(format!("{}.peak", l.signal));
        header.push(format!("{}.time_beyond", l.signal));
    }
    for f in &base.summary.flag {
        header.push(format!("{f}.time"));
    }
    header.push("converged".into());
    header.push("message".into());
    header
}

/// The lines of [`table`] for `outcomes`, each named by its run's index: the rows of a sweep's
/// parts, joined, are the rows of the whole.
pub fn rows(outcomes: &[Outcome], base: &Scenario) -> String {
    let mut out = String::new();
    for o in outcomes {
        let row: Vec<String> = cells(o, base).iter().map(Cell::to_string).collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// One cell of a sweep's table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Run(usize),
    /// A varied value or a figure; None where the run has no summary or the figure is
    /// undefined (never risen, never settled).
    Number(Option<f64>),
    Status(&'static str),
    Converged(bool),
    Message(String),
}

impl std::fmt::Display for Cell {
    /// The cell as the CSV table writes it: numbers in Rust's shortest round-trip form,
    /// nothing for None, the message on one line, quoted, its quotes doubled (RFC 4180).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Run(i) => write!(f, "{i}"),
            Cell::Number(Some(x)) => write!(f, "{x:?}"),
            Cell::Number(None) => Ok(()),
            Cell::Status(s) => f.write_str(s),
            Cell::Converged(c) => write!(f, "{c}"),
            Cell::Message(m) => write!(f, "\"{}\"", one_line(m).replace('"', "\"\"")),
        }
    }
}

/// A message on one line: its lines trimmed and joined by " | ".
pub fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" | ")
}

/// The cells of `o`'s row, in the order of [`columns`].
pub fn cells(o: &Outcome, base: &Scenario) -> Vec<Cell> {
    let mut row = vec![Cell::Run(o.index)];
    row.extend(o.values.iter().map(|v| Cell::Number(Some(*v))));
    row.push(Cell::Status(o.status));
    let figures =
        base.summary.axis.len() * 4 + base.summary.limit.len() * 2 + base.summary.flag.len();
    match &o.summary {
        Some(s) => {
            for a in &s.axes {
                row.push(Cell::Number(a.rise_time));
                row.push(Cell::Number(a.overshoot_percent));
                row.push(Cell::Number(a.settling_time));
                row.push(Cell::Number(Some(a.steady_state_error)));
            }
            for l in &s.limits {
                row.push(Cell::Number(Some(l.peak)));
                row.push(Cell::Number(Some(l.time_beyond)));
            }
            for (_, t) in &s.flags {
                row.push(Cell::Number(Some(*t)));
            }
        }
        None => row.extend(std::iter::repeat_n(Cell::Number(None), figures)),
    }
    row.push(Cell::Converged(o.converged));
    row.push(Cell::Message(o.message.clone()));
    row
}

/// The envelope of the summary axes' outputs over all runs: per recorded time of the longest
/// run, the smallest and the largest value, as a run with columns `<output> min` and `max`.
pub fn envelope(outcomes: &[Outcome], base: &Scenario) -> crate::results::Run {
    let times = outcomes
        .iter()
        .map(|o| &o.times)
        .max_by_key(|t| t.len())
        .cloned()
        .unwrap_or_default();
    let mut columns = Vec::new();
    for a in &base.summary.axis {
        columns.push(format!("{} min", a.output));
        columns.push(format!("{} max", a.output));
    }
    let width = 1 + columns.len();
    let mut rows = vec![f64::NAN; times.len() * width];
    for (k, t) in times.iter().enumerate() {
        rows[k * width] = *t;
    }
    for o in outcomes {
        for (a, trace) in o.traces.iter().enumerate() {
            for (k, y) in trace.iter().enumerate().filter(|(_, y)| y.is_finite()) {
                let (lo, hi) = (k * width + 1 + 2 * a, k * width + 2 + 2 * a);
                rows[lo] = if rows[lo].is_nan() {
                    *y
                } else {
                    rows[lo].min(*y)
                };
                rows[hi] = if rows[hi].is_nan() {
                    *y
                } else {
                    rows[hi].max(*y)
                };
            }
        }
    }
    crate::results::Run {
        columns,
        rows,
        text_columns: vec![],
        texts: vec![],
        end: End::Complete,
    }
}

/// An SVG histogram of `values` (the finite ones) in 30 bins.
pub fn write_histogram(
    values: &[f64],
    label: &str,
    title: &str,
    path: &Path,
) -> anyhow::Result<()> {
    use plotters::prelude::*;
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let (lo, hi) = v
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let (lo, hi) = if v.is_empty() {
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
        root.present().map_err(err)?;
    }
    crate::results::write_atomically(path, |w| {
        use std::io::Write;
        w.write_all(svg.as_bytes())
    })
}
