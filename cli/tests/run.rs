//! `heli run` as a user runs it: what it writes, under which names, and its exit status.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Gain.fmu (harness/test-fmu), built and packed once.
fn gain_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let gain = harness::pack::FmuCrate {
            package: "test-fmu-gain",
            library: "libtest_fmu_gain.so",
            describe_package: "test-fmu-gain",
            describe: "test-fmu-gain-describe",
            model_identifier: "Gain",
        };
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let out = root.join("target").join("test-fmus-cli");
        harness::pack::build_and_pack(root, &[gain], &out)
            .expect("builds Gain.fmu")
            .remove(0)
    })
    .clone()
}

fn heli(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_heli"))
        .args(args)
        .output()
        .expect("runs heli");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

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
    let s = dir.path().join("stair.toml");
    std::fs::write(
        &s,
        format!(
            "stop = 1.0\nstep = 0.1\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n\
             parameters = {{ terminate_at = 0.55 }}\n",
            gain_fmu().display()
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
    assert!(err.contains("g ended the simulation at t = 0.55"), "{err}");
    let csv = std::fs::read_to_string(out.join("stair.csv")).unwrap();
    assert!(csv.lines().last().unwrap().starts_with("0.55,"), "{csv}");
}

/// A copy of Gain.fmu at `to` whose modelDescription.xml is changed by `edit`.
fn gain_with(to: &Path, edit: impl Fn(String) -> String) {
    use std::io::{Read, Write};
    let mut src = zip::ZipArchive::new(std::fs::File::open(gain_fmu()).unwrap()).unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for i in 0..src.len() {
        let mut e = src.by_index(i).unwrap();
        let name = e.name().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            bytes = edit(String::from_utf8(bytes).unwrap()).into_bytes();
        }
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn every_fmu_that_needs_its_tool_is_named_and_verbose_turns_the_fmus_logging_on() {
    let dir = tempfile::tempdir().unwrap();
    let tool = dir.path().join("tool.fmu");
    gain_with(&tool, |xml| {
        xml.replace("<CoSimulation", "<CoSimulation needsExecutionTool=\"true\"")
    });
    let s = dir.path().join("two.toml");
    std::fs::write(
        &s,
        format!(
            "stop = 0.2\nstep = 0.1\n[[fmu]]\nname = \"first\"\npath = \"{0}\"\n\
             [[fmu]]\nname = \"second\"\npath = \"{0}\"\n",
            tool.display()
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
