//! The plan of a system, made from its members' modelDescription.xml alone: which variable
//! each name of a scenario means (resolve), whether each connection, input and parameter is
//! allowed (validate), and in which order the values of a communication point are exchanged
//! (plan). Nothing here loads an FMU, so the rules and the orders are unit-tested on
//! descriptions.
use anyhow::anyhow;

use crate::scenario::{split_name, LoopPolicy, Scenario};
use model_description::{Causality, ModelDescription, ScalarVariable, VariableType};
use std::collections::HashMap;

/// A member of the system as the plan sees it: its instance name and its description.
#[derive(Clone, Copy)]
pub struct Named<'a> {
    pub name: &'a str,
    pub md: &'a ModelDescription,
}

/// A variable of one member of the system.
#[derive(Debug, Clone, PartialEq)]
pub struct VarRef {
    pub member: usize,
    pub var: ScalarVariable,
    /// 1-based index in the member's ModelVariables.
    pub index: u32,
}

/// A connection output -> input.
#[derive(Debug, Clone)]
pub struct Link {
    pub from: VarRef,
    pub to: VarRef,
}

/// Reads or writes variables of the members through a value buffer.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    Get(Batch),
    Set(Batch),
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

/// Real variables of one member, read or written in one call, and their slots in the value
/// buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    pub member: usize,
    pub vrs: Vec<u32>,
    pub slots: Vec<usize>,
    /// The first of `slots` if they are consecutive: the call then reads or writes the buffer
    /// in place.
    pub run: Option<usize>,
}

impl Batch {
    pub fn new(member: usize, vrs: Vec<u32>, slots: Vec<usize>) -> Batch {
        let run = slots
            .first()
            .copied()
            .filter(|&first| slots.iter().enumerate().all(|(i, &s)| s == first + i));
        Batch {
            member,
            vrs,
            slots,
            run,
        }
    }
}

/// The exchange of one communication point.
#[derive(Debug, Clone)]
pub struct Plan {
    /// In dependency order.
    pub ops: Vec<Op>,
    /// The size of the value buffer: one slot per connected output.
    pub slots: usize,
    /// The connected output of each slot.
    pub sources: Vec<VarRef>,
    /// Whether the exchange must be iterated (an algebraic loop the scenario asks to solve).
    pub iterate: bool,
}

/// What the names of a scenario mean, checked.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub links: Vec<Link>,
    /// Each external input's target, in the order of the scenario's inputs.
    pub inputs: Vec<VarRef>,
    pub recorded: Vec<VarRef>,
}

/// The most values one batched call carries.
pub const BATCH: usize = 64;

/// "instance.variable" of `v`.
pub fn full_name(members: &[Named], v: &VarRef) -> String {
    format!("{}.{}", members[v.member].name, v.var.name)
}

/// "Did you mean" for a variable `name` that `md` does not have.
fn variable_hint(md: &ModelDescription, name: &str) -> String {
    crate::names::did_you_mean(name, md.model_variables.iter().map(|v| v.name.as_str()))
}

/// The variable that "instance.variable" names.
pub fn lookup(members: &[Named], full: &str) -> anyhow::Result<VarRef> {
    let (inst, var) = split_name(full)?;
    let m = members.iter().position(|m| m.name == inst).ok_or_else(|| {
        anyhow!(
            "\"{full}\": there is no instance \"{inst}\"{} (the instances are {})",
            crate::names::did_you_mean(inst, members.iter().map(|m| m.name)),
            members
                .iter()
                .map(|m| m.name)
                .collect::<Vec<_>>()
                .join(", ")
        )
    })?;
    let md = members[m].md;
    let v = md.variable(var).ok_or_else(|| {
        anyhow!(
            "\"{full}\": {} has no variable \"{var}\"{}",
            md.model_name,
            variable_hint(md, var)
        )
    })?;
    Ok(VarRef {
        member: m,
        var: v.clone(),
        index: md.index_of(var).expect("found above"),
    })
}

