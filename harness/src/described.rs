//! A system described: the FMUs of a scenario by their modelDescription.xml alone, the
//! scenario's names resolved and checked, and the exchange planned. Nothing here extracts an
//! archive or loads a library, so SSP export and sweep planning work on it, and every mistake
//! a scenario can make is named before any FMU code runs; [`crate::master::System::instantiate`]
//! loads and instantiates what it describes.
use anyhow::anyhow;

use crate::description::Description;
use crate::plan::{self, Link, Named, Op, Plan, Resolved, VarRef};
use crate::scenario::Scenario;
use crate::signal::Source;
use model_description::{ModelDescription, ScalarVariable};
#[cfg(feature = "import")]
use std::path::PathBuf;
use std::sync::Arc;

/// An instance of the system, by its description.
#[derive(Debug, Clone)]
pub struct Member {
    pub name: String,
    pub description: Description,
}

/// Signal tables given as text, by their path as a scenario writes it.
pub type Tables = std::collections::HashMap<std::path::PathBuf, String>;

/// A system planned from its descriptions and its scenario.
#[derive(Debug, Clone)]
pub struct Described {
    /// The scenario the system was described from (its parameters may be changed with
    /// [`Described::set_parameters`]).
    pub scenario: Arc<Scenario>,
    pub members: Vec<Member>,
    pub links: Vec<Link>,
    /// Each external input's target and its signal, in the scenario's order.
    pub inputs: Vec<(VarRef, Source)>,
    pub recorded: Vec<VarRef>,
    /// The exchange of one communication point, in dependency order.
    pub plan: Plan,
    /// Reads the recorded variables into a row.
    pub record_ops: Vec<Op>,
    /// The connected output of each slot of the exchange's buffer, for messages.
    pub slot_names: Vec<String>,
}

/// The most bytes a run's recorded values may take in memory.
const MAX_RECORDING: u64 = 4 << 30;

impl Described {
    /// Reads the description of each FMU file of `s` (each distinct file once) and describes
    /// the system.
    #[cfg(feature = "import")]
    pub fn read(s: &Scenario) -> anyhow::Result<Described> {
        let mut read: Vec<(PathBuf, Description)> = Vec::new();
        let mut descriptions = Vec::new();
        for spec in &s.fmus {
            let path = s.resolve(&spec.path);
            let key = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
            let description = match read.iter().find(|(k, _)| *k == key) {
                Some((_, d)) => d.clone(),
                None => {
                    let d = Description::read(&path)
                        .map_err(|e| anyhow!("[[fmu]] \"{}\": {e}", spec.name))?;
                    read.push((key, d.clone()));
                    d
                }
            };
            descriptions.push(description);
        }
        Described::new(s.clone(), descriptions)
    }

    /// The system of `s` whose FMUs (in the order of `s.fmus`) are described by
    /// `descriptions`: names resolved, connections, inputs and parameters checked, the
    /// exchange planned, the signals made.
    pub fn new(s: Scenario, descriptions: Vec<Description>) -> anyhow::Result<Described> {
        Described::with_tables(s, descriptions, &Tables::new())
    }

