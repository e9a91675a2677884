//! The importer and the master against the tests' own FMU (Gain) and broken archives.

use harness::archive::{self, Budget, Limits};
use harness::fmu::Fmu;
use harness::master::{End, System};
use harness::scenario::Scenario;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Gain.fmu and HeliSignal.fmu (the signal source of SSP packages), built and packed once for
/// all tests.
fn test_fmus() -> &'static [PathBuf] {
    static FMUS: OnceLock<Vec<PathBuf>> = OnceLock::new();
    FMUS.get_or_init(|| {
        let crates = [
            heli_dist::FmuCrate {
                package: "test-fmu-gain",
                library: "test_fmu_gain",
                describe_package: "test-fmu-gain",
                describe: "test-fmu-gain-describe",
                model_identifier: "Gain",
                fmi3: false,
            },
            *heli_dist::repository_fmu("HeliSignal").expect("a repository FMU"),
        ];
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let out = root.join("target").join("test-fmus");
        heli_dist::build_and_pack(root, &crates, &out, heli_dist::Platforms::Host)
            .expect("builds Gain.fmu and HeliSignal.fmu")
    })
}

fn gain_fmu() -> PathBuf {
    test_fmus()[0].clone()
}

fn signal_fmu() -> PathBuf {
    test_fmus()[1].clone()
}

fn scenario(dir: &Path, body: &str) -> Result<Scenario, String> {
    scenario_of(dir, body).map_err(|e| e.to_string())
}

fn scenario_of(dir: &Path, body: &str) -> anyhow::Result<Scenario> {
    let text = body.replace("GAIN", &gain_fmu().display().to_string());
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path)
}

fn run(body: &str) -> Result<harness::master::Run, String> {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path(), body)?;
    let mut sys = System::build(&s, false).map_err(|e| e.to_string())?;
    sys.run(|_| {}).map_err(|e| e.to_string())
}

const HEAD: &str = "stop = 1.0\nstep = 0.1\n";

/// A shared library compiled from C `source`, in which every function name in `stubs` returns
/// `status` (the rest of an FMU's functions a test writes itself); its bytes.
/// The functions a master needs, but `defined` (which the C source defines itself).
fn required_except(defined: &[&str]) -> Vec<&'static str> {
    harness::fmu::required_functions()
        .filter(|f| !defined.contains(f))
        .collect()
}

fn c_library(dir: &Path, source: &str, stubs: &[&str], status: i32) -> Vec<u8> {
    let mut src = String::from(source);
    for f in stubs {
        src += &format!("int {f}(void) {{ return {status}; }}\n");
    }
    let (c, so) = (dir.join("stub.c"), dir.join("stub.so"));
    std::fs::write(&c, src).unwrap();
    let built = std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&so)
        .arg(&c)
        .status()
        .unwrap();
    assert!(built.success());
    std::fs::read(&so).unwrap()
}

#[test]
fn feedthrough_orders_the_exchange_whatever_the_file_order() {
    // b is listed first and depends on a through a's direct feedthrough y = k u.
    let r = run(&format!(
        "{HEAD}record = [\"b.y\", \"b.x\", \"a.y\"]\n\
         [[fmu]]\nname = \"b\"\npath = \"GAIN\"\nparameters = {{ k = 3.0 }}\n\
         [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ k = 2.0 }}\n\
         [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n\
         [[input]]\nto = \"a.u\"\nsignal = {{ kind = \"constant\", value = 1.5 }}\n"
    ))
    .unwrap();
    assert_eq!(
        r.column("b.y").unwrap(),
        vec![9.0; 11],
        "b.y = 3 * (2 * 1.5) from the first point on"
    );
    let x = r.column("b.x").unwrap();
    for (t, x) in r.times().iter().zip(x) {
        assert!((x - 3.0 * t).abs() < 1e-12, "b.x({t}) = {x}");
    }
}

#[test]
fn values_read_in_one_call_into_slots_apart_land_each_in_its_own() {
    // a's y and x are read in one call into the recorded columns 0 and 2 (b's y is 1): that
    // batch goes through the scratch array, b's in place.
    let r = run(&format!(
        "{HEAD}record = [\"a.y\", \"b.y\", \"a.x\"]\n\
         [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ k = 2.0 }}\n\
         [[fmu]]\nname = \"b\"\npath = \"GAIN\"\nparameters = {{ k = 5.0 }}\n\
         [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n\
         [[input]]\nto = \"a.u\"\nsignal = {{ kind = \"constant\", value = 1.5 }}\n"
    ))
    .unwrap();
    assert_eq!(r.column("a.y").unwrap(), vec![3.0; 11], "a.y = 2 * 1.5");
    assert_eq!(r.column("b.y").unwrap(), vec![15.0; 11], "b.y = 5 * a.y");
    for (t, x) in r.times().iter().zip(r.column("a.x").unwrap()) {
        assert!((x - 1.5 * t).abs() < 1e-12, "a.x({t}) = {x}");
    }
}

#[test]
fn an_ssp_package_runs_as_its_scenario_with_its_signals_as_components_each_carrying_what_it_starts_with(
) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("u.csv"), "time,u\n0,1\n0.5,2\n1,4\n").unwrap();
    let body = format!(
        "{HEAD}record = [\"a.y\", \"b.x\"]\n\
         [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ k = 2.0 }}\n\
         [[fmu]]\nname = \"b\"\npath = \"GAIN\"\n\
         [[input]]\nto = \"a.u\"\nsignal = {{ kind = \"table\", path = \"u.csv\", column = \"u\" }}\n\
         [[input]]\nto = \"b.u\"\nsignal = {{ kind = \"table\", path = \"u.csv\", column = \"u\", interpolation = \"hold\" }}\n"
    );
    let s = scenario(dir.path(), &body).unwrap();
    let direct = System::build(&s, false).unwrap().run(|_| {}).unwrap();
    let package = dir.path().join("s.ssp");
    std::fs::write(&package, "an older package").unwrap();
    let system = harness::described::Described::read(&s).unwrap();
    harness::ssp::export(&system, &dir.path().join("s.toml"), &signal_fmu(), &package).unwrap();
    let entries: Vec<String> = zip::ZipArchive::new(std::fs::File::open(&package).unwrap())
        .unwrap()
        .file_names()
        .map(String::from)
        .collect();
    assert_eq!(
        entries,
        [
            "SystemStructure.ssd",
            "resources/Gain.fmu",
            "resources/a/Gain.fmu",
            "resources/signal_a_u/HeliSignal.fmu",
            "resources/signal_b_u/HeliSignal.fmu"
        ]
    );
    // a's copy carries k = 2 (b has no parameters: the FMU as it is); each signal its table.
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&package).unwrap()).unwrap();
    let inner = |archive: &mut zip::ZipArchive<std::fs::File>, name: &str, entry: &str| {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut archive.by_name(name).unwrap(), &mut bytes).unwrap();
        let mut fmu = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let mut text = String::new();
        std::io::Read::read_to_string(&mut fmu.by_name(entry).unwrap(), &mut text).unwrap();
        text
    };
    assert!(inner(
        &mut archive,
        "resources/a/Gain.fmu",
        "resources/start_values.txt"
    )
    .ends_with("\nk = 2.0\n"));
    assert!(
        inner(&mut archive, "resources/a/Gain.fmu", "modelDescription.xml")
            .contains("start=\"2.0\"")
    );
    for signal in ["signal_a_u", "signal_b_u"] {
        assert_eq!(
            inner(
                &mut archive,
                &format!("resources/{signal}/HeliSignal.fmu"),
                "resources/table.csv"
            ),
            "time,u\n0,1\n0.5,2\n1,4\n"
        );
    }
    let loaded = harness::ssp::load(&package).unwrap();
    assert_eq!(loaded.scenario.fmus.len(), 4);
    assert!(loaded.scenario.inputs.is_empty());
    let from_ssp = System::build(&loaded.scenario, false)
        .unwrap()
        .run(|_| {})
        .unwrap();
    assert_eq!(from_ssp, direct);
    // Nothing but the package is left in the folder (no temporary file).
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["s.ssp", "s.toml", "u.csv"]);
}

