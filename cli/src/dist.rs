//! `heli dist`: builds this repository's FMUs and packs each into `<out>/<modelIdentifier>.fmu`.

use harness::pack::{self, FmuCrate, Platforms};
use std::path::{Path, PathBuf};

/// The FMUs this repository ships: each a thin cdylib crate under `fmus/` over its model crate
/// under `models/`, whose describe binary writes modelDescription.xml and the documentation.
pub const FMUS: &[FmuCrate] = &[
    FmuCrate {
        package: "heli-plant-fmu",
        library: "heli_plant_fmu",
        describe_package: "heli-plant",
        describe: "heli-plant-describe",
        model_identifier: "HeliPlant",
    },
    FmuCrate {
        package: "heli-controller-fmu",
        library: "heli_controller_fmu",
        describe_package: "heli-controller",
        describe: "heli-controller-describe",
        model_identifier: "HeliController",
    },
    FmuCrate {
        package: "heli-signal-fmu",
        library: "heli_signal_fmu",
        describe_package: "heli-signal",
        describe: "heli-signal-describe",
        model_identifier: "HeliSignal",
    },
];

/// Builds the FMU crates in release mode and writes `<out>/<id>.fmu`: the linux64 binaries
/// against glibc 2.17, or with `host_only` with this machine's toolchain.
pub fn dist(out: &Path, host_only: bool) -> anyhow::Result<Vec<PathBuf>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ has a parent: the workspace");
    let platforms = if host_only {
        Platforms::Host
    } else {
        Platforms::All
    };
    pack::build_and_pack(root, FMUS, out, platforms)
}
