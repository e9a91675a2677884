#!/usr/bin/env bash
# The main job: builds and packs the FMUs into dist/, then runs the lab's Task 9.2 closed loop
# (the controllers on the nonlinear helicopter from phi_H(0) = 10 deg) with the harness,
# writing out/task9_2_nonlinear.csv, .svg and .summary.txt.
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ensure_tools
cd "$ROOT"
cargo run --release -q -p heli -- dist
./target/release/heli run scenarios/task9_2_nonlinear.toml --out out
