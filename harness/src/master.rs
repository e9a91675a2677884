//! The co-simulation master: loads and instantiates the FMUs of a [`Described`] system (or
//! takes its members as [`Unit`]s made otherwise, e.g. models linked in-process), and runs
//! it, whole ([`System::run`]) or step by step for a caller that sets inputs between steps
//! (the lab).
//!
//! At each communication point t_k the outputs are read in dependency order and passed on at
//! once, so an output with direct feedthrough (the controller's voltages) is computed from
//! inputs that are already those of t_k (the plant's angles at t_k); then every FMU steps from
//! t_k to t_k+1 with its inputs held.
use anyhow::anyhow;

pub use crate::described::Described;
#[cfg(feature = "import")]
use crate::description::Description;
#[cfg(feature = "import")]
use crate::fmu::Fmu;
use crate::plan::{Op, VarRef, BATCH};
pub use crate::results::{End, Run};
use crate::scenario::{Given, Scenario};
pub use crate::unit::{CallError, Unit};
use model_description::{ScalarVariable, VariableType};
#[cfg(feature = "import")]
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A member of the system: an FMU instance or another [`Unit`].
pub struct Member {
    pub name: String,
    pub unit: Box<dyn Unit>,
    /// The FMU the unit is an instance of, if it was loaded from one.
    #[cfg(feature = "import")]
    pub fmu: Option<Fmu>,
}

