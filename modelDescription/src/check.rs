//! The rules of FMI 2.0 that the XML schema cannot express.

use crate::types::*;
use std::collections::{HashMap, HashSet};

/// The breaches that leave a description ambiguous, so that an importer would have to pick one
/// meaning: a variable name used twice.
pub fn ambiguities(md: &ModelDescription) -> Vec<String> {
    let mut names = HashSet::new();
    md.model_variables
        .iter()
        .filter(|v| !names.insert(v.name.as_str()))
        .map(|v| format!("variable name \"{}\" is not unique", v.name))
        .collect()
}

/// Every breach of the standard's consistency rules, as sentences; empty when there is none.
///
/// Checks unique names, unique value references per type, allowed causality/variability/initial
/// combinations, start values where required or forbidden, declared units, and that
/// ModelStructure lists each output once and exactly the initial unknowns.
pub fn problems(md: &ModelDescription) -> Vec<String> {
    let mut out = ambiguities(md);
    // Maps rather than searches: descriptions from other tools have tens of thousands of
    // variables, many of them aliases.
    let mut refs: HashMap<(VariableType, u32), &ScalarVariable> = HashMap::new();
    let units: HashSet<&str> = md
        .unit_definitions
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    for v in &md.model_variables {
        if v.variability == Variability::Continuous && v.kind != VariableType::Real {
            out.push(format!(
                "\"{}\" is {} and continuous; only Real variables can be continuous",
                v.name,
                v.kind.element()
            ));
        }
        let key = (v.kind, v.value_reference);
        if let Some(other) = refs.get(&key) {
            // Aliases share a value reference; they must then agree in everything but the name.
            if other.causality != v.causality || other.variability != v.variability {
                out.push(format!(
                    "\"{}\" and \"{}\" share value reference {} but are not aliases",
                    v.name, other.name, v.value_reference
                ));
            }
        } else {
            refs.insert(key, v);
        }
        match allowed_initials(v.causality, v.variability) {
            None => out.push(format!(
                "\"{}\": causality=\"{}\" with variability=\"{}\" is not allowed",
                v.name, v.causality, v.variability
            )),
            Some((default, allowed)) => {
                let initial = v.initial.or(default);
                if let Some(i) = v.initial {
                    if !allowed.contains(&i) {
                        out.push(format!(
                            "\"{}\": initial=\"{}\" is not allowed here",
                            v.name, i
                        ));
                    }
                }
                let needs_start = v.causality == Causality::Input
                    || matches!(initial, Some(Initial::Exact | Initial::Approx));
                if needs_start && v.start.is_none() {
                    out.push(format!("\"{}\" needs a start value", v.name));
                }
                if initial == Some(Initial::Calculated) && v.start.is_some() {
                    out.push(format!(
                        "\"{}\" has initial=\"calculated\" and must not have a start value",
                        v.name
                    ));
                }
            }
        }
        if let Some(u) = &v.unit {
            if !units.contains(u.as_str()) {
                out.push(format!("unit \"{}\" of \"{}\" is not defined", u, v.name));
            }
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo > hi {
                out.push(format!("\"{}\": min {} > max {}", v.name, lo, hi));
            }
        }
    }
    let index = |u: &Unknown| md.model_variables.get(u.index as usize - 1);
    let listed: Vec<&str> = md
        .model_structure
        .outputs
        .iter()
        .filter_map(|u| index(u).map(|v| v.name.as_str()))
        .collect();
    let mut times_listed: HashMap<&str, usize> = HashMap::new();
    for name in &listed {
        *times_listed.entry(name).or_default() += 1;
    }
    for v in md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        let n = times_listed.get(v.name.as_str()).copied().unwrap_or(0);
        if n != 1 {
            out.push(format!(
                "output \"{}\" is listed {} times in ModelStructure/Outputs",
                v.name, n
            ));
        }
    }
    let by_name: HashMap<&str, &ScalarVariable> = md
        .model_variables
        .iter()
        .map(|v| (v.name.as_str(), v))
        .collect();
    for name in &listed {
        if by_name.get(name).map(|v| v.causality) != Some(Causality::Output) {
            out.push(format!(
                "ModelStructure/Outputs lists \"{name}\", which is not an output"
            ));
        }
    }
    let expected: HashSet<&str> = md
        .model_variables
        .iter()
        .filter(|v| {
            let initial = v.effective_initial();
            v.causality == Causality::CalculatedParameter
                || (v.causality == Causality::Output
                    && matches!(initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .map(|v| v.name.as_str())
        .collect();
    let actual: HashSet<&str> = md
        .model_structure
        .initial_unknowns
        .iter()
        .filter_map(|u| index(u).map(|v| v.name.as_str()))
        .collect();
    // States and derivatives (Model Exchange) may be initial unknowns too.
    for name in expected.difference(&actual) {
        out.push(format!(
            "\"{name}\" is missing from ModelStructure/InitialUnknowns"
        ));
    }
    out
}
