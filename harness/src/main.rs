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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Dist { out } => dist::dist(&out).map(|fmus| {
            for f in fmus {
                println!("{}", f.display());
            }
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heli: {e}");
            ExitCode::FAILURE
        }
    }
}
