//! What one run of a sweep gave: its summary figures, whether it came to rest, its message.

use crate::master::End;
use crate::scenario::Scenario;
use crate::summary::{summarize, Summary};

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

pub(super) fn outcome(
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

impl Outcome {
    /// Per summary axis of `base`, whether the run completed and the axis meets its
    /// specification.
    pub fn meets(&self, base: &Scenario) -> Vec<bool> {
        base.summary
            .axis
            .iter()
            .enumerate()
            .map(|(i, a)| {
                self.status == "complete"
                    && self
                        .summary
                        .as_ref()
                        .and_then(|s| s.axes.get(i))
                        .is_some_and(|f| a.spec.met_by(f))
            })
            .collect()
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
