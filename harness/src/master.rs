//! The co-simulation master: loads and instantiates the FMUs of a [`Described`] system, and
//! runs it.
//!
//! At each communication point t_k the outputs are read in dependency order and passed on at
//! once, so an output with direct feedthrough (the controller's voltages) is computed from
//! inputs that are already those of t_k (the plant's angles at t_k); then every FMU steps from
//! t_k to t_k+1 with its inputs held.
use anyhow::anyhow;

pub use crate::described::Described;
use crate::fmu::{CallError, Description, Fmu, Instance};
use crate::plan::{Op, VarRef, BATCH};
pub use crate::results::{End, Run};
use crate::scenario::{Given, Scenario};
use model_description::{ScalarVariable, VariableType};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An FMU instance of the system.
pub struct Member {
    pub name: String,
    pub fmu: Fmu,
    pub instance: Instance,
}

/// A system ready to run: a [`Described`] system with its FMUs loaded and instantiated.
pub struct System {
    pub described: Described,
    pub members: Vec<Member>,
    /// Value buffer: one slot per connected output.
    buffer: Vec<f64>,
    /// The String values of the buffer's slots.
    texts: Vec<String>,
    /// The String values of one recorded row, and which recorded columns are Strings.
    record_texts: Vec<String>,
    text_columns: Vec<usize>,
    /// The values of one batched get or set call.
    scratch: Vec<f64>,
}

impl System {
    /// Resets every instance (fmi2Reset), for another run of the same system.
    pub fn reset(&mut self) -> anyhow::Result<()> {
        for m in &self.members {
            m.instance
                .reset()
                .map_err(|e| anyhow!("{}: fmi2Reset: {e}", m.name))?;
        }
        Ok(())
    }

    /// The scenario the system runs.
    pub fn scenario(&self) -> &Scenario {
        &self.described.scenario
    }

    /// The variables recorded, in the order of the run's columns.
    pub fn recorded(&self) -> &[VarRef] {
        &self.described.recorded
    }
}

impl System {
    /// Describes the system of `s` from its FMUs' descriptions, then loads and instantiates
    /// it: every name and check of the scenario is settled before any FMU code runs.
    pub fn build(s: &Scenario, logging_on: bool) -> anyhow::Result<System> {
        System::instantiate(Described::read(s)?, logging_on)
    }

    /// Loads the FMUs of `described` (each distinct file once, together on threads) and
    /// instantiates its members.
    pub fn instantiate(described: Described, logging_on: bool) -> anyhow::Result<System> {
        let mut budget = crate::archive::Budget::default();
        let descriptions: Vec<&Description> =
            described.members.iter().map(|m| &m.description).collect();
        let keys: Vec<PathBuf> = descriptions
            .iter()
            .map(|d| std::fs::canonicalize(&d.path).unwrap_or_else(|_| d.path.clone()))
            .collect();
        let mut opening = open_distinct(&descriptions, &keys, &mut budget);
        let mut fmus: Vec<Fmu> = Vec::new();
        // Instances of one FMU file share its extraction and its library (one copy of the
        // code for the instruction cache, one extraction on disk), unless the FMU says it can
        // be instantiated only once per process.
        let mut opened: Vec<(PathBuf, Fmu)> = Vec::new();
        for (i, m) in described.members.iter().enumerate() {
            let key = &keys[i];
            let fmu = match opened.iter().find(|(p, f)| p == key && f.shareable()) {
                Some((_, f)) => f.clone(),
                None => {
                    let fmu = match opening[i].take() {
                        Some(first) => first,
                        None => Fmu::open_described(m.description.clone(), &mut budget),
                    }
                    .map_err(|e| anyhow!("[[fmu]] \"{}\": {e}", m.name))?;
                    opened.push((key.clone(), fmu.clone()));
                    fmu
                }
            };
            fmus.push(fmu);
        }
        let mut members = Vec::new();
        for (m, fmu) in described.members.iter().zip(fmus) {
            let instance = fmu.instantiate(&m.name, logging_on)?;
            members.push(Member {
                name: m.name.clone(),
                fmu,
                instance,
            });
        }
        let (slots, recorded) = (described.plan.slots, &described.recorded);
        Ok(System {
            members,
            buffer: vec![0.0; slots],
            texts: vec![String::new(); slots],
            record_texts: vec![String::new(); recorded.len()],
            text_columns: recorded
                .iter()
                .enumerate()
                .filter(|(_, v)| v.var.kind == VariableType::String)
                .map(|(i, _)| i)
                .collect(),
            scratch: vec![0.0; BATCH],
            described,
        })
    }