/// How a step of the system ended the run early.
pub struct Ended {
    pub end: End,
    /// Where the member that ended it got to, after the step's start.
    pub at: Option<f64>,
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
        for m in &mut self.members {
            m.unit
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
    #[cfg(feature = "import")]
    pub fn build(s: &Scenario, logging_on: bool) -> anyhow::Result<System> {
        System::instantiate(Described::read(s)?, logging_on)
    }

    /// Loads the FMUs of `described` (each distinct file once, together on threads) and
    /// instantiates its members.
    #[cfg(feature = "import")]
    pub fn instantiate(described: Described, logging_on: bool) -> anyhow::Result<System> {
        System::instantiate_with(described, logging_on, Vec::new())
    }

    /// [`System::instantiate`], but the members named by the units of `given` (each unit's
    /// instance name) are those units (models linked in-process): only the others are
    /// loaded from their FMUs.
    #[cfg(feature = "import")]
    pub fn instantiate_with(
        described: Described,
        logging_on: bool,
        given: Vec<Box<dyn Unit>>,
    ) -> anyhow::Result<System> {
        let mut given: Vec<Option<Box<dyn Unit>>> = given.into_iter().map(Some).collect();
        if let Some(u) = given
            .iter()
            .flatten()
            .find(|u| !described.members.iter().any(|m| m.name == u.name()))
        {
            return Err(anyhow!("the system has no member \"{}\"", u.name()));
        }
        let mut units: Vec<Option<Box<dyn Unit>>> = described
            .members
            .iter()
            .map(|m| {
                given
                    .iter_mut()
                    .find(|u| u.as_ref().is_some_and(|u| u.name() == m.name))
                    .and_then(Option::take)
            })
            .collect();
        let loaded: Vec<usize> = (0..units.len()).filter(|&i| units[i].is_none()).collect();
        let mut budget = crate::archive::Budget::default();
        let descriptions: Vec<&Description> = loaded
            .iter()
            .map(|&i| &described.members[i].description)
            .collect();
        let keys: Vec<PathBuf> = descriptions
            .iter()
            .map(|d| std::fs::canonicalize(&d.path).unwrap_or_else(|_| d.path.clone()))
            .collect();
        let mut opening = open_distinct(&descriptions, &keys, &mut budget);
        // Instances of one FMU file share its extraction and its library (one copy of the
        // code for the instruction cache, one extraction on disk), unless the FMU says it can
        // be instantiated only once per process.
        let mut opened: Vec<(PathBuf, Fmu)> = Vec::new();
        let mut fmus: Vec<(usize, Fmu)> = Vec::new();
        for (j, &i) in loaded.iter().enumerate() {
            let m = &described.members[i];
            let key = &keys[j];
            let fmu = match opened.iter().find(|(p, f)| p == key && f.shareable()) {
                Some((_, f)) => f.clone(),
                None => {
                    let fmu = match opening[j].take() {
                        Some(first) => first,
                        None => Fmu::open_described(m.description.clone(), &mut budget),
                    }
                    .map_err(|e| anyhow!("[[fmu]] \"{}\": {e}", m.name))?;
                    opened.push((key.clone(), fmu.clone()));
                    fmu
                }
            };
            fmus.push((i, fmu));
        }
        let mut loaded_fmus: Vec<Option<Fmu>> = vec![None; units.len()];
        for (i, fmu) in fmus {
            units[i] = Some(fmu.instantiate(&described.members[i].name, logging_on)?);
            loaded_fmus[i] = Some(fmu);
        }
        let units = units
            .into_iter()
            .map(|u| u.expect("given or loaded"))
            .collect();
        let mut system = System::of_units(described, units);
        for (m, fmu) in system.members.iter_mut().zip(loaded_fmus) {
            m.fmu = fmu;
        }
        Ok(system)
    }

    /// The system of `described` whose members are `units`, in the scenario's order (each
    /// instantiated as its member's name, of the model its description describes).
    pub fn with_units(described: Described, units: Vec<Box<dyn Unit>>) -> anyhow::Result<System> {
        if units.len() != described.members.len() {
            return Err(anyhow!(
                "{} units for the system's {} members",
                units.len(),
                described.members.len()
            ));
        }
        if let Some((m, u)) = described
            .members
            .iter()
            .zip(&units)
            .find(|(m, u)| m.name != u.name())
        {
            return Err(anyhow!(
                "member \"{}\" is given a unit instantiated as \"{}\"",
                m.name,
                u.name()
            ));
        }
        Ok(System::of_units(described, units))
    }

    fn of_units(described: Described, units: Vec<Box<dyn Unit>>) -> System {
        let members = described
            .members
            .iter()
            .zip(units)
            .map(|(m, unit)| Member {
                name: m.name.clone(),
                unit,
                #[cfg(feature = "import")]
                fmu: None,
            })
            .collect();
        let (slots, recorded) = (described.plan.slots, &described.recorded);
        System {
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
        }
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
            self.members[to.member].unit.set(&to.var, x)?;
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
            &mut self.members,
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
        self.read_recorded(&mut out[start..])?;
        for &i in &self.text_columns {
            texts.push(std::mem::take(&mut self.record_texts[i]));
        }
        Ok(())
    }

    /// Runs the system's scenario; `progress` is called with the fraction done.
    pub fn run(&mut self, mut progress: impl FnMut(f64)) -> anyhow::Result<Run> {
        let s = Arc::clone(&self.described.scenario);
        let s = &*s;
        self.initialize(Some(s.stop))?;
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
            if let Err(e) = self.terminate() {
                run.end = End::Failed(e.to_string());
            }
        }
        Ok(run)
    }

    /// Initializes every member at the scenario's start: fmi2SetupExperiment (with `stop`,
    /// if the run has one), the scenario's parameters, initialization mode around the
    /// exchange at the start.
    pub fn initialize(&mut self, stop: Option<f64>) -> anyhow::Result<()> {
        let s = Arc::clone(&self.described.scenario);
        let s = &*s;
        for ((spec, m), d) in s
            .fmus
            .iter()
            .zip(&mut self.members)
            .zip(&self.described.members)
        {
            m.unit.setup_experiment(s.tolerance, s.start, stop)?;
            for (name, value) in &spec.parameters {
                let v = d
                    .description
                    .variable(name)
                    .expect("checked when described");
                let given = value.for_type(v.kind)?;
                set_given(&mut *m.unit, v, &given).map_err(|e| {
                    anyhow!("[[fmu]] \"{}\": setting {name} = {value}: {e}", spec.name)
                })?;
            }
        }
        for m in &mut self.members {
            m.unit.enter_initialization_mode()?;
        }
        self.exchange(s.start, s)?;
        for m in &mut self.members {
            m.unit.exit_initialization_mode()?;
        }
        Ok(())
    }

