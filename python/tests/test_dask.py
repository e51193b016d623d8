"""prt_energy.dask on a dask.distributed LocalCluster of 2 worker processes:
20,000 routes in 4 JSON Lines shards give the rows of the CLI's CSV on the
concatenated file, and a bag of Route objects those of evaluate_many."""

import csv
import json
import math

import dask.bag
import dask.dataframe as dd
import pandas as pd
import pytest
from distributed import Client, LocalCluster

import prt_energy as pe
import prt_energy.dask as ped
from prt_energy.frame import empty_frame

ROUTES = 20_000
SHARDS = 4
# short routes at a coarse step keep the CLI's debug build and the workers
# within CI's time on 2 cores (about 200 samples a route)
MIN_LENGTH_M, MAX_LENGTH_M, STEP_M = 50, 250, 0.75
CONFIG = {
    "step_m": STEP_M,
    "vehicle": {"mass_kg": 1480, "drag_coefficient": 0.4},
    "limits": {"max_speed_mps": 9, "max_accel_mps2": 1.1},
    "headwind_mps": 1.5,
}
# routes that fail (radius below the loss map's, a waypoint doubling back), placed among the shards
BAD_LINES = [
    {"id": "bad-tight", "elements": [{"type": "line", "length_m": 30},
                                     {"type": "arc", "length_m": 5, "radius_m": 2, "direction": "left"}]},
    {"id": "bad-one-point", "waypoints": [[0, 0]]},
]
# the CSV's figures in kJ and kW, against the frame's SI columns
SCALED = {"energy_net_kj": "energy_net_j", "energy_motoring_kj": "energy_motoring_j",
          "energy_braking_kj": "energy_braking_j", "energy_aero_kj": "energy_aero_j",
          "energy_loss_kj": "energy_loss_j", "energy_grade_kj": "energy_grade_j",
          "peak_power_kw": "peak_power_w", "mean_power_kw": "mean_power_w"}
PLAIN = ["length_m", "time_s", "mean_speed_mps", "max_speed_mps", "max_lateral_accel_mps2", "peak_factor"]


@pytest.fixture(scope="module")
def client():
    # 2 worker processes of 1 Dask thread each; each task's rayon pool takes the cores
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


@pytest.fixture(scope="module")
def study(cli, tmp_path_factory):
    """The shards, their config, and the CLI's CSV on the concatenated file."""
    d = tmp_path_factory.mktemp("study")
    whole = d / "all.jsonl"
    cli("synth", "--routes", ROUTES, "--seed", 17, "--min-length", MIN_LENGTH_M, "--max-length", MAX_LENGTH_M, "-o", whole)
    lines = whole.read_text().splitlines(keepends=True)
    assert len(lines) == ROUTES
    lines.insert(7_000, json.dumps(BAD_LINES[0]) + "\n")
    lines.insert(15_001, json.dumps(BAD_LINES[1]) + "\n")
    whole.write_text("".join(lines))
    config = d / "settings.json"
    config.write_text(json.dumps(CONFIG))
    size = math.ceil(len(lines) / SHARDS)
    shards = []
    for k in range(SHARDS):
        shard = d / f"shard-{k}.jsonl"
        shard.write_text("".join(lines[k * size:(k + 1) * size]))
        shards.append(shard)
    out = d / "cli.csv"
    run = cli("eval", whole, "--config", config, "--csv", out, "-q", check=False)
    assert run.returncode == 1, run.stderr  # the two bad routes
    with out.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return shards, config, rows


def test_the_clusters_rows_are_the_clis_csv(client, study):
    shards, config, rows = study
    frame = ped.evaluate(shards, config=config)
    assert frame.npartitions == SHARDS
    got = frame.compute()
    # the columns and dtypes of as_frame=True, in the meta and in what comes back
    assert frame.dtypes.to_dict() == got.dtypes.to_dict() == empty_frame().dtypes.to_dict()
    # the partitions come back in shard order, each in its file's order
    assert len(got) == len(rows) == ROUTES + len(BAD_LINES)
    assert list(got["route_id"]) == [r["route_id"] for r in rows]
    failed = 0
    for row, (_, f) in zip(rows, got.iterrows()):
        if row["error"]:
            failed += 1
            assert f["error"] == row["error"]
            assert math.isnan(f["energy_net_j"])
            continue
        assert pd.isna(f["error"]), row["route_id"]
        # the CSV prints the shortest text that reads back as the same f64,
        # so equality is exact: x_j / 1000 is the CLI's x_kj bit for bit
        for printed, si in SCALED.items():
            assert f[si] / 1000 == float(row[printed]), (row["route_id"], si)
        for name in PLAIN:
            if row[name] == "":
                assert math.isnan(f[name]), (row["route_id"], name)
            else:
                assert f[name] == float(row[name]), (row["route_id"], name)
    assert failed == len(BAD_LINES)
    assert (got["mode"].dropna() == "minimum_time").all()
    # the config matters to every figure, so the equality above says it reached the workers
    head = shards[0].with_name("head.jsonl")
    head.write_text("".join(shards[0].read_text().splitlines(keepends=True)[:20]))
    defaults = pe.evaluate_file(head, step_m=STEP_M, as_frame=True)
    assert (defaults["energy_net_j"] != got["energy_net_j"][:20]).all()


def test_a_bag_of_routes_gives_evaluate_manys_rows(client, tmp_path):
    routes = pe.synth_routes(900, seed=23, max_length_m=300)
    csv_map = tmp_path / "map.csv"
    csv_map.write_text("speed_mps,inf,30,3\n3,60,70,90\n12,900,1100,-\n")
    settings = {"vehicle": pe.Vehicle(mass_kg=1390), "loss_map": pe.LossMap.from_csv(csv_map, extrapolate=True),
                "limits": pe.Limits(max_speed_mps=11), "step_m": 0.5, "driving": "comfort"}
    csv_map.unlink()  # the workers get the map's grid, not its path
    bag = dask.bag.from_sequence(routes, npartitions=3)
    frame = ped.evaluate(bag, **settings)
    assert frame.npartitions == 3
    got = frame.compute().reset_index(drop=True)
    assert frame.dtypes.to_dict() == empty_frame().dtypes.to_dict()
    here = pe.evaluate_many(routes, as_frame=True, **settings)
    pd.testing.assert_frame_equal(got, here, check_exact=True)
    assert (got["mode"] == "comfort").all()


def test_the_meta_is_given_so_no_partition_runs_to_learn_it(client, tmp_path):
    missing = [tmp_path / "not-there-0.jsonl", tmp_path / "not-there-1.jsonl"]
    frame = ped.evaluate(missing)  # builds without reading a shard
    assert list(frame.columns) == list(empty_frame().columns)
    assert frame.npartitions == 2
    # whichever shard a worker reaches first names itself
    with pytest.raises(pe.InputError, match=r"cannot read .*not-there-[01]\.jsonl: No such file"):
        frame.compute()


def test_settings_go_where_they_apply(tmp_path):
    with pytest.raises(ValueError, match="vehicle= apply to a bag of routes"):
        ped.evaluate([tmp_path / "a.jsonl"], vehicle=pe.Vehicle())
    with pytest.raises(ValueError, match="config= applies to shards"):
        ped.evaluate(dask.bag.from_sequence([], npartitions=1), config=tmp_path / "c.json")
    assert isinstance(ped.evaluate(tmp_path / "one.jsonl"), dd.DataFrame)
