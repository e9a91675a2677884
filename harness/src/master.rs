//! The co-simulation master: loads the FMUs of a scenario, makes its [`plan`] from their
//! descriptions, and runs it.
//!
//! At each communication point t_k the outputs are read in dependency order and passed on at
//! once, so an output with direct feedthrough (the controller's voltages) is computed from
//! inputs that are already those of t_k (the plant's angles at t_k); then every FMU steps from
//! t_k to t_k+1 with its inputs held.
use anyhow::anyhow;

use crate::fmu::{CallError, Fmu, Instance};
use crate::plan::{self, Link, Named, Op, Plan, Resolved, VarRef, BATCH};
pub use crate::results::{End, Run};
use crate::scenario::{Given, Scenario};
use crate::signal::Source;
use model_description::VariableType;
use std::path::PathBuf;

/// An FMU instance of the system.
pub struct Member {
    pub name: String,
    pub fmu: Fmu,
    pub instance: Instance,
}

/// A system ready to run.
pub struct System {
    pub members: Vec<Member>,
    pub links: Vec<Link>,
    inputs: Vec<(VarRef, Source)>,
    /// The exchange of one communication point, in dependency order.
    plan: Vec<Op>,
    /// Value buffer: one slot per connected output.
    buffer: Vec<f64>,
    /// The String values of the buffer's slots.
    texts: Vec<String>,
    /// The String values of one recorded row, and which recorded columns are Strings.
    record_texts: Vec<String>,
    text_columns: Vec<usize>,
    /// The connected output of each slot, for messages.
    slot_names: Vec<String>,
    /// The values of one batched get or set call.
    scratch: Vec<f64>,
    /// Whether the exchange must be iterated (an algebraic loop the scenario asks to solve).
    iterate: bool,
    pub recorded: Vec<VarRef>,
    record_ops: Vec<Op>,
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

    /// The variable each of the scenario's external inputs drives, in the scenario's order.
    pub fn input_targets(&self) -> impl Iterator<Item = &VarRef> {
        self.inputs.iter().map(|(to, _)| to)
    }
}

/// The most bytes a run's recorded values may take in memory.
const MAX_RECORDING: u64 = 4 << 30;

/// The members as the plan sees them.
fn named(members: &[Member]) -> Vec<Named<'_>> {
    members
        .iter()
        .map(|m| Named {
            name: &m.name,
            md: &m.fmu.md,
        })
        .collect()
}

