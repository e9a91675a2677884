#!/usr/bin/env bash
# The main job: builds and packs the FMUs into dist/, then runs the lab's Task 3 open-loop
# experiment on HeliPlant.fmu, writing out/task3_open_loop.csv and printing a summary.
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$ROOT"
cargo run --release -q -p harness -- dist
"$PYTHON" examples/task3_open_loop.py dist/HeliPlant.fmu out/task3_open_loop.csv
