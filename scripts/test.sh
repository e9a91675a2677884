#!/usr/bin/env bash
# Runs every check and test: formatting, clippy, rustdoc, the MSRV and WebAssembly builds, the Rust
# tests (release, and debug for the model and export crates), packaging of the FMUs, and the
# Python tests that load the FMUs in fmpy.
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
# Each step says how long it took (stderr), so that CI's minutes can be accounted for.
timed() {
    local started=$SECONDS
    "$@"
    echo "test.sh: $((SECONDS - started)) s: $*" >&2
}
timed ensure_tools
timed ensure_venv
timed ensure_test_tools
timed ensure_wheelhouse
timed ensure_rust_checks
cd "$ROOT"
timed cargo fmt --all --check
timed cargo clippy --workspace --all-targets --release -- -D warnings
RUSTDOCFLAGS="-D warnings" timed cargo doc --workspace --no-deps --quiet
# The declared minimum supported Rust version builds everything (its own target folder: the
# two compilers' artifacts do not mix).
CARGO_TARGET_DIR="$ROOT/target/msrv" timed cargo "+$MSRV" check --workspace --all-targets --quiet
# The model crates, the export layer's safe core, the master without its FMU loader and the lab
# without its server know no C: the static lab's module (heli dist builds it) has them all in
# WebAssembly, linted here as built.
timed cargo clippy --release --target wasm32-unknown-unknown -p heli-lab-web --quiet -- -D warnings
timed cargo test --workspace --release
# Debug assertions run in the model and export crates.
timed cargo test -p fmi-model -p fmi-export -p heli-plant -p heli-controller -p heli-signal
timed cargo run --release -q -p heli -- dist
# heli for Windows, which tests/test_windows.py runs under Wine.
timed cargo clippy --release -q --target x86_64-pc-windows-gnu -p heli -- -D warnings
timed cargo zigbuild --release -q --target x86_64-pc-windows-gnu -p heli
# release/ for Linux (x86_64, aarch64) and Windows, whose wheels and archives tests/test_wheel.py
# installs and runs, under qemu-user and Wine; not the Windows wheel, which no test installs (no
# Windows CPython here) and whose build costs CI minutes. scripts/release.sh without arguments
# builds all five platforms' everything, macOS's too.
HELI_RELEASE_NO_WHEEL=x86_64-windows timed bash scripts/release.sh x86_64-linux aarch64-linux x86_64-windows
timed ensure_python_package
timed "$PYTHON" -m pytest tests -q --durations=12
