//! Where FMUs' log lines go: fmi-sys's C shim formats each message and hands it to the `log`
//! crate with the instance name as target; this sink prints problems to stderr (everything
//! with `verbose`) and keeps each instance's last lines for error messages.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

const KEEP: usize = 8;

static VERBOSE: AtomicBool = AtomicBool::new(false);
static LAST: Mutex<Option<HashMap<String, VecDeque<String>>>> = Mutex::new(None);

struct Sink;

impl log::Log for Sink {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, r: &log::Record) {
        let line = format!("{}", r.args());
        let who = r.target();
        if r.level() <= log::Level::Warn || VERBOSE.load(Ordering::Relaxed) {
            eprintln!("[{who}] {}: {line}", r.level().as_str().to_lowercase());
        }
        let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
        let lines = last
            .get_or_insert_with(HashMap::new)
            .entry(who.to_string())
            .or_default();
        if lines.len() == KEEP {
            lines.pop_front();
        }
        lines.push_back(line);
    }

    fn flush(&self) {}
}

static SINK: Sink = Sink;

/// Installs the sink (once per process).
pub fn install() {
    if log::set_logger(&SINK).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// Print every FMU log line, not only problems.
pub fn set_verbose(on: bool) {
    VERBOSE.store(on, Ordering::Relaxed);
}

/// Whether every FMU log line is printed: FMUs are then instantiated with loggingOn.
pub fn verbose() -> bool {
    VERBOSE.load(Ordering::Relaxed)
}

/// The last log lines of `instance`, formatted to end an error message ("" if none).
pub fn last_lines(instance: &str) -> String {
    let last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    match last.as_ref().and_then(|m| m.get(instance)) {
        Some(lines) if !lines.is_empty() => {
            let body: Vec<String> = lines
                .iter()
                .map(|l| format!("\n  [{instance}] {l}"))
                .collect();
            format!("; its last log lines:{}", body.concat())
        }
        _ => String::new(),
    }
}
