//! The lab's simulation loop without a browser: real-time pacing on a fake clock, parameters
//! changed while flying, the motor bridge's trip and Clear Error, recording at 1 ms.

use heli_lab::sim::{Command, Lab, Mode, H};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// HeliPlant.fmu and HeliController.fmu, built and packed once (linux64, this machine).
fn fmus() -> &'static (PathBuf, PathBuf) {
    static FMUS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    FMUS.get_or_init(|| {
        let crates = ["HeliPlant", "HeliController"]
            .map(|id| *heli_dist::repository_fmu(id).expect("a repository FMU"));
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let out = root.join("target").join("lab-test-fmus");
        let built = heli_dist::build_and_pack(root, &crates, &out, heli_dist::Platforms::Host)
            .expect("builds the FMUs");
        (built[0].clone(), built[1].clone())
    })
}

fn lab() -> Lab {
    let (plant, controller) = fmus();
    Lab::new(plant, controller).unwrap()
}

fn ok(lab: &mut Lab, c: Command) {
    lab.apply(c.clone(), 0.0)
        .unwrap_or_else(|e| panic!("{c:?}: {e}"));
}

/// The Automatic flight of the shipped design from `start_deg`, `extra` applied before START.
fn automatic_from(start_deg: f64, extra: Vec<Command>) -> Lab {
    let mut lab = lab();
    let mut commands = vec![
        Command::SetStartAngle {
            value: start_deg.to_radians(),
        },
        Command::LoadDesign,
    ];
    commands.extend(extra);
    commands.extend([
        Command::SetMode {
            mode: Mode::Automatic,
        },
        Command::Start,
    ]);
    for c in commands {
        ok(&mut lab, c);
    }
    lab
}

#[test]
fn the_simulation_keeps_to_the_wall_clock_and_drops_a_backlog_as_an_overrun() {
    let mut lab = lab();
    ok(&mut lab, Command::Start);
    // The server's loop asks every few milliseconds; here every 5 ms of a fake clock.
    for k in 1..=150 {
        lab.advance_to(k as f64 * 0.005, 0.1).unwrap();
        assert!(
            (lab.status().t - k as f64 * 0.005).abs() <= H,
            "{}",
            lab.status().t
        );
    }
    assert_eq!(lab.status().overruns, 0);
    // The machine stalled for 3 s: the simulation catches up 0.1 s only, and says so.
    lab.advance_to(3.75, 0.1).unwrap();
    let s = lab.status();
    assert!((s.t - 0.85).abs() <= H && s.overruns == 1, "{s:?}");
    for k in 1..=200 {
        lab.advance_to(3.75 + k as f64 * 0.005, 0.1).unwrap();
    }
    let s = lab.status();
    assert!((s.t - 1.85).abs() <= H && s.overruns == 1, "{s:?}");
    assert!((s.real_time_factor - 1.0).abs() < 0.01, "{s:?}");
}

