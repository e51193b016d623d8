#!/usr/bin/env bash
# All station pairs of synthesized networks, end to end: `prt-energy synth
# --network N`, then `prt-energy eval --csv` on 2 threads, timed with peak
# RSS by /usr/bin/time, best of RUNS. With OLD, the two builds run side by
# side (interleaved, on the same input) and their CSVs must be identical,
# or, with TOLERANCE, have the same routes and errors and every figure
# within TOLERANCE relative (for an old build that sampled otherwise).
#
#   bash benches/network.sh [SIZES] [STEP] [RUNS] [OLD] [TOLERANCE]
#     SIZES      station counts, comma-separated (default 100,200,350,500)
#     STEP       step_m for every run (default 0.1, the tool's default)
#     RUNS       runs per build and size (default 3)
#     OLD        a prt-energy binary of the build before (optional)
#     TOLERANCE  the largest relative difference allowed (optional)
#
# Prints per size and build: routes, samples, best time, routes/s, samples/s
# and peak RSS (the largest over the runs); with TOLERANCE, the largest
# relative difference of each figure too.
set -euo pipefail
cd "$(dirname "$0")/.."
sizes=${1:-100,200,350,500}
step=${2:-0.1}
runs=${3:-3}
old=${4:-}
tolerance=${5:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/prt-network-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

cargo build --release --locked -q -p prt-cli
new=target/release/prt-energy
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(uptime | sed 's/.*load/load/')"
echo "step_m $step, 2 threads, best of $runs"
printf '%-8s %-5s %9s %11s %8s %9s %12s %9s\n' stations build routes samples best_s routes/s "M samples/s" peak_MB

for n in ${sizes//,/ }; do
  net="$work/net-$n.json"
  "$new" synth --network "$n" --seed 1 -o "$net" 2>/dev/null
  builds=(new)
  [[ -n $old ]] && builds=(old new)
  declare -A best=() peak=()
  for ((k = 0; k < runs; k++)); do
    for b in "${builds[@]}"; do
      bin=$new
      [[ $b == old ]] && bin=$old
      /usr/bin/time -f '%e %M' -o "$work/time" \
        "$bin" eval "$net" --step "$step" --threads 2 -q --csv "$work/$b.csv"
      read -r secs kb <"$work/time"
      if [[ -z ${best[$b]:-} ]] || awk "BEGIN{exit !($secs < ${best[$b]})}"; then best[$b]=$secs; fi
      if [[ -z ${peak[$b]:-} ]] || ((kb > ${peak[$b]})); then peak[$b]=$kb; fi
    done
  done
  if [[ -n $old && -n $tolerance ]]; then
    # row by row: the same ids and errors, each figure within the tolerance
    paste -d, "$work/old.csv" "$work/new.csv" | awk -F, -v tol="$tolerance" -v n="$n" '
      NR == 1 { cols = NF / 2; for (k = 1; k <= cols; k++) name[k] = $k; next }
      {
        if ($1 != $(cols + 1) || $cols != $(2 * cols)) { bad = "route " $1 " or its error differs"; exit }
        for (k = 2; k < cols; k++) {
          # relative, or absolute for a figure within 1e-6 of zero (a level grade)
          a = $k + 0; b = $(cols + k) + 0; den = a < 0 ? -a : a
          d = (a - b) / (den > 1e-6 ? den : 1); if (d < 0) d = -d
          if (d > worst[k]) worst[k] = d
        }
      }
      END {
        if (bad != "") { print n " stations: " bad > "/dev/stderr"; exit 1 }
        line = n " stations, largest relative difference:"
        over = 0
        for (k = 2; k < cols; k++) {
          line = line sprintf(" %s %.1e", name[k], worst[k])
          if (worst[k] > tol) over = 1
        }
        print line
        if (over) { print n " stations: a figure differs by more than " tol > "/dev/stderr"; exit 1 }
      }'
  elif [[ -n $old ]] && ! cmp -s "$work/old.csv" "$work/new.csv"; then
    echo "$n stations: the two builds' CSVs differ" >&2
    exit 1
  fi
  for b in "${builds[@]}"; do
    # samples: round(length / step) + 1 per route that ran
    awk -F, -v step="$step" -v n="$n" -v b="$b" -v secs="${best[$b]}" -v kb="${peak[$b]}" '
      NR > 1 { routes++; if ($NF == "") samples += int($2 / step + 0.5) + 1; else failed++ }
      END {
        if (failed) { print n " stations: " failed " routes failed" > "/dev/stderr"; exit 1 }
        printf "%-8s %-5s %9d %11.0f %8.2f %9.0f %12.1f %9.1f\n", n, b, routes, samples, secs,
          routes / secs, samples / secs / 1e6, kb / 1024 }' "$work/$b.csv"
  done
  unset best peak
done
