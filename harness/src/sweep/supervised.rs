//! A sweep's runs in supervised worker processes. Each worker (the caller's program again,
//! spawned as the caller says) loads the FMUs once and runs the runs it is sent, as a worker
//! thread would; a worker that crashes, aborts, exits or overruns the per-run timeout costs
//! its one run, a row that says how and in which FMI call, and is replaced. Every worker has a
//! private temporary folder (its TMPDIR, where its extractions land), removed when it ends
//! however it ends. A stop the caller asks for ends the workers and returns the rows done.

use super::outcome::Outcome;
use super::pool::Sweep;
use super::runs::Runs;
use super::wire::{self, Answer};
use crate::child::{Process, GRACE};
use anyhow::anyhow;
use std::io::{BufRead, Write};
use std::path::Path;
use std::process::{Command, ExitStatus};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How the parent runs its workers.
pub struct Supervision<'a> {
    /// A worker's command, given the worker's private temporary folder (to be its TMPDIR).
    pub worker: &'a (dyn Fn(&Path) -> Command + Sync),
    /// The longest one run may take \[s\].
    pub timeout: Option<f64>,
    /// Whether the caller asks to stop: called every 20 ms on the calling thread (where,
    /// for Python, signals can be checked).
    pub stop: &'a dyn Fn() -> bool,
}

/// How a supervised sweep went.
pub struct Supervised {
    /// How many runs were done (given to `on_outcome`).
    pub done: usize,
    /// Whether the caller's stop ended it early.
    pub stopped: bool,
}

/// The worker's side: reads run indices (one per line) on `input` and answers each with its
/// outcome on `output`, until the end of `input`. A sweep that cannot run at all (its
/// scenario does not build) is answered with why, once.
pub fn serve(
    sweep: &mut Sweep,
    runs_folder: Option<&Path>,
    input: impl BufRead,
    mut output: impl Write,
) -> anyhow::Result<()> {
    for line in input.lines() {
        let line = line?;
        let i: usize = line
            .trim()
            .parse()
            .map_err(|_| anyhow!("the sweep worker got \"{line}\", not a run index"))?;
        match sweep.run(&[i], runs_folder, &|_| {}) {
            Ok(mut o) => wire::write(&mut output, &o.pop().expect("one run"))?,
            Err(e) => {
                wire::write_fatal(&mut output, &format!("{e:#}"))?;
                return Ok(());
            }
        }
    }
    Ok(())
}

/// What the watchdog knows of a worker: its process and its current run.
#[derive(Default)]
struct Watch {
    /// The worker's pid while it lives (0 once it has been waited for).
    pid: u32,
    /// When the current run was sent; None between runs.
    started: Option<Instant>,
    /// When the watchdog sent SIGTERM (a timeout or a stop).
    terminated: Option<Instant>,
    timed_out: bool,
}

/// Sends run `i` to worker `w` and reads the answer; None if it did not answer (it died).
fn ask(w: &mut Process, i: usize) -> Option<Answer> {
    writeln!(w.stdin, "{i}").ok()?;
    w.stdin.flush().ok()?;
    wire::read(w.stdout.as_mut()?).ok().flatten()
}

/// Supervised workers kept from one [`Pool::run`] to the next (each with its FMUs loaded);
/// they end when the pool is dropped.
pub struct Pool {
    slots: Vec<Option<Process>>,
    started: usize,
}

impl Drop for Pool {
    fn drop(&mut self) {
        for w in self.slots.iter_mut().filter_map(Option::take) {
            w.reap();
        }
    }
}

impl Pool {
    /// A pool of `workers` worker processes (started when first needed).
    pub fn new(workers: usize) -> Pool {
        Pool {
            slots: (0..workers.max(1)).map(|_| None).collect(),
            started: 0,
        }
    }

    /// How many worker processes the pool has started (each loads the FMUs once; a crash or
    /// a timeout costs one more).
    pub fn started(&self) -> usize {
        self.started
    }

