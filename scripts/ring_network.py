#!/usr/bin/env python3
"""A one-way ring network for the all-pairs scale and interrupt checks.

    python3 scripts/ring_network.py --stations 1500 -o ring.json

The ring has 2 N nodes and 2 N links: a straight of --straight m (default
10) from each station's node, then a left arc of --arc m (default 5)
turning 360/N degrees to the next station. With "station_pairs": "all" it
gives N (N - 1) routes, each the way round the ring from one station to
another (on average half the ring, N links). The 1,500-station ring is
some 400 KB.
"""

import argparse
import json
import math


def ring(stations, straight_m=10.0, arc_m=5.0, step_m=None):
    turn = 2 * math.pi / stations
    radius = arc_m / turn
    nodes, links = [], []
    x = y = 0.0
    for i in range(stations):
        heading = i * turn
        nodes.append({"id": f"n{2 * i}", "x_m": round(x, 9), "y_m": round(y, 9)})
        x += straight_m * math.cos(heading)
        y += straight_m * math.sin(heading)
        nodes.append({"id": f"n{2 * i + 1}", "x_m": round(x, 9), "y_m": round(y, 9)})
        # the chord of a left arc of `turn` radians at `radius`
        chord = 2 * radius * math.sin(turn / 2)
        x += chord * math.cos(heading + turn / 2)
        y += chord * math.sin(heading + turn / 2)
        deg = round(math.degrees(heading), 12)
        links.append({"id": f"l{2 * i}", "from": f"n{2 * i}", "to": f"n{2 * i + 1}",
                      "start": {"heading_deg": deg},
                      "elements": [{"type": "line", "length_m": straight_m}]})
        links.append({"id": f"l{2 * i + 1}", "from": f"n{2 * i + 1}",
                      "to": f"n{(2 * i + 2) % (2 * stations)}",
                      "start": {"heading_deg": deg},
                      "elements": [{"type": "arc", "length_m": arc_m,
                                    "radius_m": round(radius, 9), "direction": "left"}]})
    out = {"description": f"one-way ring of {stations} stations", "nodes": nodes,
           "links": links,
           "stations": [{"id": f"S{i}", "node": f"n{2 * i}"} for i in range(stations)],
           "station_pairs": "all"}
    if step_m is not None:
        out = {"step_m": step_m, **out}
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--stations", type=int, default=1500)
    p.add_argument("--straight", type=float, default=10.0, help="straight link, m")
    p.add_argument("--arc", type=float, default=5.0, help="arc link, m")
    p.add_argument("--step", type=float, default=None, help="step_m of the input")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()
    with open(a.output, "w") as f:
        json.dump(ring(a.stations, a.straight, a.arc, a.step), f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
