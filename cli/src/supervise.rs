//! `heli run` in a child process: an FMU that crashes (a segfault, an abort) or hangs takes
//! only the child with it. The parent gives the child a private temporary folder (TMPDIR), so
//! that every extraction lands there; it removes that folder and any half-written result
//! whatever happens, says which FMU and which call died, and enforces `--timeout`. SIGINT,
//! SIGTERM and SIGHUP stop the child and clean up too.

use anyhow::{anyhow, Context, Result};
pub use harness::child::signal_name;
use harness::crash::on_signals;
pub use harness::crash::{ignore_interrupts, install_crash_reports};
use std::path::Path;
use std::process::{Child, Command, ExitCode, ExitStatus};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::{Duration, Instant};

/// Set in the child's environment: run in this process, with the crash handlers.
pub const CHILD: &str = "HELI_SUPERVISED_CHILD";
/// Set in a sweep worker's environment: serve the parent's runs (harness::sweep::supervised).
pub const SWEEP_WORKER: &str = "HELI_SWEEP_WORKER";

/// The signal that asked the parent to stop, or 0.
static STOP: AtomicI32 = AtomicI32::new(0);

extern "C" fn stop_requested(signal: libc::c_int) {
    STOP.store(signal, Ordering::SeqCst);
}

/// The signals that ask heli to stop.
#[cfg(unix)]
const STOPS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];
#[cfg(windows)]
const STOPS: [libc::c_int; 2] = [libc::SIGINT, libc::SIGTERM];

/// From now on SIGINT, SIGTERM and SIGHUP (Ctrl-C on Windows) only ask the process to stop
/// ([`stop_signal`]).
pub fn catch_stop_signals() {
    on_signals(&STOPS, stop_requested, false);
}

/// The stop signal that arrived, or 0.
pub fn stop_signal() -> i32 {
    STOP.load(Ordering::SeqCst)
}

/// Runs this program again with the same arguments as a supervised child; returns its exit
/// code, or reports how it died.
pub fn run_supervised(out: &Path, timeout: Option<f64>) -> Result<ExitCode> {
    let folder = tempfile::Builder::new()
        .prefix("heli-run-")
        .tempdir()
        .context("cannot create a temporary folder for the run")?;
    catch_stop_signals();
    let exe = std::env::current_exe().context("cannot find the heli program to run the child")?;
    let mut command = Command::new(exe);
    command
        .args(std::env::args_os().skip(1))
        .env(CHILD, "1")
        .env("TMPDIR", folder.path());
    #[cfg(windows)]
    command.env("TMP", folder.path()).env("TEMP", folder.path());
    let mut child = command
        .spawn()
        .context("cannot start the child process of the run")?;
    let started = Instant::now();
    let ended = ChildEnd::of(&child);
    let outcome = wait(&mut child, started, timeout, ended);
    // Whatever happened: nothing of the run stays in temporary folders, and no result file is
    // left half written (only the child's: another run may be writing into `out` too).
    remove_partial_writes(out, child.id());
    drop(folder);
    match outcome? {
        // A Windows exception ends a process with its code.
        Ended::Exited(status) if cfg!(windows) && status.code().is_some_and(|c| c < 0) => {
            Err(anyhow!(
                "the run {}; an FMU crashed; the temporary folders of the run are removed",
                harness::child::ended(Some(status))
            ))
        }
        Ended::Exited(status) if harness::child::could_not_execute(Some(status)) => Err(anyhow!(
            "the child process of the run exited with 127: heli could not start itself again \
             ({}); where it cannot (under qemu-user without binfmt_misc, say), \
             `heli run --in-process` runs in this process",
            std::env::current_exe()
                .map(|e| e.display().to_string())
                .unwrap_or_default()
        )),
        Ended::Exited(status) => Ok(ExitCode::from(status.code().unwrap_or(1) as u8)),
        // The reader of the output went away (`heli run --json | head`): no crash.
        #[cfg(unix)]
        Ended::Signaled(libc::SIGPIPE) => Ok(ExitCode::from(141)),
        Ended::Signaled(signal) => Err(anyhow!(
            "the run died of signal {signal} ({}); an FMU crashed (its call is named above); \
             the temporary folders of the run are removed",
            signal_name(signal)
        )),
        Ended::TimedOut(limit) => Err(anyhow!(
            "the run did not end within --timeout {limit} s and was stopped{}; the temporary \
             folders of the run are removed",
            if cfg!(unix) {
                " (the call it was in is named above)"
            } else {
                ""
            }
        )),
        Ended::Stopped(signal) => Err(anyhow!(
            "stopped by {} before the run ended; the temporary folders of the run are removed",
            signal_name(signal)
        )),
    }
}

