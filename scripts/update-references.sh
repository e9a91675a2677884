#!/usr/bin/env bash
# Regenerates references/<scenario>.csv from the current FMUs and harness. Run it only after a
# deliberate change of behaviour, and say why in the commit; the tests compare every scenario
# with its reference (heli check).
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
ensure_tools
cd "$ROOT"
cargo run --release -q -p heli -- dist >/dev/null
tmp=$(mktemp -d)
mkdir -p references
for s in scenarios/*.toml; do
    name=$(basename "$s" .toml)
    ./target/release/heli run --quiet --out "$tmp" "$s" >/dev/null
    # Results recorded at 1 ms are kept at 10 ms: check interpolates between reference rows.
    rows=$(wc -l < "$tmp/$name.csv")
    if [ "$rows" -gt 2002 ]; then
        awk 'NR == 1 || (NR - 2) % 10 == 0' "$tmp/$name.csv" > "references/$name.csv"
    else
        cp "$tmp/$name.csv" "references/$name.csv"
    fi
    echo "references/$name.csv"
done
rm -rf "$tmp"
