//! The table of a sweep: one row of figures per run.

use super::outcome::Outcome;
use super::runs::Runs;
use crate::scenario::Scenario;

/// The table of a sweep as CSV: the run, the varied values, the status, then per axis rise
/// time, overshoot, settling time and steady-state error, per limit peak and time beyond, per
/// flag the time it is true, per axis whether it meets its specification, whether the run
/// came to rest (converged), and the message.
pub fn table(runs: &Runs, outcomes: &[Outcome], base: &Scenario) -> String {
    header(runs, base) + &rows(outcomes, base)
}

/// The header line of [`table`].
pub fn header(runs: &Runs, base: &Scenario) -> String {
    columns(runs, base).join(",") + "\n"
}

/// The names of the table's columns.
pub fn columns(runs: &Runs, base: &Scenario) -> Vec<String> {
    let mut header: Vec<String> = vec!["run".into()];
    header.extend(runs.names.iter().cloned());
    header.push("status".into());
    for a in &base.summary.axis {
        for f in [
            "rise_time",
            "overshoot_percent",
            "settling_time",
            "steady_state_error",
        ] {
            header.push(format!("{}.{f}", a.name));
        }
    }
    for l in &base.summary.limit {
        header.push(format!("{}.peak", l.signal));
        header.push(format!("{}.time_beyond", l.signal));
    }
    for f in &base.summary.flag {
        header.push(format!("{f}.time"));
    }
    for a in &base.summary.axis {
        header.push(format!("{}.meets_spec", a.name));
    }
    header.push("converged".into());
    header.push("message".into());
    header
}

/// The lines of [`table`] for `outcomes`, each named by its run's index: the rows of a sweep's
/// parts, joined, are the rows of the whole.
pub fn rows(outcomes: &[Outcome], base: &Scenario) -> String {
    let mut out = String::new();
    for o in outcomes {
        let row: Vec<String> = cells(o, base).iter().map(Cell::to_string).collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// One cell of a sweep's table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Run(usize),
    /// A varied value or a figure; None where the run has no summary or the figure is
    /// undefined (never risen, never settled).
    Number(Option<f64>),
    Status(&'static str),
    /// Whether an axis meets its specification, whether the run came to rest.
    Bool(bool),
    Message(String),
}

impl std::fmt::Display for Cell {
    /// The cell as the CSV table writes it: numbers in Rust's shortest round-trip form,
    /// nothing for None, the message on one line, quoted, its quotes doubled (RFC 4180).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Run(i) => write!(f, "{i}"),
            Cell::Number(Some(x)) => write!(f, "{x:?}"),
            Cell::Number(None) => Ok(()),
            Cell::Status(s) => f.write_str(s),
            Cell::Bool(c) => write!(f, "{c}"),
            Cell::Message(m) => write!(f, "\"{}\"", one_line(m).replace('"', "\"\"")),
        }
    }
}

/// A message on one line: its lines trimmed and joined by " | ".
pub fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" | ")
}

/// The cells of `o`'s row, in the order of [`columns`].
pub fn cells(o: &Outcome, base: &Scenario) -> Vec<Cell> {
    let mut row = vec![Cell::Run(o.index)];
    row.extend(o.values.iter().map(|v| Cell::Number(Some(*v))));
    row.push(Cell::Status(o.status));
    let figures =
        base.summary.axis.len() * 4 + base.summary.limit.len() * 2 + base.summary.flag.len();
    match &o.summary {
        Some(s) => {
            for a in &s.axes {
                row.push(Cell::Number(a.rise_time));
                row.push(Cell::Number(a.overshoot_percent));
                row.push(Cell::Number(a.settling_time));
                row.push(Cell::Number(Some(a.steady_state_error)));
            }
            for l in &s.limits {
                row.push(Cell::Number(Some(l.peak)));
                row.push(Cell::Number(Some(l.time_beyond)));
            }
            for f in &s.flags {
                row.push(Cell::Number(Some(f.time_true)));
            }
        }
        None => row.extend(std::iter::repeat_n(Cell::Number(None), figures)),
    }
    row.extend(o.meets(base).into_iter().map(Cell::Bool));
    row.push(Cell::Bool(o.converged));
    row.push(Cell::Message(o.message.clone()));
    row
}