const LOOP: &str = "[[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = { k = 0.5, c = 1.0 }\n\
    [[fmu]]\nname = \"b\"\npath = \"GAIN\"\nparameters = { k = 0.5, c = 1.0 }\n\
    [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n[[connection]]\nfrom = \"b.y\"\nto = \"a.u\"\n";

#[test]
fn an_algebraic_loop_is_named() {
    let e = run(&format!("{HEAD}{LOOP}"))
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("algebraic loop")
            && (e.contains("a.y -> b.u -> b.y -> a.u -> a.y")
                || e.contains("b.y -> a.u -> a.y -> b.u -> b.y")),
        "{e}"
    );
}

#[test]
fn an_algebraic_loop_is_solved_when_asked() {
    let r = run(&format!(
        "{HEAD}algebraic_loops = \"iterate\"\nrecord = [\"a.y\", \"b.y\"]\n{LOOP}"
    ))
    .unwrap();
    // y = 0.5 y + 1 in both: y = 2.
    for y in r
        .column("a.y")
        .unwrap()
        .into_iter()
        .chain(r.column("b.y").unwrap())
    {
        assert!((y - 2.0).abs() < 1e-10, "{y}");
    }
}

#[test]
fn discard_ends_the_run_cleanly_and_error_stops_it_with_the_fmus_words() {
    let r = run(&format!("{HEAD}record = [\"g.x\"]\n[[fmu]]\nname = \"g\"\npath = \"GAIN\"\nparameters = {{ discard_at = 0.5 }}\n")).unwrap();
    let End::Discarded(why) = &r.end else {
        panic!("{:?}", r.end)
    };
    assert!(
        why.contains("t = 0.5") && why.contains("fmi2Discard") && why.contains("asked to discard"),
        "{why}"
    );
    assert_eq!(*r.times().last().unwrap(), 0.5);
    let r = run(&format!(
        "{HEAD}record = [\"g.x\"]\n[[fmu]]\nname = \"g\"\npath = \"GAIN\"\nparameters = {{ error_at = 0.3 }}\n"
    ))
    .unwrap();
    let End::Failed(e) = &r.end else {
        panic!("{:?}", r.end)
    };
    assert!(
        e.contains("fmi2DoStep returned fmi2Error")
            && e.contains("asked to fail from t = 0.3")
            && e.contains("[g]"),
        "{e}"
    );
    // The rows up to the failure are kept.
    assert_eq!(*r.times().last().unwrap(), 0.30000000000000004);
}

#[test]
fn an_algebraic_loop_that_diverges_to_infinity_says_so() {
    // y = 2 u + 1 in both: the iteration doubles until it overflows.
    let body = LOOP.replace("k = 0.5", "k = 2.0");
    let r = run(&format!(
        "{HEAD}algebraic_loops = \"iterate\"\nmax_iterations = 5000\n{body}"
    ));
    let e = match r {
        Err(e) => e,
        Ok(r) => format!("{:?}", r.end),
    };
    assert!(
        e.contains("iterating the algebraic loop: ") && e.contains(" = inf"),
        "{e}"
    );
}

#[test]
fn an_fmu_that_ends_the_simulation_ends_the_run_cleanly_at_its_last_point() {
    // Like the Reference FMUs' Stair: Gain ends the simulation at t = 0.55, inside a step.
    let r = run(&format!(
        "{HEAD}record = [\"g.x\"]\n[[fmu]]\nname = \"g\"\npath = \"GAIN\"\nparameters = {{ terminate_at = 0.55 }}\n\
         [[input]]\nto = \"g.u\"\nsignal = {{ kind = \"constant\", value = 2.0 }}\n"
    ))
    .unwrap();
    assert_eq!(
        r.end,
        End::Terminated("g ended the simulation at t = 0.55".into())
    );
    assert!(r.end.is_complete());
    let (t, x) = (r.times(), r.column("g.x").unwrap());
    assert_eq!(*t.last().unwrap(), 0.55);
    assert!((x.last().unwrap() - 1.1).abs() < 1e-12, "{x:?}");
}

#[test]
fn a_value_that_is_not_finite_ends_the_run_naming_it_unless_allowed() {
    // y = k u overflows to infinity; it feeds b.u, and is recorded.
    let body = |extra: &str| {
        format!(
            "{HEAD}{extra}record = [\"a.y\", \"b.x\"]\n\
             [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ k = 10.0 }}\n\
             [[fmu]]\nname = \"b\"\npath = \"GAIN\"\n\
             [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n\
             [[input]]\nto = \"a.u\"\nsignal = {{ kind = \"step\", time = 0.3, before = 1.0, after = 1e308 }}\n"
        )
    };
    let r = run(&body("")).unwrap();
    let End::Failed(e) = &r.end else {
        panic!("{:?}", r.end)
    };
    assert!(e.contains("at t = 0.30000000000000004: a.y = inf"), "{e}");
    assert!(e.contains("allow_non_finite"), "{e}");
    assert!(r.rows.iter().all(|v| v.is_finite()));
    // Allowed, the infinity reaches b, which refuses it (as FMI 2.0 lets an FMU do).
    let r = run(&body("allow_non_finite = true\n")).unwrap();
    let End::Failed(e) = &r.end else {
        panic!("{:?}", r.end)
    };
    assert!(e.contains("[b] fmi2SetReal: u = inf is not allowed"), "{e}");
    // Recorded only, it is recorded (at t = 0.3; then Gain's own fmi2DoStep refuses to go on
    // with an infinite output).
    let r = run(&format!(
        "{HEAD}allow_non_finite = true\nrecord = [\"a.y\"]\n\
         [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ k = 10.0 }}\n\
         [[input]]\nto = \"a.u\"\nsignal = {{ kind = \"step\", time = 0.3, before = 1.0, after = 1e308 }}\n"
    ))
    .unwrap();
    let End::Failed(e) = &r.end else {
        panic!("{:?}", r.end)
    };
    assert!(e.contains("made y = inf"), "{e}");
    assert!(r.column("a.y").unwrap().last().unwrap().is_infinite());
}

