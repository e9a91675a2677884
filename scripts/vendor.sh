#!/usr/bin/env bash
# Renews lab/page/vendor/ from the npm registry: uPlot (the lab's charts), pinned by version and
# by the SHA-256 of its package. The build embeds the vendored files into the page (heli lab and
# the static lab); neither the build nor the tests need the network.
set -euo pipefail
cd "$(dirname "$0")/.."
version=1.6.32
sha256=4b8a8191e425658e3ea8c8c1314b0fc679c861ee3a1af2b20c7b16ba50b5133d
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && npm pack --silent "uplot@$version" >/dev/null)
echo "$sha256  $work/uplot-$version.tgz" | sha256sum -c --quiet
tar -xzf "$work/uplot-$version.tgz" -C "$work"
cp "$work/package/dist/uPlot.iife.min.js" "$work/package/dist/uPlot.min.css" lab/page/vendor/
cp "$work/package/LICENSE" lab/page/vendor/uPlot.LICENSE
echo "lab/page/vendor: uPlot $version"
