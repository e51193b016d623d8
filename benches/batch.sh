#!/usr/bin/env bash
# End-to-end batch benchmark: `prt-energy eval` on a synthesized batch,
# including JSON parsing and CSV writing, on 1 thread and on all cores.
#
#   bash benches/batch.sh [ROUTES] [SEED]      (default 10000 routes, seed 1)
#
# Prints routes/s and samples/s (samples = total length / 0.1 m + 1 per route).
set -euo pipefail
cd "$(dirname "$0")/.."
routes=${1:-10000}
seed=${2:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cargo build --release --locked -q -p prt-cli
bin=target/release/prt-energy
"$bin" synth --routes "$routes" --seed "$seed" -o "$work/batch.json" 2>/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "input: $routes synthesized routes (seed $seed), $(du -h "$work/batch.json" | cut -f1) of JSON"

for threads in 1 "$(nproc)"; do
  start=$(date +%s.%N)
  "$bin" eval "$work/batch.json" --csv "$work/out.csv" --threads "$threads" -q
  end=$(date +%s.%N)
  python3 - "$work/out.csv" "$start" "$end" "$threads" <<'PY'
import csv, sys
path, start, end, threads = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
rows = list(csv.DictReader(open(path)))
ok = [r for r in rows if not r["error"]]
samples = sum(round(float(r["length_m"]) / 0.1) + 1 for r in ok)
dt = end - start
print(f"threads {threads}: {len(rows)} routes ({len(rows) - len(ok)} failed), {samples} samples in {dt:.2f} s: "
      f"{len(rows) / dt:,.0f} routes/s, {samples / dt / 1e6:.2f} M samples/s")
PY
done