#[test]
fn connections_are_checked() {
    let two = "[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n[[fmu]]\nname = \"b\"\npath = \"GAIN\"\n";
    for (conn, needle) in [
        (
            "from = \"a.nope\"\nto = \"b.u\"",
            "has no variable \"nope\"",
        ),
        ("from = \"c.y\"\nto = \"b.u\"", "there is no instance \"c\""),
        (
            "from = \"a.u\"\nto = \"b.u\"",
            "\"a.u\" has causality input, not output",
        ),
        (
            "from = \"a.y\"\nto = \"b.y\"",
            "\"b.y\" has causality output, not input",
        ),
        ("from = \"a.x\"\nto = \"b.u\"", "units differ (V.s -> V)"),
        (
            "from = \"a.y\"\nto = \"b.k\"",
            "has causality parameter, not input",
        ),
    ] {
        let e = run(&format!("{HEAD}{two}[[connection]]\n{conn}\n"))
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("connection 1") && e.contains(needle),
            "{needle}: {e}"
        );
    }
    let e = run(&format!("{HEAD}{two}[[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n[[input]]\nto = \"b.u\"\nsignal = {{ kind = \"constant\", value = 1 }}\n")).err().unwrap().to_string();
    assert!(e.contains("already driven by connection 1"), "{e}");
    let e = run(&format!(
        "{HEAD}[[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ kk = 1.0 }}\n"
    ))
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("has no variable \"kk\""), "{e}");
    // x is an output with initial calculated: the FMU computes it, nobody sets it.
    let e = run(&format!(
        "{HEAD}[[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = {{ x = 1.0 }}\n"
    ))
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("\"x\" (causality output, variability continuous, initial calculated) cannot be set before initialization"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let e = scenario(dir.path(), "stop = 1.0\nstep = 0.1\nbogus = 3\n")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("bogus"), "{e}");
}

/// A copy of Gain.fmu with its entries changed by `edit` (name, bytes) -> Some(new) or None to drop.
fn rewritten(
    edit: impl Fn(&str, Vec<u8>) -> Option<(String, Vec<u8>)>,
    extra: &[(&str, &[u8])],
) -> tempfile::NamedTempFile {
    let mut src = zip::ZipArchive::new(std::fs::File::open(gain_fmu()).unwrap()).unwrap();
    let out = tempfile::Builder::new().suffix(".fmu").tempfile().unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(out.path()).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for i in 0..src.len() {
        let mut e = src.by_index(i).unwrap();
        let name = e.name().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if let Some((n, b)) = edit(&name, bytes) {
            w.start_file(n, opts).unwrap();
            w.write_all(&b).unwrap();
        }
    }
    for (n, b) in extra {
        w.start_file(*n, opts).unwrap();
        w.write_all(b).unwrap();
    }
    w.finish().unwrap();
    out
}

fn keep(n: &str, b: Vec<u8>) -> Option<(String, Vec<u8>)> {
    Some((n.to_string(), b))
}

#[test]
fn an_fmu_with_a_fixed_step_gets_it_to_the_end() {
    let fixed = rewritten(
        |n, b| {
            let b = if n == "modelDescription.xml" {
                String::from_utf8(b)
                    .unwrap()
                    .replace(
                        "canHandleVariableCommunicationStepSize=\"true\"",
                        "canHandleVariableCommunicationStepSize=\"false\"",
                    )
                    .into_bytes()
            } else {
                b
            };
            keep(n, b)
        },
        &[],
    );
    let body = |stop: f64| {
        format!(
            "stop = {stop}\nstep = 0.1\n[[fmu]]\nname = \"g\"\npath = \"{}\"\n",
            fixed.path().display()
        )
    };
    assert_eq!(run(&body(1.0)).unwrap().times().len(), 11);
    let e = run(&body(1.05)).expect_err("refused").to_string();
    assert!(
        e.contains("[[fmu]] \"g\"")
            && e.contains("cannot handle a variable communication step size")
            && e.contains("the last step would be 0.05"),
        "{e}"
    );
}