enum Ended {
    Exited(ExitStatus),
    #[cfg_attr(windows, allow(dead_code))]
    Signaled(i32),
    TimedOut(f64),
    Stopped(i32),
}

/// Waits for `child` to end (by `ended` where there is one), to overrun `timeout`, or for a
/// stop signal.
fn wait(
    child: &mut Child,
    started: Instant,
    timeout: Option<f64>,
    ended: Option<ChildEnd>,
) -> Result<Ended> {
    // Without a pidfd, short naps first: a short run's end is noticed within a tenth of its
    // time, a long run costs the parent 500 wake-ups a second.
    let mut nap = Duration::from_micros(50);
    loop {
        let stop = STOP.load(Ordering::SeqCst);
        if let Some(status) = child
            .try_wait()
            .context("cannot wait for the run's child")?
        {
            return Ok(match signal_of(status) {
                // A terminal's Ctrl-C reaches the child too.
                Some(_) if stop != 0 => Ended::Stopped(stop),
                Some(s) => Ended::Signaled(s),
                None => Ended::Exited(status),
            });
        }
        let late = timeout.filter(|&t| started.elapsed().as_secs_f64() > t);
        if stop != 0 || late.is_some() {
            end(child);
            return Ok(match late {
                Some(t) if stop == 0 => Ended::TimedOut(t),
                _ => Ended::Stopped(stop),
            });
        }
        let left = timeout
            .map(|t| Duration::from_secs_f64((t - started.elapsed().as_secs_f64()).max(0.0)));
        match &ended {
            Some(ended) => ended.wait(left.map_or(WAKE, |l| l.min(WAKE))),
            None => {
                std::thread::sleep(nap);
                nap = (nap * 2).min(Duration::from_millis(2));
            }
        }
    }
}

/// The signal that ended a process, if one did.
#[cfg(unix)]
fn signal_of(status: ExitStatus) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    status.signal()
}

#[cfg(windows)]
fn signal_of(_: ExitStatus) -> Option<i32> {
    None
}

/// The longest the parent sleeps at a time while a pidfd tells it of the child's end: the
/// stop signals wake it too, except one that arrives just before it sleeps.
const WAKE: Duration = Duration::from_millis(50);

/// A file descriptor that becomes readable when the child ends (Linux's pidfd), so that the
/// parent sleeps until then instead of napping and noticing up to a nap late. None where the
/// kernel has none (before Linux 5.3, other systems, a sandbox that refuses the call).
#[cfg(unix)]
struct ChildEnd(std::os::fd::OwnedFd);

/// Windows: no such descriptor; the parent naps.
#[cfg(windows)]
struct ChildEnd;

#[cfg(windows)]
impl ChildEnd {
    fn of(_: &Child) -> Option<ChildEnd> {
        None
    }

    fn wait(&self, limit: Duration) {
        std::thread::sleep(limit);
    }
}

