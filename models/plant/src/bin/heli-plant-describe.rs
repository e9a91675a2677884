//! Writes HeliPlant's modelDescription.xml and documentation/index.html into the folder given
//! as the first argument; `heli dist` packs them with the shared library into HeliPlant.fmu.

fn main() -> std::process::ExitCode {
    fmi_model::docs::describe_main::<heli_plant::HeliPlant>(include_str!("../../doc/index.html"))
}
