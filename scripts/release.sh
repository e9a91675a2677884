#!/usr/bin/env bash
# Writes release/: what a user installs without building.
# - HeliPlant.fmu, HeliController.fmu, HeliSignal.fmu: every platform's binaries (heli dist).
# - heli-VERSION-PLATFORM.tar.gz (a .zip for Windows): the heli program with the FMUs in dist/
#   and the shipped scenarios beside it, so that `heli run scenarios/task9_2_nonlinear.toml` and
#   `heli lab` (and `heli lab --static`, from dist/heli_lab.wasm) work in the unpacked folder.
# - heli-lab-static-VERSION.zip: the static lab (`heli lab --static`), for any plain web server.
# - heli-VERSION-*.whl: the Python package (abi3: one wheel per platform for every CPython from
#   3.9), carrying the FMUs, the scenarios and its platform's heli as the `heli` command.
# - SHA256SUMS.
# Usage: bash scripts/release.sh [PLATFORM...], PLATFORM among x86_64-linux aarch64-linux
# x86_64-windows x86_64-darwin aarch64-darwin (FMI 3.0's platform tuples; default: all five).
# release/ is replaced only when everything is built and checked. HELI_RELEASE_NO_WHEEL="P ..."
# leaves those platforms' wheels out (scripts/test.sh: a partial release/ for the tests).
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ensure_tools
ensure_venv
cd "$ROOT"

all=(x86_64-linux aarch64-linux x86_64-windows x86_64-darwin aarch64-darwin)
platforms=("$@")
[ ${#platforms[@]} -gt 0 ] || platforms=("${all[@]}")
version=$(sed -n 's/^version = "\(.*\)"$/\1/p' Cargo.toml | head -1)
work=$(mktemp -d "${TMPDIR:-/tmp}/heli-release-XXXXXX")
data="$ROOT/python/heli/_data"
trap 'rm -rf "$work" "$data"' EXIT

# PLATFORM -> the Rust target heli is built for (glibc 2.17 on Linux, as the FMUs).
rust_target() {
    case $1 in
    x86_64-linux) echo x86_64-unknown-linux-gnu.2.17 ;;
    aarch64-linux) echo aarch64-unknown-linux-gnu.2.17 ;;
    x86_64-windows) echo x86_64-pc-windows-gnu ;;
    x86_64-darwin) echo x86_64-apple-darwin ;;
    aarch64-darwin) echo aarch64-apple-darwin ;;
    *)
        echo "release: unknown platform '$1' (one of: ${all[*]})" >&2
        return 1
        ;;
    esac
}
for p in "${platforms[@]}"; do rust_target "$p" >/dev/null; done

# heli dist's stubs of macOS's system libraries (an SDK without Xcode's).
DARWIN_SDK="$ROOT/target/darwin-sdk/MacOSX.sdk"
# macOS without Xcode: LLVM's ld64 (rust-lld) against the stubs, as the FMUs are linked; unused
# libraries are dropped from the program.
darwin_env() {
    local variable
    variable=$(echo "$1" | tr '[:lower:]-' '[:upper:]_')
    export "CARGO_TARGET_${variable}_LINKER=rust-lld"
    export "CARGO_TARGET_${variable}_RUSTFLAGS=-C linker-flavor=ld64.lld -C link-arg=-dead_strip_dylibs"
    export SDKROOT="$DARWIN_SDK"
    darwin_deployment "$1"
}
# The C of fmi-sys for the same macOS as Rust's code (zig's default is newer).
darwin_deployment() {
    case $1 in
    x86_64-*) export MACOSX_DEPLOYMENT_TARGET=10.12 ;;
    *) export MACOSX_DEPLOYMENT_TARGET=11.0 ;;
    esac
}

zig=$("$TOOLS/bin/python" -c 'import os, ziglang; print(os.path.join(os.path.dirname(ziglang.__file__), "zig"))')
cargo build --release -q -p heli
target/release/heli dist --out "$work/dist"
mkdir -p "$work/release"
cp "$work"/dist/*.fmu "$work/release/"
# The static lab: the page with the simulation in the browser, for any plain web server.
target/release/heli lab --static "$work/static/heli-lab-static-$version" --dist "$work/dist" >/dev/null 2>&1
(cd "$work/static" && "$PYTHON" -m zipfile -c "$work/release/heli-lab-static-$version.zip" "heli-lab-static-$version")

for p in "${platforms[@]}"; do
    target=$(rust_target "$p")
    triple=${target%.2.17}
    echo "release: $p" >&2
    (
        case $p in *-darwin) darwin_env "$triple" ;; esac
        cargo zigbuild --release -q --target "$target" -p heli
    )
    exe=heli
    [ "$p" = x86_64-windows ] && exe=heli.exe
    program="target/$triple/release/$exe"
    "$PYTHON" "$ROOT/scripts/release_check.py" binary "$p" "$program"

    # The archive: heli-VERSION-PLATFORM/{heli, dist/, scenarios/, README.md, LICENSE}.
    name="heli-$version-$p"
    folder="$work/archive/$name"
    mkdir -p "$folder"
    cp "$program" README.md LICENSE "$folder/"
    cp -r "$work/dist" scenarios "$folder/"
    if [ "$p" = x86_64-windows ]; then
        (cd "$work/archive" && "$PYTHON" -m zipfile -c "$work/release/$name.zip" "$name")
    else
        tar -C "$work/archive" -czf "$work/release/$name.tar.gz" "$name"
    fi
    rm -rf "$work/archive"
    [[ " ${HELI_RELEASE_NO_WHEEL:-} " == *" $p "* ]] && continue

    # The wheel: python/heli with _data/{bin,dist,scenarios} (gitignored; included by
    # pyproject.toml's [tool.maturin] include).
    rm -rf "$data"
    mkdir -p "$data/bin"
    cp "$program" "$data/bin/"
    cp -r "$work/dist" scenarios "$data/"
    wheel=(--target "$triple")
    case $p in
    *-linux) wheel+=(--zig --compatibility manylinux2014) ;;
    *-darwin) wheel+=(--zig) ;;
    # maturin --zig exports PyInit_heli._native on Windows; mingw-w64 links it right.
    x86_64-windows) ;;
    esac
    (
        # maturin links with zig cc (it passes cc's -Wl, arguments), given the libiconv stub.
        case $p in *-darwin) darwin_deployment "$triple" && export \
            "CARGO_TARGET_$(echo "$triple" | tr '[:lower:]-' '[:upper:]_')_RUSTFLAGS=-C link-arg=-L$DARWIN_SDK/usr/lib" ;;
        esac
        # maturin's zig is found as cargo-zigbuild's is: the venv's python3 has no ziglang.
        export CARGO_ZIGBUILD_ZIG_PATH="$zig"
        VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" "$VENV/bin/maturin" build --release -q \
            -m python/Cargo.toml "${wheel[@]}" --out "$work/wheels/$p"
    )
    "$PYTHON" "$ROOT/scripts/release_check.py" wheel "$p" "$work"/wheels/"$p"/*.whl
    mv "$work"/wheels/"$p"/*.whl "$work/release/"
done

(cd "$work/release" && sha256sum -- * >SHA256SUMS)
rm -rf release
mv "$work/release" release
ls -l release >&2
