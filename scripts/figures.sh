#!/usr/bin/env bash
# Regenerates the README's figures in docs/img/ from the paper test section
# (data/examples/paper-test-section.json) with `prt-energy plot`: its speed
# profile, its traction power against time, and the loss map. Run from
# anywhere; builds the CLI (debug) if needed. PNG, with the bundled font, so
# that the README shows the same text everywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet -p prt-cli
bin="${CARGO_TARGET_DIR:-target}/debug/prt-energy"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" plot data/examples/paper-test-section.json -o "$out" --format png --quiet
mkdir -p docs/img
route="$out/routes/paper-test-section"
cp "$route/speed.png" docs/img/paper-test-section-speed.png
cp "$route/traction.png" docs/img/paper-test-section-traction.png
cp "$out/batch/loss-map.png" docs/img/loss-map.png
echo "docs/img: $(ls docs/img | tr '\n' ' ')"
