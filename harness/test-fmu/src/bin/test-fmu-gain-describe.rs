//! Writes Gain's modelDescription.xml and documentation into the folder given as argument.

fn main() {
    let dir = std::env::args()
        .nth(1)
        .expect("usage: test-fmu-gain-describe <folder>");
    let page = "<html><body><h1>{{identifier}}</h1><p>A test FMU of the harness.</p>{{variables}}</body></html>";
    fmi2_export::docs::write_fmu_files::<test_fmu_gain::Gain>(
        dir.as_ref(),
        page,
        &fmi2_export::docs::utc_now(),
    )
    .expect("writes the FMU files");
}