impl System {
    /// Opens the FMUs of `s`, resolves and checks its names and plans the exchange from their
    /// descriptions, and only then instantiates them.
    pub fn build(s: &Scenario, logging_on: bool) -> anyhow::Result<System> {
        let mut budget = crate::archive::Budget::default();
        let paths: Vec<PathBuf> = s.fmus.iter().map(|spec| s.resolve(&spec.path)).collect();
        let keys: Vec<PathBuf> = paths
            .iter()
            .map(|p| std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()))
            .collect();
        let mut opening = open_distinct(&paths, &keys, &mut budget);
        let mut fmus: Vec<Fmu> = Vec::new();
        // Instances of one FMU file share its extraction and its library (one copy of the
        // code for the instruction cache, one extraction on disk), unless the FMU says it can
        // be instantiated only once per process.
        let mut opened: Vec<(PathBuf, Fmu)> = Vec::new();
        for (i, spec) in s.fmus.iter().enumerate() {
            let key = &keys[i];
            let fmu = match opened.iter().find(|(p, f)| p == key && f.shareable()) {
                Some((_, f)) => f.clone(),
                None => {
                    let fmu = match opening[i].take() {
                        Some(first) => first,
                        None => Fmu::open_within(&paths[i], &mut budget),
                    }
                    .map_err(|e| anyhow!("[[fmu]] \"{}\": {e}", spec.name))?;
                    opened.push((key.clone(), fmu.clone()));
                    fmu
                }
            };
            check_step_size(s, &spec.name, &fmu)?;
            fmus.push(fmu);
        }
        let named: Vec<Named> = s
            .fmus
            .iter()
            .zip(&fmus)
            .map(|(spec, fmu)| Named {
                name: &spec.name,
                md: &fmu.md,
            })
            .collect();
        let Resolved {
            links,
            inputs: targets,
            recorded,
        } = plan::resolve(s, &named)?;
        let Plan {
            ops: plan,
            slots,
            sources,
            iterate,
        } = plan::exchange(&named, &links, s.algebraic_loops)?;
        let slot_names = sources.iter().map(|v| plan::full_name(&named, v)).collect();
        let record_ops = plan::record(&recorded);
        let (n, every) = (s.steps(), s.record_every());
        let rows = n / every + 1 + usize::from(n % every != 0);
        let bytes = rows as f64 * (recorded.len() + 1) as f64 * 8.0;
        if bytes > MAX_RECORDING as f64 {
            return Err(anyhow!(
                "recording {rows} rows of {} values takes {:.1} GB, more than the {:.1} GB allowed; \
                 record fewer variables or a longer output_interval",
                recorded.len() + 1,
                bytes / 1e9,
                MAX_RECORDING as f64 / 1e9
            ));
        }
        let mut inputs = Vec::new();
        for (i, (inp, to)) in s.inputs.iter().zip(targets).enumerate() {
            let what = format!("input {} (-> {})", i + 1, inp.to);
            inputs.push((
                to,
                Source::new(&inp.signal, &s.dir).map_err(|e| anyhow!("{what}: {e}"))?,
            ));
        }
        let mut members = Vec::new();
        for (spec, fmu) in s.fmus.iter().zip(fmus) {
            let instance = fmu.instantiate(&spec.name, logging_on)?;
            members.push(Member {
                name: spec.name.clone(),
                fmu,
                instance,
            });
        }
        Ok(System {
            members,
            links,
            inputs,
            plan,
            buffer: vec![0.0; slots],
            texts: vec![String::new(); slots],
            record_texts: vec![String::new(); recorded.len()],
            text_columns: recorded
                .iter()
                .enumerate()
                .filter(|(_, v)| v.var.kind == VariableType::String)
                .map(|(i, _)| i)
                .collect(),
            slot_names,
            scratch: vec![0.0; BATCH],
            iterate,
            recorded,
            record_ops,
        })
    }

    fn exchange(&mut self, t: f64, s: &Scenario) -> Result<(), CallError> {
        for (i, (to, src)) in self.inputs.iter().enumerate() {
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
        if !self.iterate {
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
        let finite = (!s.allow_non_finite).then_some(&self.slot_names[..]);
        run_ops(
            &self.members,
            &self.plan,
            &mut self.buffer,
            &mut self.texts,
            &mut self.scratch,
            finite,
        )
    }

    /// Appends the recorded values to `out`, and the recorded String values to `texts`.
    fn record(&mut self, out: &mut Vec<f64>, texts: &mut Vec<String>) -> Result<(), CallError> {
        let start = out.len();
        out.resize(start + self.recorded.len(), 0.0);
        run_ops(
            &self.members,
            &self.record_ops,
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

    /// Runs the scenario; `progress` is called with the fraction done.
    pub fn run(&mut self, s: &Scenario, mut progress: impl FnMut(f64)) -> anyhow::Result<Run> {
        let stop = Some(s.stop);
        for (spec, m) in s.fmus.iter().zip(&self.members) {
            m.instance.setup_experiment(s.tolerance, s.start, stop)?;
            for (name, value) in &spec.parameters {
                let v = m.fmu.variable(name).expect("checked in build");
                let given = value.for_type(v.kind)?;
                m.instance.set_given(v, &given).map_err(|e| {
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
                .recorded
                .iter()
                .map(|v| plan::full_name(&named(&self.members), v))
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
    paths: &[PathBuf],
    keys: &[PathBuf],
    budget: &mut crate::archive::Budget,
) -> Vec<Option<anyhow::Result<Fmu>>> {
    let first = |i: usize| !keys[..i].contains(&keys[i]);
    let checked: Vec<Option<anyhow::Result<crate::archive::Checked>>> = (0..paths.len())
        .map(|i| first(i).then(|| crate::archive::check(&paths[i], budget)))
        .collect();
    let declared: Vec<u64> = checked
        .iter()
        .map(|c| match c {
            Some(Ok(c)) => c.declared(),
            _ => 0,
        })
        .collect();
    let open = |path: &PathBuf, c: anyhow::Result<crate::archive::Checked>| {
        c.and_then(|c| Fmu::open_checked(path, c))
    };
    let opened: Vec<Option<anyhow::Result<Fmu>>> =
        if declared.iter().filter(|d| **d > 0).count() < 2 {
            checked
                .into_iter()
                .zip(paths)
                .map(|(c, path)| c.map(|c| open(path, c)))
                .collect()
        } else {
            std::thread::scope(|scope| {
                let running: Vec<_> = checked
                    .into_iter()
                    .zip(paths)
                    .map(|(c, path)| {
                        c.map(|c| {
                            std::thread::Builder::new()
                                .name("heli-open".into())
                                .spawn_scoped(scope, move || open(path, c))
                        })
                    })
                    .collect();
                running
                    .into_iter()
                    .zip(paths)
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

/// An FMU that cannot handle a variable communication step size must get the scenario's
/// step every time, the last one included.
fn check_step_size(s: &Scenario, name: &str, fmu: &Fmu) -> anyhow::Result<()> {
    let variable_ok = fmu
        .md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_handle_variable_communication_step_size);
    let last = s.step_size(s.steps() - 1);
    if variable_ok || (last - s.step).abs() <= 1e-9 * s.step {
        return Ok(());
    }
    Err(anyhow!(
        "[[fmu]] \"{name}\": the FMU cannot handle a variable communication step size \
         (canHandleVariableCommunicationStepSize is false), but stop - start = {} is not a \
         multiple of step = {}: the last step would be {last}; make it a multiple",
        s.stop - s.start,
        s.step
    ))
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
            Op::SetOne { target, slot } if target.var.kind == VariableType::String => {
                let text = Given::Text(texts[*slot].clone());
                members[target.member]
                    .instance
                    .set_given(&target.var, &text)?
            }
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