#[test]
fn broken_archives_are_refused_with_a_reason() {
    let slip = rewritten(keep, &[("../evil.txt", b"x")]);
    assert!(Fmu::open(slip.path())
        .err()
        .unwrap()
        .to_string()
        .contains("points outside the extraction folder"));
    let abs = rewritten(keep, &[("/tmp/evil.txt", b"x")]);
    assert!(Fmu::open(abs.path())
        .err()
        .unwrap()
        .to_string()
        .contains("points outside"));
    let no_bin = rewritten(
        |n, b| {
            if n.starts_with("binaries/") {
                None
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(no_bin.path()).err().unwrap().to_string();
    assert!(e.contains("no binary binaries/linux64/Gain.so"), "{e}");
    assert!(e.contains("(platforms in the archive: none)"), "{e}");
    // The platforms it has are named, though they are not extracted.
    let other = rewritten(
        |n, b| {
            let n = n.replace("binaries/linux64/", "binaries/win64/");
            keep(&n, b)
        },
        &[("binaries/darwin64/Gain.dylib", b"x")],
    );
    let e = Fmu::open(other.path()).err().unwrap().to_string();
    assert!(
        e.contains("(platforms in the archive: darwin64, win64)"),
        "{e}"
    );
    // A modelIdentifier that would name a binary outside the archive.
    for id in ["../../../../tmp/x", "/usr/lib/x", "a.b", "9lives", ""] {
        let sneaky = rewritten(
            |n, b| {
                if n == "modelDescription.xml" {
                    let t = String::from_utf8(b).unwrap();
                    keep(
                        n,
                        t.replace(
                            "modelIdentifier=\"Gain\"",
                            &format!("modelIdentifier=\"{id}\""),
                        )
                        .into_bytes(),
                    )
                } else {
                    keep(n, b)
                }
            },
            &[],
        );
        let e = Fmu::open(sneaky.path()).err().unwrap().to_string();
        assert!(e.contains("is not a plain identifier"), "{id}: {e}");
    }
    // A library without the FMI functions (libm, which every process has loaded already).
    let libm = std::fs::read("/lib/x86_64-linux-gnu/libm.so.6").unwrap();
    let not_an_fmu = rewritten(
        |n, b| {
            if n == "binaries/linux64/Gain.so" {
                keep(n, libm.clone())
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(not_an_fmu.path()).err().unwrap().to_string();
    assert!(
        e.contains("the binary does not export fmi2Instantiate, fmi2FreeInstance,")
            && e.ends_with("fmi2DoStep, fmi2GetVersion"),
        "{e}"
    );
    let bad_xml = rewritten(
        |n, b| {
            if n == "modelDescription.xml" {
                keep(n, b[..b.len() / 2].to_vec())
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(bad_xml.path()).err().unwrap().to_string();
    assert!(e.contains("modelDescription.xml line"), "{e}");
    // Latin-1 (an umlaut as the single byte 0xFC): the standard requires UTF-8.
    let latin1 = rewritten(
        |n, b| {
            if n == "modelDescription.xml" {
                let text = String::from_utf8(b).unwrap();
                let mut bytes = text
                    .replacen("description=\"", "description=\"f", 1)
                    .into_bytes();
                let at = bytes
                    .windows(14)
                    .position(|w| w == b"description=\"f")
                    .unwrap()
                    + 14;
                bytes[at - 1] = 0xFC;
                keep(n, bytes)
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(latin1.path()).err().unwrap().to_string();
    assert!(e.contains("is not UTF-8 text (FMI requires UTF-8)"), "{e}");
    let guid = rewritten(
        |n, b| {
            if n == "modelDescription.xml" {
                let text = String::from_utf8(b).unwrap();
                let start = text.find("guid=\"").unwrap() + 6;
                let end = start + text[start..].find('"').unwrap();
                keep(
                    n,
                    format!(
                        "{}{{00000000-1111-2222-3333-444444444444}}{}",
                        &text[..start],
                        &text[end..]
                    )
                    .into_bytes(),
                )
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let fmu = Fmu::open(guid.path()).unwrap();
    let e = fmu
        .instantiate("wrong-guid", false)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("returned NULL") && e.contains("does not match the GUID of this binary"),
        "{e}"
    );
    // A symbolic link entry.
    let link = tempfile::Builder::new().suffix(".fmu").tempfile().unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(link.path()).unwrap());
    w.add_symlink(
        "modelDescription.xml",
        "/etc/passwd",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    w.finish().unwrap();
    assert!(Fmu::open(link.path())
        .err()
        .unwrap()
        .to_string()
        .contains("symbolic link"));
    // A bomb: 20 MB of zeros, over a 1 MB limit and far over the ratio.
    let zeros = vec![0u8; 20 << 20];
    let bomb = rewritten(keep, &[("resources/zeros.bin", &zeros)]);
    let e = archive::extract(
        bomb.path(),
        &mut Budget::new(Limits {
            max_total: 1 << 20,
            ..Limits::default()
        }),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("zip bomb") || e.contains("unpacks to"), "{e}");
    let e = archive::extract(bomb.path(), &mut Budget::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("zip bomb"), "{e}");
    let not_zip = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(not_zip.path(), b"hello").unwrap();
    assert!(Fmu::open(not_zip.path())
        .err()
        .unwrap()
        .to_string()
        .contains("not a zip archive"));
}

#[test]
fn the_extraction_folder_is_removed() {
    let x = archive::extract(&gain_fmu(), &mut Budget::default()).unwrap();
    let dir = x.path().to_path_buf();
    assert!(dir.join("modelDescription.xml").is_file());
    drop(x);
    assert!(!dir.exists());
}

#[test]
fn a_system_of_several_fmu_files_opens_them_together_and_names_the_first_description_then_the_first_binary_that_fails(
) {
    let dir = tempfile::tempdir().unwrap();
    let not_zip = dir.path().join("broken.fmu");
    std::fs::write(&not_zip, b"hello").unwrap();
    let no_binary = rewritten(
        |n, b| (!n.starts_with("binaries/")).then(|| (n.to_string(), b)),
        &[],
    );
    let fmu = |name: &str, path: &Path| {
        format!(
            "[[fmu]]\nname = \"{name}\"\npath = \"{}\"\n",
            path.display()
        )
    };
    // Both files opened (on two threads): the run works as with one.
    let signal = signal_fmu();
    let both = format!("{HEAD}{}{}", fmu("a", &gain_fmu()), fmu("b", &signal));
    let s = scenario_of(dir.path(), &both).unwrap();
    let sys = System::build(&s, false).unwrap();
    assert_eq!(sys.members.len(), 2);
    drop(sys);
    // Every description is read before any binary is loaded: an unreadable archive is named
    // before a missing binary, whatever their order; among equals, the first in the scenario.
    for (first, second, named) in [
        (not_zip.as_path(), no_binary.path(), "a"),
        (no_binary.path(), not_zip.as_path(), "b"),
        (not_zip.as_path(), not_zip.as_path(), "a"),
        (no_binary.path(), no_binary.path(), "a"),
        (gain_fmu().as_path(), not_zip.as_path(), "b"),
        (gain_fmu().as_path(), no_binary.path(), "b"),
    ] {
        let text = format!("{HEAD}{}{}", fmu("a", first), fmu("b", second));
        let s = scenario_of(dir.path(), &text).unwrap();
        let e = System::build(&s, false).err().unwrap().to_string();
        assert!(e.starts_with(&format!("[[fmu]] \"{named}\"")), "{e}");
    }
}

#[test]
fn an_importer_extracts_only_the_description_its_platforms_binaries_and_the_resources() {
    let fmu = rewritten(
        keep,
        &[
            ("resources/data/table.txt", b"1 2"),
            ("binaries/win64/Gain.dll", &[0u8; 4096]),
            ("binaries/linux64extra/Gain.so", b"not this"),
            ("documentation/notes.html", b"<html/>"),
            ("sources/gain.c", b"int x;"),
        ],
    );
    let mut budget = Budget::default();
    let x =
        archive::extract_matching(fmu.path(), &mut budget, archive::needed_on("linux64")).unwrap();
    let mut files: Vec<String> = walk(x.path())
        .iter()
        .map(|p| p.strip_prefix(x.path()).unwrap().display().to_string())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "binaries/linux64/Gain.so",
            "modelDescription.xml",
            "resources/data/table.txt"
        ]
    );
    let written: u64 = walk(x.path())
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().len())
        .sum();
    assert_eq!(
        budget.written(),
        written,
        "the budget counts what is written"
    );
    // The entries left in the archive are still checked: one pointing outside refuses it.
    let outside = rewritten(keep, &[("../evil.txt", b"x")]);
    let e = archive::extract_matching(outside.path(), &mut budget, archive::needed_on("linux64"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("points outside the extraction folder"), "{e}");
}

/// The files below `dir`, recursively.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn many_small_entries_that_add_up_to_a_bomb_are_refused_from_the_table_of_contents() {
    // 3000 entries of 200 KiB of zeros: each under the one-entry ratio threshold, 600 MB in
    // all from 600 KB.
    let zeros = vec![0u8; 200 << 10];
    let names: Vec<String> = (0..3000).map(|i| format!("resources/z{i}.bin")).collect();
    let extra: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &zeros[..])).collect();
    let bomb = rewritten(keep, &extra);
    let mut budget = Budget::default();
    let e = archive::extract(bomb.path(), &mut budget)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("zip bomb") && e.contains("3003 entries"), "{e}");
    assert_eq!(budget.written(), 0, "refused from the table of contents");
}

#[test]
fn an_entry_that_inflates_beyond_its_declared_size_is_cut_there() {
    // 8 MiB of zeros whose headers claim 1000 bytes.
    let zeros = vec![0u8; 8 << 20];
    let fmu = rewritten(keep, &[("resources/liar.bin", &zeros)]);
    let mut bytes = std::fs::read(fmu.path()).unwrap();
    let real = (8u32 << 20).to_le_bytes();
    let claimed = 1000u32.to_le_bytes();
    // The uncompressed size in the local header (offset 22) and in the central directory
    // (offset 24) of the entry named resources/liar.bin.
    let name = b"resources/liar.bin";
    let mut patched = 0;
    for (sig, offset, name_at) in [(b"PK\x03\x04", 22, 30), (b"PK\x01\x02", 24, 46)] {
        let mut i = 0;
        while let Some(p) = bytes[i..].windows(4).position(|w| w == sig) {
            let at = i + p;
            if bytes[at + name_at..].starts_with(name) {
                assert_eq!(bytes[at + offset..at + offset + 4], real);
                bytes[at + offset..at + offset + 4].copy_from_slice(&claimed);
                patched += 1;
            }
            i = at + 4;
        }
    }
    assert_eq!(patched, 2);
    std::fs::write(fmu.path(), &bytes).unwrap();
    let mut budget = Budget::default();
    let e = archive::extract(fmu.path(), &mut budget)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("inflates to more than the 1000 bytes it declares") || e.contains("liar.bin"),
        "{e}"
    );
    assert!(
        budget.written() < 1 << 20,
        "{} bytes written",
        budget.written()
    );
}

#[test]
fn the_archives_of_one_run_share_one_budget() {
    let size = std::fs::metadata(gain_fmu()).unwrap().len();
    let mut budget = Budget::new(Limits {
        max_total: 5 * size, // the extracted Gain.fmu is larger than the archive
        ..Limits::default()
    });
    let mut n = 0;
    let e = loop {
        match archive::extract(&gain_fmu(), &mut budget) {
            Ok(_) => n += 1,
            Err(e) => break e.to_string(),
        }
        assert!(n < 100);
    };
    assert!(n >= 1, "{e}");
    assert!(e.contains("all its archives together"), "{e}");
}

#[test]
fn a_scenario_too_large_to_run_or_record_is_refused_before_it_runs_with_the_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = "[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n";
    for (head, expected) in [
        (
            "stop = 1.0\nstep = 1e-12\n",
            "1e12 communication steps, more than 1e10",
        ),
        (
            "start = -1e308\nstop = 1.0\nstep = 1.0\n",
            "communication steps, more than 1e10",
        ),
    ] {
        let e = scenario(dir.path(), &format!("{head}{fmu}"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(expected), "{head}: {e}");
    }
    // 10^9 rows of three values would take 24 GB.
    let s = scenario(dir.path(), &format!("stop = 1e3\nstep = 1e-6\n{fmu}")).unwrap();
    let e = System::build(&s, false).err().unwrap().to_string();
    assert!(
        e.contains("recording 1000000001 rows of 3 values takes 24.0 GB"),
        "{e}"
    );
}

#[test]
fn the_lab_record_stays_in_the_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["../heli_record.csv", "/tmp/heli_record.csv"] {
        let e = scenario(
            dir.path(),
            &format!(
                "{HEAD}[lab_record]\npath = \"{bad}\"\nphi_desired = \"a.y\"\nphi_actual = \"a.y\"\n\
                 psi_desired = \"a.y\"\npsi_actual = \"a.y\"\n[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n"
            ),
        )
        .err().unwrap().to_string();
        assert!(
            e.contains("must be a relative path inside the output folder"),
            "{bad}: {e}"
        );
    }
}

#[test]
fn an_ssp_names_nothing_outside_itself() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        &format!("{HEAD}[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n"),
    )
    .unwrap();
    let system = harness::described::Described::read(&s).unwrap();
    let good = dir.path().join("good.ssp");
    harness::ssp::export(&system, &dir.path().join("s.toml"), &signal_fmu(), &good).unwrap();
    // The same package with its component's source pointing out of it.
    let mut src = zip::ZipArchive::new(std::fs::File::open(&good).unwrap()).unwrap();
    let evil = dir.path().join("evil.ssp");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&evil).unwrap());
    for i in 0..src.len() {
        let mut e = src.by_index(i).unwrap();
        let name = e.name().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if name == "SystemStructure.ssd" {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("source=\"resources/Gain.fmu\""), "{text}");
            bytes = text
                .replace(
                    "source=\"resources/Gain.fmu\"",
                    &format!("source=\"{}\"", gain_fmu().display()),
                )
                .into_bytes();
        }
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
    let e = harness::ssp::load(&evil).err().unwrap().to_string();
    assert!(
        e.contains("component \"a\" source") && e.contains("is outside the package"),
        "{e}"
    );
    assert!(harness::ssp::load(&good).is_ok());
}

#[test]
fn a_backslash_entry_is_named_as_such() {
    let fmu = rewritten(keep, &[("resources\\data.txt", b"x")]);
    let e = Fmu::open(fmu.path()).err().unwrap().to_string();
    assert!(
        e.contains("entry \"resources\\data.txt\" separates its folders with '\\'; ZIP archives (and FMI 2.0) use '/'"),
        "{e}"
    );
}

#[test]
fn a_null_from_fmi2_get_version_is_an_error_not_a_crash() {
    // A binary with every function a master needs, whose fmi2GetVersion returns NULL.
    let dir = tempfile::tempdir().unwrap();
    let lib = c_library(
        dir.path(),
        "#include <stddef.h>\nconst char* fmi2GetVersion(void) { return NULL; }\n",
        &required_except(&["fmi2GetVersion"]),
        3,
    );
    let fmu = rewritten(
        |n, b| {
            if n == "binaries/linux64/Gain.so" {
                keep(n, lib.clone())
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(fmu.path()).err().unwrap().to_string();
    assert!(e.contains("fmi2GetVersion returned NULL"), "{e}");
}

#[test]
fn an_archive_or_description_with_two_of_a_kind_is_refused_not_picked_from() {
    // Two entries of the same name: made as a.txt and b.txt, then renamed in the bytes. With
    // different contents it is not known which is meant; with the same, either will do (the
    // Reference FMUs' Roberts.fmu lists its extra/ files twice).
    let twice = |second: &[u8]| {
        let fmu = rewritten(
            keep,
            &[("resources/a.txt", b"one"), ("resources/b.txt", second)],
        );
        let mut bytes = std::fs::read(fmu.path()).unwrap();
        let (from, to) = (b"resources/b.txt", b"resources/a.txt");
        let mut i = 0;
        while let Some(p) = bytes[i..].windows(from.len()).position(|w| w == from) {
            bytes[i + p..i + p + from.len()].copy_from_slice(to);
            i += p + from.len();
        }
        std::fs::write(fmu.path(), &bytes).unwrap();
        fmu
    };
    let fmu = twice(b"two");
    let e = Fmu::open(fmu.path()).err().unwrap().to_string();
    assert!(
        e.ends_with(
            "entry \"resources/a.txt\" is in the archive 2 times with different contents \
             (which one is meant?)"
        ),
        "{e}"
    );
    let fmu = twice(b"one");
    let opened = Fmu::open(fmu.path()).unwrap();
    drop(opened);
    // A variable name used twice.
    let dup = rewritten(
        |n, b| {
            if n == "modelDescription.xml" {
                let t = String::from_utf8(b).unwrap();
                keep(n, t.replace("name=\"c\"", "name=\"k\"").into_bytes())
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    let e = Fmu::open(dup.path()).err().unwrap().to_string();
    assert!(
        e.contains("modelDescription.xml is ambiguous: variable name \"k\" is not unique"),
        "{e}"
    );
}

#[test]
fn strings_travel_as_parameters_connections_and_records() {
    // A C FMU with a String output "label", a String input "text" and an output "echo" of it.
    let dir = tempfile::tempdir().unwrap();
    let lib = c_library(
        dir.path(),
        "#include <stddef.h>\n#include <stdint.h>\n#include <string.h>\n\
         static char text[256] = \"\";\n\
         const char* fmi2GetVersion(void) { return \"2.0\"; }\n\
         void* fmi2Instantiate(void) { return (void*)(intptr_t)1; }\n\
         void fmi2FreeInstance(void* c) { (void)c; }\n\
         int fmi2GetString(void* c, const unsigned* vr, size_t n, const char** v) {\n\
           for (size_t i = 0; i < n; i++) v[i] = vr[i] == 1 ? \"hello, \\\"world\\\"\" : text;\n\
           return 0; }\n\
         int fmi2SetString(void* c, const unsigned* vr, size_t n, const char** v) {\n\
           if (n > 0) { strncpy(text, v[0], 255); } return 0; }\n",
        &required_except(&["fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"]),
        0,
    );
    let xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
        <fmiModelDescription fmiVersion=\"2.0\" modelName=\"Text\" guid=\"{t}\">\n\
        <CoSimulation modelIdentifier=\"Text\" canHandleVariableCommunicationStepSize=\"true\"/>\n\
        <ModelVariables>\n\
        <ScalarVariable name=\"label\" valueReference=\"1\" causality=\"output\" variability=\"discrete\"><String/></ScalarVariable>\n\
        <ScalarVariable name=\"text\" valueReference=\"2\" causality=\"input\" variability=\"discrete\"><String start=\"\"/></ScalarVariable>\n\
        <ScalarVariable name=\"echo\" valueReference=\"2\" causality=\"output\" variability=\"discrete\"><String/></ScalarVariable>\n\
        </ModelVariables>\n\
        <ModelStructure><Outputs><Unknown index=\"1\" dependencies=\"\"/><Unknown index=\"3\" dependencies=\"2\"/></Outputs></ModelStructure>\n\
        </fmiModelDescription>\n";
    let fmu = dir.path().join("Text.fmu");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    w.start_file("modelDescription.xml", opts).unwrap();
    w.write_all(xml.as_bytes()).unwrap();
    w.start_file("binaries/linux64/Text.so", opts).unwrap();
    w.write_all(&lib).unwrap();
    w.finish().unwrap();
    let body = format!(
        "{HEAD}record = [\"a.label\", \"b.echo\"]\n\
         [[fmu]]\nname = \"a\"\npath = \"{0}\"\n\
         [[fmu]]\nname = \"b\"\npath = \"{0}\"\nparameters = {{ text = \"a start value\" }}\n\
         [[connection]]\nfrom = \"a.label\"\nto = \"b.text\"\n",
        fmu.display()
    );
    let s = scenario(dir.path(), &body).unwrap();
    let r = System::build(&s, false).unwrap().run(|_| {}).unwrap();
    assert_eq!(r.end, End::Complete);
    assert_eq!(r.text_columns, [0, 1]);
    assert_eq!(r.texts.len(), 2 * 11);
    assert!(
        r.texts.iter().all(|t| t == "hello, \"world\""),
        "{:?}",
        r.texts
    );
    let csv = dir.path().join("r.csv");
    harness::results::write_csv(&r, &csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().nth(1).unwrap(),
        "0.0,\"hello, \"\"world\"\"\",\"hello, \"\"world\"\"\""
    );
    // Read back, the text columns are left out of the comparison.
    let t = harness::results::read_csv(&csv).unwrap();
    assert!(t.columns.is_empty() && t.time.len() == 11);
    // A String input cannot be driven by a (numeric) signal.
    let e = scenario(
        dir.path(),
        &format!(
            "{HEAD}[[fmu]]\nname = \"b\"\npath = \"{}\"\n[[input]]\nto = \"b.text\"\nsignal = {{ kind = \"constant\", value = 1.0 }}\n",
            fmu.display()
        ),
    )
    .and_then(|s| System::build(&s, false).map(|_| ()).map_err(|e| e.to_string()))
    .unwrap_err().to_string();
    assert!(
        e.contains("is a String input, and signals are numbers"),
        "{e}"
    );
}

#[test]
fn a_boolean_input_takes_a_table_of_true_and_false_and_refuses_other_numbers() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("hold.csv"),
        "time,hold\n0,false\n0.5,true\n",
    )
    .unwrap();
    let body = |signal: &str| {
        format!(
            "{HEAD}record = [\"g.x\"]\n[[fmu]]\nname = \"g\"\npath = \"GAIN\"\n\
             [[input]]\nto = \"g.u\"\nsignal = {{ kind = \"constant\", value = 1.0 }}\n\
             [[input]]\nto = \"g.hold\"\nsignal = {signal}\n"
        )
    };
    let s = scenario(
        dir.path(),
        &body("{ kind = \"table\", path = \"hold.csv\", column = \"hold\", interpolation = \"hold\" }"),
    )
    .unwrap();
    let r = System::build(&s, false).unwrap().run(|_| {}).unwrap();
    assert_eq!(r.end, End::Complete);
    let x = r.column("g.x").unwrap();
    assert!(
        (x[5] - 0.5).abs() < 1e-12 && x[10] == x[5],
        "x holds from t = 0.5: {x:?}"
    );
    let s = scenario(dir.path(), &body("{ kind = \"constant\", value = 0.5 }")).unwrap();
    // Refused at the first exchange, in initialization mode.
    let e = System::build(&s, false)
        .unwrap()
        .run(|_| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "input 2 (-> g.hold) is 0.5, but g.hold is Boolean: it takes 0 (false) or 1 (true)"
        ),
        "{e}"
    );
}

#[test]
fn instances_of_one_fmu_file_share_one_library_unless_it_can_be_instantiated_only_once() {
    let dir = tempfile::tempdir().unwrap();
    let once = rewritten(
        |n, b| {
            if n == "modelDescription.xml" {
                let t = String::from_utf8(b).unwrap();
                keep(
                    n,
                    t.replace(
                        "<CoSimulation",
                        "<CoSimulation canBeInstantiatedOnlyOncePerProcess=\"true\"",
                    )
                    .into_bytes(),
                )
            } else {
                keep(n, b)
            }
        },
        &[],
    );
    for (path, shared) in [(gain_fmu(), true), (once.path().to_path_buf(), false)] {
        let s = scenario(
            dir.path(),
            &format!(
                "{HEAD}[[fmu]]\nname = \"a\"\npath = \"{0}\"\n[[fmu]]\nname = \"b\"\npath = \"{0}\"\n\
                 [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n",
                path.display()
            ),
        )
        .unwrap();
        let mut sys = System::build(&s, false).unwrap();
        let (a, b) = (&sys.members[0].fmu, &sys.members[1].fmu);
        assert_eq!(
            a.as_ref().unwrap().same_library(b.as_ref().unwrap()),
            shared
        );
        assert_eq!(sys.run(|_| {}).unwrap().end, End::Complete);
    }
}

/// A sweep over the Gain FMU's gain: x integrates k*u with u = 1, so x(1) = k.
const SWEEP_SCENARIO: &str = "stop = 1.0\nstep = 0.1\nrecord = [\"a.x\", \"a.y\"]\n\
    [[fmu]]\nname = \"a\"\npath = \"GAIN\"\nparameters = { k = 2.0 }\n\
    [[input]]\nto = \"a.u\"\nsignal = { kind = \"constant\", value = 1.0 }\n\
    [summary]\naxis = [{ name = \"x\", output = \"a.x\" }]\n\
    limit = [{ signal = \"a.y\", limit = 3.0 }]\n";

fn sweep_of(dir: &Path, body: &str) -> (harness::sweep::Runs, Scenario) {
    let s = scenario(dir, SWEEP_SCENARIO).unwrap();
    std::fs::write(dir.join("w.toml"), body).unwrap();
    let file = harness::sweep::SweepFile::load(&dir.join("w.toml")).unwrap();
    let plan = harness::sweep::runs_of(&file, |_| Ok(2.0)).unwrap();
    (plan, s)
}

#[test]
fn a_sweep_equals_separate_runs_bit_for_bit_whatever_the_number_of_workers() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, s) = sweep_of(
        dir.path(),
        "scenario = \"s.toml\"\nsamples = 3\nseed = 5\n\
         [[vary]]\nparameter = \"a.k\"\nvalues = [1.0, 4.0]\n\
         [[vary]]\nparameter = \"a.c\"\nuniform = { low = 0.9, high = 1.1 }\nrelative = true\n",
    );
    assert_eq!(plan.values.len(), 6);
    assert!(
        plan.values[..3].iter().all(|r| r[0] == 1.0)
            && plan.values[3..].iter().all(|r| r[0] == 4.0)
    );
    assert!(
        plan.values.iter().all(|r| (1.8..=2.2).contains(&r[1])),
        "{:?}",
        plan.values
    );
    let one = harness::sweep::run_all(&s, &plan, 1, None, &|_| {}).unwrap();
    let three = harness::sweep::run_all(&s, &plan, 3, Some(dir.path()), &|_| {}).unwrap();
    assert_eq!(
        harness::sweep::table(&plan, &one, &s),
        harness::sweep::table(&plan, &three, &s)
    );
    for (values, o) in plan.values.iter().zip(&one) {
        // The same variation as a scenario of its own, in a fresh system.
        let alone = harness::sweep::scenario_of(&s, &plan.names, values).unwrap();
        let run = System::build(&alone, false).unwrap().run(|_| {}).unwrap();
        let summary = harness::summary::summarize(&run, &alone.summary).unwrap();
        assert_eq!(o.summary.as_ref(), Some(&summary));
        assert_eq!(o.traces[0], run.column("a.x").unwrap());
        // The per-run CSV of the three-worker sweep is the run's.
        let i = plan.values.iter().position(|r| r == values).unwrap();
        let written = harness::results::read_csv(&dir.path().join(format!("run{i}.csv"))).unwrap();
        assert_eq!(
            written.column("a.x").unwrap(),
            run.column("a.x").unwrap().as_slice()
        );
        assert_eq!(o.status, "complete");
    }
}

#[test]
fn a_sweep_run_in_parts_keeps_its_systems_and_its_parts_rows_join_to_the_whole_table() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, s) = sweep_of(
        dir.path(),
        "scenario = \"s.toml\"\nsamples = 7\nseed = 3\n\
         [[vary]]\nparameter = \"a.k\"\nuniform = { low = 1.0, high = 3.0 }\n",
    );
    let whole = harness::sweep::table(
        &plan,
        &harness::sweep::run_all(&s, &plan, 2, None, &|_| {}).unwrap(),
        &s,
    );
    // One worker: it must build its system once for both parts.
    let mut sweep = harness::sweep::Sweep::new(s.clone(), plan.clone(), 1);
    let first = sweep.run(&[0, 1, 2], None, &|_| {}).unwrap();
    let rest = sweep.run(&[3, 4, 5, 6], None, &|_| {}).unwrap();
    assert_eq!(
        sweep.builds(),
        1,
        "the system is kept from one part to the next"
    );
    let joined = harness::sweep::header(&plan, &s)
        + &harness::sweep::rows(&first, &s)
        + &harness::sweep::rows(&rest, &s);
    assert_eq!(joined, whole);
    // Two workers (each builds at most once), out of order: the rows name their runs.
    let mut sweep = harness::sweep::Sweep::new(s.clone(), plan.clone(), 2);
    let parts = [
        sweep.run(&[5, 3], None, &|_| {}).unwrap(),
        sweep.run(&[4], None, &|_| {}).unwrap(),
    ];
    assert!(sweep.builds() <= 2, "{} builds", sweep.builds());
    let lines: Vec<&str> = whole.lines().collect();
    assert_eq!(
        harness::sweep::rows(&parts[0], &s) + &harness::sweep::rows(&parts[1], &s),
        format!("{}\n{}\n{}\n", lines[6], lines[4], lines[5])
    );
    let six = sweep.run(&[6], None, &|_| {}).unwrap();
    assert_eq!(
        harness::sweep::rows(&six, &s),
        whole.lines().last().unwrap().to_string() + "\n"
    );
    let e = sweep.run(&[7], None, &|_| {}).unwrap_err().to_string();
    assert_eq!(e, "run 7: the sweep has runs 0 to 6");
}

#[test]
fn a_failing_run_is_a_row_with_its_message_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, s) = sweep_of(
        dir.path(),
        "scenario = \"s.toml\"\n[[vary]]\nparameter = \"a.error_at\"\nvalues = [0.5, 100.0, 0.3]\n",
    );
    let outcomes = harness::sweep::run_all(&s, &plan, 2, None, &|_| {}).unwrap();
    let status: Vec<&str> = outcomes.iter().map(|o| o.status).collect();
    assert_eq!(status, ["failed", "complete", "failed"]);
    assert!(
        outcomes[0].message.contains("t = 0.5"),
        "{}",
        outcomes[0].message
    );
    let table = harness::sweep::table(&plan, &outcomes, &s);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[0],
        "run,a.error_at,status,x.rise_time,x.overshoot_percent,x.settling_time,\
         x.steady_state_error,a.y.peak,a.y.time_beyond,x.meets_spec,converged,message"
    );
    assert!(lines[2].starts_with("1,100.0,complete,"), "{}", lines[2]);
}

