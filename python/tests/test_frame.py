"""evaluate_many and evaluate_file with as_frame=True: a pandas DataFrame of
the same figures as the list of dicts, every column whatever the modes."""

import builtins
import csv
import json
import math
import sys

import numpy as np
import pandas as pd
import pytest

import prt_energy as pe
from prt_energy.frame import empty_frame

TEXT = ("route_id", "mode", "reference", "error")
COUNTS = ("sample_count", "samples_over_speed_limit", "steps")


def mixed_routes():
    """Routes of every mode, and one that fails."""
    return [
        pe.Route.from_waypoints([[0, 0], [40, 5], [80, 30]], id="plain"),
        pe.Route.from_json({"id": "traced", "waypoints": [[0, 0], [60, 0]],
                            "speed_trace": {"t_s": [0, 5, 10, 15], "speed_mps": [0, 6, 6, 0]}}),
        pe.Route.from_json({"id": "loop", "waypoints": [[0, 0], [70, 10]], "driving": {"mode": "drive_loop"}}),
        pe.Route.from_json({"id": "soft", "waypoints": [[0, 0], [50, 20], [90, 20]], "driving": {"mode": "comfort"}}),
        pe.Route.from_elements([{"type": "line", "length_m": 30}, {"type": "arc", "length_m": 5, "radius_m": 2, "direction": "left"},
                                {"type": "line", "length_m": 30}], id="tight"),
        pe.Route.from_elements([{"type": "line", "length_m": 120, "grade_permille": -60}], id="downhill"),
    ]


def same(frame_value, dict_value):
    if dict_value is None:
        return pd.isna(frame_value)
    if isinstance(dict_value, float):
        return frame_value == dict_value  # exact
    return frame_value == dict_value


def test_the_frame_holds_the_dicts_figures_row_for_row():
    rs = mixed_routes()
    dicts = pe.evaluate_many(rs, step_m=0.2)
    frame = pe.evaluate_many(rs, step_m=0.2, as_frame=True)
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.index) == list(range(len(rs)))
    assert list(frame["route_id"]) == [r.id for r in rs]
    assert [d["mode"] for d in dicts] == ["minimum_time", "speed_trace", "drive_loop", "comfort", None, "minimum_time"]
    for row, d in zip(frame.to_dict("records"), dicts):
        for key, value in d.items():
            assert same(row[key], value), (d["route_id"], key, row[key], value)
        # every key of the frame that the dict lacks is a figure of another mode: missing
        for key in set(row) - set(d):
            assert pd.isna(row[key]), (d["route_id"], key)


def test_columns_and_dtypes_are_fixed_and_documented():
    frame = pe.evaluate_many(mixed_routes(), step_m=0.5, as_frame=True)
    empty = empty_frame()
    assert len(empty) == 0
    assert list(frame.columns) == list(empty.columns)
    assert frame.dtypes.to_dict() == empty.dtypes.to_dict()
    for name, dtype in frame.dtypes.items():
        if name in TEXT:
            assert dtype == pd.StringDtype(na_value=np.nan) if pd.__version__ >= "3" else dtype == object, name
        elif name in COUNTS:
            assert dtype == pd.Int64Dtype(), name
        else:
            assert dtype == np.float64, name
            assert name.endswith(("_m", "_s", "_mps", "_mps2", "_mps3", "_j", "_w", "_ratio", "peak_factor")), name
    # the frame is in SI: joules and watts, no kJ or kW
    assert not [c for c in frame.columns if c.endswith(("_kj", "_kw"))]


def test_a_failed_route_keeps_its_row_with_its_error():
    dicts = pe.evaluate_many(mixed_routes(), step_m=0.5)
    frame = pe.evaluate_many(mixed_routes(), step_m=0.5, as_frame=True)
    tight = frame.set_index("route_id").loc["tight"]
    assert tight["error"] == dicts[4]["error"] and tight["error"].startswith('route "tight": radius 2 m')
    assert math.isnan(tight["energy_net_j"]) and math.isnan(tight["length_m"])
    assert tight["sample_count"] is pd.NA and pd.isna(tight["mode"])
    assert frame["error"].isna().sum() == len(frame) - 1
    # a downhill run's peak factor is NaN in the frame, None in the dict
    down = frame.set_index("route_id").loc["downhill"]
    assert math.isnan(down["peak_factor"]) and dicts[5]["peak_factor"] is None
    assert down["energy_net_j"] < 0