#[test]
fn automatic_mode_with_the_shipped_design_flies_task_9_2_and_a_gain_applies_mid_flight() {
    // Task 9.2 has no reference filter.
    let mut lab = automatic_from(
        10.0,
        vec![Command::SetParameter {
            name: "T_ref".into(),
            value: 0.0,
        }],
    );
    lab.advance_to(5.0, 10.0).unwrap();
    let now = lab.status().now.unwrap();
    // The same signal path as the harness's Task 9.2: the same angles, to the bit.
    let (plant, controller) = fmus();
    let dir = tempfile::tempdir().unwrap();
    let scenario = format!(
        "stop = 5.0\nstep = 1e-3\nrecord = [\"plant.phi_H\", \"plant.phi_V\"]\n\
         [[fmu]]\nname = \"plant\"\npath = {plant:?}\nparameters = {{ phistart_H = {:?} }}\n\
         [[fmu]]\nname = \"controller\"\npath = {controller:?}\n\
         [[connection]]\nfrom = \"plant.y_H\"\nto = \"controller.y_H\"\n\
         [[connection]]\nfrom = \"plant.y_V\"\nto = \"controller.y_V\"\n\
         [[connection]]\nfrom = \"controller.U_R\"\nto = \"plant.U_R\"\n\
         [[connection]]\nfrom = \"controller.U_S\"\nto = \"plant.U_S\"\n",
        10f64.to_radians()
    );
    std::fs::write(dir.path().join("t.toml"), scenario).unwrap();
    let s = harness::scenario::Scenario::load(&dir.path().join("t.toml")).unwrap();
    let run = harness::master::System::build(&s, false)
        .unwrap()
        .run(|_| {})
        .unwrap();
    // The row of t = 4.999, the lab's last (the harness's last step, to 5.0, is shortened).
    let last = |c: &str| {
        let column = run.column(c).unwrap();
        column[column.len() - 2]
    };
    assert_eq!(
        (now.phi, now.psi),
        (last("plant.phi_H"), last("plant.phi_V")),
        "{now:?}"
    );
    assert!(
        now.phi.abs() < 1e-4 && now.psi.abs() < 2e-3,
        "settled: {now:?}"
    );
    assert_eq!(
        lab.status().tripped,
        [false, false],
        "the design flies without a trip"
    );
    // K_phi doubled while flying: the controller's voltage follows at once.
    let k = lab.status().parameters[0].1;
    ok(
        &mut lab,
        Command::SetReference {
            axis: 0,
            value: 0.05,
        },
    );
    lab.advance_to(5.001, 10.0).unwrap();
    let before = lab.status().now.unwrap().U_R;
    let doubled = Command::SetParameter {
        name: "K_phi".into(),
        value: 2.0 * k,
    };
    ok(&mut lab, doubled);
    lab.advance_to(5.002, 10.0).unwrap();
    let after = lab.status().now.unwrap().U_R;
    assert!((after - before).abs() > 0.1, "{before} -> {after}");
    assert_eq!(lab.status().parameters[0], ("K_phi".to_string(), 2.0 * k));
    // The prefilter V_phi (1 in the shipped design) is on the Controller page too.
    let v = |lab: &Lab| {
        lab.status()
            .parameters
            .iter()
            .find(|(n, _)| n == "V_phi")
            .unwrap()
            .1
    };
    assert_eq!(v(&lab), 1.0);
    ok(
        &mut lab,
        Command::SetParameter {
            name: "V_phi".into(),
            value: 0.5878,
        },
    );
    assert_eq!(v(&lab), 0.5878);
}

#[test]
fn automatic_engaged_after_start_takes_over_from_the_present_angles_without_a_trip() {
    // Tasks 10.3 and 13.3: START (idle: the helicopter sinks onto its stop), then Automatic
    // with the shipped design.
    let mut lab = lab();
    ok(&mut lab, Command::LoadDesign);
    ok(&mut lab, Command::Start);
    lab.advance_to(3.0, 10.0).unwrap();
    let resting = lab.status().now.unwrap();
    assert!(resting.phi.abs() > 0.5, "on the stop: {resting:?}");
    ok(
        &mut lab,
        Command::SetMode {
            mode: Mode::Automatic,
        },
    );
    let s = lab.status();
    assert!(
        (s.reference[0] - resting.phi).abs() < 1e-4 && (s.reference[1] - resting.psi).abs() < 1e-4,
        "the references are the present angles: {:?} {resting:?}",
        s.reference
    );
    lab.advance_to(3.001, 10.0).unwrap();
    let first = lab.status().now.unwrap();
    let uff = |lab: &Lab, n: &str| {
        let parameters = lab.status().parameters;
        parameters.iter().find(|(p, _)| p == n).unwrap().1
    };
    // The voltages continue from U_FF: the compensators had tracked at zero error.
    assert!(
        (first.U_R - uff(&lab, "U_FF_phi")).abs() < 0.05
            && (first.U_S - uff(&lab, "U_FF_psi")).abs() < 0.05,
        "{first:?}"
    );
    lab.advance_to(8.0, 10.0).unwrap();
    let s = lab.status();
    let now = s.now.unwrap();
    assert_eq!(s.tripped, [false, false], "{now:?}");
    assert!(
        (now.phi - resting.phi).abs() < 1f64.to_radians(),
        "{resting:?} -> {now:?}"
    );
    // The shipped design includes its reference filter.
    assert_eq!(uff(&lab, "T_ref"), heli_lab::sim::T_REF);
}