/// Resolves and validates the connections, external inputs, records and parameters of `s`.
pub fn resolve(s: &Scenario, members: &[Named]) -> anyhow::Result<Resolved> {
    let mut driven: HashMap<String, String> = HashMap::new();
    let mut links = Vec::new();
    for (i, c) in s.connections.iter().enumerate() {
        let what = format!("connection {} ({} -> {})", i + 1, c.from, c.to);
        let from = lookup(members, &c.from).map_err(|e| anyhow!("{what}: {e}"))?;
        let to = lookup(members, &c.to).map_err(|e| anyhow!("{what}: {e}"))?;
        validate_connection(&what, &c.from, &from, &c.to, &to)?;
        if let Some(other) = driven.insert(c.to.clone(), what.clone()) {
            return Err(anyhow!("{what}: \"{}\" is already driven by {other}", c.to));
        }
        links.push(Link { from, to });
    }
    let mut inputs = Vec::new();
    for (i, inp) in s.inputs.iter().enumerate() {
        let what = format!("input {} (-> {})", i + 1, inp.to);
        let to = lookup(members, &inp.to).map_err(|e| anyhow!("{what}: {e}"))?;
        if to.var.causality != Causality::Input {
            return Err(anyhow!(
                "{what}: \"{}\" has causality {}, not input",
                inp.to,
                to.var.causality
            ));
        }
        if let Some(other) = driven.insert(inp.to.clone(), what.clone()) {
            return Err(anyhow!(
                "{what}: \"{}\" is already driven by {other}",
                inp.to
            ));
        }
        if to.var.kind == VariableType::String {
            return Err(anyhow!(
                "{what}: \"{}\" is a String input, and signals are numbers; connect a String output to it, or give it a start value",
                inp.to
            ));
        }
        inputs.push(to);
    }
    let recorded = if s.record.is_empty() {
        members
            .iter()
            .enumerate()
            .flat_map(|(m, mem)| {
                mem.md
                    .model_variables
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.causality == Causality::Output)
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
            .map(|r| lookup(members, r).map_err(|e| anyhow!("record: {e}")))
            .collect::<Result<Vec<_>, _>>()?
    };
    // Parameters are checked here so that a typo is named before anything runs.
    check_parameters(s, members)?;
    Ok(Resolved {
        links,
        inputs,
        recorded,
    })
}

/// Checks that each parameter of `s` names a variable that takes a start value, and that its
/// value fits the variable's type.
pub fn check_parameters(s: &Scenario, members: &[Named]) -> anyhow::Result<()> {
    for (spec, m) in s.fmus.iter().zip(members) {
        for name in spec.parameters.keys() {
            let v = m.md.variable(name).ok_or_else(|| {
                anyhow!(
                    "[[fmu]] \"{}\": {} has no variable \"{name}\"{}",
                    spec.name,
                    m.md.model_name,
                    variable_hint(m.md, name)
                )
            })?;
            validate_start_value(&spec.name, name, v)?;
            spec.parameters[name].for_type(v.kind).map_err(|e| {
                anyhow!(
                    "[[fmu]] \"{}\": {name} = {}: {e}",
                    spec.name,
                    spec.parameters[name]
                )
            })?;
        }
    }
    Ok(())
}

/// An output may drive an input of the same type and unit.
fn validate_connection(
    what: &str,
    from_name: &str,
    from: &VarRef,
    to_name: &str,
    to: &VarRef,
) -> anyhow::Result<()> {
    if from.var.causality != Causality::Output {
        return Err(anyhow!(
            "{what}: \"{from_name}\" has causality {}, not output",
            from.var.causality
        ));
    }
    if to.var.causality != Causality::Input {
        return Err(anyhow!(
            "{what}: \"{to_name}\" has causality {}, not input",
            to.var.causality
        ));
    }
    if from.var.kind != to.var.kind {
        return Err(anyhow!(
            "{what}: types differ ({} -> {})",
            from.var.kind.element(),
            to.var.kind.element()
        ));
    }
    // An output whose unit is not declared (a signal source's) may drive any input, as an
    // external signal may; declared units must agree.
    if from.var.unit.is_some() && from.var.unit != to.var.unit {
        return Err(anyhow!(
            "{what}: units differ ({} -> {})",
            from.var.unit.as_deref().unwrap_or("none"),
            to.var.unit.as_deref().unwrap_or("none")
        ));
    }
    Ok(())
}

/// A scenario may set what the standard lets be set before initialization.
fn validate_start_value(instance: &str, name: &str, v: &ScalarVariable) -> anyhow::Result<()> {
    if v.settable_before_initialization() {
        return Ok(());
    }
    if v.variability == model_description::Variability::Constant {
        return Err(anyhow!(
            "[[fmu]] \"{instance}\": \"{name}\" is a constant: its value is the FMU's and cannot be set"
        ));
    }
    let initial = v
        .effective_initial()
        .map_or("none".to_string(), |i| i.to_string());
    Err(anyhow!(
        "[[fmu]] \"{instance}\": \"{name}\" (causality {}, variability {}, initial {initial}) \
         cannot be set before initialization; only inputs and variables with \
         initial exact or approx (parameters, start values of states) can",
        v.causality,
        v.variability
    ))
}

/// The gets of the recorded variables, into slots in their order.
pub fn record(recorded: &[VarRef]) -> Vec<Op> {
    batched(
        recorded
            .iter()
            .cloned()
            .enumerate()
            .map(|(i, v)| (v, i))
            .collect(),
        true,
    )
}

/// Gets (or sets) of these variables: the Reals of each member in one call, the others one
/// at a time.
pub fn batched(items: Vec<(VarRef, usize)>, get: bool) -> Vec<Op> {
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
        let batch = Batch::new(member, vrs, slots);
        ops.push(if get { Op::Get(batch) } else { Op::Set(batch) });
    }
    ops
}

