//! What the CLI's tests share: the test FMU, stub FMUs whose functions crash or hang, heli.
#![allow(dead_code)] // each test file uses its part

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Gain.fmu (harness/test-fmu), built and packed once.
pub fn gain_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let gain = heli_dist::FmuCrate {
            package: "test-fmu-gain",
            library: "test_fmu_gain",
            describe_package: "test-fmu-gain",
            describe: "test-fmu-gain-describe",
            model_identifier: "Gain",
            fmi3: false,
        };
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let out = root.join("target").join("test-fmus-cli");
        heli_dist::build_and_pack(root, &[gain], &out, heli_dist::Platforms::Host)
            .expect("builds Gain.fmu")
            .remove(0)
    })
    .clone()
}

pub fn heli(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_heli"))
        .args(args)
        .output()
        .expect("runs heli");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Gain.fmu with its binary replaced by a C stub whose fmi2DoStep runs `do_step` (every other
/// function a master calls succeeds), at `to`.
pub fn stub_fmu(dir: &Path, to: &Path, do_step: &str) {
    let code = format!("int fmi2DoStep(void) {{ {do_step} return 0; }}\n");
    stub_fmu_with(dir, to, &["fmi2DoStep"], &code);
}

/// Gain.fmu with its binary replaced by a C stub: `code` defines the functions `own`, every
/// other function a master calls succeeds and does nothing.
pub fn stub_fmu_with(dir: &Path, to: &Path, own: &[&str], code: &str) {
    let c = dir.join("stub.c");
    let mut src = String::from(
        "#include <stddef.h>\n#include <stdint.h>\n\
         const char* fmi2GetVersion(void) { return \"2.0\"; }\n\
         void* fmi2Instantiate(void) { return (void*)(intptr_t)1; }\n\
         void fmi2FreeInstance(void* c) { (void)c; }\n",
    );
    let defined = ["fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"];
    for f in harness::fmu::required_functions().filter(|f| !defined.contains(f) && !own.contains(f))
    {
        src += &format!("int {f}(void) {{ return 0; }}\n");
    }
    src += code;
    std::fs::write(&c, src).unwrap();
    let so = dir.join("stub.so");
    let built = Command::new("cc")
        .args(["-shared", "-fPIC", "-O0", "-o"])
        .arg(&so)
        .arg(&c)
        .status()
        .unwrap();
    assert!(built.success());
    let lib = std::fs::read(&so).unwrap();
    gain_rewritten(to, |name, bytes| {
        if name == "binaries/linux64/Gain.so" {
            lib.clone()
        } else {
            bytes
        }
    });
}

/// A copy of Gain.fmu at `to`, each entry's bytes as `edit` gives them (name, bytes).
pub fn gain_rewritten(to: &Path, edit: impl Fn(&str, Vec<u8>) -> Vec<u8>) {
    use std::io::{Read, Write};
    let mut src = zip::ZipArchive::new(std::fs::File::open(gain_fmu()).unwrap()).unwrap();
    let mut w = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for i in 0..src.len() {
        let mut e = src.by_index(i).unwrap();
        let name = e.name().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        let bytes = edit(&name, bytes);
        w.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(&bytes).unwrap();
    }
    w.finish().unwrap();
}
