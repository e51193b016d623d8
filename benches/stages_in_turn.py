"""Builds of the `dense_stages` example in turn, for a change inside the
evaluation: each round runs each binary once (its best of 5 runs in one warm
process, reading and evaluating), the order reversed every other round, and
each binary's median and minimum over the rounds are printed. In turn, so
that all see the same machine load; medians, as a round is only ever slowed
down and the machine's speed drifts.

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
    times = [{"read": [], "evaluate": []} for _ in binaries]
    order = list(range(len(binaries)))
    for k in range(rounds):
        for i in order if k % 2 == 0 else order[::-1]:
            out = subprocess.run(
                [binaries[i], data, "5"], capture_output=True, text=True, check=True
            ).stdout
            for stage in ("read", "evaluate"):
                m = re.search(rf"\b{stage} (?:on one thread )?([0-9.]+) ms", out)
                times[i][stage].append(float(m.group(1)))
    for b, stages in zip(binaries, times):
        cells = []
        for stage, t in stages.items():
            cells.append(f"{stage} median {statistics.median(t):.2f} ms, min {min(t):.2f}")
        print(f"{b}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
