//! The runs of a sweep: the product of its listed values and grids, each point run `samples`
//! times with the random entries drawn anew.
use anyhow::anyhow;

use super::draw::draw;
use super::file::{Kind, SweepFile};
use crate::described::Described;
use crate::scenario::{Scenario, Value};

/// The most runs a sweep may have: its plan is made in memory (about 100 bytes a run).
pub const MAX_RUNS: usize = 1_000_000;

/// The parameter values of every run: one row per run, one value per `[[vary]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Runs {
    pub names: Vec<String>,
    /// Each run's values, in the order of `names`.
    pub values: Vec<Vec<f64>>,
}

/// The values of each run of `sweep`; `base(name)` is a parameter's base value.
pub fn runs_of(
    sweep: &SweepFile,
    base: impl Fn(&str) -> anyhow::Result<f64>,
) -> anyhow::Result<Runs> {
    let mut kinds = Vec::new();
    for (i, v) in sweep.vary.iter().enumerate() {
        kinds.push(v.kind(i, &base)?);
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
        .filter(|n| *n <= MAX_RUNS)
        .ok_or_else(|| {
            anyhow!(
                "the sweep has {points} grid points x {} samples = {} runs, more than the \
                 {MAX_RUNS} a sweep may have",
                sweep.samples,
                points as u128 * sweep.samples as u128
            )
        })?;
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
    Ok(Runs {
        names: sweep.vary.iter().map(|v| v.parameter.clone()).collect(),
        values: runs,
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
pub fn runs_for(sweep: &SweepFile, base: &Scenario) -> anyhow::Result<Runs> {
    let described = Described::read(base)?;
    runs_of(sweep, |name| {
        let (instance, parameter) =
            crate::scenario::split_name(name).map_err(|e| anyhow!("[[vary]] {e}"))?;
        let md = described.description(instance).ok_or_else(|| {
            let names = described.members.iter().map(|m| m.name.as_str());
            anyhow!(
                "[[vary]] \"{name}\": there is no instance \"{instance}\"{}",
                crate::names::did_you_mean(instance, names)
            )
        })?;
        let spec = base.fmus.iter().find(|f| f.name == instance);
        if let Some(Value::Float(x)) = spec.and_then(|f| f.parameters.get(parameter)) {
            return Ok(*x);
        }
        let v = md.variable(parameter).ok_or_else(|| {
            let names = md.model_variables.iter().map(|v| v.name.as_str());
            anyhow!(
                "[[vary]] \"{name}\": {} has no variable \"{parameter}\"{}",
                md.model_name,
                crate::names::did_you_mean(parameter, names)
            )
        })?;
        v.start
            .as_deref()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| {
                anyhow!(
                    "[[vary]] \"{name}\" is relative, but the parameter has no numeric start value"
                )
            })
    })
}
