//! `heli run` as a user runs it: what it writes, under which names, and its exit status.

mod common;

use common::{files, gain_fmu, gain_rewritten, heli, stub_fmu};
use std::path::Path;
use std::process::Command;

#[test]
fn a_run_that_stops_early_is_written_as_partial_and_keeps_the_complete_results() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("s.csv"), "an earlier complete result").unwrap();
    let scenario = |extra: &str| {
        format!(
            "stop = 1.0\nstep = 0.1\nrecord = [\"g.x\"]\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n\
             parameters = {{ {extra} }}\n[[input]]\nto = \"g.u\"\n\
             signal = {{ kind = \"constant\", value = 1.0 }}\n",
            gain_fmu().display()
        )
    };
    let s = dir.path().join("s.toml");
    std::fs::write(&s, scenario("discard_at = 0.5")).unwrap();
    let (code, err) = heli(&[
        "run",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        s.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("the run ended at t = 0.5") && err.contains("s.partial.csv"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("s.csv")).unwrap(),
        "an earlier complete result"
    );
    let partial = std::fs::read_to_string(out.join("s.partial.csv")).unwrap();
    assert!(
        partial.lines().last().unwrap().starts_with("0.5,"),
        "{partial}"
    );
    let summary = std::fs::read_to_string(out.join("s.partial.summary.txt")).unwrap();
    assert!(
        summary.starts_with("PARTIAL: the run ended at t = 0.5"),
        "{summary}"
    );
    assert_eq!(
        files(&out),
        [
            "s.csv",
            "s.partial.csv",
            "s.partial.summary.txt",
            "s.partial.svg"
        ]
    );
    // A complete run replaces the old result and supersedes the partial one.
    std::fs::write(&s, scenario("k = 1.0")).unwrap();
    let (code, err) = heli(&[
        "run",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        s.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(files(&out), ["s.csv", "s.summary.txt", "s.svg"]);
    let csv = std::fs::read_to_string(out.join("s.csv")).unwrap();
    assert!(
        csv.starts_with("\"time\",\"g.x\"\n") && csv.lines().count() == 12,
        "{csv}"
    );
}

#[test]
fn an_fmu_that_ends_the_simulation_is_a_complete_run() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = run_gain(dir.path(), "stair", "terminate_at = 0.55");
    let out = dir.path().join("out");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("g ended the simulation at t = 0.55"), "{err}");
    let csv = std::fs::read_to_string(out.join("stair.csv")).unwrap();
    assert!(csv.lines().last().unwrap().starts_with("0.55,"), "{csv}");
}

#[test]
fn a_result_that_would_overwrite_an_input_of_its_run_is_refused_before_the_run() {
    // A lab session replayed where it was downloaded: session.csv is its table of references.
    let dir = tempfile::tempdir().unwrap();
    let table = "time,u\n0,0\n1,2\n";
    std::fs::write(dir.path().join("session.csv"), table).unwrap();
    let scenario = dir.path().join("session.toml");
    std::fs::write(
        &scenario,
        format!(
            "stop = 1.0\nstep = 0.1\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n\
             [[input]]\nto = \"g.u\"\nsignal = {{ kind = \"table\", path = \"session.csv\", column = \"u\" }}\n",
            gain_fmu().display()
        ),
    )
    .unwrap();
    let (code, err) = run_quiet(dir.path(), &scenario);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("session.csv would be written over the table of the input to g.u")
            && err.contains("give another --out"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("session.csv")).unwrap(),
        table
    );
    assert_eq!(files(dir.path()), ["session.csv", "session.toml"]);
    // Elsewhere the same run goes.
    let (code, err) = run_quiet(&dir.path().join("out"), &scenario);
    assert_eq!(code, 0, "{err}");
}

/// `heli run --quiet --out OUT SCENARIO`: its exit code and stderr.
fn run_quiet(out: &Path, scenario: &Path) -> (i32, String) {
    heli(&[
        "run",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        scenario.to_str().unwrap(),
    ])
}

/// heli run of `<dir>/<name>.toml`, Gain.fmu from 0 to 1 s with `parameters`, into `<dir>/out`:
/// its exit code and stderr.
fn run_gain(dir: &Path, name: &str, parameters: &str) -> (i32, String) {
    let s = dir.join(format!("{name}.toml"));
    std::fs::write(
        &s,
        format!(
            "stop = 1.0\nstep = 0.1\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n\
             parameters = {{ {parameters} }}\n",
            gain_fmu().display()
        ),
    )
    .unwrap();
    run_quiet(&dir.join("out"), &s)
}