    fn exchange(&mut self, t: f64, s: &Scenario) -> Result<(), CallError> {
        for (i, (to, src)) in self.described.inputs.iter().enumerate() {
            let x = src.at(t);
            if !x.is_finite() && !s.allow_non_finite {
                return Err(CallError::Failed(format!(
                    "input {} (-> {}) is {x}",
                    i + 1,
                    s.inputs[i].to
                )));
            }
            let fits = match to.var.kind {
                VariableType::Boolean => x == 0.0 || x == 1.0,
                VariableType::Integer | VariableType::Enumeration => {
                    x.fract() == 0.0 && x >= i32::MIN as f64 && x <= i32::MAX as f64
                }
                _ => true,
            };
            if !fits && x.is_finite() {
                return Err(CallError::Failed(format!(
                    "input {} (-> {}) is {x}, but {} is {}: it takes {}",
                    i + 1,
                    s.inputs[i].to,
                    s.inputs[i].to,
                    to.var.kind.element(),
                    if to.var.kind == VariableType::Boolean {
                        "0 (false) or 1 (true)"
                    } else {
                        "whole numbers in the Int32 range"
                    }
                )));
            }
            self.members[to.member].instance.set(&to.var, x)?;
        }
        if !self.described.plan.iterate {
            return self.pass_on(s);
        }
        for _ in 0..s.max_iterations {
            let before = self.buffer.clone();
            self.pass_on(s).map_err(|e| match e {
                CallError::Failed(m) => {
                    CallError::Failed(format!("iterating the algebraic loop: {m}"))
                }
                other => other,
            })?;
            let converged = self
                .buffer
                .iter()
                .zip(&before)
                .all(|(a, b)| (a - b).abs() <= s.iteration_tolerance * (1.0 + b.abs()));
            if converged {
                return Ok(());
            }
        }
        Err(CallError::Failed(format!(
            "the algebraic loop did not converge at t = {t} within {} iterations (tolerance {})",
            s.max_iterations, s.iteration_tolerance
        )))
    }

    /// One pass of the exchange plan: the connected outputs read, each passed on.
    #[inline]
    fn pass_on(&mut self, s: &Scenario) -> Result<(), CallError> {
        let finite = (!s.allow_non_finite).then_some(&self.described.slot_names[..]);
        run_ops(
            &self.members,
            &self.described.plan.ops,
            &mut self.buffer,
            &mut self.texts,
            &mut self.scratch,
            finite,
        )
    }

    /// Appends the recorded values to `out`, and the recorded String values to `texts`.
    fn record(&mut self, out: &mut Vec<f64>, texts: &mut Vec<String>) -> Result<(), CallError> {
        let start = out.len();
        out.resize(start + self.described.recorded.len(), 0.0);
        run_ops(
            &self.members,
            &self.described.record_ops,
            &mut out[start..],
            &mut self.record_texts,
            &mut self.scratch,
            None,
        )?;
        for &i in &self.text_columns {
            texts.push(std::mem::take(&mut self.record_texts[i]));
        }
        Ok(())
    }

    /// Runs the system's scenario; `progress` is called with the fraction done.
    pub fn run(&mut self, mut progress: impl FnMut(f64)) -> anyhow::Result<Run> {
        let s = Arc::clone(&self.described.scenario);
        let s = &*s;
        let stop = Some(s.stop);
        for (spec, m) in s.fmus.iter().zip(&self.members) {
            m.instance.setup_experiment(s.tolerance, s.start, stop)?;
            for (name, value) in &spec.parameters {
                let v = m.fmu.variable(name).expect("checked when described");
                let given = value.for_type(v.kind)?;
                set_given(&m.instance, v, &given).map_err(|e| {
                    anyhow!("[[fmu]] \"{}\": setting {name} = {value}: {e}", spec.name)
                })?;
            }
        }
        for m in &self.members {
            m.instance.enter_initialization_mode()?;
        }
        self.exchange(s.start, s)?;
        for m in &self.members {
            m.instance.exit_initialization_mode()?;
        }
        let mut run = Run {
            columns: self
                .described
                .recorded
                .iter()
                .map(|v| self.described.full_name(v))
                .collect(),
            units: self
                .described
                .recorded
                .iter()
                .map(|v| v.var.unit.clone().unwrap_or_default())
                .collect(),
            rows: Vec::new(),
            text_columns: self.text_columns.clone(),
            texts: Vec::new(),
            end: End::Complete,
        };
        run.end = match self.steps(s, &mut run, &mut progress) {
            Ok(end) => end,
            Err(why) => End::Failed(why.to_string()),
        };
        if run.end.is_complete() {
            for m in &self.members {
                if let Err(e) = m.instance.terminate() {
                    run.end = End::Failed(e.to_string());
                    break;
                }
            }
        }
        Ok(run)
    }

