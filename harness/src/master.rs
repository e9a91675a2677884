//! The co-simulation master: builds the system of a scenario, orders the exchange of values by
//! the FMUs' direct feedthrough, and runs it.
//!
//! At each communication point t_k the outputs are read in dependency order and passed on at
//! once, so an output with direct feedthrough (the controller's voltages) is computed from
//! inputs that are already those of t_k (the plant's angles at t_k); then every FMU steps from
//! t_k to t_k+1 with its inputs held.

use crate::fmu::{CallError, Fmu, Instance};
use crate::scenario::{split_name, LoopPolicy, Scenario};
use crate::signal::Source;
use model_description::{Causality, ScalarVariable, VariableType};
use std::collections::HashMap;

/// A variable of one member of the system.
#[derive(Debug, Clone, PartialEq)]
pub struct VarRef {
    pub member: usize,
    pub var: ScalarVariable,
    /// 1-based index in the member's ModelVariables.
    pub index: u32,
}

/// An FMU instance of the system.
pub struct Member {
    pub name: String,
    pub fmu: Fmu,
    pub instance: Instance,
}

/// A connection output -> input.
#[derive(Debug, Clone)]
pub struct Link {
    pub from: VarRef,
    pub to: VarRef,
}

/// Reads or writes a batch of Real variables of one member through a value buffer.
#[derive(Debug, Clone)]
enum Op {
    Get {
        member: usize,
        vrs: Vec<u32>,
        slots: Vec<usize>,
    },
    Set {
        member: usize,
        vrs: Vec<u32>,
        slots: Vec<usize>,
    },
    /// A non-Real variable, one at a time.
    GetOne {
        source: VarRef,
        slot: usize,
    },
    SetOne {
        target: VarRef,
        slot: usize,
    },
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
    /// The values of one batched get or set call.
    scratch: Vec<f64>,
    /// Whether the exchange must be iterated (an algebraic loop the scenario asks to solve).
    iterate: bool,
    pub recorded: Vec<VarRef>,
    record_ops: Vec<Op>,
}

fn full_name(members: &[Member], v: &VarRef) -> String {
    format!("{}.{}", members[v.member].name, v.var.name)
}