#[test]
fn a_huge_manual_voltage_trips_the_main_motor_until_clear_error() {
    let mut lab = lab();
    ok(&mut lab, Command::Start);
    lab.advance_to(2.0, 10.0).unwrap(); // idle: the rotors spin down
    assert_eq!(lab.status().tripped, [false, false]);
    // Manual: 6 V of U_FF plus 10 V of full joystick on a slow rotor, far beyond i_max.
    ok(&mut lab, Command::SetMode { mode: Mode::Manual });
    let uff = |v: f64| Command::SetParameter {
        name: "U_FF_phi".into(),
        value: v,
    };
    ok(&mut lab, uff(6.0));
    ok(&mut lab, Command::Joystick { x: 0.0, y: 1.0 });
    lab.advance_to(2.5, 10.0).unwrap();
    let s = lab.status();
    assert_eq!(s.tripped, [true, false], "{s:?}");
    // It tripped 0.1 s over i_max after Manual at 2 s, and keeps that time.
    let at = s.tripped_at[0].expect("the time it tripped");
    assert!(
        at > 2.1 - 1e-9 && at < 2.5 && s.tripped_at[1].is_none(),
        "{s:?}"
    );
    lab.advance_to(2.55, 10.0).unwrap();
    assert_eq!(lab.status().tripped_at[0], Some(at));
    let now = s.now.unwrap();
    assert!(
        now.i_R.abs() < 10.0,
        "switched off: only the back-EMF current, {now:?}"
    );
    // Clear Error with a moderate voltage: the motor runs again and stays on.
    ok(&mut lab, Command::Joystick { x: 0.0, y: 0.0 });
    ok(&mut lab, uff(3.0));
    ok(&mut lab, Command::ClearError);
    lab.advance_to(2.6, 10.0).unwrap();
    assert_eq!(lab.status().tripped, [false, false]);
    assert_eq!(lab.status().tripped_at, [None, None]);
    // STOP sets idle (and ends the experiment).
    ok(&mut lab, Command::Stop);
    assert_eq!(lab.status().mode, Mode::Idle);
    assert!(!lab.status().running);
}

#[test]
fn recording_gives_heli_record_csv_at_1_ms_and_a_replayable_session() {
    let mut lab = lab();
    assert!(
        lab.apply(Command::Record { on: true }, 0.0).is_err(),
        "not before START"
    );
    ok(&mut lab, Command::Start);
    ok(
        &mut lab,
        Command::SetReference {
            axis: 1,
            value: 0.1,
        },
    );
    ok(&mut lab, Command::Record { on: true });
    lab.advance_to(0.25, 10.0).unwrap();
    ok(&mut lab, Command::Record { on: false });
    lab.advance_to(0.5, 10.0).unwrap();
    let csv = lab.record_csv().unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "PHI_desired,PHI_actual,PSI_desired,PSI_actual,time"
    );
    assert_eq!(lines.len() - 1, 250, "250 ms at 1 ms");
    assert!(lines[1].starts_with("0.0,") && lines[1].split(',').nth(2) == Some("0.1"));
    // The time of each sample, 1 ms apart from START.
    let times: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    assert_eq!(times[0], 0.0);
    assert!(
        times.windows(2).all(|w| ((w[1] - w[0]) - H).abs() < 1e-12),
        "{times:?}"
    );
    let session = lab.session_csv().unwrap();
    assert_eq!(session.lines().count() - 1, 500);
    let scenario = lab.session_scenario();
    assert!(scenario.contains("path = \"session_references.csv\", column = \"psi_ref\""));
    // Idle from START: the replay (Automatic throughout) says it is not the session.
    assert!(
        scenario.contains("# It is NOT the session") && scenario.contains("#   from START: Idle"),
        "{scenario}"
    );
    // The replay is a scenario the harness accepts.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("session.toml"), &scenario).unwrap();
    std::fs::write(dir.path().join("session_references.csv"), &session).unwrap();
    let s = harness::scenario::Scenario::load(&dir.path().join("session.toml")).unwrap();
    let run = harness::master::System::build(&s, false)
        .unwrap()
        .run(|_| {})
        .unwrap();
    assert!(run.column("controller.psi_ref").unwrap().contains(&0.1));
}

