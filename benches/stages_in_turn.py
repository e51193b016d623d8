"""Two builds of the `dense_stages` example in turn, for a change inside the
evaluation: each round runs each binary once (its best of 5 runs in one warm
process), and the medians and minima over the rounds are compared. In turn,
so that both see the same machine load; medians, as a round is only ever
slowed down and the machine's speed drifts.

    cargo build --release -p prt-core --example dense_stages
    cp target/release/examples/dense_stages /tmp/stages-new
    python3 benches/stages_in_turn.py 21 /tmp/dense.json /tmp/stages-old /tmp/stages-new

(`bash benches/dense.sh --write /tmp/dense.json` writes the input.)
"""

import re
import statistics
import subprocess
import sys


def main() -> None:
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    rounds, data, binaries = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
    times = {b: {"read": [], "evaluate": []} for b in binaries}
    for _ in range(rounds):
        for b in binaries:
            out = subprocess.run([b, data, "5"], capture_output=True, text=True, check=True).stdout
            for stage in ("read", "evaluate"):
                m = re.search(rf"{stage} (?:on one thread )?([0-9.]+) ms", out)
                times[b][stage].append(float(m.group(1)))
    for b in binaries:
        cells = []
        for stage, t in times[b].items():
            cells.append(f"{stage} median {statistics.median(t):.2f} ms, min {min(t):.2f}")
        print(f"{b}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
