//! Packing FMUs made with `fmi-export`: build their crates with cargo (cross-built for every
//! platform with cargo-zigbuild), then zip each crate's
//! modelDescription.xml, documentation and shared libraries into `<out>/<modelIdentifier>.fmu`.
//! The repository's own FMUs are [`REPOSITORY_FMUS`]; the harness, which imports any FMU,
//! knows none of this.

#![forbid(unsafe_code)]

use anyhow::anyhow;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU made with `fmi-export`: the crate of its shared library, that library's name as
/// cargo writes it (`heli_plant_fmu` for `libheli_plant_fmu.so`, `heli_plant_fmu.dll`), and the
/// binary that writes its modelDescription.xml and documentation.
#[derive(Debug, Clone, Copy)]
pub struct FmuCrate {
    pub package: &'static str,
    pub library: &'static str,
    /// The package of the describe binary (the model's crate).
    pub describe_package: &'static str,
    pub describe: &'static str,
    pub model_identifier: &'static str,
    /// The library exports FMI 3.0 too (`export_fmi3!`): an FMI 3.0 FMU is packed beside.
    pub fmi3: bool,
}

/// The FMUs this repository ships: each a thin cdylib crate under `fmus/` over its model crate
/// under `models/`, whose describe binary writes modelDescription.xml and the documentation.
pub const REPOSITORY_FMUS: &[FmuCrate] = &[
    FmuCrate {
        package: "heli-plant-fmu",
        library: "heli_plant_fmu",
        describe_package: "heli-plant",
        describe: "heli-plant-describe",
        model_identifier: "HeliPlant",
        fmi3: true,
    },
    FmuCrate {
        package: "heli-controller-fmu",
        library: "heli_controller_fmu",
        describe_package: "heli-controller",
        describe: "heli-controller-describe",
        model_identifier: "HeliController",
        fmi3: true,
    },
    FmuCrate {
        package: "heli-signal-fmu",
        library: "heli_signal_fmu",
        describe_package: "heli-signal",
        describe: "heli-signal-describe",
        model_identifier: "HeliSignal",
        fmi3: true,
    },
];

/// The repository's FMU whose modelIdentifier is `id`.
pub fn repository_fmu(id: &str) -> Option<&'static FmuCrate> {
    REPOSITORY_FMUS.iter().find(|f| f.model_identifier == id)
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

/// The static lab's WebAssembly module as it goes beside the FMUs (`heli lab --static` finds it
/// there).
pub const LAB_WASM: &str = "heli_lab.wasm";

/// Builds the static lab's WebAssembly module (the `heli-lab-web` crate, for
/// wasm32-unknown-unknown) of the workspace at `root` and writes `<out>/heli_lab.wasm`.
pub fn build_lab_wasm(root: &Path, out: &Path) -> anyhow::Result<PathBuf> {
    const TARGET: &str = "wasm32-unknown-unknown";
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    run(Command::new(&cargo).current_dir(root).args([
        "build",
        "--release",
        "--quiet",
        "--target",
        TARGET,
        "-p",
        "heli-lab-web",
    ]))
    .map_err(|e| {
        anyhow!("{e}\nthe static lab needs the Rust target: rustup target add {TARGET}")
    })?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let built = target
        .join(TARGET)
        .join("release")
        .join("heli_lab_web.wasm");
    fs::create_dir_all(out).map_err(|e| anyhow!("cannot make {}: {e}", out.display()))?;
    let to = out.join(LAB_WASM);
    let partial = out.join(format!(".{LAB_WASM}.partial"));
    fs::copy(&built, &partial)
        .and_then(|_| fs::rename(&partial, &to))
        .map_err(|e| {
            let _ = fs::remove_file(&partial);
            anyhow!("cannot copy {} to {}: {e}", built.display(), to.display())
        })?;
    Ok(to)
}

/// Which binaries `build_and_pack` puts in the FMUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Platforms {
    /// linux64 only, with this machine's toolchain and glibc.
    Host,
    /// The folders of FMI 2.0.4 (section 2.3): linux64, win64 and darwin64 for x86-64 (darwin64
    /// universal, see [`DARWIN_TARGETS`]), and by their FMI 3.0 platform tuples aarch64-linux
    /// and aarch64-darwin; the Linux binaries
    /// against glibc 2.17 (the manylinux2014 floor: RHEL 7, Ubuntu 16.04 and later); all
    /// cross-built with zig through cargo-zigbuild.
    All,
}