    /// The communication points of the run, recorded into `run`; how the run ended, or why it
    /// failed.
    fn steps(
        &mut self,
        s: &Scenario,
        run: &mut Run,
        progress: &mut impl FnMut(f64),
    ) -> anyhow::Result<End> {
        let n = s.steps();
        let every = s.record_every();
        // The next point recorded, every `every`-th (a counter rather than k % every: no
        // integer division per point).
        let mut next_recorded = 0;
        for k in 0..=n {
            let t = s.time_of(k, n);
            self.exchange(t, s)
                .map_err(|e| anyhow!("at t = {t}: {e}"))?;
            let due = k == next_recorded;
            if due {
                next_recorded += every;
            }
            if due || k == n {
                self.record_row(t, s, run)?;
            }
            if k == n {
                break;
            }
            let h = s.step_size_of(k, n);
            for i in 0..self.members.len() {
                let m = &self.members[i];
                match m.instance.do_step(t, h) {
                    Ok(()) => {}
                    Err(CallError::Discard(why)) => {
                        let Some(at) = m.instance.termination() else {
                            return Ok(End::Discarded(format!("the run ended at t = {t}: {why}")));
                        };
                        let message = format!("{} ended the simulation at t = {at}", m.name);
                        // Where the FMU ended is the run's last point.
                        if at > t {
                            self.record_row(at, s, run)?;
                        }
                        return Ok(End::Terminated(message));
                    }
                    Err(e) => return Err(anyhow!("at t = {t}: {e}")),
                }
            }
            if k % 256 == 0 {
                progress(k as f64 / n as f64);
            }
        }
        Ok(End::Complete)
    }

    /// Records the row of time `t`; a non-finite value is an error unless the scenario allows
    /// them.
    fn record_row(&mut self, t: f64, s: &Scenario, run: &mut Run) -> anyhow::Result<()> {
        let start = run.rows.len();
        run.rows.push(t);
        self.record(&mut run.rows, &mut run.texts)
            .map_err(|e| anyhow!("at t = {t}: {e}"))?;
        if !s.allow_non_finite {
            if let Some(i) = run.rows[start + 1..].iter().position(|v| !v.is_finite()) {
                run.rows.truncate(start);
                return Err(anyhow!(
                    "{} = {} at t = {t} (set allow_non_finite = true in the scenario to record such values)",
                    run.columns[i],
                    run.rows.get(start + 1 + i).copied().unwrap_or(f64::NAN)
                ));
            }
        }
        Ok(())
    }
}