#[test]
fn sweep_files_are_checked_with_the_entry_that_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path(), SWEEP_SCENARIO).unwrap();
    let plan = |body: &str| {
        std::fs::write(dir.path().join("w.toml"), body).unwrap();
        harness::sweep::SweepFile::load(&dir.path().join("w.toml"))
            .and_then(|f| harness::sweep::runs_of(&f, |_| Ok(2.0)))
            .map(|p| (p.names, p.values.len()))
            .map_err(|e| e.to_string())
    };
    let head = "scenario = \"s.toml\"\n[[vary]]\nparameter = \"a.k\"\n";
    for (body, why) in [
        (
            format!("{head}values = [1.0]\nuniform = {{ low = 1.0, high = 2.0 }}\n"),
            "exactly one of",
        ),
        (
            format!("{head}uniform = {{ low = 2.0, high = 1.0 }}\n"),
            "low must be below high",
        ),
        (
            format!("{head}log_uniform = {{ low = 0.0, high = 1.0 }}\n"),
            "needs low > 0",
        ),
        (
            format!("{head}normal = {{ mean = 5.0, sd = 1.0, low = 0.0, high = 1.0 }}\n"),
            "mean must lie in",
        ),
        (
            format!("{head}grid = {{ from = 0.0, to = 1.0, count = 0 }}\n"),
            "count = 0",
        ),
        (
            format!("{head}values = [1.0]\nspread = 2\n"),
            "unknown field `spread`",
        ),
    ] {
        let e = plan(&body).unwrap_err();
        assert!(e.contains(why), "{body}: {e}");
    }
    assert_eq!(
        plan(&format!(
            "{head}grid = {{ from = 1.0, to = 3.0, count = 3 }}\n"
        ))
        .unwrap()
        .1,
        3
    );
    // A name the FMU does not have is refused before anything runs.
    let (p, _) = sweep_of(
        dir.path(),
        "scenario = \"s.toml\"\n[[vary]]\nparameter = \"a.gain\"\nvalues = [1.0]\n",
    );
    let e = harness::sweep::run_all(&s, &p, 1, None, &|_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("gain"), "{e}");
}

