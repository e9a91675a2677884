//! Writes HeliPlant's modelDescription.xml and documentation/index.html into the folder given
//! as the first argument; `heli dist` packs them with the shared library into HeliPlant.fmu.

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: heli-plant-describe <folder> [generationDateAndTime]");
        std::process::exit(2);
    };
    let date = std::env::args()
        .nth(2)
        .unwrap_or_else(fmi2_export::docs::utc_now);
    let template = include_str!("../../doc/index.html");
    if let Err(e) =
        fmi2_export::docs::write_fmu_files::<heli_plant::HeliPlant>(dir.as_ref(), template, &date)
    {
        eprintln!("heli-plant-describe: cannot write the FMU files into {dir}: {e}");
        std::process::exit(1);
    }
}