/// Which inputs of its member an output depends on directly (all of them if undeclared).
fn feedthrough(members: &[Named], out: &VarRef) -> Vec<u32> {
    let md = members[out.member].md;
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
/// passed on to its inputs at once; an algebraic loop is an error naming it, unless `policy`
/// says to iterate.
pub fn exchange(members: &[Named], links: &[Link], policy: LoopPolicy) -> anyhow::Result<Plan> {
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
                return Err(anyhow!(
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
    Ok(Plan {
        ops,
        slots: n,
        sources: nodes,
        iterate,
    })
}

fn describe_cycle(
    members: &[Named],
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

#[cfg(test)]
mod tests {
    use super::*;

    /// An FMU with input u and outputs y (direct feedthrough from u if `feedthrough`, declared
    /// in ModelStructure unless `undeclared`) and x (no feedthrough), unit V, and a parameter k.
    fn gain(feedthrough: bool, undeclared: bool) -> ModelDescription {
        let deps = if feedthrough { "1" } else { "" };
        let outputs = if undeclared {
            "<Unknown index=\"2\"/><Unknown index=\"3\" dependencies=\"\"/>".to_string()
        } else {
            format!("<Unknown index=\"2\" dependencies=\"{deps}\"/><Unknown index=\"3\" dependencies=\"\"/>")
        };
        let xml = format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Gain\" guid=\"g\">\
             <CoSimulation modelIdentifier=\"Gain\"/>\
             <UnitDefinitions><Unit name=\"V\"/><Unit name=\"A\"/></UnitDefinitions>\
             <ModelVariables>\
             <ScalarVariable name=\"u\" valueReference=\"1\" causality=\"input\"><Real unit=\"V\" start=\"0\"/></ScalarVariable>\
             <ScalarVariable name=\"y\" valueReference=\"2\" causality=\"output\"><Real unit=\"V\"/></ScalarVariable>\
             <ScalarVariable name=\"x\" valueReference=\"3\" causality=\"output\"><Real unit=\"A\"/></ScalarVariable>\
             <ScalarVariable name=\"k\" valueReference=\"4\" causality=\"parameter\" variability=\"fixed\"><Real start=\"1\"/></ScalarVariable>\
             <ScalarVariable name=\"k2\" valueReference=\"5\" causality=\"calculatedParameter\" variability=\"fixed\" initial=\"calculated\"><Real/></ScalarVariable>\
             <ScalarVariable name=\"on\" valueReference=\"6\" causality=\"parameter\" variability=\"fixed\"><Boolean start=\"false\"/></ScalarVariable>\
             <ScalarVariable name=\"n\" valueReference=\"7\" causality=\"parameter\" variability=\"fixed\"><Integer start=\"1\"/></ScalarVariable>\
             <ScalarVariable name=\"label\" valueReference=\"8\" causality=\"parameter\" variability=\"fixed\"><String start=\"x\"/></ScalarVariable>\
             <ScalarVariable name=\"g\" valueReference=\"9\" causality=\"parameter\" variability=\"constant\"><Real start=\"9.81\"/></ScalarVariable>\
             </ModelVariables>\
             <ModelStructure><Outputs>{outputs}</Outputs></ModelStructure>\
             </fmiModelDescription>"
        );
        model_description::from_xml(&xml).expect("a valid description")
    }

    /// A scenario of members a and b; `body`'s top-level keys come first, then its tables.
    fn scenario(body: &str) -> Scenario {
        let tables = body.find("[[").unwrap_or(body.len());
        let mut text = format!("stop = 1.0\nstep = 0.1\n{}", &body[..tables]);
        for name in ["a", "b"] {
            text += &format!("[[fmu]]\nname = \"{name}\"\npath = \"{name}.fmu\"\n");
        }
        toml::from_str(&(text + &body[tables..])).expect("a valid scenario")
    }

    fn connections(pairs: &[(&str, &str)]) -> String {
        pairs
            .iter()
            .map(|(f, t)| format!("[[connection]]\nfrom = \"{f}\"\nto = \"{t}\"\n"))
            .collect()
    }

    /// The plan of two members a and b.
    fn plan_of(a: &ModelDescription, b: &ModelDescription, body: &str) -> anyhow::Result<Plan> {
        let members = [Named { name: "a", md: a }, Named { name: "b", md: b }];
        let s = scenario(body);
        let r = resolve(&s, &members)?;
        exchange(&members, &r.links, s.algebraic_loops)
    }

    fn get(member: usize, vrs: &[u32], slots: &[usize]) -> Op {
        Op::Get(Batch::new(member, vrs.to_vec(), slots.to_vec()))
    }

    fn set(member: usize, vrs: &[u32], slots: &[usize]) -> Op {
        Op::Set(Batch::new(member, vrs.to_vec(), slots.to_vec()))
    }

    #[test]
    fn a_feedthrough_output_is_read_after_the_input_it_depends_on_is_written() {
        // a is a plant (no feedthrough), b a controller (y depends on u): a.x -> b.u first,
        // then b.y -> a.u, so the controller's output at t_k sees the plant's output at t_k.
        let (plant, controller) = (gain(false, false), gain(true, false));
        let body = connections(&[("b.y", "a.u"), ("a.y", "b.u")]);
        let p = plan_of(&plant, &controller, &body).unwrap();
        assert_eq!(
            p.ops,
            vec![
                get(0, &[2], &[1]),
                set(1, &[1], &[1]),
                get(1, &[2], &[0]),
                set(0, &[1], &[0])
            ]
        );
        assert_eq!((p.slots, p.iterate), (2, false));
    }

    #[test]
    fn a_batch_of_consecutive_slots_uses_the_buffer_in_place_and_any_other_a_scratch_array() {
        let run = |op: Op| match op {
            Op::Get(b) | Op::Set(b) => b.run,
            _ => unreachable!(),
        };
        assert_eq!(run(get(0, &[1, 2, 3], &[4, 5, 6])), Some(4));
        assert_eq!(run(set(1, &[7], &[3])), Some(3));
        assert_eq!(run(get(0, &[1, 2], &[5, 4])), None);
        assert_eq!(run(set(0, &[1, 2], &[0, 0])), None);
        assert_eq!(run(get(0, &[1, 2, 3], &[0, 1, 3])), None);
        assert_eq!(run(get(0, &[], &[])), None);
    }

    #[test]
    fn outputs_of_one_level_are_read_in_one_call_per_member() {
        let (a, b) = (gain(false, false), gain(false, false));
        let body = connections(&[("a.y", "b.u"), ("b.y", "a.u")]);
        let p = plan_of(&a, &b, &body).unwrap();
        // No feedthrough anywhere: one level, the gets of both members, then the sets.
        assert_eq!(
            p.ops,
            vec![
                get(0, &[2], &[0]),
                get(1, &[2], &[1]),
                set(1, &[1], &[0]),
                set(0, &[1], &[1])
            ]
        );
    }

    #[test]
    fn an_algebraic_loop_is_named_or_iterated_when_the_scenario_asks() {
        let (a, b) = (gain(true, false), gain(true, false));
        let body = connections(&[("a.y", "b.u"), ("b.y", "a.u")]);
        let e = plan_of(&a, &b, &body).unwrap_err().to_string();
        assert!(e.contains("a.y -> b.u -> b.y -> a.u -> a.y"), "{e}");
        assert!(e.contains("algebraic_loops = \"iterate\""), "{e}");
        let p = plan_of(
            &a,
            &b,
            &(String::from("algebraic_loops = \"iterate\"\n") + &body),
        );
        assert!(p.unwrap().iterate);
    }

    #[test]
    fn an_output_without_declared_dependencies_depends_on_every_input() {
        // Undeclared: y may depend on u, so two such members in a ring are a loop.
        let (a, b) = (gain(false, true), gain(false, true));
        let body = connections(&[("a.y", "b.u"), ("b.y", "a.u")]);
        assert!(plan_of(&a, &b, &body)
            .unwrap_err()
            .to_string()
            .contains("algebraic loop"));
    }

    #[test]
    fn connections_are_validated_with_their_reasons() {
        let g = gain(false, false);
        let cases = [
            (connections(&[("a.x", "b.u")]), "units differ (A -> V)"),
            (
                connections(&[("a.y", "b.x")]),
                "\"b.x\" has causality output, not input",
            ),
            (
                connections(&[("a.u", "b.u")]),
                "\"a.u\" has causality input, not output",
            ),
            (
                connections(&[("a.y", "b.u"), ("a.y", "b.u")]),
                "\"b.u\" is already driven by connection 1",
            ),
            (
                connections(&[("c.y", "b.u")]),
                "there is no instance \"c\" (the instances are a, b)",
            ),
            (connections(&[("a.z", "b.u")]), "Gain has no variable \"z\""),
            (
                connections(&[("a.y", "b.u")])
                    + "[[input]]\nto = \"b.u\"\nsignal = { kind = \"constant\", value = 1.0 }\n",
                "input 1 (-> b.u): \"b.u\" is already driven by connection 1",
            ),
        ];
        for (body, expected) in cases {
            let e = plan_of(&g, &g, &body).unwrap_err().to_string();
            assert!(e.contains(expected), "{body}: {e}");
        }
    }

    #[test]
    fn only_what_may_be_set_before_initialization_is_a_start_value() {
        let g = gain(false, false);
        let members = [Named { name: "a", md: &g }, Named { name: "b", md: &g }];
        let mut s = scenario("");
        let ok = toml::from_str("k = 2.0\nu = 1.0").unwrap();
        s.fmus[0].parameters = ok;
        assert!(resolve(&s, &members).is_ok());
        s.fmus[0].parameters = toml::from_str("k2 = 2.0").unwrap();
        let e = resolve(&s, &members).unwrap_err().to_string();
        assert!(e.contains("\"k2\" (causality calculatedParameter"), "{e}");
        s.fmus[0].parameters = toml::from_str("q = 2.0").unwrap();
        assert!(resolve(&s, &members)
            .unwrap_err()
            .to_string()
            .contains("has no variable \"q\""));
    }

    #[test]
    fn a_start_value_must_have_the_type_of_its_variable() {
        let g = gain(false, false);
        let members = [Named { name: "a", md: &g }, Named { name: "b", md: &g }];
        let cases = [
            (
                "on = 2.5",
                "on = 2.5: a Boolean variable takes true or false, not 2.5",
            ),
            (
                "on = 1",
                "on = 1: a Boolean variable takes true or false, not 1",
            ),
            (
                "n = 2.5",
                "n = 2.5: an Integer variable takes a whole number",
            ),
            (
                "n = 3000000000",
                "n = 3000000000: an Integer variable takes a whole number",
            ),
            (
                "k = true",
                "k = true: a Real variable takes a number, not true",
            ),
            (
                "label = 1.0",
                "label = 1.0: a String variable takes a string, not 1.0",
            ),
            (
                "g = 9.0",
                "\"g\" is a constant: its value is the FMU's and cannot be set",
            ),
        ];
        for (set, expected) in cases {
            let mut s = scenario("");
            s.fmus[0].parameters = toml::from_str(set).unwrap();
            let e = resolve(&s, &members).unwrap_err().to_string();
            assert!(e.contains(expected), "{set}: {e}");
            assert!(!e.contains("Number(") && !e.contains("Float("), "{e}");
        }
        let mut s = scenario("");
        s.fmus[0].parameters =
            toml::from_str("on = true\nn = 3.0\nk = 2\nlabel = \"text\"").unwrap();
        assert!(resolve(&s, &members).is_ok());
    }

    #[test]
    fn every_output_is_recorded_unless_the_scenario_names_some() {
        let g = gain(false, false);
        let members = [Named { name: "a", md: &g }, Named { name: "b", md: &g }];
        let names = |r: &Resolved| -> Vec<String> {
            r.recorded.iter().map(|v| full_name(&members, v)).collect()
        };
        let all = resolve(&scenario(""), &members).unwrap();
        assert_eq!(names(&all), ["a.y", "a.x", "b.y", "b.x"]);
        let some = resolve(&scenario("record = [\"b.x\", \"a.u\"]\n"), &members).unwrap();
        assert_eq!(names(&some), ["b.x", "a.u"]);
        assert_eq!(
            record(&some.recorded),
            vec![get(1, &[3], &[0]), get(0, &[1], &[1])]
        );
    }
}
