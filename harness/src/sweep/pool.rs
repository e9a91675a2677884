//! The sweep's workers: one system per worker thread, kept from one call to the next.
use anyhow::anyhow;

use super::file::SweepFile;
use super::outcome::{outcome, Outcome};
use super::runs::{runs_for, scenario_of, Runs};
use crate::master::System;
use crate::scenario::Scenario;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// A sweep ready to run: its base scenario, its runs, and one system per worker, kept from one
/// call of [`Sweep::run`] to the next (one extraction and library per FMU file; instances
/// reset between runs with fmi2Reset).
pub struct Sweep {
    pub base: Scenario,
    pub runs: Runs,
    systems: Vec<Option<System>>,
    builds: usize,
}

impl Sweep {
    /// The sweep of `file`: its scenario with the file's flags and specification, and its runs.
    pub fn load(file: &SweepFile, workers: usize) -> anyhow::Result<Sweep> {
        let base = file.base_of(&Scenario::load(&file.dir.join(&file.scenario))?)?;
        let runs = runs_for(file, &base)?;
        Ok(Sweep::new(base, runs, workers))
    }

    pub fn new(base: Scenario, runs: Runs, workers: usize) -> Sweep {
        Sweep {
            base,
            runs,
            systems: (0..workers.max(1)).map(|_| None).collect(),
            builds: 0,
        }
    }

    /// How many systems the sweep has built so far (one per worker, unless a run broke its
    /// instances).
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// Runs the runs `which` (indices into `runs.values`) on the workers' threads; a run
    /// that fails is a row with its message. The outcomes are in the order of `which` whatever
    /// the number of workers. `progress(done)` is called after each run. With `runs_folder`,
    /// each run's recording is written there too, as `run<index>.csv`.
    pub fn run(
        &mut self,
        which: &[usize],
        runs_folder: Option<&Path>,
        progress: &(dyn Fn(usize) + Sync),
    ) -> anyhow::Result<Vec<Outcome>> {
        let Sweep {
            base,
            runs,
            systems,
            ..
        } = self;
        if let Some(i) = which.iter().find(|i| **i >= runs.values.len()) {
            return Err(anyhow!(
                "run {i}: the sweep has runs 0 to {}",
                runs.values.len().saturating_sub(1)
            ));
        }
        // The base with every varied parameter, so that building checks their names: each
        // worker's first build refuses a wrong one before it runs anything.
        let first = runs.values.first().map_or(&[][..], |r| r.as_slice());
        let job = Job {
            base,
            runs,
            template: scenario_of(base, &runs.names, first)?,
            runs_folder,
            builds: AtomicUsize::new(0),
        };
        let next = AtomicUsize::new(0);
        let done = AtomicUsize::new(0);
        let results: Mutex<Vec<Option<Outcome>>> = Mutex::new(vec![None; which.len()]);
        let workers = systems.len().min(which.len().max(1));
        if workers == 1 {
            // On this thread: a supervised worker's SIGTERM report then reads the call in
            // progress where it is made.
            let mut out = Vec::with_capacity(which.len());
            for (k, &i) in which.iter().enumerate() {
                out.push(job.run_one(&mut systems[0], i)?);
                progress(k + 1);
            }
            self.builds += job.builds.into_inner();
            return Ok(out);
        }
        std::thread::scope(|scope| -> anyhow::Result<()> {
            let mut handles = Vec::new();
            for system in systems.iter_mut().take(workers) {
                let (job, next, done, results) = (&job, &next, &done, &results);
                handles.push(scope.spawn(move || -> anyhow::Result<()> {
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&i) = which.get(k) else {
                            return Ok(());
                        };
                        let o = job.run_one(system, i)?;
                        results.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(o);
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    }
                }));
            }
            for h in handles {
                h.join().map_err(|_| anyhow!("a sweep worker panicked"))??;
            }
            Ok(())
        })?;
        self.builds += job.builds.into_inner();
        Ok(results
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .into_iter()
            .map(|o| o.expect("every run ran"))
            .collect())
    }

    /// Every run's index, for [`Sweep::run`].
    pub fn all(&self) -> Vec<usize> {
        (0..self.runs.values.len()).collect()
    }
}

/// Runs every run of `runs` on `workers` threads (see [`Sweep::run`]).
pub fn run_all(
    base: &Scenario,
    runs: &Runs,
    workers: usize,
    runs_folder: Option<&Path>,
    progress: &(dyn Fn(usize) + Sync),
) -> anyhow::Result<Vec<Outcome>> {
    let mut sweep = Sweep::new(base.clone(), runs.clone(), workers);
    let all = sweep.all();
    sweep.run(&all, runs_folder, progress)
}

/// What every worker of one [`Sweep::run`] shares.
struct Job<'a> {
    base: &'a Scenario,
    runs: &'a Runs,
    /// The base with the first run's values, from which a worker builds its system.
    template: Scenario,
    runs_folder: Option<&'a Path>,
    /// How many systems the workers built.
    builds: AtomicUsize,
}

impl Job<'_> {
    /// Run `i` on the worker's `system` (built from the template if there is none, and
    /// dropped after a run that broke its instances).
    fn run_one(&self, system: &mut Option<System>, i: usize) -> anyhow::Result<Outcome> {
        let (names, values) = (&self.runs.names, self.runs.values[i].clone());
        // An instance that cannot be reset (no fmi2Reset, or it refuses) is made anew.
        if system.as_mut().is_some_and(|sys| sys.reset().is_err()) {
            *system = None;
        }
        let result = match system {
            Some(sys) => sys
                .described
                .set_parameters(names, &values)
                .and_then(|()| sys.run(|_| {})),
            None => {
                let mut sys = System::build(&self.template, false)
                    .map_err(|e| anyhow!("the sweep's scenario: {e:#}"))?;
                self.builds.fetch_add(1, Ordering::Relaxed);
                let r = sys
                    .described
                    .set_parameters(names, &values)
                    .and_then(|()| sys.run(|_| {}));
                *system = Some(sys);
                r
            }
        };
        // A run that broke its instances (a failure mid-run) leaves them to be made anew for
        // the next.
        if result.as_ref().map_or(true, |r| !r.end.is_complete()) {
            *system = None;
        }
        if let (Some(folder), Ok(r)) = (self.runs_folder, &result) {
            crate::results::write_csv(r, &folder.join(format!("run{i}.csv")))?;
        }
        // The figures depend on the summary spec, the base's whatever the run's values.
        Ok(outcome(i, values, self.base, result))
    }
}