    /// Runs the runs `which` (indices into `runs.values`) on the pool's workers;
    /// `on_outcome(k, outcome)` takes the outcome of `which[k]` as it comes (in the order the
    /// runs end), on the workers' threads.
    pub fn run(
        &mut self,
        runs: &Runs,
        which: &[usize],
        s: &Supervision,
        on_outcome: &(dyn Fn(usize, Outcome) + Sync),
    ) -> anyhow::Result<Supervised> {
        let started = AtomicUsize::new(0);
        let result = run_on(&mut self.slots, &started, runs, which, s, on_outcome);
        self.started += started.into_inner();
        result
    }
}

fn run_on(
    slots: &mut [Option<Process>],
    started: &AtomicUsize,
    runs: &Runs,
    which: &[usize],
    s: &Supervision,
    on_outcome: &(dyn Fn(usize, Outcome) + Sync),
) -> anyhow::Result<Supervised> {
    if let Some(i) = which.iter().find(|i| **i >= runs.values.len()) {
        return Err(anyhow!(
            "run {i}: the sweep has runs 0 to {}",
            runs.values.len().saturating_sub(1)
        ));
    }
    let n = slots.len().clamp(1, which.len().max(1));
    let watches: Vec<Mutex<Watch>> = slots[..n]
        .iter()
        .map(|w| {
            Mutex::new(Watch {
                pid: w.as_ref().map_or(0, |w| w.child.id()),
                ..Watch::default()
            })
        })
        .collect();
    let (next, done) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let fatal = Mutex::new(None::<String>);
    let stopped = AtomicBool::new(false);
    let (command, timeout) = (s.worker, s.timeout);
    std::thread::scope(|scope| -> anyhow::Result<()> {
        let mut handles = Vec::new();
        for (watch, worker) in watches.iter().zip(slots.iter_mut()) {
            let (next, done, fatal, stopped) = (&next, &done, &fatal, &stopped);
            handles.push(scope.spawn(move || -> anyhow::Result<()> {
                loop {
                    if stopped.load(Ordering::SeqCst) || fatal.lock().is_ok_and(|f| f.is_some()) {
                        break;
                    }
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = which.get(k) else { break };
                    let fresh = worker.is_none();
                    let w = match worker {
                        Some(w) => w,
                        None => {
                            let w = Process::start(command)?;
                            started.fetch_add(1, Ordering::Relaxed);
                            *lock(watch) = Watch {
                                pid: w.child.id(),
                                ..Watch::default()
                            };
                            worker.insert(w)
                        }
                    };
                    lock(watch).started = Some(Instant::now());
                    let answer = ask(w, i);
                    let ending = {
                        let mut watched = lock(watch);
                        watched.started = None;
                        watched.terminated.is_some()
                    };
                    let outcome = match answer {
                        Some(Answer::Run(o)) => {
                            // Answered just as the watchdog ended it: the run counts, the
                            // worker is made anew.
                            if ending {
                                *lock(watch) = Watch::default();
                                worker.take().expect("asked").reap();
                            }
                            o
                        }
                        Some(Answer::Fatal(why)) => {
                            *fatal.lock().unwrap_or_else(|e| e.into_inner()) = Some(why);
                            break;
                        }
                        None => {
                            // The watch forgets the pid before the worker is waited for, so
                            // the watchdog never signals a pid that is no longer the worker's.
                            let watched = std::mem::take(&mut *lock(watch));
                            let (status, tail) = worker.take().expect("asked").reap();
                            if stopped.load(Ordering::SeqCst) && !watched.timed_out {
                                break; // stopped: the run is not done
                            }
                            if fresh && could_not_start(status, &tail) {
                                *lock(fatal) = Some(NOT_STARTED.to_string());
                                break;
                            }
                            lost(i, runs.values[i].clone(), status, &tail, &watched, timeout)
                        }
                    };
                    on_outcome(k, outcome);
                    done.fetch_add(1, Ordering::Relaxed);
                }
                // A stop or a fatal answer ends the worker; otherwise it waits for the next call.
                let ended = stopped.load(Ordering::SeqCst) || lock(fatal).is_some();
                if let Some(w) = worker.take_if(|_| ended) {
                    *lock(watch) = Watch::default();
                    w.reap();
                }
                Ok(())
            }));
        }
        // The watchdog is this thread, until every worker thread is done.
        while !handles.iter().all(|h| h.is_finished()) {
            watch_once(&watches, timeout, s.stop, &stopped);
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut first_error = None;
        for h in handles {
            let r = h
                .join()
                .map_err(|_| anyhow!("a sweep thread panicked"))
                .and_then(|r| r);
            if let Err(e) = r {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    })?;
    if let Some(why) = fatal.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(anyhow!("{why}"));
    }
    Ok(Supervised {
        done: done.into_inner(),
        stopped: stopped.into_inner(),
    })
}

const NOT_STARTED: &str = "a worker process exited with status 127 before its first answer: \
     its program could not be started (as under qemu-user without binfmt_misc); run the sweep \
     in threads of this process instead (`heli sweep --threads`, or supervised=False in Python)";

/// A new worker that could not execute its program and said nothing, which costs the sweep,
/// not one run.
fn could_not_start(status: Option<ExitStatus>, tail: &[String]) -> bool {
    crate::child::could_not_execute(status) && tail.is_empty()
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The row of run `i`, whose worker ended without answering.
fn lost(
    i: usize,
    values: Vec<f64>,
    status: Option<ExitStatus>,
    tail: &[String],
    watched: &Watch,
    timeout: Option<f64>,
) -> Outcome {
    // The worker's own account of the call it was in (its crash or stop report).
    let report = crate::child::report(tail);
    let (status, how) = if watched.timed_out {
        (
            "timed out",
            format!(
                "the run did not end within --timeout {} s and its worker was stopped",
                timeout.unwrap_or(0.0)
            ),
        )
    } else {
        (
            "crashed",
            format!("its worker process {}", crate::child::ended(status)),
        )
    };
    Outcome {
        index: i,
        values,
        summary: None,
        status,
        message: format!("{how}{report}"),
        converged: false,
        times: vec![],
        traces: vec![],
    }
}

/// One look of the watchdog: a run over the timeout, or every run once the caller asks to
/// stop, gets its worker SIGTERM (it then reports the call it was in and exits), and SIGKILL
/// a second later.
fn watch_once(
    watches: &[Mutex<Watch>],
    timeout: Option<f64>,
    stop: &dyn Fn() -> bool,
    stopped: &AtomicBool,
) {
    let stop = stopped.load(Ordering::SeqCst) || stop();
    if stop {
        stopped.store(true, Ordering::SeqCst);
    }
    for watch in watches {
        let mut w = lock(watch);
        if w.pid == 0 {
            continue;
        }
        let over = match (w.started, timeout) {
            (Some(t0), Some(limit)) => t0.elapsed().as_secs_f64() > limit,
            _ => false,
        };
        match w.terminated {
            None if over || stop => {
                w.timed_out = over && !stop;
                w.terminated = Some(Instant::now());
                signal(w.pid, Kill::Term);
            }
            Some(at) if at.elapsed() > GRACE => signal(w.pid, Kill::Kill),
            _ => {}
        }
    }
}

enum Kill {
    Term,
    Kill,
}

/// Sends SIGTERM or SIGKILL to the worker `pid` (which the watch says is alive: its thread
/// clears the pid before it waits for the worker, so the pid is not another process's).
fn signal(pid: u32, how: Kill) {
    #[cfg(unix)]
    {
        let sig = match how {
            Kill::Term => libc::SIGTERM,
            Kill::Kill => libc::SIGKILL,
        };
        // SAFETY: kill with a pid and a signal number has no memory effects.
        unsafe { libc::kill(pid as libc::pid_t, sig) };
    }
    // Windows has no SIGTERM: the worker is ended at once (its row says so, without the call).
    #[cfg(windows)]
    {
        let _ = how;
        let _ = std::process::Command::new("taskkill")
            .args(["/F", "/PID", &pid.to_string()])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status();
    }
}