def test_evaluate_file_gives_the_same_frame_as_evaluate_many(tmp_path):
    rs = pe.synth_routes(60, seed=11, max_length_m=300)
    path = tmp_path / "routes.jsonl"
    path.write_text("".join(r.to_json() + "\n" for r in rs))
    config = tmp_path / "settings.json"
    config.write_text(json.dumps({"step_m": 0.5, "vehicle": {"mass_kg": 1500}}))
    from_file = pe.evaluate_file(path, config=config, as_frame=True)
    from_routes = pe.evaluate_many(rs, vehicle=pe.Vehicle(mass_kg=1500), step_m=0.5, as_frame=True)
    pd.testing.assert_frame_equal(from_file, from_routes, check_exact=True)
    assert (from_file["mode"] == "minimum_time").all()


def test_the_frame_gives_the_clis_csv_figures(cli, tmp_path):
    rs = mixed_routes()
    doc = tmp_path / "routes.json"
    doc.write_text(json.dumps({"step_m": 0.2, "routes": [json.loads(r.to_json()) for r in rs]}))
    out = tmp_path / "out.csv"
    cli("eval", doc, "--csv", out, "-q", check=False)
    rows = list(csv.DictReader(out.open()))
    frame = pe.evaluate_file(doc, as_frame=True)
    assert list(frame["route_id"]) == [r["route_id"] for r in rows]
    for (_, f), r in zip(frame.iterrows(), rows):
        assert (r["error"] or None) == (None if pd.isna(f["error"]) else f["error"])
        for si, printed, scale in [("energy_net_j", "energy_net_kj", 1000), ("peak_power_w", "peak_power_kw", 1000),
                                   ("time_s", "time_s", 1), ("peak_factor", "peak_factor", 1)]:
            if r[printed] == "":
                assert math.isnan(f[si])
            else:
                assert f[si] / scale == float(r[printed]), (f["route_id"], si)


def test_without_pandas_the_error_names_the_extra(monkeypatch):
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    for name in [n for n in sys.modules if n == "pandas" or n.startswith("pandas.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    route = pe.Route.from_waypoints([[0, 0], [50, 0]])
    with pytest.raises(ImportError, match=r"pip install 'prt-energy\[pandas\]'"):
        pe.evaluate_many([route], as_frame=True)
    # the list of dicts needs no pandas
    assert pe.evaluate_many([route])[0]["error"] is None


def test_each_modes_figures_are_named_and_valued_as_in_the_clis_json(cli, tmp_path):
    rs = [r for r in mixed_routes() if r.id != "tight"]
    doc = tmp_path / "routes.json"
    doc.write_text(json.dumps({"step_m": 0.2, "routes": [json.loads(r.to_json()) for r in rs]}))
    out = tmp_path / "out.json"
    cli("eval", doc, "--json", out, "-q")
    records = json.loads(out.read_text())
    dicts = pe.evaluate_many(rs, step_m=0.2)
    frame = pe.evaluate_many(rs, step_m=0.2, as_frame=True)
    for rec, d, (_, row) in zip(records, dicts, frame.iterrows()):
        # the record's driving figures: what it has beyond the CSV's columns
        driving = {k: v for k, v in rec.items() if k not in CSV_KEYS}
        assert driving and "mode" in driving, rec
        for key, value in driving.items():
            assert d[key] == value, (rec["route_id"], key)
            assert same(row[key], value), (rec["route_id"], key)


CSV_KEYS = {"route_id", "length_m", "time_s", "mean_speed_mps", "max_speed_mps", "max_lateral_accel_mps2",
            "energy_net_kj", "energy_motoring_kj", "energy_braking_kj", "energy_aero_kj", "energy_loss_kj",
            "energy_grade_kj", "peak_power_kw", "mean_power_kw", "peak_factor", "error"}
