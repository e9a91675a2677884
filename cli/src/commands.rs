//! The short commands: `dist`, `design`, `check` and `ssp`.

use crate::supervise;
use anyhow::{anyhow, Context, Result};
use harness::{check, results, scenario, ssp};
use std::io::Write;
use std::path::Path;

/// A check that found a violation exits with this code after naming it.
const EXIT_VIOLATION: i32 = 1;

pub fn dist(out: &Path, host_only: bool) -> Result<()> {
    for f in crate::dist::dist(out, host_only)? {
        println!("{}", f.display());
    }
    Ok(())
}

pub fn design(json: bool, plots: &Path) -> Result<()> {
    use std::io::IsTerminal;
    // On a terminal, one line that says what the design is doing, cleared when it is done.
    let terminal = std::io::stderr().is_terminal();
    let mut progress = |stage: &str| {
        if terminal {
            eprint!("\r\x1b[Kheli design: {stage} ...");
        }
    };
    let report =
        heli_design::design_with_progress(&heli_plant::physics::Params::default(), &mut progress);
    if terminal {
        eprint!("\r\x1b[K");
    }
    let report = report.map_err(anyhow::Error::msg)?;
    let written = heli_design::plot::write_plots(&report, plots).map_err(anyhow::Error::msg)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.text());
        for p in written {
            println!("plot: {}", p.display());
        }
    }
    Ok(())
}

pub fn check(
    result: &Path,
    reference: &Path,
    abs: f64,
    rel: f64,
    band: Option<f64>,
    vars: &[String],
) -> Result<()> {
    let method = |abs, rel| match band {
        Some(time_rel) => check::Method::Band { abs, rel, time_rel },
        None => check::Method::Tolerance { abs, rel },
    };
    let mut per = Vec::new();
    for v in vars {
        let bad = || anyhow!("--var {v}: expected NAME=ABS,REL");
        let (name, tol) = v.split_once('=').ok_or_else(bad)?;
        let (a, r) = tol.split_once(',').ok_or_else(bad)?;
        let m = method(a.parse().map_err(|_| bad())?, r.parse().map_err(|_| bad())?);
        if let Some(why) = m.problem() {
            return Err(anyhow!("--var {v}: {why}"));
        }
        per.push((name.to_string(), m));
    }
    let options = [
        ("--abs", abs),
        ("--rel", rel),
        ("--band", band.unwrap_or(0.0)),
    ];
    if let Some(why) = method(abs, rel).problem() {
        let (name, x) = options
            .iter()
            .find(|(n, _)| why.starts_with(&n[2..]))
            .copied()
            .unwrap_or(("the tolerances", f64::NAN));
        return Err(anyhow!(
            "{name} {x}: {}",
            why.split_once(": ").map_or(why.as_str(), |w| w.1)
        ));
    }
    let res = results::read_csv(result)?;
    let refr = results::read_csv(reference)?;
    match check::compare(&res, &refr, method(abs, rel), &per)? {
        None => {
            let text = match refr.text_columns.as_slice() {
                [] => String::new(),
                t => format!(" (text columns, not compared: {})", t.join(", ")),
            };
            println!(
                "{}: all {} variables of {} agree{text}",
                result.display(),
                refr.columns.len(),
                reference.display()
            );
            Ok(())
        }
        Some(v) => {
            eprintln!("heli check: {}: {v}", result.display());
            std::process::exit(EXIT_VIOLATION);
        }
    }
}

pub fn export_ssp(path: &Path, out: &Path, signal_fmu: Option<&Path>) -> Result<()> {
    let s = scenario::Scenario::load(path)?;
    // The package is written from the FMUs' descriptions: no library is loaded.
    let system = harness::described::Described::read(&s)?;
    let signal_fmu = match signal_fmu {
        Some(p) => p.to_path_buf(),
        None => system
            .members
            .first()
            .and_then(|m| m.description.path.parent())
            .unwrap_or(Path::new("."))
            .join(format!("{}.fmu", ssp::SIGNAL_FMU)),
    };
    ssp::export(&system, path, &signal_fmu, out)?;
    println!("{}", out.display());
    Ok(())
}

