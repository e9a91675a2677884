//! `heli sweep` on supervised worker processes: a run whose FMU crashes, aborts, exits or hangs
//! costs its row, says how and in which call, and the sweep goes on; a stop writes the rows
//! done as a partial table; no temporary folder is left.

mod common;

use common::{files, stub_fmu_with};
use std::path::Path;
use std::process::{Command, Stdio};

/// A stub FMU whose fmi2DoStep does what its parameter k (value reference 10, as Gain's) says:
/// 3 a memory fault, 4 an abort, 5 exit(7), 6 hang; anything else a normal step.
fn misbehaving_fmu(dir: &Path) -> std::path::PathBuf {
    let fmu = dir.join("misbehaving.fmu");
    let code = "#include <stdlib.h>\n#include <unistd.h>\n\
        static double k = 0;\n\
        int fmi2SetReal(void* c, const unsigned int* vr, size_t n, const double* v) {\n\
          (void)c; for (size_t i = 0; i < n; i++) if (vr[i] == 10) k = v[i]; return 0; }\n\
        int fmi2DoStep(void) {\n\
          if (k == 3) { volatile int *p = NULL; *p = 1; }\n\
          if (k == 4) abort();\n\
          if (k == 5) _exit(7);\n\
          if (k == 6) for (;;) {}\n\
          return 0; }\n";
    stub_fmu_with(dir, &fmu, &["fmi2SetReal", "fmi2DoStep"], code);
    fmu
}

/// The sweep file of `ks` on the misbehaving FMU, in `dir`.
fn sweep_file(dir: &Path, ks: &[f64]) -> std::path::PathBuf {
    let fmu = misbehaving_fmu(dir);
    std::fs::write(
        dir.join("s.toml"),
        format!(
            "stop = 1.0\nstep = 0.1\nrecord = [\"a.x\"]\n\
             [[fmu]]\nname = \"a\"\npath = \"{}\"\n\
             [summary]\naxis = [{{ name = \"x\", output = \"a.x\" }}]\n",
            fmu.display()
        ),
    )
    .unwrap();
    let ks: Vec<String> = ks.iter().map(|k| format!("{k:?}")).collect();
    let sweep = dir.join("k.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = \"s.toml\"\n[[vary]]\nparameter = \"a.k\"\nvalues = [{}]\n",
            ks.join(", ")
        ),
    )
    .unwrap();
    sweep
}

fn sweep_in(tmp: &Path, sweep: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_heli"))
        .args(["sweep", "--quiet", "--out", out.to_str().unwrap()])
        .args(extra)
        .arg(sweep)
        .env("TMPDIR", tmp)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn rows(table: &Path) -> Vec<String> {
    std::fs::read_to_string(table)
        .unwrap()
        .lines()
        .skip(1)
        .map(String::from)
        .collect()
}

#[test]
fn a_run_that_crashes_aborts_exits_or_hangs_costs_its_row_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let sweep = sweep_file(dir.path(), &[1.0, 3.0, 2.0, 4.0, 5.0, 6.0, 7.0]);
    let out = dir.path().join("out");
    let started = std::time::Instant::now();
    let run = sweep_in(&tmp, &sweep, &out, &["--workers", "2", "--timeout", "1"])
        .wait_with_output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert_eq!(run.status.code(), Some(0), "{stdout}{stderr}");
    assert!(started.elapsed().as_secs_f64() < 30.0);
    assert!(
        stdout.contains("7 runs on 2 workers")
            && stdout.contains("4 crashed or timed out (each cost its worker process)"),
        "{stdout}"
    );
    let rows = rows(&out.join("k.csv"));
    let row = |k: &str| {
        rows.iter()
            .find(|r| r.split(',').nth(1) == Some(k))
            .unwrap_or_else(|| panic!("no row of k = {k}: {rows:?}"))
            .clone()
    };
    for k in ["1.0", "2.0", "7.0"] {
        assert!(row(k).contains(",complete,"), "{}", row(k));
    }
    let expect = [
        ("3.0", ",crashed,", "its worker process died of signal 11 (SIGSEGV, a memory fault): memory fault (SIGSEGV) during fmi2DoStep of FMU instance \"\"a\"\""),
        ("4.0", ",crashed,", "died of signal 6 (SIGABRT, an abort): abort (SIGABRT) during fmi2DoStep of FMU instance \"\"a\"\""),
        ("5.0", ",crashed,", "its worker process exited with code 7 in the middle of the run"),
        ("6.0", ",timed out,", "the run did not end within --timeout 1 s and its worker was stopped: stopped during fmi2DoStep of FMU instance \"\"a\"\""),
    ];
    for (k, status, message) in expect {
        let r = row(k);
        assert!(r.contains(status) && r.contains(message), "{r}");
    }
    // In the order of the runs, as the threads' table is.
    let order: Vec<String> = rows
        .iter()
        .map(|r| r.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(order, ["0", "1", "2", "3", "4", "5", "6"]);
    assert_eq!(files(&tmp), Vec::<String>::new(), "temporary folders left");
}

#[test]
fn rows_of_the_supervised_workers_are_the_threads_rows_to_the_bit() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let sweep = sweep_file(dir.path(), &[0.5, 1.0, 1.5, 2.0, 2.5]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (out, extra) in [
        (&a, &["--workers", "3"][..]),
        (&b, &["--threads", "--workers", "2"][..]),
    ] {
        let run = sweep_in(&tmp, &sweep, out, extra)
            .wait_with_output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    assert_eq!(
        std::fs::read(a.join("k.csv")).unwrap(),
        std::fs::read(b.join("k.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(a.join("k.envelope.svg")).unwrap(),
        std::fs::read(b.join("k.envelope.svg")).unwrap()
    );
}

#[test]
fn a_stop_signal_ends_the_workers_and_writes_the_rows_done_as_a_partial_table() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // Two quick runs, then one that hangs until the stop.
    let sweep = sweep_file(dir.path(), &[1.0, 2.0, 6.0, 1.0]);
    let out = dir.path().join("out");
    let child = sweep_in(&tmp, &sweep, &out, &["--workers", "1"]);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let run = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_ne!(run.status.code(), Some(0));
    assert!(
        stderr.contains("stopped by SIGINT: 2 of 4 runs done, their rows in")
            && stderr.contains("k.partial.csv (partial)"),
        "{stderr}"
    );
    let rows = rows(&out.join("k.partial.csv"));
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows.iter().all(|r| r.contains(",complete,")), "{rows:?}");
    assert!(!out.join("k.csv").exists());
    assert_eq!(files(&tmp), Vec::<String>::new(), "temporary folders left");
}
