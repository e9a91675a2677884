#!/usr/bin/env bash
# Runs every check and test: formatting, clippy, the Rust tests, packaging of the FMUs, and the
# Python tests that load the FMUs in fmpy.
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ensure_tools
ensure_venv
ensure_test_tools
cd "$ROOT"
cargo fmt --all --check
cargo clippy --workspace --all-targets --release -- -D warnings
cargo test --workspace --release
cargo run --release -q -p heli -- dist
ensure_python_package
"$PYTHON" -m pytest tests -q