#[test]
fn after_a_reference_step_each_axis_shows_heli_run_s_summary_figures_of_it() {
    let mut lab = lab();
    ok(&mut lab, Command::LoadDesign);
    ok(
        &mut lab,
        Command::SetMode {
            mode: Mode::Automatic,
        },
    );
    ok(&mut lab, Command::Start);
    ok(&mut lab, Command::Record { on: true });
    lab.advance_to(2.0, 10.0).unwrap();
    assert_eq!(
        lab.status().figures[0].as_ref().map(|f| f.since),
        Some(0.0),
        "the references of START"
    );
    ok(
        &mut lab,
        Command::SetReference {
            axis: 0,
            value: 10f64.to_radians(),
        },
    );
    lab.advance_to(12.0, 10.0).unwrap();
    let s = lab.status();
    let phi = s.figures[0].clone().expect("phi's step");
    assert_eq!(phi.since, 2.0);
    assert_eq!(phi.figures.target, 10f64.to_radians());
    // heli run's summary of the recorded samples since the step gives the same figures.
    let csv = lab.record_csv().unwrap();
    let mut rows = Vec::new();
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        if v[4] >= phi.since {
            rows.extend([v[4], v[1]]);
        }
    }
    let run = harness::results::Run {
        columns: vec!["plant.phi_H".into()],
        units: vec!["rad".into()],
        rows,
        text_columns: vec![],
        texts: vec![],
        end: harness::results::End::Complete,
    };
    let spec: harness::scenario::SummarySpec = toml::from_str(&format!(
        "axis = [{{ name = \"phi\", output = \"plant.phi_H\", reference_value = {:?} }}]",
        10f64.to_radians()
    ))
    .unwrap();
    let summary = harness::summary::summarize(&run, &spec).unwrap();
    assert_eq!(phi.figures, summary.axes[0]);
    let f = &phi.figures;
    // The design has no integral action: phi stays 6 deg off and never settles within 2 %.
    assert!(
        f.rise_time.is_some() && f.overshoot_percent.is_some() && f.settling_time.is_none(),
        "{f:?}"
    );
    assert_eq!(f.steady_state_error, f.target - s.now.unwrap().phi);
    // psi's reference did not change: it has no step to rise or overshoot.
    let psi = s.figures[1].clone().unwrap();
    assert_eq!((psi.since, psi.figures.rise_time), (0.0, None));
    // Outside Automatic there is no reference to follow.
    ok(&mut lab, Command::SetMode { mode: Mode::Manual });
    lab.advance_to(12.01, 10.0).unwrap();
    assert_eq!(lab.status().figures, [None, None]);
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    let mut lab = lab();
    let before = lab.status();
    for (c, why) in [
        (
            Command::SetParameter {
                name: "K_phi".into(),
                value: 31.0,
            },
            "outside the allowed values [0, 30]",
        ),
        (
            Command::SetParameter {
                name: "alpha_psi".into(),
                value: 1.0,
            },
            "outside the allowed values (0, 1)",
        ),
        (
            Command::SetParameter {
                name: "K_phi".into(),
                value: f64::NAN,
            },
            "is not a number",
        ),
        (
            Command::SetParameter {
                name: "gain".into(),
                value: 1.0,
            },
            "no controller parameter \"gain\"",
        ),
        (
            Command::SetReference {
                axis: 2,
                value: 0.0,
            },
            "the axes are 0 (phi) and 1 (psi)",
        ),
        (Command::Joystick { x: 2.0, y: 0.0 }, "outside [-1, 1]"),
        (Command::SetStartAngle { value: 2.0 }, "beyond the stops"),
        (
            Command::SetControlVariable {
                axis: 1,
                value: -8.5,
            },
            "U_S + -8.5 V: the Control Variable is within +-8 V",
        ),
        (
            Command::SetControlVariable {
                axis: 2,
                value: 0.0,
            },
            "the axes are 0 (U_R) and 1 (U_S)",
        ),
    ] {
        let e = lab.apply(c.clone(), 0.0).unwrap_err();
        assert!(e.contains(why), "{c:?}: {e}");
    }
    assert_eq!(lab.status(), before);
}

