//! A run's outcome as a sweep's worker process sends it to the parent: one frame per run
//! ([`crate::child::send`]: floats exact, NaN included), so the parent's table is the one the
//! worker computed.

use super::outcome::Outcome;
use crate::child::{receive, send};
use crate::summary::Summary;
use anyhow::anyhow;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// The statuses a row can have: a worker's, and the parent's for a run its worker did not
/// survive.
pub const STATUSES: [&str; 6] = [
    "complete",
    "terminated",
    "discarded",
    "failed",
    "crashed",
    "timed out",
];

/// What a worker answers to a run: its outcome, or why the sweep cannot go on at all (its
/// scenario does not build), which ends the sweep as it would in one process.
#[derive(Serialize, Deserialize)]
enum Frame {
    Run(Wire),
    Fatal(String),
}

/// What a worker's answer is.
#[derive(Debug)]
pub enum Answer {
    Run(Outcome),
    Fatal(String),
}

#[derive(Serialize, Deserialize)]
struct Wire {
    index: usize,
    values: Vec<f64>,
    summary: Option<Summary>,
    status: String,
    message: String,
    converged: bool,
    times: Vec<f64>,
    traces: Vec<Vec<f64>>,
}

/// Writes `o` as one frame, and flushes.
pub fn write(out: &mut impl Write, o: &Outcome) -> anyhow::Result<()> {
    let wire = Frame::Run(Wire {
        index: o.index,
        values: o.values.clone(),
        summary: o.summary.clone(),
        status: o.status.to_string(),
        message: o.message.clone(),
        converged: o.converged,
        times: o.times.clone(),
        traces: o.traces.clone(),
    });
    send(out, &wire)
}

/// Writes the frame that ends the sweep with `why`.
pub fn write_fatal(out: &mut impl Write, why: &str) -> anyhow::Result<()> {
    send(out, &Frame::Fatal(why.to_string()))
}

/// Reads one frame; None at the end of the stream before a frame starts.
pub fn read(input: &mut impl Read) -> anyhow::Result<Option<Answer>> {
    let Some(frame) = receive::<Frame>(input)? else {
        return Ok(None);
    };
    let w = match frame {
        Frame::Run(w) => w,
        Frame::Fatal(why) => return Ok(Some(Answer::Fatal(why))),
    };
    let status = STATUSES
        .iter()
        .find(|s| **s == w.status)
        .ok_or_else(|| anyhow!("a row with status \"{}\"", w.status))?;
    Ok(Some(Answer::Run(Outcome {
        index: w.index,
        values: w.values,
        summary: w.summary,
        status,
        message: w.message,
        converged: w.converged,
        times: w.times,
        traces: w.traces,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::{AxisFigures, FlagFigures};

    #[test]
    fn an_outcome_comes_through_a_frame_bit_for_bit_nan_included() {
        let o = Outcome {
            index: 7,
            values: vec![0.1 + 0.2, f64::MIN_POSITIVE / 3.0],
            summary: Some(Summary {
                axes: vec![AxisFigures {
                    name: "phi".into(),
                    initial: 0.17453292519943295,
                    target: 0.0,
                    rise_time: None,
                    overshoot_percent: Some(f64::NAN),
                    settling_time: Some(4.06),
                    steady_state_error: -8.619e-7,
                    unit: "rad".into(),
                    output_range: [-1e-3, 0.17453292519943295],
                }],
                limits: vec![],
                flags: vec![FlagFigures {
                    signal: "plant.overcurrent".into(),
                    time_true: 0.06,
                }],
            }),
            status: "discarded",
            message: "the run ended at t = 1: \"why\"".into(),
            converged: false,
            times: vec![0.0, 1e-3],
            traces: vec![vec![f64::INFINITY, -0.0]],
        };
        let mut buf = Vec::new();
        write(&mut buf, &o).unwrap();
        write(&mut buf, &o).unwrap();
        write_fatal(&mut buf, "the sweep's scenario: no").unwrap();
        let mut r = &buf[..];
        for _ in 0..2 {
            let Some(Answer::Run(back)) = read(&mut r).unwrap() else {
                panic!("not a run")
            };
            assert_eq!(format!("{back:?}"), format!("{o:?}"));
            assert_eq!(back.traces[0][1].to_bits(), (-0.0f64).to_bits());
        }
        assert!(
            matches!(read(&mut r).unwrap(), Some(Answer::Fatal(m)) if m == "the sweep's scenario: no")
        );
        assert!(read(&mut r).unwrap().is_none());
        let cut = &buf[..20];
        let mut r = cut;
        assert!(read(&mut r)
            .unwrap_err()
            .to_string()
            .contains("a frame cut after"));
    }
}