    /// The exchange at communication point `t`: the scenario's inputs set, the connected
    /// outputs passed on in the plan's order.
    pub fn exchange_at(&mut self, t: f64) -> anyhow::Result<()> {
        let s = Arc::clone(&self.described.scenario);
        self.exchange(t, &s).map_err(|e| anyhow!("at t = {t}: {e}"))
    }

    /// Steps every member from `t` by `h`; how the run ended if a member ended it (a
    /// discarded step, or a member that asks to end the simulation).
    pub fn step(&mut self, t: f64, h: f64) -> anyhow::Result<Option<Ended>> {
        for m in &mut self.members {
            match m.unit.do_step(t, h) {
                Ok(()) => {}
                Err(CallError::Discard(why)) => {
                    let Some(at) = m.unit.termination() else {
                        return Ok(Some(Ended {
                            end: End::Discarded(format!("the run ended at t = {t}: {why}")),
                            at: None,
                        }));
                    };
                    let message = format!("{} ended the simulation at t = {at}", m.name);
                    return Ok(Some(Ended {
                        end: End::Terminated(message),
                        at: (at > t).then_some(at),
                    }));
                }
                Err(e) => return Err(anyhow!("at t = {t}: {e}")),
            }
        }
        Ok(None)
    }

    /// Ends the run: fmi2Terminate on every member.
    pub fn terminate(&mut self) -> Result<(), CallError> {
        for m in &mut self.members {
            m.unit.terminate()?;
        }
        Ok(())
    }

    /// The recorded values now (the system's recorded variables, in order), into `out`.
    pub fn read_recorded(&mut self, out: &mut [f64]) -> Result<(), CallError> {
        run_ops(
            &mut self.members,
            &self.described.record_ops,
            out,
            &mut self.record_texts,
            &mut self.scratch,
            None,
        )
    }

    /// Variable `v` of the system, as a number.
    pub fn get(&mut self, v: &VarRef) -> Result<f64, CallError> {
        self.members[v.member].unit.get(&v.var)
    }

    /// Sets variable `v` of the system (an input or a tunable parameter between steps: what
    /// a live source, such as the lab's page, drives).
    pub fn set(&mut self, v: &VarRef, x: f64) -> Result<(), CallError> {
        self.members[v.member].unit.set(&v.var, x)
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
            if let Some(ended) = self.step(t, h)? {
                // Where the member ended is the run's last point.
                if let Some(at) = ended.at {
                    self.record_row(at, s, run)?;
                }
                return Ok(ended.end);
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
#[cfg(feature = "import")]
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
    members: &mut [Member],
    ops: &[Op],
    buffer: &mut [f64],
    texts: &mut [String],
    scratch: &mut [f64],
    finite: Option<&[String]>,
) -> Result<(), CallError> {
    for op in ops {
        match op {
            Op::Get(b) => {
                let instance = &mut members[b.member].unit;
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
                let instance = &mut members[b.member].unit;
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
                texts[*slot] = members[source.member].unit.get_string(&source.var)?;
            }
            Op::SetOne { target, slot } if target.var.kind == VariableType::String => members
                [target.member]
                .unit
                .set_string(&target.var, &texts[*slot])?,
            Op::GetOne { source, slot } => {
                buffer[*slot] = members[source.member].unit.get(&source.var)?;
                if let Some(names) = finite {
                    check_finite(names, buffer, std::slice::from_ref(slot))?;
                }
            }
            Op::SetOne { target, slot } => members[target.member]
                .unit
                .set(&target.var, buffer[*slot])?,
        }
    }
    Ok(())
}

/// Sets one variable to a value checked against its type.
fn set_given(instance: &mut dyn Unit, v: &ScalarVariable, value: &Given) -> Result<(), CallError> {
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