#[cfg(unix)]
impl ChildEnd {
    #[cfg(target_os = "linux")]
    fn of(child: &Child) -> Option<ChildEnd> {
        use std::os::fd::FromRawFd;
        // SAFETY: pidfd_open takes a pid and flags and returns a new descriptor or -1.
        let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, child.id() as libc::pid_t, 0) };
        // SAFETY: a descriptor pidfd_open just returned, owned by nothing else.
        (fd >= 0).then(|| ChildEnd(unsafe { std::os::fd::OwnedFd::from_raw_fd(fd as i32) }))
    }

    #[cfg(not(target_os = "linux"))]
    fn of(_: &Child) -> Option<ChildEnd> {
        None
    }

    /// Sleeps until the child ends, a signal arrives, or `limit` passes.
    fn wait(&self, limit: Duration) {
        use std::os::fd::AsRawFd;
        let mut fd = libc::pollfd {
            fd: self.0.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        // Rounded up, so that a timeout is not polled for in a busy loop of zero-length waits.
        let ms = limit.as_micros().div_ceil(1000).min(i32::MAX as u128) as i32;
        // SAFETY: one valid pollfd; an interrupted or failed poll just ends this wait.
        unsafe { libc::poll(&mut fd, 1, ms) };
    }
}

/// Windows: the child is ended at once (it cannot say where it was).
#[cfg(windows)]
fn end(child: &mut Child) {
    let _ = child.kill();
    let _ = child.wait();
}

/// SIGTERM (the child then names the call it was in), then SIGKILL after a second.
#[cfg(unix)]
fn end(child: &mut Child) {
    // SAFETY: kill with a child's pid and a signal number has no memory effects.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let asked = Instant::now();
    while asked.elapsed() < Duration::from_secs(1) {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// Temporary files of results that the child `pid` was writing when it died.
fn remove_partial_writes(out: &Path, pid: u32) {
    let prefix = format!(".heli-{pid}-");
    if let Ok(entries) = std::fs::read_dir(out) {
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with(&prefix) && name.ends_with(".part") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// Windows: the stop signals are caught, and [`wait_for`] naps until one came.
#[cfg(windows)]
pub struct StopSignals;

#[cfg(windows)]
pub fn block_stop_signals() -> StopSignals {
    catch_stop_signals();
    StopSignals
}

/// Windows: waits until a stop signal came.
#[cfg(windows)]
pub fn wait_for(_: &StopSignals) {
    while stop_signal() == 0 {
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The stop signals (SIGINT, SIGTERM, SIGHUP), blocked in this thread and every thread it
/// starts afterwards, so that [`wait_for`] receives them in one thread.
#[cfg(unix)]
pub fn block_stop_signals() -> libc::sigset_t {
    // SAFETY: sigset_t is plain data, initialized by sigemptyset before use; pthread_sigmask
    // changes only this thread's mask.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for s in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, s);
        }
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        set
    }
}

/// Waits until one of `signals` (blocked by [`block_stop_signals`]) arrives.
#[cfg(unix)]
pub fn wait_for(signals: &libc::sigset_t) {
    let mut signal = 0;
    // SAFETY: the set was initialized by block_stop_signals; sigwait writes the signal number.
    unsafe { libc::sigwait(signals, &mut signal) };
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn shell(script: &str) -> Child {
        Command::new("sh").args(["-c", script]).spawn().unwrap()
    }

    /// Both ways of waiting: a pidfd where the kernel has one, and naps.
    fn both(child: impl Fn() -> Child, timeout: Option<f64>, check: impl Fn(Ended)) {
        for by_pidfd in [true, false] {
            let mut c = child();
            let ended = if by_pidfd { ChildEnd::of(&c) } else { None };
            if by_pidfd && cfg!(target_os = "linux") {
                assert!(ended.is_some(), "no pidfd for the child");
            }
            check(wait(&mut c, Instant::now(), timeout, ended).unwrap());
        }
    }

    #[test]
    fn the_parent_gets_the_childs_exit_code_or_signal_and_stops_it_at_the_timeout() {
        both(
            || shell("sleep 0.05; exit 3"),
            None,
            |e| assert!(matches!(e, Ended::Exited(s) if s.code() == Some(3))),
        );
        both(
            || shell("kill -SEGV $$"),
            Some(30.0),
            |e| assert!(matches!(e, Ended::Signaled(libc::SIGSEGV))),
        );
        let started = Instant::now();
        both(
            || shell("exec sleep 30"),
            Some(0.2),
            |e| assert!(matches!(e, Ended::TimedOut(t) if t == 0.2)),
        );
        assert!(started.elapsed() < Duration::from_secs(20));
    }
}