    /// [`Described::new`], the signal tables whose path (as the scenario writes it) is in
    /// `tables` read from the text given there instead of from their files.
    pub fn with_tables(
        s: Scenario,
        descriptions: Vec<Description>,
        tables: &Tables,
    ) -> anyhow::Result<Described> {
        if descriptions.len() != s.fmus.len() {
            return Err(anyhow!(
                "{} descriptions for the scenario's {} FMUs",
                descriptions.len(),
                s.fmus.len()
            ));
        }
        let members: Vec<Member> = s
            .fmus
            .iter()
            .zip(descriptions)
            .map(|(spec, description)| Member {
                name: spec.name.clone(),
                description,
            })
            .collect();
        for m in &members {
            check_step_size(&s, &m.name, &m.description.md)?;
        }
        let named = named(&members);
        let Resolved {
            links,
            inputs: targets,
            recorded,
        } = plan::resolve(&s, &named)?;
        let plan = plan::exchange(&named, &links, s.algebraic_loops)?;
        let slot_names = plan
            .sources
            .iter()
            .map(|v| plan::full_name(&named, v))
            .collect();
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
            let given = match &inp.signal {
                crate::scenario::Signal::Table { path, .. } => tables.get(path),
                _ => None,
            };
            let source = match given {
                Some(text) => Source::from_text(&inp.signal, text),
                None => Source::new(&inp.signal, &s.dir),
            }
            .map_err(|e| anyhow!("{what}: {e}"))?;
            check_within_range(&source, &to.var, s.start, s.stop)
                .map_err(|e| anyhow!("{what}: {e}"))?;
            inputs.push((to, source));
        }
        Ok(Described {
            scenario: Arc::new(s),
            members,
            links,
            inputs,
            recorded,
            plan,
            record_ops,
            slot_names,
        })
    }

    /// The members as the plan sees them.
    pub fn named(&self) -> Vec<Named<'_>> {
        named(&self.members)
    }

    /// The variable "instance.variable" of the system (an error naming what is there if
    /// not).
    pub fn lookup(&self, full: &str) -> anyhow::Result<VarRef> {
        plan::lookup(&self.named(), full)
    }

    /// "instance.variable" of `v`.
    pub fn full_name(&self, v: &VarRef) -> String {
        format!("{}.{}", self.members[v.member].name, v.var.name)
    }

    /// The description of member `instance`, if there is one.
    pub fn description(&self, instance: &str) -> Option<&ModelDescription> {
        self.members
            .iter()
            .find(|m| m.name == instance)
            .map(|m| &m.description.md)
    }

    /// Variable `variable` of member `instance`, if both exist.
    pub fn variable(&self, instance: &str, variable: &str) -> Option<&ScalarVariable> {
        self.description(instance)?.variable(variable)
    }

    /// Sets parameter `names[i]` ("instance.parameter") to `values[i]` in the system's
    /// scenario, each checked as the scenario's own parameters are; on an error nothing is
    /// changed.
    pub fn set_parameters(&mut self, names: &[String], values: &[f64]) -> anyhow::Result<()> {
        let mut s = (*self.scenario).clone();
        for (name, value) in names.iter().zip(values) {
            s.set_parameter(name, crate::scenario::Value::Float(*value))?;
        }
        plan::check_parameters(&s, &self.named())?;
        self.scenario = Arc::new(s);
        Ok(())
    }
}

fn named(members: &[Member]) -> Vec<Named<'_>> {
    members
        .iter()
        .map(|m| Named {
            name: &m.name,
            md: &m.description.md,
        })
        .collect()
}

/// An FMU that cannot handle a variable communication step size must get the scenario's
/// step every time, the last one included.
fn check_step_size(s: &Scenario, name: &str, md: &ModelDescription) -> anyhow::Result<()> {
    let variable_ok = md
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

/// Refuses a signal that would give its input a value beyond the input's declared min or max
/// (the FMU would refuse it there, mid-run), naming the value and the range with their unit.
fn check_within_range(
    source: &Source,
    var: &ScalarVariable,
    start: f64,
    stop: f64,
) -> anyhow::Result<()> {
    let (lo, hi) = source.extent(start, stop);
    let unit = var.unit.as_deref().unwrap_or("");
    let beyond = match (var.min, var.max) {
        (Some(min), _) if lo < min => lo,
        (_, Some(max)) if hi > max => hi,
        _ => return Ok(()),
    };
    let bound = |b: Option<f64>, none: &str| {
        b.map_or(none.to_string(), |x| crate::summary::with_unit(x, 6, unit))
    };
    let hint = if unit == "rad" && beyond.abs() > std::f64::consts::PI / 2.0 {
        format!(
            "; if {beyond} was meant in degrees, give {:.6} rad",
            beyond.to_radians()
        )
    } else {
        String::new()
    };
    Err(anyhow!(
        "the signal reaches {}, beyond {}'s range from {} to {}{hint}",
        crate::summary::with_unit(beyond, 6, unit),
        var.name,
        bound(var.min, "-inf"),
        bound(var.max, "inf"),
    ))
}
