//! A sweep's results taken as the runs end, in memory that does not grow with the runs'
//! traces: each row goes to the table file as soon as every row before it has (a run done
//! early waits, with its traces, until then), the envelope is folded in in the runs' order (so
//! it is the one of [`super::envelope`] to the bit), and the figures for the histograms and
//! the counts are kept.

use super::outcome::Outcome;
use super::plots::Envelope;
use super::runs::Runs;
use super::table::{cells, header, Cell};
use crate::scenario::Scenario;
use anyhow::anyhow;
use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The table being written, the envelope and the figures so far.
pub struct Collector {
    pub(super) base: Scenario,
    table: PathBuf,
    file: BufWriter<tempfile::NamedTempFile>,
    /// The position (in the runs asked for) of the next row to write, and the rows done
    /// after it, waiting.
    next: usize,
    waiting: BTreeMap<usize, Outcome>,
    pub envelope: Envelope,
    /// Per summary axis, each run's settling time (where it has one).
    pub settling: Vec<Vec<f64>>,
    /// Per summary axis, each run's steady-state error (where it has a summary).
    pub errors: Vec<Vec<f64>>,
    /// Per summary axis, its output's unit (from the first run with a summary).
    pub units: Vec<String>,
    /// Per summary axis, the runs that meet its specification.
    pub meet: Vec<usize>,
    /// The runs that meet the specification on every axis.
    pub meet_all: usize,
    pub written: usize,
    /// The runs that came to rest (see [`Outcome::converged`]).
    pub converged: usize,
    /// Failed or discarded.
    pub failed: usize,
    /// Crashed or timed out.
    pub lost: usize,
}

impl Collector {
    /// A collector writing the table of `runs` to `table` (when [`Collector::finish`]ed).
    pub fn new(table: &Path, runs: &Runs, base: &Scenario) -> anyhow::Result<Collector> {
        let file = crate::results::temporary_beside(table)?;
        let mut c = Collector {
            base: base.clone(),
            table: table.to_path_buf(),
            file: BufWriter::new(file),
            next: 0,
            waiting: BTreeMap::new(),
            envelope: Envelope::new(base),
            settling: vec![Vec::new(); base.summary.axis.len()],
            errors: vec![Vec::new(); base.summary.axis.len()],
            meet: vec![0; base.summary.axis.len()],
            units: vec![String::new(); base.summary.axis.len()],
            meet_all: 0,
            written: 0,
            converged: 0,
            failed: 0,
            lost: 0,
        };
        c.write(header(runs, base).as_bytes())?;
        Ok(c)
    }

    fn write(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        self.file
            .write_all(bytes)
            .map_err(|e| anyhow!("cannot write {}: {e}", self.table.display()))
    }

    /// Takes the outcome of the run at position `k` of the runs asked for.
    pub fn add(&mut self, k: usize, o: Outcome) -> anyhow::Result<()> {
        self.waiting.insert(k, o);
        while let Some(o) = self.waiting.remove(&self.next) {
            self.commit(o)?;
            self.next += 1;
        }
        Ok(())
    }

    fn commit(&mut self, o: Outcome) -> anyhow::Result<()> {
        let row: Vec<String> = cells(&o, &self.base).iter().map(Cell::to_string).collect();
        self.write((row.join(",") + "\n").as_bytes())?;
        self.envelope.add(&o);
        if let Some(s) = &o.summary {
            for (a, fig) in s.axes.iter().enumerate() {
                if let (Some(t), Some(list)) = (fig.settling_time, self.settling.get_mut(a)) {
                    list.push(t);
                }
                if let Some(list) = self.errors.get_mut(a) {
                    list.push(fig.steady_state_error);
                }
                if let Some(unit) = self.units.get_mut(a).filter(|u| u.is_empty()) {
                    unit.clone_from(&fig.unit);
                }
            }
        }
        let meets = o.meets(&self.base);
        for (count, m) in self.meet.iter_mut().zip(&meets) {
            *count += *m as usize;
        }
        self.meet_all += meets.iter().all(|m| *m) as usize;
        self.written += 1;
        self.converged += o.converged as usize;
        self.failed += matches!(o.status, "failed" | "discarded") as usize;
        self.lost += matches!(o.status, "crashed" | "timed out") as usize;
        Ok(())
    }

    /// Writes the rows that wait for an earlier one too (a stop left gaps), in order.
    fn commit_waiting(&mut self) -> anyhow::Result<()> {
        while let Some((_, o)) = self.waiting.pop_first() {
            self.commit(o)?;
        }
        Ok(())
    }

    /// The whole table, at its path (replacing an older one only now).
    pub fn finish(self) -> anyhow::Result<()> {
        if !self.waiting.is_empty() {
            return Err(anyhow!("the sweep's table misses the row at {}", self.next));
        }
        let table = self.table.clone();
        self.persist(&table)
    }

    /// The rows done, at `path` instead (a stopped sweep's partial table); how many.
    pub fn finish_partial(mut self, path: &Path) -> anyhow::Result<usize> {
        self.commit_waiting()?;
        let n = self.written;
        self.persist(path)?;
        Ok(n)
    }

    fn persist(self, path: &Path) -> anyhow::Result<()> {
        let err = |e: std::io::Error| anyhow!("cannot write {}: {e}", path.display());
        let file = self.file.into_inner().map_err(|e| err(e.into_error()))?;
        file.persist(path).map_err(|e| err(e.error))?;
        Ok(())
    }
}

impl Collector {
    /// The sweep's result in lines: how many runs meet the specification (on every axis, per
    /// axis with its bounds), came to rest, failed or were lost.
    pub fn headline(&self) -> String {
        let n = self.written;
        let share = |k: usize| 100.0 * k as f64 / n.max(1) as f64;
        let mut text = format!(
            "{} of {n} runs ({:.1} %) meet the specification on every axis\n",
            self.meet_all,
            share(self.meet_all)
        );
        for ((a, m), u) in self
            .base
            .summary
            .axis
            .iter()
            .zip(&self.meet)
            .zip(&self.units)
        {
            text.push_str(&format!(
                "  {}: {m} of {n} ({:.1} %) meet {}\n",
                a.name,
                share(*m),
                a.spec.text(u)
            ));
        }
        text.push_str(&format!(
            "{} of {n} ({:.1} %) came to rest (moved by at most 2 % over the last tenth), {} failed or discarded",
            self.converged,
            share(self.converged),
            self.failed,
        ));
        if self.lost > 0 {
            text.push_str(&format!(
                ", {} crashed or timed out (each cost its worker process)",
                self.lost
            ));
        }
        text
    }
}
