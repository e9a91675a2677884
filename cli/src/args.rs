//! The command line of `heli`.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "heli",
    version,
    about = "FMI 2.0 and 3.0 co-simulation harness of the IfA helicopter lab"
)]
pub struct Cli {
    /// Print every log line of the FMUs, not only warnings and errors.
    #[arg(long, global = true)]
    pub verbose: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Build the FMU crates in release mode and pack them into OUT/MODEL_IDENTIFIER.fmu (FMI
    /// 2.0) and OUT/MODEL_IDENTIFIER-fmi3.fmu (FMI 3.0, the same libraries), with binaries for
    /// Linux (x86_64 and aarch64, against glibc 2.17), Windows and macOS (x86_64 and arm64),
    /// cross-built with zig (cargo-zigbuild).
    Dist {
        /// Where the .fmu files go.
        #[arg(long, default_value = "dist")]
        out: PathBuf,
        /// Build the binaries with this machine's toolchain only (fast; they need this
        /// machine's glibc).
        #[arg(long)]
        host_only: bool,
    },
    /// Run a scenario (TOML): write the CSV, the SVG plot and the summary.
    Run {
        /// The scenario file (.toml), or an SSP package (.ssp) written by `heli ssp`.
        scenario: PathBuf,
        /// Where the results go: OUT/NAME.csv, .svg, .summary.txt (NAME: the scenario's file name).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Stop the run if it has not ended after this many seconds of wall time (an FMU that
        /// hangs).
        #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
        timeout: Option<f64>,
        /// Run in this process instead of a supervised child (where heli cannot start itself
        /// again, as under qemu-user without binfmt_misc): an FMU that crashes then ends heli,
        /// and --timeout does not apply.
        #[arg(long, conflicts_with = "timeout")]
        in_process: bool,
    },
    /// Write the system of a scenario as an SSP 1.0 package (SystemStructure.ssd, the FMUs
    /// under resources/), which fmpy.ssp, ecospy and `heli run` can run.
    Ssp {
        /// The scenario file (.toml).
        scenario: PathBuf,
        /// The .ssp file to write.
        out: PathBuf,
        /// The signal source FMU that carries the scenario's signals (default: HeliSignal.fmu
        /// next to the scenario's first FMU, as `heli dist` writes it).
        #[arg(long)]
        signal_fmu: Option<PathBuf>,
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
    /// Run a sweep (TOML): many runs of one scenario with varied parameters on every core; write
    /// the table of their summary figures, the envelope of the angles and histograms.
    Sweep {
        /// The sweep file (.toml).
        sweep: PathBuf,
        /// Where the table and the plots go.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Worker processes (default: one per core); a run that crashes or hangs costs only
        /// its row, and its worker is replaced.
        #[arg(long)]
        workers: Option<usize>,
        /// Also write each run's recording, as OUT/STEM/runINDEX.csv.
        #[arg(long)]
        runs: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Stop a run after this many seconds of wall time; its row says "timed out".
        #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
        timeout: Option<f64>,
        /// Run on threads of this process instead of supervised worker processes: a crashing
        /// FMU then ends the whole sweep (for comparisons of speed).
        #[arg(long)]
        threads: bool,
    },
    /// The virtual lab (Tasks 10-15): HeliPlant.fmu and HeliController.fmu in real time behind
    /// the lab's GUI, served to a browser on this machine.
    Lab {
        /// The port (0: any free one).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        /// The address to listen on; the default serves this machine only.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// Serve an address beyond loopback (--host): anyone who reaches it and has the secret
        /// printed with the URL can drive the simulation.
        #[arg(long)]
        expose: bool,
        /// Open the page in the default browser.
        #[arg(long)]
        open: bool,
        /// The folder with HeliPlant.fmu and HeliController.fmu, and heli_lab.wasm for
        /// --static (default: ./dist, else the folder of the heli program or a dist/ beside or
        /// above it).
        #[arg(long)]
        dist: Option<PathBuf>,
        /// Write the static lab into DIR instead of serving: the same page with the simulation
        /// in the browser (heli_lab.wasm in a Web Worker), for any plain file server.
        #[arg(long = "static", value_name = "DIR", conflicts_with_all = ["port", "host", "expose", "open"])]
        static_dir: Option<PathBuf>,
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

/// A time limit: a finite number of seconds > 0.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{text} is not a number of seconds > 0")),
    }
}
