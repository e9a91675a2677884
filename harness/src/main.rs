//! `heli`: the co-simulation harness of the helicopter lab.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod dist;

#[derive(Parser)]
#[command(
    name = "heli",
    version,
    about = "FMI 2.0 co-simulation harness of the IfA helicopter lab"
)]
struct Cli {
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Dist { out } => dist::dist(&out).map(|fmus| {
            for f in fmus {
                println!("{}", f.display());
            }
        }),
        Command::Design { json, plots } => design(json, &plots),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heli: {e}");
            ExitCode::FAILURE
        }
    }
}
