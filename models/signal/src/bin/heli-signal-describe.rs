//! Writes HeliSignal's modelDescription.xml and documentation/index.html into the folder given
//! as the first argument; `heli dist` packs them with the shared library into HeliSignal.fmu.

fn main() -> std::process::ExitCode {
    fmi_model::docs::describe_main::<heli_signal::HeliSignal>(include_str!("../../doc/index.html"))
}
