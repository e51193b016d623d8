#!/usr/bin/env bash
# Dense waypoints, end to end: `prt-energy eval` on 1,000 copies of one
# 150 m route of 151 waypoints 1 m apart (as a GIS or CAD export gives
# them), step_m 0.5, one thread, best of N runs; the per-route figure is
# the wall time over 1,000, process start and JSON reading included.
#
#   bash benches/dense.sh [RUNS] [OTHER_BINARY]     (default 7 runs)
#
# With OTHER_BINARY (say a copy of an older build's target/release/prt-energy)
# the two binaries run in turn on the same file, so that both see the same
# machine load. `bash benches/dense.sh --write FILE [COPIES]` only writes the
# input file.
set -euo pipefail
cd "$(dirname "$0")/.."

write() {
  python3 - "$1" "${2:-1000}" <<'PY'
import json, math, sys
path, copies = sys.argv[1], int(sys.argv[2])
# 40 m straight, a 90° turn whose curvature ramps up and down over 70 m, 40 m
# straight, rising 1.5 m over the route; each waypoint 1 m of arc after the last
points, x, y, h, sub = [], 0.0, 0.0, 0.0, 1000
for k in range(151):
    points.append([round(x, 6), round(y, 6), round(1.5 * math.sin(0.5 * math.pi * k / 150), 6)])
    for q in range(sub):
        s = k + (q + 0.5) / sub
        t = min(max((s - 40.0) / 70.0, 0.0), 1.0)
        kappa = (math.pi / 2) / 70.0 * 6.0 * t * (1.0 - t)  # ∫ = π/2 over the 70 m
        h += kappa / sub
        x += math.cos(h) / sub
        y += math.sin(h) / sub
routes = [{"id": f"dense-{i}", "waypoints": points} for i in range(copies)]
with open(path, "w") as f:
    json.dump({"description": f"{copies} copies of a 150 m route of 151 waypoints 1 m apart",
               "step_m": 0.5, "routes": routes}, f)
PY
}

if [[ "${1:-}" == "--write" ]]; then
  write "$2" "${3:-1000}"
  exit 0
fi
runs=${1:-7}
other=${2:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --locked -q -p prt-cli
cp target/release/prt-energy "$work/new"
write "$work/dense.json" 1000
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "input: 1,000 copies of a 151-waypoint 150 m route, $(du -h "$work/dense.json" | cut -f1) of JSON, step_m 0.5"
bins=("$work/new")
[[ -n "$other" ]] && bins+=("$other")
# each run timed from the spawn to the reaping of the process itself (a
# `date` before and after would add its own two spawns, 2-3 ms on this VM)
python3 - "$runs" "$work/dense.json" "$work/out.csv" "${bins[@]}" <<'PY'
import subprocess, sys, time
runs, data, out, bins = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4:]
best = {b: float("inf") for b in bins}
for _ in range(runs):
    for b in bins:
        start = time.perf_counter_ns()
        subprocess.run([b, "eval", data, "--threads", "1", "-q", "--csv", out], check=True)
        best[b] = min(best[b], time.perf_counter_ns() - start)
for i, b in enumerate(bins):
    ns = best[b]
    name = "this build" if i == 0 else b
    print(f"{name}: best of {runs}: {ns/1e6:.1f} ms, {ns/1e3/1000:.1f} µs a route, "
          f"{1000/(ns/1e9):,.0f} routes/s, {301000/(ns/1e9)/1e6:.2f} M samples/s")
PY