/// What each platform folder is, for the FMU's documentation.
pub fn platform_text(folder: &str) -> &'static str {
    match folder {
        "linux64" | "x86_64-linux" => "Linux on x86-64, glibc 2.17 and later",
        "aarch64-linux" => "Linux on 64-bit ARM (Raspberry Pi OS 64-bit, ARM servers, Docker on Apple silicon), glibc 2.17 and later",
        "win64" | "x86_64-windows" => "Windows 10 and later on x86-64",
        "x86_64-darwin" => "macOS 10.12 and later on Intel",
        "darwin64" => "macOS 10.12 and later on Intel, and 11 and later on Apple silicon (one universal file, for the importers that look here on any Mac)",
        "aarch64-darwin" => "macOS 11 and later on Apple silicon",
        _ => "",
    }
}

/// How each platform folder is tested here, for the FMU's documentation.
pub fn platform_tested(folder: &str) -> &'static str {
    match folder {
        "linux64" | "x86_64-linux" => "run by every test",
        "aarch64-linux" => "run under qemu-user: Task 3 and the Task 9.2 loop give linux64's results bit for bit",
        "win64" => "run under Wine: every shipped scenario gives linux64's results bit for bit",
        "x86_64-windows" => "run under Wine: the Task 9.2 loop gives linux64's results bit for bit",
        "darwin64" | "x86_64-darwin" | "aarch64-darwin" => "built and checked (architectures, exports, linked libraries, signature), not run: it is built on Linux, with no Mac to run it",
        _ => "",
    }
}

/// Replaces `{{platforms}}` in the staged FMU's documentation/index.html with the list of the
/// platform folders it carries.
fn name_platforms(staging: &Path, platforms: &[&str]) -> anyhow::Result<()> {
    let page = staging.join("documentation").join("index.html");
    let Ok(text) = fs::read_to_string(&page) else {
        return Ok(());
    };
    let list: Vec<String> = platforms
        .iter()
        .map(|p| {
            format!(
                "<li><code>binaries/{p}</code>: {}. Tested: {}.</li>",
                platform_text(p),
                platform_tested(p)
            )
        })
        .collect();
    let text = text.replace(
        "{{platforms}}",
        &format!("<ul>\n{}\n</ul>", list.join("\n")),
    );
    fs::write(&page, text).map_err(|e| anyhow!("cannot write {}: {e}", page.display()))
}

/// The Rust target that cargo-zigbuild links against glibc 2.17.
pub const GLIBC_217_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// The Rust target of the win64 binaries (linked by zig; mingw-w64's dlltool is needed).
pub const WIN64_TARGET: &str = "x86_64-pc-windows-gnu";

/// The Rust target of aarch64-linux, linked against glibc 2.17 as linux64's.
pub const AARCH64_LINUX_TARGET: &str = "aarch64-unknown-linux-gnu.2.17";

/// The Rust targets of macOS: Apple silicon's library goes to aarch64-darwin, the folder FMI
/// 2.0.4 names for it (linked by LLVM's ld64, which signs the arm64 code ad hoc, as Apple
/// silicon requires), and darwin64 holds one universal file of both, because importers of
/// FMI 2.0 such as fmpy load binaries/darwin64 on any Mac (an importer that follows the
/// standard takes the file's x86_64 part there).
pub const DARWIN_TARGETS: [&str; 2] = ["x86_64-apple-darwin", "aarch64-apple-darwin"];

const HOW_TO_INSTALL: &str = "scripts/setup.sh (ensure_tools) installs what the cross builds \
    need: ziglang==0.15.2 and cargo-zigbuild==0.20.1 from PyPI, the rustup targets, Debian's \
    binutils-mingw-w64-x86-64 and llvm; heli dist --host-only builds linux64 with this \
    machine's toolchain only";

/// What an FMI 3.0 FMU's file name adds to its FMI 2.0 twin's: `HeliPlant-fmi3.fmu` beside
/// `HeliPlant.fmu` (FMI 2.0 and 3.0 cannot share one archive; the model's name in a tool is
/// modelName, not the file name).
pub const FMI3_SUFFIX: &str = "-fmi3";

/// A platform's binaries: (FMI 2.0 folder, FMI 3.0 folder, extension, libraries).
type Binaries = (
    Option<&'static str>,
    Option<&'static str>,
    &'static str,
    Vec<PathBuf>,
);

