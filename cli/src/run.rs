//! `heli run`: a scenario or an SSP package through the harness, with a progress bar, then its
//! CSV, plot, lab record and summary.

use anyhow::{anyhow, Result};
use harness::{master, plot, results, scenario, ssp, summary};
use model_description::VariableType;
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// Runs `path` and writes its results under `out`. Err when the run failed or ended early
/// (the results up to there are written).
pub fn run(path: &Path, out: &Path, quiet: bool, json: bool) -> Result<()> {
    // An SSP is extracted to a folder that lives until the run is over.
    let (s, _ssp) = if path.extension().is_some_and(|e| e == "ssp") {
        let loaded = ssp::load(path).map_err(anyhow::Error::msg)?;
        (loaded.scenario.clone(), Some(loaded))
    } else {
        (
            scenario::Scenario::load(path).map_err(anyhow::Error::msg)?,
            None,
        )
    };
    let name = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    let mut system = master::System::build(&s, false).map_err(anyhow::Error::msg)?;
    let started = Instant::now();
    let mut progress = Progress::new(!quiet && std::io::stderr().is_terminal(), started);
    let result = system.run(&s, |fraction| progress.show(fraction));
    progress.finish();
    let run_time = started.elapsed().as_secs_f64();
    let r = result.map_err(anyhow::Error::msg)?;
    let csv = out.join(format!("{name}.csv"));
    results::write_csv(&r, &csv).map_err(anyhow::Error::msg)?;
    let units: Vec<String> = system
        .recorded
        .iter()
        .map(|v| {
            if v.var.kind == VariableType::Boolean {
                "flag".into()
            } else {
                v.var.unit.clone().unwrap_or_default()
            }
        })
        .collect();
    let svg = out.join(format!("{name}.svg"));
    plot::write_svg(&r, &units, &format!("{name}: {}", s.description), &svg)
        .map_err(anyhow::Error::msg)?;
    if let Some(lab) = &s.lab_record {
        results::write_lab_record(&r, lab, &out.join(&lab.path)).map_err(anyhow::Error::msg)?;
    }
    let sum = summary::summarize(&r, &s.summary).map_err(anyhow::Error::msg)?;
    let text = sum.text();
    let summary_path = out.join(format!("{name}.summary.txt"));
    std::fs::write(&summary_path, &text).map_err(|e| anyhow!(e))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&sum)?);
    } else {
        print!("{text}");
        println!(
            "wrote {} and {} ({} points; the run took {:.6} s of wall time, {:.0} times faster than real time)",
            csv.display(),
            svg.display(),
            r.times().len(),
            run_time,
            (s.stop - s.start) / run_time
        );
    }
    match r.ended_early {
        Some(why) => Err(anyhow!(why)),
        None => Ok(()),
    }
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
