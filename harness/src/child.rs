//! A supervised child process (a sweep worker, a Python run's child): started with a private
//! temporary folder as its TMPDIR, its stderr passed on and its last lines kept, ended and
//! waited for, and how it ended put in words with its own crash report.

use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The lines of a child's stderr kept for a message.
pub const TAIL: usize = 8;
/// How long a child has to end after SIGTERM (or its input closed) before SIGKILL.
pub const GRACE: Duration = Duration::from_secs(1);

/// Whether a child ended as a process that could not execute its program does: with 127
/// (posix_spawn's child, a shell's "cannot execute"), which heli itself never exits with.
pub fn could_not_execute(status: Option<ExitStatus>) -> bool {
    status.and_then(|s| s.code()) == Some(127)
}

/// A supervised child process: its pipes, the last lines of its stderr (which go on to this
/// process's stderr as they come), and its private temporary folder, removed when it ends.
pub struct Process {
    pub child: Child,
    pub stdin: ChildStdin,
    /// None once taken by a reader of its own ([`Process::take_stdout`]).
    pub stdout: Option<BufReader<ChildStdout>>,
    tail: Arc<Mutex<VecDeque<String>>>,
    stderr: Option<JoinHandle<()>>,
    _folder: tempfile::TempDir,
}

impl Process {
    /// Starts `command(folder)`, `folder` a new private temporary folder (to be its TMPDIR).
    pub fn start(command: &(dyn Fn(&Path) -> Command + Sync)) -> anyhow::Result<Process> {
        let folder = tempfile::Builder::new()
            .prefix("heli-child-")
            .tempdir()
            .context("cannot create a temporary folder for a child process")?;
        let mut command = command(folder.path());
        // Windows finds its temporary folder by TMP and TEMP.
        #[cfg(windows)]
        command.env("TMP", folder.path()).env("TEMP", folder.path());
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .context("cannot start a child process")?;
        let (Some(stdin), Some(stdout), Some(stderr)) =
            (child.stdin.take(), child.stdout.take(), child.stderr.take())
        else {
            return Err(anyhow!("a child process without its pipes"));
        };
        let tail = Arc::new(Mutex::new(VecDeque::new()));
        let kept = Arc::clone(&tail);
        // The worker's messages go on to this process's stderr as they come; the last are
        // kept for a crash's row.
        let stderr = std::thread::Builder::new()
            .name("heli-child-stderr".into())
            .spawn(move || {
                for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                    eprintln!("{line}");
                    let mut t = kept.lock().unwrap_or_else(|e| e.into_inner());
                    if t.len() == TAIL {
                        t.pop_front();
                    }
                    t.push_back(line);
                }
            })
            .ok();
        Ok(Process {
            child,
            stdin,
            stdout: Some(BufReader::new(stdout)),
            tail,
            stderr,
            _folder: folder,
        })
    }

    /// The child's stdout, for a reader on another thread.
    pub fn take_stdout(&mut self) -> Option<BufReader<ChildStdout>> {
        self.stdout.take()
    }

    /// Asks the child to end with SIGTERM (it then reports the call it was in and exits);
    /// on Windows it is ended at once.
    pub fn terminate(&mut self) {
        #[cfg(not(unix))]
        let _ = self.child.kill();
        #[cfg(unix)]
        // SAFETY: kill with the pid of a child not yet waited for, and a signal number.
        unsafe {
            libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM)
        };
    }

    /// Ends the process (its input closed; SIGKILL if it has not ended a second later) and
    /// waits for it; its status and its last stderr lines.
    pub fn reap(mut self) -> (Option<ExitStatus>, Vec<String>) {
        drop(self.stdin);
        let asked = Instant::now();
        let mut status = None;
        while status.is_none() && asked.elapsed() < GRACE {
            match self.child.try_wait() {
                Ok(Some(s)) => status = Some(s),
                Ok(None) => std::thread::sleep(Duration::from_millis(2)),
                Err(_) => break,
            }
        }
        if status.is_none() {
            let _ = self.child.kill();
            status = self.child.wait().ok();
        }
        if let Some(h) = self.stderr.take() {
            let _ = h.join();
        }
        let tail = self.tail.lock().unwrap_or_else(|e| e.into_inner());
        (status, tail.iter().cloned().collect())
    }
}

/// The child's own account of the call it was in (its crash or stop report, see
/// [`crate::crash`]), from its last stderr lines: "`: REPORT`", or "" if it gave none.
pub fn report(tail: &[String]) -> String {
    tail.iter()
        .rev()
        .find(|l| l.starts_with("heli: "))
        .map(|l| format!(": {}", l.trim_start_matches("heli: ")))
        .unwrap_or_default()
}

/// How a child process ended, in words.
pub fn ended(status: Option<ExitStatus>) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.and_then(|s| s.signal()) {
            return format!("died of signal {signal} ({})", signal_name(signal));
        }
    }
    match status.and_then(|s| s.code()) {
        Some(code) => match windows_exception(code) {
            Some(what) => format!("died of {what} (exception 0x{:08X})", code as u32),
            None => format!(
                "exited with code {code} in the middle of the run (an FMU ended the process)"
            ),
        },
        None => "ended without an exit status".into(),
    }
}

/// What a Windows process's exit code says of the exception that ended it, if it is one.
fn windows_exception(code: i32) -> Option<&'static str> {
    if !cfg!(windows) {
        return None;
    }
    Some(match code as u32 {
        0xC000_0005 => "an access violation",
        0xC000_00FD => "a stack overflow",
        0xC000_001D => "an illegal instruction",
        0xC000_0094 => "an integer division by zero",
        0xC000_0409 => "a stack buffer overrun (abort)",
        _ => return None,
    })
}

/// A signal's name, with what it means where that helps.
#[cfg(windows)]
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGINT => "Ctrl-C",
        libc::SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// A signal's name, with what it means where that helps.
#[cfg(unix)]
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGSEGV => "SIGSEGV, a memory fault",
        libc::SIGBUS => "SIGBUS, a bus error",
        libc::SIGFPE => "SIGFPE, an arithmetic fault",
        libc::SIGILL => "SIGILL, an illegal instruction",
        libc::SIGABRT => "SIGABRT, an abort",
        libc::SIGKILL => "SIGKILL",
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// Writes `value` to a child or a parent as one frame (u32 length, little-endian, then
/// postcard: floats exact, NaN included), and flushes.
pub fn send<T: Serialize>(out: &mut impl Write, value: &T) -> anyhow::Result<()> {
    let bytes = postcard::to_stdvec(value).map_err(|e| anyhow!("encoding: {e}"))?;
    let len = u32::try_from(bytes.len())
        .map_err(|_| anyhow!("{} bytes: too large for one frame", bytes.len()))?;
    out.write_all(&len.to_le_bytes())?;
    out.write_all(&bytes)?;
    out.flush()?;
    Ok(())
}

/// Reads one frame; None at the end of the stream before a frame starts.
pub fn receive<T: for<'de> Deserialize<'de>>(input: &mut impl Read) -> anyhow::Result<Option<T>> {
    let mut len = [0u8; 4];
    match input.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e.into()),
    }
    let len = u32::from_le_bytes(len) as u64;
    let mut bytes = Vec::new();
    input.take(len).read_to_end(&mut bytes)?;
    if bytes.len() as u64 != len {
        return Err(anyhow!("a frame cut after {} of {len} bytes", bytes.len()));
    }
    Ok(Some(postcard::from_bytes(&bytes).map_err(|e| {
        anyhow!("a frame that does not decode: {e}")
    })?))
}