#[test]
fn random_draws_depend_on_the_seed_and_the_run_only() {
    let dir = tempfile::tempdir().unwrap();
    let body = |seed: u64, samples: usize| {
        format!(
            "scenario = \"s.toml\"\nsamples = {samples}\nseed = {seed}\n[[vary]]\nparameter = \"a.k\"\n\
             normal = {{ mean = 1.0, sd = 0.5, low = 0.5, high = 1.5 }}\n"
        )
    };
    let (a, _) = sweep_of(dir.path(), &body(1, 100));
    let (b, _) = sweep_of(dir.path(), &body(1, 200));
    let (c, _) = sweep_of(dir.path(), &body(2, 100));
    assert_eq!(
        a.values[..],
        b.values[..100],
        "more samples extend, they do not reshuffle"
    );
    assert_ne!(a.values, c.values);
    assert!(a.values.iter().all(|r| (0.5..=1.5).contains(&r[0])));
    let mean = a.values.iter().map(|r| r[0]).sum::<f64>() / 100.0;
    assert!((mean - 1.0).abs() < 0.1, "{mean}");
}

#[test]
fn a_device_as_scenario_sweep_result_or_table_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let zero = dir.path().join("zero.csv");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let not_a_file = |e: String| assert!(e.contains("not a regular file"), "{e}");
    not_a_file(Scenario::load(&zero).unwrap_err().to_string());
    not_a_file(
        harness::sweep::SweepFile::load(&zero)
            .unwrap_err()
            .to_string(),
    );
    not_a_file(harness::results::read_csv(&zero).unwrap_err().to_string());
    let body = format!(
        "{HEAD}[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n[[input]]\nto = \"a.u\"\n\
         signal = {{ kind = \"table\", path = \"zero.csv\", column = \"u\" }}\n"
    );
    not_a_file(
        scenario(dir.path(), &body)
            .and_then(|s| {
                System::build(&s, false)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            })
            .unwrap_err(),
    );
}

