//! A run in a child process (the Python package's `heli.run`): what the parent asks for and
//! what the child answers, each one postcard frame (u32 length, little-endian, then the bytes;
//! floats exact). The child runs the scenario as `heli run` does; the parent learns how a child
//! that did not answer died from [`crate::child`].

use crate::child::{receive, send};
use crate::master::{Run, System};
use crate::scenario::{Scenario, Value};
use anyhow::anyhow;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::PathBuf;

/// A parameter value, as postcard carries it (the scenario's `Value` is untagged for TOML).
#[derive(Serialize, Deserialize)]
enum Given {
    Bool(bool),
    Integer(i64),
    Float(f64),
    Text(String),
}

/// What the parent asks: the scenario file, parameters for it, and whether the FMUs log all.
#[derive(Serialize, Deserialize)]
pub struct Request {
    pub scenario: PathBuf,
    parameters: Vec<(String, Given)>,
    pub verbose: bool,
}

impl Request {
    pub fn new(scenario: PathBuf, parameters: Vec<(String, Value)>, verbose: bool) -> Request {
        let parameters = parameters
            .into_iter()
            .map(|(n, v)| {
                let g = match v {
                    Value::Bool(b) => Given::Bool(b),
                    Value::Integer(i) => Given::Integer(i),
                    Value::Float(x) => Given::Float(x),
                    Value::Text(t) => Given::Text(t),
                };
                (n, g)
            })
            .collect();
        Request {
            scenario,
            parameters,
            verbose,
        }
    }

    /// The scenario with the parameters set.
    pub fn scenario(&self) -> anyhow::Result<Scenario> {
        let mut s = Scenario::load(&self.scenario)?;
        for (name, g) in &self.parameters {
            let v = match g {
                Given::Bool(b) => Value::Bool(*b),
                Given::Integer(i) => Value::Integer(*i),
                Given::Float(x) => Value::Float(*x),
                Given::Text(t) => Value::Text(t.clone()),
            };
            s.set_parameter(name, v)
                .map_err(|e| anyhow!("parameter {e:#}"))?;
        }
        Ok(s)
    }
}

/// What the child answers: the run and its summary (JSON, `heli run --json`'s), or why it
/// could not run.
pub type Answer = Result<(Run, Option<String>), String>;

/// The child's side: reads the request on `input`, runs it, writes the answer on `output`.
pub fn serve(mut input: impl Read, mut output: impl Write) -> anyhow::Result<()> {
    let request: Request = receive(&mut input)?.ok_or_else(|| anyhow!("no request"))?;
    crate::fmu_log::set_verbose(request.verbose);
    let answer: Answer = request
        .scenario()
        .and_then(|s| run_scenario(&s, request.verbose))
        .map_err(|e| format!("{e:#}"));
    send(&mut output, &answer)
}

/// Runs `s` in this process: the run and its summary as JSON (`heli run --json`'s), or None if
/// the scenario summarizes nothing it can.
pub fn run_scenario(s: &Scenario, verbose: bool) -> anyhow::Result<(Run, Option<String>)> {
    let mut system = System::build(s, verbose)?;
    let run = system.run(|_| {})?;
    let summary = crate::summary::summarize(&run, &s.summary)
        .ok()
        .map(|sum| serde_json::to_string(&sum))
        .transpose()?;
    Ok((run, summary))
}
