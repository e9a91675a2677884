//! Scenarios run with the lab's models linked in, for where there are no FMU files (the
//! static lab in a browser): each `[[fmu]]` named HeliPlant.fmu, HeliController.fmu or
//! HeliSignal.fmu is that model, driven by the harness's master through the same FMI
//! functions as the loaded FMU, so the run is `heli run`'s.
use anyhow::anyhow;
use harness::described::Described;
use harness::description::Description;
use harness::in_process::{self, InProcess};
use harness::master::System;
use harness::results::Run;
use harness::scenario::Scenario;
use harness::unit::Unit;

/// The models that can be linked in, by the file name of their FMU.
const MODELS: [&str; 3] = ["HeliPlant", "HeliController", "HeliSignal"];

/// The description and a new instance called `name` of the model of the FMU file `stem`.
fn model(stem: &str, name: &str) -> Option<(Description, Box<dyn Unit>)> {
    fn of<M: fmi2_export::Model>(name: &str) -> Option<(Description, Box<dyn Unit>)> {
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

/// The system of `scenario` with every member linked in.
pub fn system(scenario: Scenario) -> anyhow::Result<System> {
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
    System::with_units(Described::new(scenario, descriptions)?, units)
}

/// Runs the scenario `toml` (as `heli run` does, without its files: no table inputs).
pub fn run(toml: &str) -> anyhow::Result<Run> {
    let scenario = Scenario::from_toml(toml, std::path::PathBuf::new())?;
    let run = system(scenario)?.run(|_| {})?;
    match run.end.message() {
        Some(m) if !run.end.is_complete() => Err(anyhow!("the run ended early: {m}")),
        _ => Ok(run),
    }
}

/// [`run`]'s result as `heli run`'s CSV.
pub fn run_csv(toml: &str) -> anyhow::Result<String> {
    let run = run(toml)?;
    let mut out = Vec::new();
    harness::results::csv_to(&run, &mut out)?;
    Ok(String::from_utf8(out)?)
}
