//! `heli run`: a scenario or an SSP package through the harness, with a progress bar, then its
//! CSV, plot, lab record and summary.

use anyhow::{anyhow, Context, Result};
use harness::master::End;
use harness::{master, plot, results, scenario, ssp, summary};
use model_description::VariableType;
use std::io::IsTerminal;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// The files of a run's results, `<name>.<extension>`.
const RESULTS: [&str; 3] = ["csv", "svg", "summary.txt"];

/// Runs `path` and writes its results under `out`. Err when the run failed or ended early
/// (the results up to there are written).
pub fn run(path: &Path, out: &Path, quiet: bool, json: bool) -> Result<()> {
    // An SSP is extracted to a folder that lives until the run is over.
    let (s, _ssp) = if path.extension().is_some_and(|e| e == "ssp") {
        let loaded = ssp::load(path)?;
        (loaded.scenario.clone(), Some(loaded))
    } else {
        (scenario::Scenario::load(path)?, None)
    };
    let name = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    let mut outputs = Vec::new();
    for stem in [name.clone(), format!("{name}.partial")] {
        for ext in RESULTS {
            outputs.push(out.join(format!("{stem}.{ext}")));
        }
    }
    if let Some(lab) = &s.lab_record {
        outputs.push(out.join(&lab.path));
        outputs.push(out.join(lab.path.with_extension("partial.csv")));
    }
    s.refuse_overwriting_inputs(path, &outputs)?;
    if let Some(note) = s.shorter_last_step() {
        eprintln!("heli: note: {}: {note}", path.display());
    }
    let described =
        harness::described::Described::read(&s).with_context(|| path.display().to_string())?;
    let mut system = master::System::instantiate(described, harness::fmu_log::verbose())?;
    let started = Instant::now();
    let mut progress = Progress::new(!quiet && std::io::stderr().is_terminal(), started);
    let result = system.run(|fraction| progress.show(fraction));
    progress.finish();
    let run_time = started.elapsed().as_secs_f64();
    let r = result?;
    // A run that did not reach its end is written under names that say so, and leaves the
    // complete results of an earlier run as they were.
    let stem = if r.end.is_complete() {
        name.clone()
    } else {
        format!("{name}.partial")
    };
    let written = write_results(&s, &system, &r, out, &stem);
    if r.end.is_complete() && written.is_ok() {
        // A complete run supersedes the partial results of an earlier one.
        for ext in RESULTS {
            let _ = std::fs::remove_file(out.join(format!("{name}.partial.{ext}")));
        }
    }
    // A run an FMU ended is complete, and told so here; a failed one is told once, by its
    // error below.
    if let End::Terminated(m) = &r.end {
        eprintln!("heli: {m}");
    }
    let sum = written?;
    let text = sum.text();
    if json {
        println!("{}", serde_json::to_string_pretty(&sum)?);
    } else {
        print!("{text}");
        println!(
            "wrote {} and {} ({} points; the run took {:.6} s of wall time, {:.0} times faster than real time)",
            out.join(format!("{stem}.csv")).display(),
            out.join(format!("{stem}.svg")).display(),
            r.times().len(),
            run_time,
            (s.stop - s.start) / run_time
        );
    }
    match &r.end {
        End::Complete | End::Terminated(_) => Ok(()),
        End::Discarded(why) | End::Failed(why) => {
            Err(anyhow!("{why} (what was computed is in {stem}.csv)"))
        }
    }
}

/// Writes the CSV, the plot, the lab's record and the summary of `r` as `<out>/<stem>.*`; the
/// summary of a partial run says so.
fn write_results(
    s: &scenario::Scenario,
    system: &master::System,
    r: &master::Run,
    out: &Path,
    stem: &str,
) -> Result<summary::Summary> {
    let units: Vec<String> = system
        .recorded()
        .iter()
        .map(|v| {
            if v.var.kind == VariableType::Boolean {
                "flag".into()
            } else if v.var.kind == VariableType::String {
                "text".into()
            } else {
                v.var.unit.clone().unwrap_or_default()
            }
        })
        .collect();
    // The plot is drawn while the CSV is written; the files are written in the same order
    // as ever (a failed CSV leaves the earlier plot).
    let title = format!("{stem}: {}", s.description);
    let limits: Vec<plot::Limit> = s
        .summary
        .limit
        .iter()
        .map(|l| plot::Limit {
            signal: l.signal.clone(),
            limit: l.limit,
        })
        .collect();
    let draw = || plot::svg(r, &units, &limits, &title);
    let (csv, plot) = std::thread::scope(|scope| {
        let drawing = std::thread::Builder::new().spawn_scoped(scope, draw);
        let csv = results::write_csv(r, &out.join(format!("{stem}.csv")));
        let plot = match drawing {
            Ok(thread) => thread
                .join()
                .unwrap_or_else(|_| Err(anyhow!("drawing the plot panicked"))),
            // No thread to be had: draw it here.
            Err(_) => draw(),
        };
        (csv, plot)
    });
    csv?;
    let plot = plot?;
    results::write_atomically(&out.join(format!("{stem}.svg")), |w| {
        w.write_all(plot.as_bytes())
    })?;
    if let Some(lab) = &s.lab_record {
        let path = if r.end.is_complete() {
            out.join(&lab.path)
        } else {
            out.join(lab.path.with_extension("partial.csv"))
        };
        results::write_lab_record(r, lab, &path)?;
    }
    let sum = summary::summarize(r, &s.summary)?;
    let mut text = sum.text();
    if !r.end.is_complete() {
        text = format!(
            "PARTIAL: {}\n{text}",
            r.end.message().unwrap_or("the run did not reach its end")
        );
    }
    results::write_atomically(&out.join(format!("{stem}.summary.txt")), |w| {
        w.write_all(text.as_bytes())
    })?;
    Ok(sum)
}

/// The progress bar of a run that takes over a second, on a terminal.
struct Progress {
    enabled: bool,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    fn new(enabled: bool, started: Instant) -> Self {
        Progress {
            enabled,
            started,
            bar: None,
        }
    }

    fn show(&mut self, fraction: f64) {
        if self.enabled && self.bar.is_none() && self.started.elapsed().as_secs_f64() > 1.0 {
            let b = indicatif::ProgressBar::new(1000).with_elapsed(self.started.elapsed());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} {wide_bar} {percent:>3}% of the simulated time",
            ) {
                b.set_style(style);
            }
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position((fraction * 1000.0) as u64);
        }
    }

    fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
