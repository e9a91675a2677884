#!/usr/bin/env bash
# Random FMI call sequences against the FMUs (fmi_export::fuzz): CALLS calls each (default
# 10^6; the test suite runs 3*10^5), printing the calls per status. Fails on a broken promise.
#   bash scripts/fuzz.sh [CALLS]
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$ROOT"
HELI_FUZZ_CALLS="${1:-1000000}" cargo test --release -q -p heli-plant -p heli-controller -p heli-signal \
    --test fuzz -- --nocapture 2>&1 | grep -E "Report|test result|panicked|error"
