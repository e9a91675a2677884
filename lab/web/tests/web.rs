//! The static lab's module as its worker calls it (natively here: the same safe methods).
use heli_lab_web::Web;

fn json(web: &Web) -> serde_json::Value {
    serde_json::from_str(web.output()).expect("every answer but a download's is JSON")
}

#[test]
fn commands_are_applied_or_refused_with_why_and_a_refusal_changes_nothing() {
    let mut web = Web::new();
    assert_eq!(web.command(r#"{"action": "load_design"}"#, 0.0), 0);
    assert_eq!(json(&web), serde_json::json!({"ok": true}));
    for (bad, why) in [
        (r#"{"action": "fly"}"#, "unknown variant"),
        (
            r#"{"action": "set_parameter", "name": "K_phi""#,
            "not a command",
        ),
        (
            r#"{"action": "set_parameter", "name": "K_phi", "value": 31}"#,
            "[0, 30]",
        ),
        (
            r#"{"action": "joystick", "x": 5, "y": 0}"#,
            "outside [-1, 1]",
        ),
    ] {
        assert_eq!(web.command(bad, 0.0), 1, "{bad}");
        let e = json(&web)["error"].as_str().unwrap().to_string();
        assert!(e.contains(why), "{bad}: {e}");
    }
    assert_eq!(web.download(7), 1);
    assert!(json(&web)["error"]
        .as_str()
        .unwrap()
        .contains("heli_record.csv"));
    web.event();
    let parameters = &json(&web)["status"]["parameters"];
    let k_phi = parameters
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p[0] == "K_phi")
        .unwrap();
    assert!(k_phi[1].as_f64().unwrap() > 0.0 && k_phi[1].as_f64().unwrap() < 30.0);
}

#[test]
fn the_stream_starts_over_at_start_then_sends_each_sample_once_paced_to_the_clock() {
    let mut web = Web::new();
    assert_eq!(web.command(r#"{"action": "start"}"#, 10.0), 0);
    // As the worker calls it: every 4 ms of the clock.
    for k in 1..=125 {
        assert_eq!(web.advance(10.0 + 0.004 * f64::from(k)), 0);
    }
    assert_eq!(web.event(), 0);
    let first = json(&web);
    assert_eq!(first["reset"], true);
    let t = first["status"]["t"].as_f64().unwrap();
    assert!(
        (t - 0.5).abs() < 1e-9,
        "half a second of wall clock is 500 steps: t = {t}"
    );
    let times = |v: &serde_json::Value| -> Vec<f64> {
        v["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["t"].as_f64().unwrap())
            .collect()
    };
    let before = times(&first);
    assert!(!before.is_empty());
    web.advance(10.6);
    web.event();
    let second = json(&web);
    assert_eq!(second["reset"], false);
    let after = times(&second);
    assert!(
        !after.is_empty() && after[0] > *before.last().unwrap(),
        "{before:?} {after:?}"
    );
    // Ten seconds late: the backlog beyond 0.1 s is dropped as an overrun, not stepped.
    web.advance(20.6);
    web.event();
    let late = json(&web);
    let t = late["status"]["t"].as_f64().unwrap();
    assert!((t - 0.7).abs() < 1e-9, "{t}");
    assert!(late["status"]["overruns"].as_u64().unwrap() >= 1);
}

#[test]
fn a_scenario_runs_with_the_models_linked_in_and_others_are_refused() {
    let mut web = Web::new();
    let scenario = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/task9_2_nonlinear.toml"
    ))
    .unwrap();
    let request = |toml: &str| serde_json::json!({ "scenario": toml }).to_string();
    assert_eq!(web.run(&request(&scenario)), 0, "{}", web.output());
    let csv = json(&web)["csv"].as_str().unwrap().to_string();
    assert!(
        csv.starts_with("\"time\",\"plant.phi_H\""),
        "{}",
        &csv[..80]
    );
    assert_eq!(csv.lines().count(), 1 + 1001);
    let other = scenario.replace("../dist/HeliController.fmu", "Other.fmu");
    assert_eq!(web.run(&request(&other)), 1);
    let e = json(&web)["error"].as_str().unwrap().to_string();
    assert!(
        e.contains("[[fmu]] \"controller\": path = \"Other.fmu\": this lab links in HeliPlant.fmu"),
        "{e}"
    );
}

#[test]
fn a_scenario_s_tables_come_with_the_request_and_a_missing_one_is_named() {
    let mut web = Web::new();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/");
    let scenario = std::fs::read_to_string(format!("{dir}joystick.toml")).unwrap();
    let table = std::fs::read_to_string(format!("{dir}joystick.csv")).unwrap();
    let request = serde_json::json!({ "scenario": scenario, "tables": { "joystick.csv": table } });
    assert_eq!(web.run(&request.to_string()), 0, "{}", web.output());
    let answer = json(&web);
    let (name, record) = (
        answer["lab_record"][0].as_str().unwrap(),
        answer["lab_record"][1].as_str().unwrap(),
    );
    assert_eq!(name, "heli_record.csv");
    assert!(record.starts_with("PHI_desired,PHI_actual,PSI_desired,PSI_actual,time\n"));
    assert_eq!(
        record.lines().count(),
        answer["csv"].as_str().unwrap().lines().count()
    );
    let request = serde_json::json!({ "scenario": scenario });
    assert_eq!(web.run(&request.to_string()), 1);
    let e = json(&web)["error"].as_str().unwrap().to_string();
    assert!(
        e.contains("input 1 (-> controller.phi_ref): joystick.csv"),
        "{e}"
    );
}
