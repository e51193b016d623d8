"""evaluate_many on routes made from numpy waypoint arrays against
`prt-energy eval` on the same routes written as JSON, same threads, best of
N: routes/s and samples/s. Not part of the test suite; run by hand (the
command of docs/performance.md builds the wheels and the binary):

    python benches/python_vs_cli.py --cli target/release/prt-energy [--routes 2000] [--threads 1] [--repeat 7]
        [--step 0.5] [--points 151]

The routes are the dense polylines of the throughput issue: 151 waypoints
1 m apart (a 150 m route exported from GIS), each a random gentle curve in
plan with a grade, at step_m 0.5. Timed:

- ``numpy -> Route``: Route.from_waypoints on each (n, 3) array;
- ``evaluate_many``: the call on the list of Routes, list of dicts out;
- ``evaluate_many(as_frame)``: the same call with a pandas DataFrame out,
  if pandas is installed;
- ``CLI eval``: the whole process on the JSON file (parse, evaluate, CSV to
  /dev/null), timed from outside as a user would.

Samples are the summaries' sample_count, the same in every way of running.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import prt_energy as pe


def dense_routes(count, points=151, seed=1):
    """`count` (points, 3) arrays 1 m apart along a random gentle curve."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        curvature = rng.uniform(-1 / 60, 1 / 60) * np.sin(np.linspace(0, rng.uniform(1, 3) * np.pi, points - 1))
        heading = np.concatenate([[0.0], np.cumsum(curvature)])
        xy = np.cumsum(np.stack([np.cos(heading), np.sin(heading)], axis=1), axis=0) - [1.0, 0.0]
        # a rise of up to 3 m in 150 m (20 ‰), whatever the length
        z = np.linspace(0.0, rng.uniform(-3, 3) * ((points - 1) / 150), points)
        out.append(np.column_stack([xy, z]))
    return out


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def line(name, seconds, routes, samples):
    print(f"{name:28s} {seconds * 1e3:9.1f} ms {routes / seconds:12,.0f} routes/s {samples / seconds / 1e6:8.2f} M samples/s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--routes", type=int, default=2000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--step", type=float, default=0.5)
    ap.add_argument("--points", type=int, default=151, help="waypoints a route, 1 m apart")
    args = ap.parse_args()
    arrays = dense_routes(args.routes, points=args.points)
    ids = [f"d{k}" for k in range(len(arrays))]
    routes = [pe.Route.from_waypoints(a, id=i) for a, i in zip(arrays, ids)]
    dicts = pe.evaluate_many(routes, step_m=args.step, threads=args.threads)
    assert all(d["error"] is None for d in dicts), [d["error"] for d in dicts if d["error"]][:3]
    samples = sum(d["sample_count"] for d in dicts)
    print(f"prt_energy {pe.__version__} from {os.path.dirname(pe.__file__)}")
    print(f"{len(routes)} routes of {arrays[0].shape[0]} waypoints, step_m {args.step}, {samples:,} samples, "
          f"threads {args.threads}, best of {args.repeat}")

    with tempfile.TemporaryDirectory() as d:
        doc = os.path.join(d, "routes.json")
        with open(doc, "w") as f:
            # repr-exact floats: the CLI reads the same numbers the arrays hold
            json.dump({"step_m": args.step, "routes": [{"id": i, "waypoints": a.tolist()} for a, i in zip(arrays, ids)]}, f)
        print(f"the JSON file: {os.path.getsize(doc) / 1e6:.1f} MB")
        cmd = [args.cli, "eval", doc, "--threads", str(args.threads), "--csv", os.path.join(d, "out.csv"), "-q"]
        subprocess.run(cmd, check=True)
        with open(os.path.join(d, "out.csv")) as f:
            cli_rows = f.read().splitlines()[1:]
        first = cli_rows[0].split(",")
        assert first[0] == ids[0] and float(first[6]) == dicts[0]["energy_net_j"] / 1000, "not the same routes"
        cli_s = best(lambda: subprocess.run(cmd, check=True), args.repeat)

    build_s = best(lambda: [pe.Route.from_waypoints(a, id=i) for a, i in zip(arrays, ids)], args.repeat)
    many_s = best(lambda: pe.evaluate_many(routes, step_m=args.step, threads=args.threads), args.repeat)
    line("numpy -> Route", build_s, len(routes), samples)
    line("evaluate_many", many_s, len(routes), samples)
    line("numpy -> Route + evaluate_many", build_s + many_s, len(routes), samples)
    try:
        import pandas  # noqa: F401

        frame_s = best(lambda: pe.evaluate_many(routes, step_m=args.step, threads=args.threads, as_frame=True), args.repeat)
        line("evaluate_many(as_frame)", frame_s, len(routes), samples)
    except (ImportError, TypeError) as e:  # TypeError: a build without as_frame
        print(f"evaluate_many(as_frame)      not run: {e}")
    line("CLI eval (whole process)", cli_s, len(routes), samples)
    return 0


if __name__ == "__main__":
    sys.exit(main())