/// The folder of the lab's files (`file`: HeliPlant.fmu, heli_lab.wasm): `given`, else the
/// first of ./dist, the heli program's folder, a dist/ in it, and a dist/ above it
/// (target/release/heli of this repository) that holds `file`.
fn lab_folder(given: Option<&Path>, file: &str) -> Result<std::path::PathBuf> {
    if let Some(d) = given {
        return Ok(d.to_path_buf());
    }
    let mut candidates = vec![std::path::PathBuf::from("dist")];
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        candidates.push(dir.clone());
        candidates.push(dir.join("dist"));
        for up in dir.ancestors().skip(1).take(3) {
            candidates.push(up.join("dist"));
        }
    }
    candidates
        .iter()
        .find(|d| d.join(file).is_file())
        .cloned()
        .ok_or_else(|| {
            let looked: Vec<String> = candidates.iter().map(|d| d.display().to_string()).collect();
            anyhow!(
                "no {file} in {}: pass --dist FOLDER (the folder `heli dist` writes)",
                looked.join(", ")
            )
        })
}

/// `heli lab --static DIR`: the page, its worker and heli_lab.wasm, for a plain file server.
pub fn lab_static(dir: &Path, dist: Option<&Path>) -> Result<()> {
    let wasm = lab_folder(dist, heli_dist::LAB_WASM)?.join(heli_dist::LAB_WASM);
    let bytes = harness::input::read_bytes(&wasm, harness::input::MAX_TEXT)?;
    for f in heli_lab::page::write_static(dir, &bytes)? {
        println!("{}", f.display());
    }
    eprintln!(
        "heli lab: the static lab is in {0}; serve it with any file server, e.g. \
         python3 -m http.server -d {0}, and open its address",
        dir.display()
    );
    Ok(())
}

pub fn lab(host: &str, expose: bool, port: u16, open: bool, dist: Option<&Path>) -> Result<()> {
    let dist = lab_folder(dist, "HeliPlant.fmu")?;
    let options = heli_lab::server::Options {
        host: host.to_string(),
        expose,
        port,
        plant: dist.join("HeliPlant.fmu"),
        controller: dist.join("HeliController.fmu"),
    };
    // Ctrl-C, SIGTERM or SIGHUP end the lab cleanly (the FMUs' extraction folders are
    // removed): the signals are blocked here, before any thread starts, and one thread waits
    // for them.
    let signals = crate::supervise::block_stop_signals();
    let host = host.to_string();
    heli_lab::server::serve(options, move |url, stopper| {
        std::thread::spawn(move || {
            crate::supervise::wait_for(&signals);
            stopper.stop();
        });
        if expose {
            eprintln!(
                "heli lab: served beyond this machine on {host}: anyone who reaches the address \
                 with the secret in the URL below can drive the simulation and download the \
                 session"
            );
        }
        println!("heli lab: {url} (Ctrl-C ends it)");
        if open {
            let opener = if cfg!(target_os = "macos") {
                "open"
            } else if cfg!(windows) {
                "explorer"
            } else {
                "xdg-open"
            };
            if let Err(e) = std::process::Command::new(opener).arg(url).spawn() {
                eprintln!("heli lab: cannot open a browser ({opener}: {e}); open {url} yourself");
            }
        }
    })
}

