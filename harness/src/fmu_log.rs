//! Where FMUs' log lines go: fmi-sys's C shim formats each message and hands it to the `log`
//! crate with the instance name as target; this sink prints warnings to stderr (everything
//! with `verbose`) and keeps each instance's last lines for error messages (errors are said
//! there, once). The lines are kept per thread: an FMU logs during the call that went wrong,
//! on the caller's thread, and the workers of a sweep run instances of the same names side by
//! side.

use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};

const KEEP: usize = 8;

static VERBOSE: AtomicBool = AtomicBool::new(false);

thread_local! {
    static LAST: RefCell<HashMap<String, VecDeque<String>>> = RefCell::new(HashMap::new());
}

struct Sink;

impl log::Log for Sink {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, r: &log::Record) {
        let line = format!("{}", r.args());
        let who = r.target();
        // Errors are not printed here: the failed call's error carries them (its last log
        // lines), so that each is said once.
        if r.level() == log::Level::Warn || VERBOSE.load(Ordering::Relaxed) {
            eprintln!("[{who}] {}: {line}", r.level().as_str().to_lowercase());
        }
        // try_with: a line logged while the thread ends is printed only.
        let _ = LAST.try_with(|last| {
            let mut last = last.borrow_mut();
            let lines = last.entry(who.to_string()).or_default();
            if lines.len() == KEEP {
                lines.pop_front();
            }
            lines.push_back(line);
        });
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

/// Forgets the lines kept of `instance` on this thread: a new instance, or a reset one, starts
/// a run of its own.
pub fn forget(instance: &str) {
    let _ = LAST.try_with(|last| last.borrow_mut().remove(instance));
}

/// The last log lines of `instance` on this thread, formatted to end an error message ("" if
/// none).
pub fn last_lines(instance: &str) -> String {
    LAST.try_with(|last| lines_of(last.borrow().get(instance), instance))
        .unwrap_or_default()
}

fn lines_of(lines: Option<&VecDeque<String>>, instance: &str) -> String {
    match lines {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn say(instance: &str, line: &str) {
        install();
        log::logger().log(
            &log::Record::builder()
                .target(instance)
                .level(log::Level::Info)
                .args(format_args!("{line}"))
                .build(),
        );
    }

    #[test]
    fn an_instance_s_lines_are_its_thread_s_and_go_when_it_is_made_anew_or_reset() {
        say("plant", "step discarded");
        assert_eq!(
            last_lines("plant"),
            "; its last log lines:\n  [plant] step discarded"
        );
        let other = std::thread::spawn(|| {
            let before = last_lines("plant");
            say("plant", "fine");
            (before, last_lines("plant"))
        })
        .join()
        .unwrap();
        assert_eq!(
            other,
            (
                String::new(),
                "; its last log lines:\n  [plant] fine".into()
            )
        );
        assert!(last_lines("plant").ends_with("step discarded"));
        forget("plant");
        assert_eq!(last_lines("plant"), "");
    }
}
