//! `heli`: the co-simulation harness of the helicopter lab. The arguments are in [`args`], each
//! command in its own module; the master itself is the `harness` library.

mod args;
mod commands;
mod dist;
mod run;
mod supervise;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    harness::fmu_log::set_verbose(cli.verbose);
    #[cfg(unix)]
    if !matches!(cli.command, Command::Lab { .. })
        && (!matches!(cli.command, Command::Sweep { .. })
            || std::env::var_os(supervise::SWEEP_WORKER).is_some())
    {
        // Output into a closed pipe (`heli run --json | head`) ends the process quietly, as
        // other command-line tools do, instead of a panic in println!. The lab keeps Rust's
        // default (ignored), so that a browser closing its connection is an error to handle,
        // and so does a sweep's parent, to which a worker that died is an error, not its end.
        // SAFETY: setting a signal's disposition to the default is async-signal-safe and
        // done before any thread starts.
        unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    }
    let result = match cli.command {
        Command::Dist { out, host_only } => commands::dist(&out, host_only),
        Command::Design { json, plots } => commands::design(json, &plots),
        Command::Sweep {
            sweep,
            out,
            workers,
            runs,
            quiet,
            timeout,
            threads,
        } => commands::sweep(&sweep, &out, workers, runs, quiet, timeout, threads),
        Command::Lab {
            port,
            host,
            expose,
            open,
            dist,
            static_dir,
        } => match static_dir {
            Some(dir) => commands::lab_static(&dir, dist.as_deref()),
            None => commands::lab(&host, expose, port, open, dist.as_deref()),
        },
        Command::Run {
            scenario,
            out,
            quiet,
            json,
            timeout,
            in_process,
        } => {
            if in_process || std::env::var_os(supervise::CHILD).is_some() {
                supervise::install_crash_reports();
                run::run(&scenario, &out, quiet, json)
            } else {
                return finish(supervise::run_supervised(&out, timeout));
            }
        }
        Command::Check {
            result,
            reference,
            abs,
            rel,
            band,
            vars,
        } => commands::check(&result, &reference, abs, rel, band, &vars),
        Command::Ssp {
            scenario,
            out,
            signal_fmu,
        } => commands::export_ssp(&scenario, &out, signal_fmu.as_deref()),
    };
    finish(result.map(|()| ExitCode::SUCCESS))
}

fn finish(result: anyhow::Result<ExitCode>) -> ExitCode {
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("heli: {e:#}");
            ExitCode::FAILURE
        }
    }
}
