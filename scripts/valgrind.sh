#!/usr/bin/env bash
# valgrind memcheck on the Task 9.2 closed loop (heli run: extraction, loading, both FMUs,
# results), with the FMI 2.0 FMUs and with the FMI 3.0 ones, and on the fuzzers of both
# standards against the FMUs (model exchange included) (CALLS calls each, default 20000).
# Exits 1 on any memcheck error or definitely lost byte.
#   bash scripts/valgrind.sh [CALLS]
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ensure_tools
cd "$ROOT"
if ! command -v valgrind >/dev/null 2>&1; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
fi
cargo run --release -q -p heli -- dist >/dev/null
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
memcheck=(valgrind --quiet --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite
          --show-leak-kinds=definite)
echo "memcheck: heli run scenarios/task9_2_nonlinear.toml"
"${memcheck[@]}" ./target/release/heli run --quiet --out "$out" scenarios/task9_2_nonlinear.toml >/dev/null
echo "memcheck: heli run scenarios/task9_2_nonlinear.toml on HeliPlant-fmi3.fmu and HeliController-fmi3.fmu"
sed "s#\.\./dist/\(Heli[A-Za-z]*\)\.fmu#$ROOT/dist/\1-fmi3.fmu#" scenarios/task9_2_nonlinear.toml >"$out/fmi3.toml"
"${memcheck[@]}" ./target/release/heli run --quiet --out "$out" "$out/fmi3.toml" >/dev/null
for pkg in heli-plant heli-controller heli-signal; do
    bin=$(cargo test --release -p "$pkg" --test fuzz --no-run 2>&1 | grep -o 'target/release/deps/fuzz-[0-9a-f]*' | head -1)
    echo "memcheck: the fuzzer on $pkg (${1:-20000} calls)"
    HELI_FUZZ_CALLS="${1:-20000}" "${memcheck[@]}" "$bin" --test-threads=1 >/dev/null
done
echo "memcheck: 0 errors, 0 bytes definitely lost"
