//! `heli`: the co-simulation harness of the helicopter lab.

use clap::{Parser, Subcommand};
use harness::{check, dist, fmu_log, master, plot, results, scenario, ssp, summary};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "heli",
    version,
    about = "FMI 2.0 co-simulation harness of the IfA helicopter lab"
)]
struct Cli {
    /// Print every log line of the FMUs, not only warnings and errors.
    #[arg(long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build the FMU crates in release mode and pack them into <out>/<modelIdentifier>.fmu.
    Dist {
        /// Where the .fmu files go.
        #[arg(long, default_value = "dist")]
        out: PathBuf,
    },
    /// Run a scenario (TOML): write the CSV, the SVG plot and the summary.
    Run {
        /// The scenario file (.toml), or an SSP package (.ssp) written by `heli ssp`.
        scenario: PathBuf,
        /// Where the results go: <out>/<scenario name>.csv, .svg, .summary.txt.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write the system of a scenario as an SSP 1.0 package (SystemStructure.ssd, the FMUs
    /// under resources/), which fmpy.ssp, ecospy and `heli run` can run.
    Ssp {
        /// The scenario file (.toml).
        scenario: PathBuf,
        /// The .ssp file to write.
        out: PathBuf,
    },
    /// Compare a result CSV with a reference CSV; exit 1 and name the first violation.
    Check {
        /// The result CSV ("time" first, then instance.variable columns), e.g. from `heli run`.
        result: PathBuf,
        /// The reference CSV; every one of its columns must be in the result and agree.
        reference: PathBuf,
        /// Absolute tolerance.
        #[arg(long, default_value_t = 1e-9)]
        abs: f64,
        /// Relative tolerance (of the value; with --band, of the reference's range).
        #[arg(long, default_value_t = 1e-6)]
        rel: f64,
        /// Use the cross-check band (tube) instead of pointwise tolerances; the value is the
        /// time half-width relative to the duration, e.g. 0.002.
        #[arg(long)]
        band: Option<f64>,
        /// A tolerance for one variable: NAME=ABS,REL (repeatable).
        #[arg(long = "var", value_name = "NAME=ABS,REL")]
        vars: Vec<String>,
    },
    /// The lab's design workflow (Tasks 4-8) from HeliPlant's parameters: linear model, G(s),
    /// reduction, lead designs, margins, Nyquist, coupled and nonlinear checks.
    Design {
        /// Print the report as JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Where the SVG plots go (Bode of G22, compensator and loop; Nyquist; step responses).
        #[arg(long, default_value = "out/design")]
        plots: PathBuf,
    },
}

fn design(json: bool, plots: &std::path::Path) -> Result<(), String> {
    let report = heli_design::design(&heli_plant::physics::Params::default())?;
    let written = heli_design::plot::write_plots(&report, plots)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", report.text());
        for p in written {
            println!("plot: {}", p.display());
        }
    }
    Ok(())
}

/// A failure that is not an error of the harness: the run ended early or a check failed.
const EXIT_VIOLATION: u8 = 1;

fn run(path: &Path, out: &Path, quiet: bool, json: bool) -> Result<(), String> {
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
    let mut system = master::System::build(&s, false)?;
    let started = std::time::Instant::now();
    let show = !quiet && std::io::stderr().is_terminal();
    let mut bar: Option<indicatif::ProgressBar> = None;
    let result = system.run(&s, |fraction| {
        if show && bar.is_none() && started.elapsed().as_secs_f64() > 1.0 {
            let b = indicatif::ProgressBar::new(1000).with_elapsed(started.elapsed());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} {wide_bar} {percent:>3}% of the simulated time",
            ) {
                b.set_style(style);
            }
            bar = Some(b);
        }
        if let Some(b) = &bar {
            b.set_position((fraction * 1000.0) as u64);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let run_time = started.elapsed().as_secs_f64();
    let r = result?;
    let csv = out.join(format!("{name}.csv"));
    results::write_csv(&r, &csv)?;
    let units: Vec<String> = system
        .recorded
        .iter()
        .map(|v| {
            if v.var.kind == model_description::VariableType::Boolean {
                "flag".into()
            } else {
                v.var.unit.clone().unwrap_or_default()
            }
        })
        .collect();
    let svg = out.join(format!("{name}.svg"));
    plot::write_svg(&r, &units, &format!("{name}: {}", s.description), &svg)?;
    if let Some(lab) = &s.lab_record {
        results::write_lab_record(&r, lab, &out.join(&lab.path))?;
    }
    let sum = summary::summarize(&r, &s.summary)?;
    let text = sum.text();
    std::fs::write(out.join(format!("{name}.summary.txt")), &text).map_err(|e| e.to_string())?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&sum).map_err(|e| e.to_string())?
        );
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
        Some(why) => Err(why),
        None => Ok(()),
    }
}

fn check_cmd(
    result: &Path,
    reference: &Path,
    abs: f64,
    rel: f64,
    band: Option<f64>,
    vars: &[String],
) -> Result<(), String> {
    let method = |abs, rel| match band {
        Some(time_rel) => check::Method::Band { abs, rel, time_rel },
        None => check::Method::Tolerance { abs, rel },
    };
    let mut per = Vec::new();
    for v in vars {
        let bad = || format!("--var {v}: expected NAME=ABS,REL");
        let (name, tol) = v.split_once('=').ok_or_else(bad)?;
        let (a, r) = tol.split_once(',').ok_or_else(bad)?;
        per.push((
            name.to_string(),
            method(a.parse().map_err(|_| bad())?, r.parse().map_err(|_| bad())?),
        ));
    }
    let (res, refr) = (results::read_csv(result)?, results::read_csv(reference)?);
    match check::compare(&res, &refr, method(abs, rel), &per)? {
        None => {
            println!(
                "{}: all {} variables of {} agree",
                result.display(),
                refr.columns.len(),
                reference.display()
            );
            Ok(())
        }
        Some(v) => {
            eprintln!("heli check: {}: {v}", result.display());
            std::process::exit(EXIT_VIOLATION as i32);
        }
    }
}

fn export_ssp(path: &Path, out: &Path) -> Result<(), String> {
    let s = scenario::Scenario::load(path)?;
    let system = master::System::build(&s, false)?;
    ssp::export(&s, path, &system, out)?;
    println!("{}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    fmu_log::set_verbose(cli.verbose);
    let result = match cli.command {
        Command::Dist { out } => dist::dist(&out).map(|fmus| {
            for f in fmus {
                println!("{}", f.display());
            }
        }),
        Command::Design { json, plots } => design(json, &plots),
        Command::Run {
            scenario,
            out,
            quiet,
            json,
        } => run(&scenario, &out, quiet, json),
        Command::Check {
            result,
            reference,
            abs,
            rel,
            band,
            vars,
        } => check_cmd(&result, &reference, abs, rel, band, &vars),
        Command::Ssp { scenario, out } => export_ssp(&scenario, &out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heli: {e}");
            ExitCode::FAILURE
        }
    }
}