/// Builds `fmus` of the workspace at `root` in release mode and writes `<out>/<id>.fmu` (FMI
/// 2.0) for each, and `<out>/<id>-fmi3.fmu` (FMI 3.0) for each that exports FMI 3.0; returns
/// their paths, the FMI 2.0 ones first, in the order of `fmus`.
pub fn build_and_pack(
    root: &Path,
    fmus: &[FmuCrate],
    out: &Path,
    platforms: Platforms,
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
    packages(&mut build, platforms == Platforms::Host, true);
    run(&mut build)?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let release = target.join("release");
    let zigbuild = |rust_target: &str, configure: &dyn Fn(&mut Command)| {
        let mut zig = Command::new(&cargo);
        zig.current_dir(root)
            .args(["zigbuild", "--release", "--quiet", "--target", rust_target]);
        packages(&mut zig, true, false);
        configure(&mut zig);
        run(&mut zig).map_err(|e| anyhow!("{e}\n{HOW_TO_INSTALL}"))?;
        let folder = rust_target.trim_end_matches(".2.17");
        anyhow::Ok(target.join(folder).join("release"))
    };
    // (FMI 2.0 folder, FMI 3.0 folder, extension, the libraries in the order of `fmus`): one
    // library serves both archives, but for macOS, where FMI 2.0's darwin64 holds a universal
    // file and FMI 3.0's x86_64-darwin the Intel one.
    let mut binaries: Vec<Binaries> = Vec::new();
    let so = |name: &str| format!("lib{name}.so");
    match platforms {
        Platforms::Host => {
            let files = fmus.iter().map(|f| release.join(so(f.library))).collect();
            binaries.push((Some("linux64"), Some("x86_64-linux"), "so", files));
        }
        Platforms::All => {
            let dir = zigbuild(GLIBC_217_TARGET, &|_| {})?;
            let files = fmus.iter().map(|f| dir.join(so(f.library))).collect();
            binaries.push((Some("linux64"), Some("x86_64-linux"), "so", files));

            let dir = zigbuild(AARCH64_LINUX_TARGET, &|_| {})?;
            let files = fmus.iter().map(|f| dir.join(so(f.library))).collect();
            binaries.push((Some("aarch64-linux"), Some("aarch64-linux"), "so", files));

            let dll = |name: &str| format!("{name}.dll");
            let dir = zigbuild(WIN64_TARGET, &|_| {})?;
            let files = fmus.iter().map(|f| dir.join(dll(f.library))).collect();
            binaries.push((Some("win64"), Some("x86_64-windows"), "dll", files));

            let dylib = |name: &str| format!("lib{name}.dylib");
            let sdk = darwin_sdk(&target)?;
            let linker = root.join("fmi-export/link/ld64-fmi.sh");
            let mut slices = Vec::new();
            for rust_target in DARWIN_TARGETS {
                let variable = rust_target.to_uppercase().replace('-', "_");
                let dir = zigbuild(rust_target, &|cmd| {
                    cmd.env(format!("CARGO_TARGET_{variable}_LINKER"), &linker)
                        .env(
                            format!("CARGO_TARGET_{variable}_RUSTFLAGS"),
                            "-C linker-flavor=ld64.lld",
                        )
                        .env("SDKROOT", &sdk);
                })?;
                slices.push(dir);
            }
            let universal = target.join("darwin64");
            fs::create_dir_all(&universal).map_err(anyhow::Error::from)?;
            let mut files = Vec::new();
            for f in fmus {
                let file = universal.join(dylib(f.library));
                let mut lipo = Command::new(llvm_tool("llvm-lipo")?);
                lipo.arg("-create")
                    .args(slices.iter().map(|dir| dir.join(dylib(f.library))))
                    .arg("-output")
                    .arg(&file);
                run(&mut lipo)?;
                files.push(file);
            }
            binaries.push((Some("darwin64"), None, "dylib", files));
            let slice = |i: usize| -> Vec<PathBuf> {
                fmus.iter()
                    .map(|f| slices[i].join(dylib(f.library)))
                    .collect()
            };
            binaries.push((None, Some("x86_64-darwin"), "dylib", slice(0)));
            binaries.push((
                Some("aarch64-darwin"),
                Some("aarch64-darwin"),
                "dylib",
                slice(1),
            ));
        }
    }
    fs::create_dir_all(out).map_err(|e| anyhow!("cannot create {}: {e}", out.display()))?;
    let mut written = Vec::new();
    for fmi3 in [false, true] {
        for (i, f) in fmus.iter().enumerate().filter(|(_, f)| f.fmi3 || !fmi3) {
            let folder_of = |b: &Binaries| if fmi3 { b.1 } else { b.0 };
            let (suffix, describe_args): (&str, &[&str]) = if fmi3 {
                (FMI3_SUFFIX, &["--fmi3"])
            } else {
                ("", &[])
            };
            let staging = out.join(format!(".{}{suffix}", f.model_identifier));
            let _ = fs::remove_dir_all(&staging);
            run(Command::new(release.join(f.describe))
                .args(describe_args)
                .arg(&staging))?;
            let platforms: Vec<&str> = binaries.iter().filter_map(folder_of).collect();
            name_platforms(&staging, &platforms)?;
            for b in &binaries {
                let Some(platform) = folder_of(b) else {
                    continue;
                };
                let bin = staging.join("binaries").join(platform);
                fs::create_dir_all(&bin).map_err(anyhow::Error::from)?;
                let name = format!("{}.{}", f.model_identifier, b.2);
                fs::copy(&b.3[i], bin.join(name))
                    .map_err(|e| anyhow!("cannot copy {}: {e}", b.3[i].display()))?;
            }
            let fmu = out.join(format!("{}{suffix}.fmu", f.model_identifier));
            zip_folder(&staging, &fmu)?;
            fs::remove_dir_all(&staging).map_err(anyhow::Error::from)?;
            written.push(fmu);
        }
    }
    Ok(written)
}

