//! `heli dist`: builds this repository's FMUs and packs each into `<out>/<modelIdentifier>.fmu`,
//! and the static lab's WebAssembly module into `<out>/heli_lab.wasm`.

use heli_dist::{self, Platforms};
use std::path::{Path, PathBuf};

/// Builds the FMU crates in release mode and writes `<out>/<id>.fmu`: the linux64 binaries
/// against glibc 2.17, or with `host_only` with this machine's toolchain; and
/// `<out>/heli_lab.wasm`.
pub fn dist(out: &Path, host_only: bool) -> anyhow::Result<Vec<PathBuf>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("cli/ has a parent: the workspace");
    let platforms = if host_only {
        Platforms::Host
    } else {
        Platforms::All
    };
    let mut written = heli_dist::build_and_pack(root, heli_dist::REPOSITORY_FMUS, out, platforms)?;
    written.push(heli_dist::build_lab_wasm(root, out)?);
    Ok(written)
}