/// Opens each distinct FMU file once, at the index of its first use: the archives are checked
/// in the scenario's order (each taking its size from `budget`), then extracted and loaded
/// on a thread each, so that a system of several FMUs starts in about the time of its largest.
fn open_distinct(
    descriptions: &[&Description],
    keys: &[PathBuf],
    budget: &mut crate::archive::Budget,
) -> Vec<Option<anyhow::Result<Fmu>>> {
    let paths: Vec<&Path> = descriptions.iter().map(|d| d.path.as_path()).collect();
    let first = |i: usize| !keys[..i].contains(&keys[i]);
    let checked: Vec<Option<anyhow::Result<crate::archive::Checked>>> = (0..paths.len())
        .map(|i| first(i).then(|| crate::archive::check(paths[i], budget)))
        .collect();
    let declared: Vec<u64> = checked
        .iter()
        .map(|c| match c {
            Some(Ok(c)) => c.declared(),
            _ => 0,
        })
        .collect();
    let open = |d: &Description, c: anyhow::Result<crate::archive::Checked>| {
        c.and_then(|c| Fmu::open_checked(d.clone(), c))
    };
    let opened: Vec<Option<anyhow::Result<Fmu>>> =
        if declared.iter().filter(|d| **d > 0).count() < 2 {
            checked
                .into_iter()
                .zip(descriptions)
                .map(|(c, d)| c.map(|c| open(d, c)))
                .collect()
        } else {
            std::thread::scope(|scope| {
                let running: Vec<_> = checked
                    .into_iter()
                    .zip(descriptions)
                    .map(|(c, d)| {
                        c.map(|c| {
                            std::thread::Builder::new()
                                .name("heli-open".into())
                                .spawn_scoped(scope, move || open(d, c))
                        })
                    })
                    .collect();
                running
                    .into_iter()
                    .zip(&paths)
                    .map(|(r, path)| {
                        r.map(|r| match r {
                            Ok(thread) => thread.join().unwrap_or_else(|_| {
                                Err(anyhow!("{}: opening it panicked", path.display()))
                            }),
                            Err(e) => Err(anyhow!(
                                "{}: cannot start a thread to open it: {e}",
                                path.display()
                            )),
                        })
                    })
                    .collect()
            })
        };
    for (o, d) in opened.iter().zip(declared) {
        let written = match o {
            Some(Ok(f)) => f.extracted_bytes(),
            _ => 0,
        };
        budget.give_back(d - written);
    }
    opened
}

/// Runs `ops` through `buffer` (and `texts`, the String values of the same slots). With
/// `finite`, the names of the buffer's slots: a value read that is not finite stops there,
/// before it is passed on.
fn run_ops(
    members: &[Member],
    ops: &[Op],
    buffer: &mut [f64],
    texts: &mut [String],
    scratch: &mut [f64],
    finite: Option<&[String]>,
) -> Result<(), CallError> {
    for op in ops {
        match op {
            Op::Get(b) => {
                let instance = &members[b.member].instance;
                if let Some(first) = b.run {
                    instance.get_real(&b.vrs, &mut buffer[first..first + b.vrs.len()])?;
                } else {
                    let vals = &mut scratch[..b.vrs.len()];
                    instance.get_real(&b.vrs, vals)?;
                    for (s, v) in b.slots.iter().zip(vals.iter()) {
                        buffer[*s] = *v;
                    }
                }
                if let Some(names) = finite {
                    check_finite(names, buffer, &b.slots)?;
                }
            }
            Op::Set(b) => {
                let instance = &members[b.member].instance;
                if let Some(first) = b.run {
                    instance.set_real(&b.vrs, &buffer[first..first + b.vrs.len()])?;
                } else {
                    let vals = &mut scratch[..b.vrs.len()];
                    for (v, s) in vals.iter_mut().zip(&b.slots) {
                        *v = buffer[*s];
                    }
                    instance.set_real(&b.vrs, vals)?;
                }
            }
            Op::GetOne { source, slot } if source.var.kind == VariableType::String => {
                texts[*slot] = members[source.member].instance.get_string(&source.var)?;
            }
            Op::SetOne { target, slot } if target.var.kind == VariableType::String => members
                [target.member]
                .instance
                .set_string(&target.var, &texts[*slot])?,
            Op::GetOne { source, slot } => {
                buffer[*slot] = members[source.member].instance.get(&source.var)?;
                if let Some(names) = finite {
                    check_finite(names, buffer, std::slice::from_ref(slot))?;
                }
            }
            Op::SetOne { target, slot } => members[target.member]
                .instance
                .set(&target.var, buffer[*slot])?,
        }
    }
    Ok(())
}

/// Sets one variable to a value checked against its type.
fn set_given(instance: &Instance, v: &ScalarVariable, value: &Given) -> Result<(), CallError> {
    let vr = [v.value_reference];
    match value {
        Given::Real(x) => instance.set_real(&vr, &[*x]),
        Given::Integer(i) => instance.set_integer(&vr, &[*i]),
        Given::Boolean(b) => instance.set_boolean(&vr, &[*b as i32]),
        Given::Text(t) => instance.set_string(v, t),
    }
}

#[inline]
fn check_finite(names: &[String], buffer: &[f64], slots: &[usize]) -> Result<(), CallError> {
    match slots.iter().find(|&&s| !buffer[s].is_finite()) {
        None => Ok(()),
        Some(&s) => Err(CallError::Failed(format!(
            "{} = {} (set allow_non_finite = true in the scenario to pass such values on)",
            names[s], buffer[s]
        ))),
    }
}