/// The stub of macOS's libiconv, which the libc crate names (`heli` links it; the FMUs do not):
/// its install name and the functions libc declares, for both architectures.
const LIBICONV_TBD: &str = "--- !tapi-tbd
tbd-version: 4
targets: [ x86_64-macos, arm64-macos ]
install-name: '/usr/lib/libiconv.2.dylib'
current-version: 7
compatibility-version: 7
exports:
  - targets: [ x86_64-macos, arm64-macos ]
    symbols: [ _iconv, _iconv_close, _iconv_open ]
...
";

/// A folder for SDKROOT with the stubs of libSystem (and of libc and libm, which rustc also
/// names and which are libSystem on macOS) from zig's, and of libiconv, so that LLVM's ld64
/// links without Xcode.
fn darwin_sdk(target: &Path) -> anyhow::Result<PathBuf> {
    let zig_lib = zig_lib_dir()?;
    let stub = zig_lib.join("libc/darwin/libSystem.tbd");
    let sdk = target.join("darwin-sdk/MacOSX.sdk");
    let lib = sdk.join("usr/lib");
    fs::create_dir_all(&lib).map_err(anyhow::Error::from)?;
    for name in ["libSystem.tbd", "libc.tbd", "libm.tbd"] {
        fs::copy(&stub, lib.join(name))
            .map_err(|e| anyhow!("cannot copy zig's {}: {e}", stub.display()))?;
    }
    fs::write(lib.join("libiconv.tbd"), LIBICONV_TBD).map_err(anyhow::Error::from)?;
    Ok(sdk)
}

/// zig's library folder, from `zig env` (zig on PATH, or PyPI's ziglang as cargo-zigbuild
/// finds it).
fn zig_lib_dir() -> anyhow::Result<PathBuf> {
    let attempts: [(&str, &[&str]); 3] = [
        ("zig", &["env"]),
        ("python-zig", &["env"]),
        ("python3", &["-m", "ziglang", "env"]),
    ];
    for (program, args) in attempts {
        let Ok(output) = Command::new(program).args(args).output() else {
            continue;
        };
        let text = String::from_utf8_lossy(&output.stdout);
        // zig 0.15 writes ZON (`.lib_dir = "...",`), older ones JSON (`"lib_dir": "...",`).
        for line in text.lines() {
            let line = line.trim();
            for key in [".lib_dir = \"", "\"lib_dir\": \""] {
                if let Some(rest) = line.strip_prefix(key) {
                    if let Some(dir) = rest.strip_suffix("\",") {
                        return Ok(PathBuf::from(dir));
                    }
                }
            }
        }
    }
    Err(anyhow!(
        "cannot find zig's library folder with `zig env`\n{HOW_TO_INSTALL}"
    ))
}

/// How an FMU's entry is packed: its binaries stored, the rest deflated. An importer extracts
/// one platform's library at every start; stored, that is a copy instead of inflating it
/// (2 ms of the 13 ms of `heli run`'s Task 9.2 per FMU here), for 1.9 MB more per FMU of our
/// three platforms. FMI 2.0 allows both methods.
pub fn compression_of(name: &str) -> zip::CompressionMethod {
    if name.starts_with("binaries/") {
        zip::CompressionMethod::Stored
    } else {
        zip::CompressionMethod::Deflated
    }
}

/// Packs the files below `dir` into the zip archive `to`, with '/' separators, sorted, each
/// as [`compression_of`] says.
pub fn zip_folder(dir: &Path, to: &Path) -> anyhow::Result<()> {
    let mut files = Vec::new();
    collect(dir, dir, &mut files)?;
    files.sort();
    let file = fs::File::create(to).map_err(|e| anyhow!("cannot create {}: {e}", to.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, path) in files {
        let options =
            zip::write::SimpleFileOptions::default().compression_method(compression_of(&name));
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

/// An LLVM tool: on PATH, or Debian's `/usr/lib/llvm-<version>/bin`.
pub fn llvm_tool(name: &str) -> anyhow::Result<PathBuf> {
    if Command::new(name).arg("--version").output().is_ok() {
        return Ok(PathBuf::from(name));
    }
    let mut found: Vec<PathBuf> = fs::read_dir("/usr/lib")
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .map(|e| e.path().join("bin").join(name))
        .filter(|p| p.is_file())
        .collect();
    found.sort();
    found
        .pop()
        .ok_or_else(|| anyhow!("cannot find {name}\n{HOW_TO_INSTALL}"))
}