/// A copy of Gain.fmu at `to` whose modelDescription.xml is changed by `edit`.
fn gain_with(to: &Path, edit: impl Fn(String) -> String) {
    gain_rewritten(to, |name, bytes| {
        if name == "modelDescription.xml" {
            edit(String::from_utf8(bytes).unwrap()).into_bytes()
        } else {
            bytes
        }
    });
}

#[test]
fn every_fmu_that_needs_its_tool_is_named_and_verbose_turns_the_fmus_logging_on() {
    let dir = tempfile::tempdir().unwrap();
    let tool = dir.path().join("tool.fmu");
    gain_with(&tool, |xml| {
        xml.replace("<CoSimulation", "<CoSimulation needsExecutionTool=\"true\"")
    });
    // Two FMU files (instances of one file share it, and its one warning).
    let tool2 = dir.path().join("tool2.fmu");
    std::fs::copy(&tool, &tool2).unwrap();
    let s = dir.path().join("two.toml");
    std::fs::write(
        &s,
        format!(
            "stop = 0.2\nstep = 0.1\n[[fmu]]\nname = \"first\"\npath = \"{}\"\n\
             [[fmu]]\nname = \"second\"\npath = \"{}\"\n",
            tool.display(),
            tool2.display()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, err) = heli(&[
        "run",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        s.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        err.matches("needsExecutionTool is true").count(),
        2,
        "{err}"
    );
    assert!(!err.contains("fmi2DoStep"), "{err}");
    // --verbose: instantiated with loggingOn, so the FMU's logCalls lines are printed.
    let (code, err) = heli(&[
        "--verbose",
        "run",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        s.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("[first] info: fmi2DoStep"), "{err}");
}

/// heli run on a one-FMU scenario of `fmu`, with TMPDIR set to `tmp`; the child process.
fn run_in(tmp: &Path, fmu: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    let s = tmp.parent().unwrap().join("s.toml");
    std::fs::write(
        &s,
        format!(
            "stop = 1.0\nstep = 0.1\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n",
            fmu.display()
        ),
    )
    .unwrap();
    Command::new(env!("CARGO_BIN_EXE_heli"))
        .args(["run", "--quiet", "--out", out.to_str().unwrap()])
        .args(extra)
        .arg(&s)
        .env("TMPDIR", tmp)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

fn finished(child: std::process::Child) -> (i32, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn an_fmu_that_crashes_is_named_with_its_call_and_leaves_no_temporary_folder() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let fmu = dir.path().join("crash.fmu");
    stub_fmu(dir.path(), &fmu, "volatile int *p = NULL; *p = 1;");
    let (code, err) = finished(run_in(&tmp, &fmu, &dir.path().join("out"), &[]));
    assert_ne!(code, 0);
    assert!(
        err.contains("heli: memory fault (SIGSEGV) during fmi2DoStep of FMU instance \"g\"")
            && err.contains("the run died of signal 11"),
        "{err}"
    );
    assert_eq!(files(&tmp), Vec::<String>::new(), "temporary folders left");
}

#[test]
fn an_fmu_that_hangs_is_stopped_by_the_timeout_and_a_stop_signal_cleans_up_too() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let fmu = dir.path().join("hang.fmu");
    stub_fmu(dir.path(), &fmu, "for (;;) {}");
    let out = dir.path().join("out");
    let started = std::time::Instant::now();
    let (code, err) = finished(run_in(&tmp, &fmu, &out, &["--timeout", "0.5"]));
    assert_ne!(code, 0);
    assert!(started.elapsed().as_secs_f64() < 10.0);
    assert!(
        err.contains("heli: stopped during fmi2DoStep of FMU instance \"g\"")
            && err.contains("did not end within --timeout 0.5 s"),
        "{err}"
    );
    assert_eq!(files(&tmp), Vec::<String>::new(), "temporary folders left");
    // SIGTERM to heli itself while the FMU hangs.
    let child = run_in(&tmp, &fmu, &out, &[]);
    std::thread::sleep(std::time::Duration::from_millis(500));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let (code, err) = finished(child);
    assert_ne!(code, 0);
    assert!(
        err.contains("stopped by SIGTERM before the run ended"),
        "{err}"
    );
    assert_eq!(files(&tmp), Vec::<String>::new(), "temporary folders left");
}

#[test]
fn an_fmu_s_error_is_said_once_in_the_error_of_the_call_that_failed() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = run_gain(dir.path(), "s", "error_at = 0.3");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("g: fmi2DoStep returned fmi2Error; its last log lines:"),
        "{err}"
    );
    let line = err
        .lines()
        .find(|l| l.contains("[g]"))
        .unwrap_or_else(|| panic!("no log line of g: {err}"));
    let said = line.trim().trim_start_matches("[g] ");
    assert_eq!(err.matches(said).count(), 1, "{err}");
}