#[test]
fn a_variable_recorded_twice_and_a_sweep_of_too_many_runs_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let twice = format!(
        "{HEAD}record = [\"a.y\", \"a.x\", \"a.y\"]\n[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n"
    );
    let e = scenario(dir.path(), &twice).unwrap_err();
    assert!(e.contains("record names \"a.y\" twice"), "{e}");
    scenario(dir.path(), SWEEP_SCENARIO).unwrap();
    std::fs::write(
        dir.path().join("w.toml"),
        "scenario = \"s.toml\"\nsamples = 10000000\n[[vary]]\nparameter = \"a.k\"\nuniform = { low = 1.0, high = 2.0 }\n",
    )
    .unwrap();
    let file = harness::sweep::SweepFile::load(&dir.path().join("w.toml")).unwrap();
    let e = harness::sweep::runs_of(&file, |_| Ok(2.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("10000000 runs, more than the 1000000 a sweep may have"),
        "{e}"
    );
}

#[test]
fn a_misspelled_name_is_answered_with_the_name_meant_and_a_step_longer_than_the_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let body =
        format!("{HEAD}[[fmu]]\nname = \"gain\"\npath = \"GAIN\"\nparameters = {{ K = 2.0 }}\n");
    let e = scenario(dir.path(), &body)
        .and_then(|s| {
            System::build(&s, false)
                .map(|_| ())
                .map_err(|e| e.to_string())
        })
        .unwrap_err();
    assert!(
        e.contains("has no variable \"K\" (did you mean \"k\"?)"),
        "{e}"
    );
    let body = format!("{HEAD}record = [\"gian.y\"]\n[[fmu]]\nname = \"gain\"\npath = \"GAIN\"\n");
    let e = scenario(dir.path(), &body)
        .and_then(|s| {
            System::build(&s, false)
                .map(|_| ())
                .map_err(|e| e.to_string())
        })
        .unwrap_err();
    assert!(
        e.contains("no instance \"gian\" (did you mean \"gain\"?)"),
        "{e}"
    );
    // A relative variation of a misspelled parameter is named as such, not as one without a
    // start value.
    scenario(dir.path(), SWEEP_SCENARIO).unwrap();
    std::fs::write(
        dir.path().join("w.toml"),
        "scenario = \"s.toml\"\n[[vary]]\nparameter = \"a.K\"\nrelative = true\nvalues = [1.0]\n",
    )
    .unwrap();
    let e = harness::sweep::SweepFile::load(&dir.path().join("w.toml"))
        .and_then(|f| harness::sweep::Sweep::load(&f, 1))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("has no variable \"K\" (did you mean \"k\"?)"),
        "{e}"
    );
    let e = scenario(
        dir.path(),
        "stop = 10.0\nstep = 20.0\n[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n",
    )
    .unwrap_err();
    assert!(
        e.contains("step = 20 s is longer than the run, stop - start = 10 s"),
        "{e}"
    );
}

#[test]
fn an_ssp_package_goes_into_a_folder_that_is_made_if_missing() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        &format!("{HEAD}[[fmu]]\nname = \"a\"\npath = \"GAIN\"\n"),
    )
    .unwrap();
    let system = harness::described::Described::read(&s).unwrap();
    let to = dir.path().join("new").join("folder").join("s.ssp");
    harness::ssp::export(&system, &dir.path().join("s.toml"), &signal_fmu(), &to).unwrap();
    assert!(to.is_file());
}
