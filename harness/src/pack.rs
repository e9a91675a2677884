//! Packing FMUs made with `fmi2-export`: build their crates with cargo, then zip each crate's
//! modelDescription.xml, documentation and shared library into `<out>/<modelIdentifier>.fmu`.
use anyhow::anyhow;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU made with `fmi2-export`: the crate of its shared library, that library's file name,
/// and the binary that writes its modelDescription.xml and documentation.
pub struct FmuCrate {
    pub package: &'static str,
    pub library: &'static str,
    /// The package of the describe binary (the model's crate).
    pub describe_package: &'static str,
    pub describe: &'static str,
    pub model_identifier: &'static str,
}

fn run(cmd: &mut Command) -> anyhow::Result<()> {
    let status = cmd
        .status()
        .map_err(|e| anyhow!("cannot run {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(anyhow!("{cmd:?} failed with {status}"))
    }
}

/// How the linux64 binaries are built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Linux64 {
    /// With this machine's toolchain and glibc.
    Host,
    /// Against glibc 2.17 (the manylinux2014 floor: RHEL 7, Ubuntu 16.04 and later), linked by
    /// zig through cargo-zigbuild; the win64 binaries are then built too.
    Glibc217,
}

/// The Rust target that cargo-zigbuild links against glibc 2.17.
pub const GLIBC_217_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// The Rust target of the win64 binaries (linked by zig; mingw-w64's dlltool is needed).
pub const WIN64_TARGET: &str = "x86_64-pc-windows-gnu";

/// Builds `fmus` of the workspace at `root` in release mode and writes `<out>/<id>.fmu` for
/// each; returns their paths.
pub fn build_and_pack(
    root: &Path,
    fmus: &[FmuCrate],
    out: &Path,
    linux64: Linux64,
) -> anyhow::Result<Vec<PathBuf>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let packages = |cmd: &mut Command, libraries: bool, describes: bool| {
        for f in fmus {
            if libraries {
                cmd.args(["-p", f.package]);
            }
            if describes && (f.describe_package != f.package || !libraries) {
                cmd.args(["-p", f.describe_package]);
            }
        }
    };
    let mut build = Command::new(&cargo);
    build
        .current_dir(root)
        .args(["build", "--release", "--quiet"]);
    packages(&mut build, linux64 == Linux64::Host, true);
    run(&mut build)?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let release = target.join("release");
    let libraries = match linux64 {
        Linux64::Host => release.clone(),
        Linux64::Glibc217 => {
            let mut zig = Command::new(&cargo);
            zig.current_dir(root).args([
                "zigbuild",
                "--release",
                "--quiet",
                "--target",
                GLIBC_217_TARGET,
            ]);
            packages(&mut zig, true, false);
            run(&mut zig).map_err(|e| {
                anyhow!(
                    "{e}\nheli dist builds the linux64 binaries against glibc 2.17 with \
                     cargo-zigbuild and ziglang (scripts/setup.sh installs them: \
                     pip install ziglang==0.15.2 cargo-zigbuild==0.20.1); \
                     heli dist --host-only builds them with this machine's toolchain"
                )
            })?;
            target.join("x86_64-unknown-linux-gnu").join("release")
        }
    };
    // With the cross builds, win64 too.
    let win64 = if linux64 == Linux64::Glibc217 {
        let mut zig = Command::new(&cargo);
        zig.current_dir(root)
            .args(["zigbuild", "--release", "--quiet", "--target", WIN64_TARGET]);
        packages(&mut zig, true, false);
        run(&mut zig).map_err(|e| {
            anyhow!(
                "{e}\nheli dist builds the win64 binaries with zig for {WIN64_TARGET} \
                 (scripts/setup.sh installs the target with rustup and Debian's \
                 binutils-mingw-w64-x86-64 for dlltool); heli dist --host-only skips them"
            )
        })?;
        Some(target.join(WIN64_TARGET).join("release"))
    } else {
        None
    };
    fs::create_dir_all(out).map_err(|e| anyhow!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for f in fmus {
        let staging = out.join(format!(".{}", f.model_identifier));
        let _ = fs::remove_dir_all(&staging);
        run(Command::new(release.join(f.describe)).arg(&staging))?;
        let bin = staging.join("binaries").join("linux64");
        fs::create_dir_all(&bin).map_err(anyhow::Error::from)?;
        fs::copy(
            libraries.join(f.library),
            bin.join(format!("{}.so", f.model_identifier)),
        )
        .map_err(|e| anyhow!("cannot copy {}: {e}", f.library))?;
        if let Some(dir) = &win64 {
            let dll = f
                .library
                .trim_start_matches("lib")
                .trim_end_matches(".so")
                .to_string()
                + ".dll";
            let bin = staging.join("binaries").join("win64");
            fs::create_dir_all(&bin).map_err(anyhow::Error::from)?;
            fs::copy(
                dir.join(&dll),
                bin.join(format!("{}.dll", f.model_identifier)),
            )
            .map_err(|e| anyhow!("cannot copy {dll}: {e}"))?;
        }
        let fmu = out.join(format!("{}.fmu", f.model_identifier));
        zip_folder(&staging, &fmu)?;
        fs::remove_dir_all(&staging).map_err(anyhow::Error::from)?;
        written.push(fmu);
    }
    Ok(written)
}
/// Packs the files below `dir` into the zip archive `to`, with '/' separators, sorted.
pub fn zip_folder(dir: &Path, to: &Path) -> anyhow::Result<()> {
    let mut files = Vec::new();
    collect(dir, dir, &mut files)?;
    files.sort();
    let file = fs::File::create(to).map_err(|e| anyhow!("cannot create {}: {e}", to.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, path) in files {
        zip.start_file(name, options).map_err(anyhow::Error::from)?;
        let bytes = fs::read(&path).map_err(anyhow::Error::from)?;
        zip.write_all(&bytes).map_err(anyhow::Error::from)?;
    }
    zip.finish().map_err(anyhow::Error::from)?;
    Ok(())
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) -> anyhow::Result<()> {
    for entry in fs::read_dir(dir).map_err(anyhow::Error::from)? {
        let path = entry.map_err(anyhow::Error::from)?.path();
        if path.is_dir() {
            collect(root, &path, out)?;
        } else {
            let rel = path.strip_prefix(root).expect("below root");
            let name = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect::<Vec<_>>()
                .join("/");
            out.push((name, path));
        }
    }
    Ok(())
}
