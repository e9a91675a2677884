//! Writes Gain's modelDescription.xml and documentation into the folder given as argument.

fn main() -> std::process::ExitCode {
    fmi_export::docs::describe_main::<test_fmu_gain::Gain>(
        "<html><body><h1>{{identifier}}</h1><p>A test FMU of the harness.</p>{{variables}}</body></html>",
    )
}
