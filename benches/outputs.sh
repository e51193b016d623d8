#!/usr/bin/env bash
# What each output of `prt-energy eval` costs: the same batch with no file,
# --csv, --parquet, --traces DIR, --traces-parquet and --mcap, best of N
# wall times each, the configurations taken in turn within each round so a
# busy neighbour slows them alike.
#
#   bash benches/outputs.sh [INPUT] [N]   (default data/examples/synth-2000.json, 5)
#
# Prints the best time, routes/s, samples/s and the size written (the
# counts read with pyarrow: PYTHON names an interpreter that has it).
set -euo pipefail
cd "$(dirname "$0")/.."
input=${1:-data/examples/synth-2000.json}
runs=${2:-5}
work=$(mktemp -d /tmp/prt-outputs-XXXXXX)
trap 'rm -rf "$work"' EXIT

cargo build --release --locked -q -p prt-cli
bin=target/release/prt-energy
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load: $(cut -d' ' -f1-3 /proc/loadavg)"
# the batch's routes and samples, from its Parquet trace table
"$bin" eval "$input" --traces-parquet "$work/count.parquet" -q
read -r routes samples < <("${PYTHON:-python3}" - "$work/count.parquet" <<'PY' 2>/dev/null || echo "? ?"
import sys
import pyarrow.parquet as pq
t = pq.read_table(sys.argv[1], columns=["route_id"])
print(len(set(t.column("route_id").to_pylist())), t.num_rows)
PY
)
rm -f "$work/count.parquet"
echo "input: $input, $routes routes, $samples samples"

configs=("none" "--csv" "--parquet" "--traces" "--traces-parquet" "--mcap")
declare -A best size
for ((r = 0; r < runs; r++)); do
  for c in "${configs[@]}"; do
    rm -rf "$work/out"
    case $c in
      none) args=() ;;
      --traces) args=(--traces "$work/out") ;;
      *) args=("$c" "$work/out") ;;
    esac
    start=$(date +%s%N)
    "$bin" eval "$input" "${args[@]}" -q
    t=$(( $(date +%s%N) - start ))
    if [[ -z ${best[$c]:-} || $t -lt ${best[$c]} ]]; then best[$c]=$t; fi
    size[$c]=$( [[ -e $work/out ]] && du -sb "$work/out" | cut -f1 || echo 0)
  done
done
rm -rf "$work/out"
printf '%-18s %9s %9s %12s %10s\n' output "best s" routes/s "samples/s" "MB written"
for c in "${configs[@]}"; do
  python3 - "$c" "${best[$c]}" "$routes" "$samples" "${size[$c]}" <<'PY'
import sys
c, ns, routes, samples, size = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], int(sys.argv[5])
s = ns / 1e9
rate = lambda n: f"{int(n) / s:,.0f}" if n.isdigit() else "?"
print(f"{c:<18} {s:9.3f} {rate(routes):>9} {rate(samples):>12} {size / 1e6:10.1f}")
PY
done