pub fn sweep(
    path: &Path,
    out: &Path,
    workers: Option<usize>,
    runs: bool,
    quiet: bool,
    timeout: Option<f64>,
    threads: bool,
) -> Result<()> {
    use harness::sweep;
    let file = sweep::SweepFile::load(path)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().trim_end_matches(".sweep").to_string())
        .unwrap_or_else(|| "sweep".into());
    let runs_folder = out.join(&stem);
    let runs_folder = runs.then_some(runs_folder.as_path());
    if std::env::var_os(supervise::SWEEP_WORKER).is_some() {
        return sweep_worker(&file, runs_folder);
    }
    let workers =
        workers.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut sweep = sweep::Sweep::load(&file, workers)?;
    let all = sweep.all();
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(all.len() as u64)
    };
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}")
    {
        bar.set_style(style);
    }
    if let Some(folder) = runs_folder {
        std::fs::create_dir_all(folder)
            .map_err(|e| anyhow!("cannot create {}: {e}", folder.display()))?;
    }
    let started = std::time::Instant::now();
    let table = out.join(format!("{stem}.csv"));
    let collector = sweep::Collector::new(&table, &sweep.runs, &sweep.base)?;
    let collector = if threads {
        let outcomes = sweep.run(&all, runs_folder, &|done| bar.set_position(done as u64))?;
        let mut collector = collector;
        for (k, o) in outcomes.into_iter().enumerate() {
            collector.add(k, o)?;
        }
        collector
    } else {
        let collector = std::sync::Mutex::new(collector);
        let failure = std::sync::Mutex::new(None::<anyhow::Error>);
        let take = |k: usize, o: sweep::Outcome| {
            let mut c = collector.lock().unwrap_or_else(|e| e.into_inner());
            if let Err(e) = c.add(k, o) {
                failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
            bar.inc(1);
        };
        let done = supervised_runs(&sweep.runs, &all, workers, timeout, &take)?;
        let collector = collector.into_inner().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
        if done.stopped {
            bar.finish_and_clear();
            return Err(stopped_sweep(out, &stem, all.len(), collector));
        }
        collector
    };
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let runs_done = collector.written;
    let figures = collector.write_figures(out, &stem)?;
    let headline = collector.headline();
    collector.finish()?;
    // SIGPIPE is ignored here (see main): a closed stdout loses the report, not the results.
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(
        stdout,
        "{runs_done} runs on {workers} workers in {seconds:.2} s ({:.0} runs/s)\n{headline}",
        runs_done as f64 / seconds,
    );
    let _ = writeln!(
        stdout,
        "wrote {} and {}",
        table.display(),
        figures
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// The sweep's runs on supervised worker processes: this program again, as a worker.
fn supervised_runs(
    runs: &harness::sweep::Runs,
    which: &[usize],
    workers: usize,
    timeout: Option<f64>,
    on_outcome: &(dyn Fn(usize, harness::sweep::Outcome) + Sync),
) -> Result<harness::sweep::supervised::Supervised> {
    use harness::sweep::supervised::{self, Supervision};
    supervise::catch_stop_signals();
    let exe = std::env::current_exe().context("cannot find the heli program to run workers")?;
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let worker = |tmp: &Path| {
        let mut c = std::process::Command::new(&exe);
        c.args(&args)
            .env(supervise::SWEEP_WORKER, "1")
            .env("TMPDIR", tmp);
        c
    };
    let s = Supervision {
        worker: &worker,
        timeout,
        stop: &|| supervise::stop_signal() != 0,
    };
    supervised::Pool::new(workers).run(runs, which, &s, on_outcome)
}

/// After a stop: the rows done, as `<stem>.partial.csv`, and the error that says so.
fn stopped_sweep(
    out: &Path,
    stem: &str,
    total: usize,
    collector: harness::sweep::Collector,
) -> anyhow::Error {
    let partial = out.join(format!("{stem}.partial.csv"));
    let signal = supervise::signal_name(supervise::stop_signal());
    match collector.finish_partial(&partial) {
        Ok(done) => anyhow!(
            "stopped by {signal}: {done} of {total} runs done, their rows in {} (partial); the \
             workers' temporary folders are removed",
            partial.display()
        ),
        Err(e) => anyhow!("stopped by {signal}, but the rows done could not be written: {e:#}"),
    }
}

/// A worker of a supervised sweep: runs what the parent sends (see
/// harness::sweep::supervised), with the crash reports of `heli run`'s child.
fn sweep_worker(file: &harness::sweep::SweepFile, runs_folder: Option<&Path>) -> Result<()> {
    supervise::install_crash_reports();
    supervise::ignore_interrupts();
    let mut sweep = harness::sweep::Sweep::load(file, 1)?;
    let input = std::io::stdin().lock();
    let output = std::io::BufWriter::new(std::io::stdout().lock());
    harness::sweep::supervised::serve(&mut sweep, runs_folder, input, output)
}
