#!/usr/bin/env python3
"""Writes data/examples/network.json: a small one-way PRT network with 10 stations.

A 300 m x 160 m counter-clockwise loop with corners of R = 20 m (10 m clothoid
transitions), the top side 4 m above the bottom (the right and left sides climb
and fall), and two one-way cross links (northbound at x = 130, southbound at
x = 200) that leave and join the loop with the same kind of curve and climb on
elements with a grade. Stations stand at nodes; "station_pairs": "all" makes
the 90 ordered pairs routes along the shortest one-way paths.

Node positions at curve ends are integrated here numerically (1 mm steps, far
inside the 0.05 m joint tolerance); run it again after changing the layout.
"""
import json
import math
import pathlib

W, H, TOP_Z = 300.0, 160.0, 4.0
R, SPIRAL = 20.0, 10.0


def curve_elements(direction):
    turn = math.pi / 2
    arc = R * turn - SPIRAL  # each spiral turns SPIRAL / 2R
    return [
        {"type": "clothoid", "length_m": SPIRAL, "start_radius_m": None, "end_radius_m": R, "direction": direction},
        {"type": "arc", "length_m": round(arc, 6), "radius_m": R, "direction": direction},
        {"type": "clothoid", "length_m": SPIRAL, "start_radius_m": R, "end_radius_m": None, "direction": direction},
    ]


def displacement(elements, heading):
    """End point of elements from the origin, heading in radians (midpoint rule, 1 mm)."""
    x = y = 0.0
    for e in elements:
        length = e["length_m"]
        sign = 1.0 if e.get("direction", "left") == "left" else -1.0
        k0 = {"line": 0.0, "arc": 1 / e.get("radius_m", math.inf)}.get(e["type"])
        if e["type"] == "clothoid":
            k0 = 1 / e["start_radius_m"] if e["start_radius_m"] else 0.0
            k1 = 1 / e["end_radius_m"] if e["end_radius_m"] else 0.0
        else:
            k1 = k0
        n = int(length / 0.001)
        h = length / n
        for i in range(n):
            u = (i + 0.5) * h
            th = heading + sign * (k0 * u + (k1 - k0) * u * u / (2 * length))
            x += h * math.cos(th)
            y += h * math.sin(th)
        heading += sign * (k0 + k1) / 2 * length
    return x, y


A, _ = displacement(curve_elements("left"), 0.0)  # a symmetric 90° curve moves A along and A across
A = round(A, 4)

nodes, links, stations = [], [], []


def node(nid, x, y, z=0.0):
    nodes.append({"id": nid, "x_m": round(x, 4), "y_m": round(y, 4), "z_m": round(z, 4)})
    return nid


def straight(lid, a, b, pts):
    links.append({"id": lid, "from": a, "to": b, "waypoints": [[round(c, 4) for c in p] for p in pts]})


def corner(lid, a, b, heading_deg):
    links.append({"id": lid, "from": a, "to": b, "start": {"heading_deg": heading_deg}, "elements": curve_elements("left")})


def side_z(t):
    return TOP_Z * t


# bottom (z = 0, heading east)
bottom = [("b0", A), ("st-b60", 60), ("div-n", 130), ("st-b165", 165), ("mer-s", 200), ("st-b250", 250), ("b1", W - A)]
for nid, x in bottom:
    node(nid, x, 0.0)
# right (climbing north)
right = [("r0", A), ("st-r80", 80), ("r1", H - A)]
for nid, y in right:
    node(nid, W, y, side_z((y - A) / (H - 2 * A)))
# top (z = 4, heading west)
top = [("t0", W - A), ("st-t250", 250), ("div-s", 200), ("st-t165", 165), ("mer-n", 130), ("st-t60", 60), ("t1", A)]
for nid, x in top:
    node(nid, x, H, TOP_Z)
# left (falling south)
left = [("l0", H - A), ("st-l80", 80), ("l1", A)]
for nid, y in left:
    node(nid, 0.0, y, side_z((y - A) / (H - 2 * A)))
# cross links' middles
node("st-n", 130 + A, 80, TOP_Z / 2)
node("st-s", 200 - A, 80, TOP_Z / 2)

pos = {n["id"]: (n["x_m"], n["y_m"], n["z_m"]) for n in nodes}
for seq in (bottom, right, top, left):
    ids = [nid for nid, _ in seq]
    for a, b in zip(ids, ids[1:]):
        straight(f"{a}>{b}", a, b, [pos[a], pos[b]])
corner("b1>r0", "b1", "r0", 0)
corner("r1>t0", "r1", "t0", 90)
corner("t1>l0", "t1", "l0", 180)
corner("l1>b0", "l1", "b0", 270)


def cross(prefix, start, mid, end, heading_deg, rise_m):
    """Curve off the loop, climb or fall on a graded straight through a station, curve back."""
    c0 = f"{prefix}0"
    c1 = f"{prefix}1"
    x0, y0, z0 = pos[start]
    sgn = 1 if heading_deg == 0 else -1  # northbound from the bottom, southbound from the top
    node(c0, x0 + sgn * A, y0 + sgn * A, z0)
    node(c1, x0 + sgn * A, (H - A) if sgn > 0 else A, z0 + rise_m)
    pos.update({n["id"]: (n["x_m"], n["y_m"], n["z_m"]) for n in nodes})
    links.append({"id": f"{start}>{c0}", "from": start, "to": c0, "start": {"heading_deg": heading_deg}, "elements": curve_elements("left")})
    half = abs(pos[mid][1] - pos[c0][1])
    grade = round(1000 * (rise_m / 2) / half, 6)
    for a, b in ((c0, mid), (mid, c1)):
        links.append({"id": f"{a}>{b}", "from": a, "to": b, "start": {"heading_deg": heading_deg + 90},
                      "elements": [{"type": "line", "length_m": round(half, 6), "grade_permille": grade}]})
    links.append({"id": f"{c1}>{end}", "from": c1, "to": end, "start": {"heading_deg": heading_deg + 90}, "elements": curve_elements("left")})


cross("xn", "div-n", "st-n", "mer-n", 0, TOP_Z)
cross("xs", "div-s", "st-s", "mer-s", 180, -TOP_Z)

stations = [{"id": n["id"][3:].upper(), "node": n["id"]} for n in nodes if n["id"].startswith("st-")]
doc = {
    "description": "A small one-way PRT network (scripts/make_network_example.py): a 300 m x 160 m loop with 20 m "
    "corners and clothoid transitions, the far side 4 m higher, two one-way cross links, 10 stations; "
    "every ordered station pair is a route along the shortest path.",
    "nodes": nodes,
    "links": links,
    "stations": stations,
    "station_pairs": "all",
}
out = pathlib.Path(__file__).resolve().parent.parent / "data" / "examples" / "network.json"
out.write_text(json.dumps(doc, indent=1) + "\n")
print(f"wrote {out}: {len(nodes)} nodes, {len(links)} links, {len(stations)} stations")