/// This process's resident memory \[bytes\] (Linux).
fn resident() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn ten_minutes_of_flight_with_record_on_cost_disk_not_memory() {
    let mut lab = lab();
    ok(&mut lab, Command::Start);
    ok(&mut lab, Command::Record { on: true });
    lab.advance_to(1.0, 10.0).unwrap();
    let before = resident();
    // 600 s at 1 ms: 600,000 rows of the session and of Record (33 MB in memory as they were).
    for k in 1..=60 {
        lab.advance_to(1.0 + 10.0 * k as f64, 20.0).unwrap();
    }
    let grown = resident().saturating_sub(before);
    assert_eq!(lab.status().recorded_rows, 601_000);
    // Other tests run beside this one in the process: a margin well below the 33 MB.
    assert!(grown < 12_000_000, "{grown} bytes more");
    let csv = lab.record_csv().unwrap();
    assert_eq!(csv.lines().count(), 601_001);
}

#[test]
fn a_session_in_automatic_from_start_replays_with_heli_run_to_1e_12_and_says_so() {
    let mut lab = automatic_from(10.0, vec![]);
    lab.advance_to(0.1, 10.0).unwrap();
    ok(&mut lab, Command::Record { on: true });
    for (t, axis, deg) in [(1.0, 0, 5.0), (2.0, 1, 10.0), (3.0, 0, -3.0)] {
        lab.advance_to(t, 10.0).unwrap();
        ok(
            &mut lab,
            Command::SetReference {
                axis,
                value: f64::to_radians(deg),
            },
        );
    }
    lab.advance_to(4.0, 10.0).unwrap();
    let record = lab.record_csv().unwrap();
    let scenario = lab.session_scenario();
    assert!(
        scenario.contains("# It reproduces the session"),
        "{scenario}"
    );
    assert_eq!(lab.status().replay_differs, 0);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("session.toml"), &scenario).unwrap();
    std::fs::write(
        dir.path().join("session_references.csv"),
        lab.session_csv().unwrap(),
    )
    .unwrap();
    let s = harness::scenario::Scenario::load(&dir.path().join("session.toml")).unwrap();
    let run = harness::master::System::build(&s, false)
        .unwrap()
        .run(|_| {})
        .unwrap();
    let times = run.times();
    let (phi, psi) = (
        run.column("plant.phi_H").unwrap(),
        run.column("plant.phi_V").unwrap(),
    );
    // heli_record.csv's rows (from Record, at 0.1 s) against the replay's at the same times.
    let mut compared = 0;
    for line in record.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let k = times
            .iter()
            .position(|t| (t - v[4]).abs() < 1e-9)
            .expect("the replay has every recorded time");
        for (name, replayed, recorded) in [("phi", phi[k], v[1]), ("psi", psi[k], v[3])] {
            assert!(
                (replayed - recorded).abs() <= 1e-12,
                "{name} at {}: {replayed} {recorded}",
                v[4]
            );
        }
        compared += 1;
    }
    assert!(compared > 3800, "{compared}");
    // A gain changed in flight and a mode switch: the replay says so, with when.
    ok(
        &mut lab,
        Command::SetParameter {
            name: "K_phi".into(),
            value: 4.0,
        },
    );
    ok(&mut lab, Command::SetMode { mode: Mode::Manual });
    let scenario = lab.session_scenario();
    assert!(
        scenario.contains("#   t = 4.000 s: K_phi = 4\n")
            && scenario.contains("#   t = 4.000 s: Manual\n"),
        "{scenario}"
    );
    assert_eq!(lab.status().replay_differs, 2);
}

#[test]
fn control_variables_add_to_the_controller_s_voltages_at_once_and_the_replay_says_so() {
    let mut lab = automatic_from(0.0, vec![]);
    lab.advance_to(1.0, 10.0).unwrap();
    let before = lab.status().now.unwrap();
    ok(
        &mut lab,
        Command::SetControlVariable {
            axis: 0,
            value: 2.0,
        },
    );
    lab.advance_to(1.001, 10.0).unwrap();
    let after = lab.status().now.unwrap();
    // One step later the controller's own output has hardly moved: the 2 V are the trim's.
    assert!(
        (after.U_R - before.U_R - 2.0).abs() < 0.05,
        "{} -> {}",
        before.U_R,
        after.U_R
    );
    assert_eq!(lab.status().control_variables, [2.0, 0.0]);
    assert!(lab
        .session_scenario()
        .contains("#   t = 1.000 s: Control Variables U_R + 2 V\n"));
}