impl System {
    /// Opens and instantiates the FMUs of `s` and checks its connections, inputs and records.
    pub fn build(s: &Scenario, logging_on: bool) -> Result<System, String> {
        let mut members = Vec::new();
        for spec in &s.fmus {
            let fmu = Fmu::open(&s.resolve(&spec.path))
                .map_err(|e| format!("[[fmu]] \"{}\": {e}", spec.name))?;
            check_step_size(s, &spec.name, &fmu)?;
            let instance = fmu.instantiate(&spec.name, logging_on)?;
            members.push(Member {
                name: spec.name.clone(),
                fmu,
                instance,
            });
        }
        let lookup = |full: &str, members: &[Member]| -> Result<VarRef, String> {
            let (inst, var) = split_name(full)?;
            let m = members.iter().position(|m| m.name == inst).ok_or_else(|| {
                format!(
                    "\"{full}\": there is no instance \"{inst}\" (the instances are {})",
                    members
                        .iter()
                        .map(|m| m.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
            let md = &members[m].fmu.md;
            let v = md.variable(var).ok_or_else(|| {
                format!("\"{full}\": {} has no variable \"{var}\"", md.model_name)
            })?;
            Ok(VarRef {
                member: m,
                var: v.clone(),
                index: md.index_of(var).expect("found above"),
            })
        };
        let mut driven: HashMap<String, String> = HashMap::new();
        let mut links = Vec::new();
        for (i, c) in s.connections.iter().enumerate() {
            let what = format!("connection {} ({} -> {})", i + 1, c.from, c.to);
            let from = lookup(&c.from, &members).map_err(|e| format!("{what}: {e}"))?;
            let to = lookup(&c.to, &members).map_err(|e| format!("{what}: {e}"))?;
            if from.var.causality != Causality::Output {
                return Err(format!(
                    "{what}: \"{}\" has causality {}, not output",
                    c.from, from.var.causality
                ));
            }
            if to.var.causality != Causality::Input {
                return Err(format!(
                    "{what}: \"{}\" has causality {}, not input",
                    c.to, to.var.causality
                ));
            }
            if from.var.kind != to.var.kind {
                return Err(format!(
                    "{what}: types differ ({} -> {})",
                    from.var.kind.element(),
                    to.var.kind.element()
                ));
            }
            if from.var.unit != to.var.unit {
                return Err(format!(
                    "{what}: units differ ({} -> {})",
                    from.var.unit.as_deref().unwrap_or("none"),
                    to.var.unit.as_deref().unwrap_or("none")
                ));
            }
            if from.var.kind == VariableType::String {
                return Err(format!("{what}: String connections are not supported"));
            }
            if let Some(other) = driven.insert(c.to.clone(), what.clone()) {
                return Err(format!("{what}: \"{}\" is already driven by {other}", c.to));
            }
            links.push(Link { from, to });
        }
        let mut inputs = Vec::new();
        for (i, inp) in s.inputs.iter().enumerate() {
            let what = format!("input {} (-> {})", i + 1, inp.to);
            let to = lookup(&inp.to, &members).map_err(|e| format!("{what}: {e}"))?;
            if to.var.causality != Causality::Input {
                return Err(format!(
                    "{what}: \"{}\" has causality {}, not input",
                    inp.to, to.var.causality
                ));
            }
            if let Some(other) = driven.insert(inp.to.clone(), what.clone()) {
                return Err(format!(
                    "{what}: \"{}\" is already driven by {other}",
                    inp.to
                ));
            }
            inputs.push((
                to,
                Source::new(&inp.signal, &s.dir).map_err(|e| format!("{what}: {e}"))?,
            ));
        }
        let recorded = if s.record.is_empty() {
            members
                .iter()
                .enumerate()
                .flat_map(|(m, mem)| {
                    mem.fmu
                        .md
                        .model_variables
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| {
                            v.causality == Causality::Output && v.kind != VariableType::String
                        })
                        .map(move |(i, v)| VarRef {
                            member: m,
                            var: v.clone(),
                            index: i as u32 + 1,
                        })
                })
                .collect()
        } else {
            s.record
                .iter()
                .map(|r| lookup(r, &members).map_err(|e| format!("record: {e}")))
                .collect::<Result<Vec<_>, _>>()?
        };
        let (plan, slots, iterate) = exchange_plan(&members, &links, s.algebraic_loops)?;
        let record_ops = batched(
            recorded
                .iter()
                .cloned()
                .enumerate()
                .map(|(i, v)| (v, i))
                .collect(),
            true,
        );
        // Parameters are checked here so that a typo is named before anything runs.
        for (spec, m) in s.fmus.iter().zip(&members) {
            for name in spec.parameters.keys() {
                let v = m.fmu.variable(name).ok_or_else(|| {
                    format!(
                        "[[fmu]] \"{}\": {} has no variable \"{name}\"",
                        spec.name, m.fmu.md.model_name
                    )
                })?;
                if !v.settable_before_initialization() {
                    let initial = v
                        .effective_initial()
                        .map_or("none".to_string(), |i| i.to_string());
                    return Err(format!(
                        "[[fmu]] \"{}\": \"{name}\" (causality {}, variability {}, initial {initial}) \
                         cannot be set before initialization; only inputs and variables with \
                         initial exact or approx (parameters, start values of states) can",
                        spec.name, v.causality, v.variability
                    ));
                }
            }
        }
        Ok(System {
            members,
            links,
            inputs,
            plan,
            buffer: vec![0.0; slots],
            scratch: vec![0.0; BATCH],
            iterate,
            recorded,
            record_ops,
        })
    }

    fn exchange(&mut self, t: f64, s: &Scenario) -> Result<(), CallError> {
        for (to, src) in &self.inputs {
            self.members[to.member].instance.set(&to.var, src.at(t))?;
        }
        if !self.iterate {
            return run_ops(
                &self.members,
                &self.plan,
                &mut self.buffer,
                &mut self.scratch,
            );
        }
        for _ in 0..s.max_iterations {
            let before = self.buffer.clone();
            run_ops(
                &self.members,
                &self.plan,
                &mut self.buffer,
                &mut self.scratch,
            )?;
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

    fn record(&mut self, out: &mut Vec<f64>) -> Result<(), CallError> {
        let start = out.len();
        out.resize(start + self.recorded.len(), 0.0);
        run_ops(
            &self.members,
            &self.record_ops,
            &mut out[start..],
            &mut self.scratch,
        )
    }

    /// Runs the scenario; `progress` is called with the fraction done.
    pub fn run(&mut self, s: &Scenario, mut progress: impl FnMut(f64)) -> Result<Run, String> {
        let stop = Some(s.stop);
        for (spec, m) in s.fmus.iter().zip(&self.members) {
            m.instance.setup_experiment(s.tolerance, s.start, stop)?;
            for (name, value) in &spec.parameters {
                let v = m.fmu.variable(name).expect("checked in build");
                m.instance.set(v, value.as_f64()).map_err(|e| {
                    format!(
                        "[[fmu]] \"{}\": setting {name} = {:?}: {e}",
                        spec.name, value
                    )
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
        let n = s.steps();
        let every = s.record_every();
        let mut run = Run {
            columns: self
                .recorded
                .iter()
                .map(|v| full_name(&self.members, v))
                .collect(),
            rows: Vec::new(),
            ended_early: None,
        };
        for k in 0..=n {
            let t = s.time(k);
            self.exchange(t, s)?;
            if k % every == 0 || k == n {
                run.rows.push(t);
                self.record(&mut run.rows)?;
            }
            if k == n {
                break;
            }
            let h = s.step_size(k);
            for m in &self.members {
                match m.instance.do_step(t, h) {
                    Ok(()) => {}
                    Err(CallError::Discard(why)) => {
                        run.ended_early = Some(format!("the run ended at t = {t}: {why}"));
                        return Ok(run);
                    }
                    Err(e) => return Err(format!("at t = {t}: {e}")),
                }
            }
            if k % 256 == 0 {
                progress(k as f64 / n as f64);
            }
        }
        for m in &self.members {
            m.instance.terminate()?;
        }
        Ok(run)
    }
}

/// An FMU that cannot handle a variable communication step size must get the scenario's
/// step every time, the last one included.
fn check_step_size(s: &Scenario, name: &str, fmu: &Fmu) -> Result<(), String> {
    let variable_ok = fmu
        .md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_handle_variable_communication_step_size);
    let last = s.step_size(s.steps() - 1);
    if variable_ok || (last - s.step).abs() <= 1e-9 * s.step {
        return Ok(());
    }
    Err(format!(
        "[[fmu]] \"{name}\": the FMU cannot handle a variable communication step size \
         (canHandleVariableCommunicationStepSize is false), but stop - start = {} is not a \
         multiple of step = {}: the last step would be {last}; make it a multiple",
        s.stop - s.start,
        s.step
    ))
}

/// The recorded result of a run: `rows` holds, per recorded point, the time and then one value
/// per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub columns: Vec<String>,
    pub rows: Vec<f64>,
    /// Why the run ended before the stop time (an FMU discarded a step), if it did.
    pub ended_early: Option<String>,
}

impl Run {
    /// The number of values per row (time included).
    pub fn width(&self) -> usize {
        self.columns.len() + 1
    }

    /// The times of the rows.
    pub fn times(&self) -> Vec<f64> {
        self.rows.chunks(self.width()).map(|r| r[0]).collect()
    }

    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)? + 1;
        Some(self.rows.chunks(self.width()).map(|r| r[i]).collect())
    }
}

/// The most values one batched call carries.
const BATCH: usize = 64;

fn run_ops(
    members: &[Member],
    ops: &[Op],
    buffer: &mut [f64],
    scratch: &mut [f64],
) -> Result<(), CallError> {
    for op in ops {
        match op {
            Op::Get { member, vrs, slots } => {
                let vals = &mut scratch[..vrs.len()];
                members[*member].instance.get_real(vrs, vals)?;
                for (s, v) in slots.iter().zip(vals.iter()) {
                    buffer[*s] = *v;
                }
            }
            Op::Set { member, vrs, slots } => {
                let vals = &mut scratch[..vrs.len()];
                for (v, s) in vals.iter_mut().zip(slots) {
                    *v = buffer[*s];
                }
                members[*member].instance.set_real(vrs, vals)?;
            }
            Op::GetOne { source, slot } => {
                buffer[*slot] = members[source.member].instance.get(&source.var)?
            }
            Op::SetOne { target, slot } => members[target.member]
                .instance
                .set(&target.var, buffer[*slot])?,
        }
    }
    Ok(())
}

/// Gets (or sets) of these variables: the Reals of each member in one call, the others one
/// at a time.
fn batched(items: Vec<(VarRef, usize)>, get: bool) -> Vec<Op> {
    let mut ops: Vec<Op> = Vec::new();
    let mut by_member: Vec<(usize, Vec<u32>, Vec<usize>)> = Vec::new();
    for (v, slot) in items {
        if v.var.kind != VariableType::Real {
            ops.push(if get {
                Op::GetOne { source: v, slot }
            } else {
                Op::SetOne { target: v, slot }
            });
            continue;
        }
        match by_member
            .iter_mut()
            .find(|(m, vrs, _)| *m == v.member && vrs.len() < BATCH)
        {
            Some((_, vrs, slots)) => {
                vrs.push(v.var.value_reference);
                slots.push(slot);
            }
            None => by_member.push((v.member, vec![v.var.value_reference], vec![slot])),
        }
    }
    for (member, vrs, slots) in by_member {
        ops.push(if get {
            Op::Get { member, vrs, slots }
        } else {
            Op::Set { member, vrs, slots }
        });
    }
    ops
}

/// Which inputs of its member an output depends on directly (all of them if undeclared).
fn feedthrough(members: &[Member], out: &VarRef) -> Vec<u32> {
    let md = &members[out.member].fmu.md;
    let declared = md
        .model_structure
        .outputs
        .iter()
        .find(|u| u.index == out.index)
        .and_then(|u| u.dependencies.clone());
    let inputs = md
        .model_variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input)
        .map(|(i, _)| i as u32 + 1);
    match declared {
        Some(deps) => deps
            .into_iter()
            .filter(|d| md.model_variables[*d as usize - 1].causality == Causality::Input)
            .collect(),
        None => inputs.collect(),
    }
}

/// The exchange of one communication point: the connected outputs in dependency order, each
/// passed on to its inputs at once. Returns the operations, the buffer size, and whether the
/// exchange must be iterated; an algebraic loop is an error naming it, unless `policy` says
/// to iterate.
fn exchange_plan(
    members: &[Member],
    links: &[Link],
    policy: LoopPolicy,
) -> Result<(Vec<Op>, usize, bool), String> {
    // Nodes: the distinct connected outputs.
    let mut nodes: Vec<VarRef> = Vec::new();
    for l in links {
        if !nodes.contains(&l.from) {
            nodes.push(l.from.clone());
        }
    }
    let node_of = |v: &VarRef| nodes.iter().position(|n| n == v);
    // Edge a -> b: a feeds an input of b's member on which b depends directly.
    let n = nodes.len();
    let mut edges: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n]; // (to node, via link)
    let mut indegree = vec![0usize; n];
    for (b, out) in nodes.iter().enumerate() {
        let deps = feedthrough(members, out);
        for (li, l) in links.iter().enumerate() {
            if l.to.member == out.member && deps.contains(&l.to.index) {
                let a = node_of(&l.from).expect("every link's source is a node");
                edges[a].push((b, li));
                indegree[b] += 1;
            }
        }
    }
    // Kahn's algorithm by levels: the outputs of one level need only values of earlier
    // levels, so each level is one get per member, then one set per member.
    let mut levels: Vec<Vec<usize>> = Vec::new();
    let mut deg = indegree.clone();
    let mut ready: Vec<usize> = (0..n).filter(|&i| deg[i] == 0).collect();
    let mut done = 0;
    while !ready.is_empty() {
        let mut next = Vec::new();
        for &a in &ready {
            for &(b, _) in &edges[a] {
                deg[b] -= 1;
                if deg[b] == 0 {
                    next.push(b);
                }
            }
        }
        done += ready.len();
        levels.push(std::mem::replace(&mut ready, next));
    }
    let mut iterate = false;
    if done < n {
        let in_loop: Vec<usize> = (0..n)
            .filter(|i| !levels.iter().flatten().any(|d| d == i))
            .collect();
        let cycle = describe_cycle(members, &nodes, &edges, links, &in_loop);
        match policy {
            LoopPolicy::Error => {
                return Err(format!(
                    "algebraic loop through direct feedthrough: {cycle} (set algebraic_loops = \"iterate\" in the scenario to solve it by fixed-point iteration)"
                ))
            }
            LoopPolicy::Iterate => {
                iterate = true;
                levels.push(in_loop);
            }
        }
    }
    let mut ops = Vec::new();
    for level in &levels {
        ops.extend(batched(
            level.iter().map(|&a| (nodes[a].clone(), a)).collect(),
            true,
        ));
        let nodes = &nodes;
        let targets = level
            .iter()
            .flat_map(|&a| {
                links
                    .iter()
                    .filter(move |l| l.from == nodes[a])
                    .map(move |l| (l.to.clone(), a))
            })
            .collect();
        ops.extend(batched(targets, false));
    }
    Ok((ops, n, iterate))
}

fn describe_cycle(
    members: &[Member],
    nodes: &[VarRef],
    edges: &[Vec<(usize, usize)>],
    links: &[Link],
    in_loop: &[usize],
) -> String {
    // Walk from a node of the loop along edges inside the loop until a node repeats.
    let mut path = vec![in_loop[0]];
    let mut vias = Vec::new();
    loop {
        let a = *path.last().expect("non-empty");
        let Some(&(b, via)) = edges[a].iter().find(|(b, _)| in_loop.contains(b)) else {
            break;
        };
        vias.push(via);
        if let Some(pos) = path.iter().position(|&p| p == b) {
            let mut text = Vec::new();
            for (k, &node) in path[pos..].iter().enumerate() {
                text.push(full_name(members, &nodes[node]));
                text.push(full_name(members, &links[vias[pos + k]].to));
            }
            text.push(full_name(members, &nodes[b]));
            return text.join(" -> ");
        }
        path.push(b);
    }
    in_loop
        .iter()
        .map(|&i| full_name(members, &nodes[i]))
        .collect::<Vec<_>>()
        .join(", ")
}
