//! Scenarios run with the lab's models linked in, for where there are no FMU files (the
//! static lab in a browser): each `[[fmu]]` named HeliPlant.fmu, HeliController.fmu or
//! HeliSignal.fmu is that model, driven by the harness's master through the same FMI
//! functions as the loaded FMU, so the run is `heli run`'s.
use anyhow::anyhow;
use harness::described::{Described, Tables};
use harness::description::Description;
use harness::in_process::{self, InProcess};
use harness::master::System;
use harness::scenario::Scenario;
use harness::unit::Unit;

/// The models that can be linked in, by the file name of their FMU.
const MODELS: [&str; 3] = ["HeliPlant", "HeliController", "HeliSignal"];

/// The description and a new instance called `name` of the model of the FMU file `stem`.
fn model(stem: &str, name: &str) -> Option<(Description, Box<dyn Unit>)> {
    fn of<M: fmi_export::Model>(name: &str) -> Option<(Description, Box<dyn Unit>)> {
        let description = in_process::description::<M>().ok()?;
        Some((
            description,
            Box::new(InProcess::<M>::instantiate(name, false)),
        ))
    }
    match stem {
        "HeliPlant" => of::<heli_plant::HeliPlant>(name),
        "HeliController" => of::<heli_controller::HeliController>(name),
        "HeliSignal" => of::<heli_signal::HeliSignal>(name),
        _ => None,
    }
}

/// The system of `scenario` with every member linked in, its signal tables from `tables`.
pub fn system(scenario: Scenario, tables: &Tables) -> anyhow::Result<System> {
    let mut descriptions = Vec::new();
    let mut units = Vec::new();
    for spec in &scenario.fmus {
        let stem = spec.path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let (d, u) = model(stem, &spec.name).ok_or_else(|| {
            anyhow!(
                "[[fmu]] \"{}\": path = \"{}\": this lab links in {} only",
                spec.name,
                spec.path.display(),
                MODELS.map(|m| format!("{m}.fmu")).join(", ")
            )
        })?;
        descriptions.push(d);
        units.push(u);
    }
    System::with_units(
        Described::with_tables(scenario, descriptions, tables)?,
        units,
    )
}

/// What a run gives: `heli run`'s CSV, and the lab's record when the scenario asks for one.
#[derive(Debug, serde::Serialize)]
pub struct Outcome {
    pub csv: String,
    /// The `[lab_record]`'s file name and text.
    pub lab_record: Option<(String, String)>,
}

/// Runs the scenario `toml` as `heli run` does, its signal tables given as text by file name
/// (there are no files here).
pub fn run(toml: &str, tables: &Tables) -> anyhow::Result<Outcome> {
    let scenario = Scenario::from_toml(toml, std::path::PathBuf::new())?;
    let lab_record = scenario.lab_record.clone();
    let run = system(scenario, tables)?.run(|_| {})?;
    if let Some(m) = run.end.message().filter(|_| !run.end.is_complete()) {
        return Err(anyhow!("the run ended early: {m}"));
    }
    let mut csv = Vec::new();
    harness::results::csv_to(&run, &mut csv)?;
    let lab_record = match lab_record {
        Some(spec) => {
            let mut text = Vec::new();
            harness::results::lab_record_to(&run, &spec, &mut text)?;
            Some((spec.path.display().to_string(), String::from_utf8(text)?))
        }
        None => None,
    };
    Ok(Outcome {
        csv: String::from_utf8(csv)?,
        lab_record,
    })
}
