//! What a supervised child (a `heli run` child, a sweep worker) does when it dies: on a crash
//! (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) it writes which call of which FMU was in
//! progress, then dies of the same signal; on SIGTERM (its parent's timeout or stop) it says
//! where it was and exits. The handlers use fixed buffers and write(2) only, as a signal
//! handler must; the parent reads the line from the child's stderr. On Windows the C
//! runtime's `signal` delivers the same (an access violation is its SIGSEGV).

/// Installs `handler` for `signals` (SA_RESETHAND when `once`).
#[cfg(unix)]
pub fn on_signals(signals: &[libc::c_int], handler: extern "C" fn(libc::c_int), once: bool) {
    for &s in signals {
        // SAFETY: a zeroed sigaction with a handler and an empty mask is a valid argument; the
        // handlers only do async-signal-safe work (atomic stores, write, _exit, raise).
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = handler as usize;
            libc::sigemptyset(&mut action.sa_mask);
            action.sa_flags = if once { libc::SA_RESETHAND } else { 0 };
            libc::sigaction(s, &action, std::ptr::null_mut());
        }
    }
}

/// Installs `handler` for `signals` through the C runtime (which resets a handler to the
/// default before it calls it, as SA_RESETHAND does; `once` re-installs nothing either way).
#[cfg(windows)]
pub fn on_signals(signals: &[libc::c_int], handler: extern "C" fn(libc::c_int), once: bool) {
    let _ = once;
    for &s in signals {
        // SAFETY: signal with a handler that does only what a CRT signal handler may.
        unsafe { libc::signal(s, handler as libc::sighandler_t) };
    }
}

/// Signals a terminal sends every process of its group, which a sweep worker leaves to its
/// parent.
#[cfg(unix)]
const INTERRUPTS: [libc::c_int; 2] = [libc::SIGINT, libc::SIGHUP];
#[cfg(windows)]
const INTERRUPTS: [libc::c_int; 1] = [libc::SIGINT];

/// A sweep worker leaves SIGINT and SIGHUP (a terminal's Ctrl-C reaches every process of its
/// group) to its parent, which stops it and says what was done.
pub fn ignore_interrupts() {
    for s in INTERRUPTS {
        // SAFETY: setting a signal's disposition to SIG_IGN has no memory effects.
        unsafe { libc::signal(s, libc::SIG_IGN) };
    }
}

#[cfg(unix)]
const CRASHES: [libc::c_int; 5] = [
    libc::SIGSEGV,
    libc::SIGBUS,
    libc::SIGFPE,
    libc::SIGILL,
    libc::SIGABRT,
];
#[cfg(windows)]
const CRASHES: [libc::c_int; 4] = [libc::SIGSEGV, libc::SIGFPE, libc::SIGILL, libc::SIGABRT];

/// In the child: on a crash, write which call of which FMU was in progress, then die of the
/// same signal; on SIGTERM (the parent's timeout or stop), say where it was and exit.
pub fn install_crash_reports() {
    on_signals(&CRASHES, crashed, true);
    on_signals(&[libc::SIGTERM], stopped, true);
}

/// A line assembled on the stack, for a signal handler: no allocation (the heap may be what
/// the crashing FMU corrupted, and malloc's lock may be held), only copies into a fixed
/// buffer; what does not fit is cut.
struct SignalLine {
    bytes: [u8; 512],
    len: usize,
}

impl SignalLine {
    const fn new() -> Self {
        SignalLine {
            bytes: [0; 512],
            len: 0,
        }
    }

    fn push(&mut self, part: &[u8]) -> &mut Self {
        let n = part.len().min(self.bytes.len() - self.len);
        self.bytes[self.len..self.len + n].copy_from_slice(&part[..n]);
        self.len += n;
        self
    }

    /// Writes the line to stderr with one write(2), ending it with a newline even if cut.
    fn write(&mut self) {
        if self.len == self.bytes.len() {
            self.len -= 1;
        }
        self.push(b"\n");
        // SAFETY: write(2) is async-signal-safe; the buffer is valid for `len` bytes.
        unsafe { libc::write(2, self.bytes.as_ptr().cast(), self.len as _) };
    }
}

/// Writes `heli: <what> during <function> of FMU instance "<name>"` and a newline to stderr: fixed
/// buffers and write(2) only, as a signal handler must.
fn report(what: &[u8]) {
    // SAFETY: current() is read on the thread that made the call (the contract).
    let (instance, function) = unsafe { crate::fmu::in_progress::current() };
    let mut line = SignalLine::new();
    line.push(b"heli: ").push(what);
    if function.is_empty() {
        line.push(b" outside any FMI call");
    } else {
        line.push(b" during ")
            .push(function)
            .push(b" of FMU instance \"")
            .push(instance)
            .push(b"\"");
    }
    line.write();
}

extern "C" fn crashed(signal: libc::c_int) {
    report(match signal {
        libc::SIGSEGV => b"memory fault (SIGSEGV)",
        #[cfg(unix)]
        libc::SIGBUS => b"bus error (SIGBUS)",
        libc::SIGFPE => b"arithmetic fault (SIGFPE)",
        libc::SIGILL => b"illegal instruction (SIGILL)",
        _ => b"abort (SIGABRT)",
    });
    // SAFETY: the handler was reset (SA_RESETHAND): the signal now takes its default action.
    #[cfg(unix)]
    unsafe {
        libc::raise(signal)
    };
    // Windows' C runtime would exit with 3, as abort() does: the exception's own code says
    // what it was (an access violation, ...), as a process that an exception ends has.
    #[cfg(windows)]
    {
        let code: u32 = match signal {
            libc::SIGSEGV => 0xC000_0005,
            libc::SIGILL => 0xC000_001D,
            libc::SIGFPE => 0xC000_0094,
            _ => 0xC000_0409,
        };
        // SAFETY: _exit ends the process at once.
        unsafe { libc::_exit(code as i32) };
    }
}

extern "C" fn stopped(_: libc::c_int) {
    report(b"stopped");
    // SAFETY: _exit is async-signal-safe and ends the process at once.
    unsafe { libc::_exit(1) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_signal_line_is_cut_to_its_buffer_and_still_ends_with_a_newline() {
        let mut line = SignalLine::new();
        line.push(b"heli: ").push(b"abort");
        assert_eq!(&line.bytes[..line.len], b"heli: abort");
        line.push(&[b'x'; 600]);
        assert_eq!(line.len, 512);
        line.len -= 1;
        line.push(b"\n");
        assert_eq!(line.bytes[511], b'\n');
    }
}
