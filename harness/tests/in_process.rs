//! Models linked in-process as members of a system, through the export layer's safe core:
//! the same runs, to the bit, as their FMUs loaded as libraries, and the same refusals.

use harness::described::Described;
use harness::in_process::{self, InProcess};
use harness::master::{CallError, System, Unit};
use harness::scenario::Scenario;
use heli_controller::HeliController;
use heli_plant::HeliPlant;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// HeliPlant.fmu and HeliController.fmu, built and packed once (this machine's platform).
fn fmus() -> &'static [PathBuf] {
    static FMUS: OnceLock<Vec<PathBuf>> = OnceLock::new();
    FMUS.get_or_init(|| {
        let crates = ["HeliPlant", "HeliController"]
            .map(|id| *heli_dist::repository_fmu(id).expect("a repository FMU"));
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let out = root.join("target").join("in-process-test-fmus");
        heli_dist::build_and_pack(root, &crates, &out, heli_dist::Platforms::Host)
            .expect("builds the FMUs")
    })
}

/// The repository's Task 9.2 scenario on the FMUs just built.
fn task9_2() -> Scenario {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut s = Scenario::load(&root.join("scenarios/task9_2_nonlinear.toml")).unwrap();
    for (spec, path) in s.fmus.iter_mut().zip(fmus()) {
        spec.path = path.clone();
    }
    s
}

fn in_process_units() -> Vec<Box<dyn Unit>> {
    vec![
        Box::new(InProcess::<HeliPlant>::instantiate("plant", false)),
        Box::new(InProcess::<HeliController>::instantiate(
            "controller",
            false,
        )),
    ]
}

#[test]
fn a_closed_loop_of_models_linked_in_process_runs_to_the_bit_as_their_fmus_do() {
    let s = task9_2();
    let loaded = System::build(&s, false).unwrap().run(|_| {}).unwrap();
    let described = Described::read(&s).unwrap();
    let mut system = System::with_units(described, in_process_units()).unwrap();
    let linked = system.run(|_| {}).unwrap();
    assert_eq!(linked.end, loaded.end);
    assert_eq!(linked.columns, loaded.columns);
    assert_eq!(linked.rows.len(), loaded.rows.len());
    let differ = linked
        .rows
        .iter()
        .zip(&loaded.rows)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    assert_eq!(differ, 0, "values that differ");
    // And again after fmi2Reset, as a sweep runs it.
    system.reset().unwrap();
    let again = system.run(|_| {}).unwrap();
    assert!(again
        .rows
        .iter()
        .zip(&loaded.rows)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn a_model_s_in_process_description_is_its_fmu_s() {
    let s = task9_2();
    let from_fmus = Described::read(&s).unwrap();
    let plant = in_process::description::<HeliPlant>().unwrap();
    let controller = in_process::description::<HeliController>().unwrap();
    for (made, read) in [plant, controller].iter().zip(&from_fmus.members) {
        let (a, b) = (&made.md, &read.description.md);
        assert_eq!(a.guid, b.guid);
        assert_eq!(a.model_variables, b.model_variables);
    }
}

#[test]
fn an_in_process_model_refuses_what_its_fmu_refuses_with_the_same_message() {
    let mut unit = InProcess::<HeliController>::instantiate("controller", false);
    match unit.do_step(0.0, 1e-3) {
        Err(CallError::Failed(m)) => assert!(
            m.starts_with("controller: fmi2DoStep returned fmi2Error")
                && m.contains("illegal call sequence: called in state Instantiated"),
            "{m}"
        ),
        other => panic!("{other:?}"),
    }
    let mut unit = InProcess::<HeliController>::instantiate("controller", false);
    let k_phi = in_process::description::<HeliController>()
        .unwrap()
        .md
        .variable("alpha_phi")
        .cloned()
        .unwrap();
    match unit.set(&k_phi, -1.0) {
        Err(CallError::Failed(m)) => assert!(
            m.contains("fmi2SetReal: alpha_phi = -1 is not allowed; allowed values are"),
            "{m}"
        ),
        other => panic!("{other:?}"),
    }
    // A unit given for a member must be instantiated under the member's name.
    let described = Described::read(&task9_2()).unwrap();
    let units: Vec<Box<dyn Unit>> = vec![
        Box::new(InProcess::<HeliPlant>::instantiate("plant", false)),
        Box::new(InProcess::<HeliController>::instantiate("control", false)),
    ];
    let e = System::with_units(described, units).err().unwrap();
    assert_eq!(
        e.to_string(),
        "member \"controller\" is given a unit instantiated as \"control\""
    );
}

#[test]
fn models_linked_in_process_without_any_fmu_file_reproduce_the_task_9_2_reference() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let text = std::fs::read_to_string(root.join("scenarios/task9_2_nonlinear.toml")).unwrap();
    let text = text.replace("../dist/", "nowhere/");
    let s = Scenario::from_toml(&text, root.join("scenarios")).unwrap();
    let descriptions = vec![
        in_process::description::<HeliPlant>().unwrap(),
        in_process::description::<HeliController>().unwrap(),
    ];
    let described = Described::new(s, descriptions).unwrap();
    let run = System::with_units(described, in_process_units())
        .unwrap()
        .run(|_| {})
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("task9_2_nonlinear.csv");
    harness::results::write_csv(&run, &csv).unwrap();
    assert!(
        std::fs::read(&csv).unwrap()
            == std::fs::read(root.join("references/task9_2_nonlinear.csv")).unwrap(),
        "the CSV differs from references/task9_2_nonlinear.csv"
    );
}
