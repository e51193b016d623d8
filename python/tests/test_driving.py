"""Driving modes from Python: a given speed trace (numpy arrays), driving=,
and the per-mode figures in the summary."""

import numpy as np
import pytest

import prt_energy as pe

ROUTE = pe.Route.from_elements(
    [
        {"type": "line", "length_m": 40},
        {"type": "arc", "length_m": 30, "radius_m": 20, "direction": "left"},
        {"type": "line", "length_m": 50, "grade_permille": 15},
    ],
    id="r",
)

SAME_KEYS = ["time_s", "energy_net_j", "energy_motoring_j", "energy_braking_j", "energy_aero_j",
             "energy_loss_j", "energy_grade_j", "peak_power_w", "max_lateral_accel_mps2"]


def test_the_minimum_time_trace_fed_back_gives_its_summary():
    plain = pe.evaluate(ROUTE)
    tr = plain.trace
    for trace in ({"t_s": tr["t_s"], "speed_mps": tr["speed_mps"]},
                  {"s_m": tr["s_m"], "speed_mps": tr["speed_mps"]},
                  {"t_s": list(tr["t_s"]), "speed_mps": list(tr["speed_mps"])}):
        given = pe.evaluate(ROUTE, speed_trace=trace, trace=False).summary
        assert given["mode"] == "speed_trace"
        assert given["samples_over_speed_limit"] == 0
        for key in SAME_KEYS:
            assert given[key] == pytest.approx(plain.summary[key], rel=1e-6), key
    assert plain.summary["mode"] == "minimum_time"


def test_a_trace_over_the_limit_is_counted_not_enforced():
    length = ROUTE.sample(1.0)["s_m"][-1]
    s = np.linspace(0.0, length, 50)
    v = np.full(50, 12.0)
    v[0] = v[-1] = 0.0
    summary = pe.evaluate(ROUTE, speed_trace={"s_m": s, "speed_mps": v}, trace=False).summary
    assert summary["max_speed_mps"] > 10.0
    assert summary["samples_over_speed_limit"] > 0
    assert summary["max_lateral_accel_mps2"] > 1.5


@pytest.mark.parametrize(
    "trace, message",
    [
        ({"t_s": [0.0, 2.0, 1.0], "speed_mps": [0.0, 1.0, 1.0]},
         'route "r": speed trace: t_s[2] = 1 does not increase from 2'),
        ({"t_s": np.array([0.0, 1.0]), "speed_mps": np.array([0.0, np.nan])},
         'route "r": speed trace: speed_mps[1] = NaN must be finite and not negative'),
        ({"s_m": [0.0], "speed_mps": [1.0]}, 'route "r": speed trace: 1 point(s) given, at least 2 are needed'),
        ({"s_m": [0.0, 1.0], "speed_mps": [1.0, 1.0]}, "the route is 120.000 m long (at most 1.000 m apart)"),
        ({"t_s": [0.0, 1.0], "s_m": [0.0, 1.0], "speed_mps": [1.0, 1.0]}, "give exactly one of t_s"),
        ({"t_s": [0.0, 1.0], "v": [1.0, 1.0]}, 'unknown key "v"'),
        ([0.0, 1.0], "expected a dict"),
    ],
)
def test_bad_traces_are_named(trace, message):
    with pytest.raises(pe.InputError) as info:
        pe.evaluate(ROUTE, speed_trace=trace)
    assert message in str(info.value)


def test_driving_by_name_or_dict():
    by_name = pe.evaluate(ROUTE, driving="minimum_time", trace=False).summary
    by_dict = pe.evaluate(ROUTE, driving={"mode": "minimum_time"}, trace=False).summary
    assert by_name == by_dict
    # a mode set by driving= drives every route its own way, a given trace or not
    tr = pe.evaluate(ROUTE).trace
    forced = pe.evaluate(ROUTE, speed_trace={"s_m": tr["s_m"], "speed_mps": tr["speed_mps"] * 0.5},
                         driving="minimum_time", trace=False).summary
    assert forced["time_s"] == pytest.approx(by_name["time_s"], rel=1e-12)
    many = pe.evaluate_many([ROUTE], driving="minimum_time")
    assert many[0]["mode"] == "minimum_time"
    with pytest.raises(pe.InputError, match='unknown mode "fastest"'):
        pe.evaluate(ROUTE, driving="fastest")
    with pytest.raises(pe.InputError, match="driving"):
        pe.evaluate(ROUTE, driving={"mode": "minimum_time", "dt_s": 0.1})


def test_a_file_with_traces_evaluates_like_the_cli(tmp_path, cli):
    import json

    tr = pe.evaluate(ROUTE).trace
    (tmp_path / "r.csv").write_text(
        "s_m,speed_mps\n" + "".join(f"{float(s)!r},{float(v)!r}\n" for s, v in zip(tr["s_m"], tr["speed_mps"])))
    spec = json.loads(ROUTE.to_json())
    spec["speed_trace"] = "r.csv"
    path = tmp_path / "in.json"
    path.write_text(json.dumps({"routes": [spec]}))
    rows = pe.evaluate_file(path)
    assert rows[0]["mode"] == "speed_trace", rows[0]["error"]
    out = tmp_path / "out.json"
    cli("eval", path, "--json", out, "-q")
    record = json.loads(out.read_text())[0]
    assert record["mode"] == "speed_trace"
    assert record["time_s"] == pytest.approx(rows[0]["time_s"], rel=1e-12)
    assert rows[0]["time_s"] == pytest.approx(pe.evaluate(ROUTE).summary["time_s"], rel=1e-6)


def test_the_drive_loop_reports_and_traces_its_reference_and_force():
    res = pe.evaluate(ROUTE, driving={"mode": "drive_loop", "dt_s": 0.005})
    s = res.summary
    assert s["mode"] == "drive_loop" and s["reference"] == "minimum_time"
    assert s["max_speed_error_mps"] < 0.1
    assert abs(s["stop_error_m"]) < 0.05
    assert s["time_ratio"] == pytest.approx(s["time_s"] / s["reference_time_s"], rel=1e-12)
    tr = res.trace
    assert {"reference_speed_mps", "force_n"} <= set(tr)
    assert len(tr["force_n"]) == len(tr["s_m"])
    np.testing.assert_allclose(tr["speed_mps"], tr["reference_speed_mps"], atol=0.1)
    # halving the step changes time and energy by less than 0.1 %
    half = pe.evaluate(ROUTE, driving={"mode": "drive_loop", "dt_s": 0.0025}, trace=False).summary
    for key in ("time_s", "energy_net_j"):
        assert half[key] == pytest.approx(s[key], rel=1e-3), key


def test_the_drive_loop_follows_a_given_trace():
    plain = pe.evaluate(ROUTE)
    tr = plain.trace
    slow = {"s_m": tr["s_m"], "speed_mps": tr["speed_mps"] * 0.6}
    s = pe.evaluate(ROUTE, speed_trace=slow, driving="drive_loop", trace=False).summary
    assert s["reference"] == "speed_trace"
    assert s["max_speed_error_mps"] < 0.1
    assert s["max_speed_mps"] == pytest.approx(0.6 * plain.summary["max_speed_mps"], abs=0.1)
    with pytest.raises(pe.InputError, match="motor_lag_s = 0 must be finite and positive"):
        pe.evaluate(ROUTE, driving={"mode": "drive_loop", "motor_lag_s": 0.0})


def test_comfort_keeps_its_jerk_limits_and_reports_against_minimum_time():
    plain = pe.evaluate(ROUTE, trace=False).summary
    for jerk, lateral in ((1.0, 0.5), (100.0, 100.0)):
        s = pe.evaluate(ROUTE, driving={"mode": "comfort", "max_jerk_mps3": jerk,
                                        "max_lateral_jerk_mps3": lateral}, trace=False).summary
        assert s["mode"] == "comfort"
        assert s["max_jerk_mps3"] <= jerk * (1 + 1e-9)
        assert s["max_lateral_jerk_mps3"] <= lateral * (1 + 1e-9)
        assert s["time_s"] >= plain["time_s"]
        assert s["reference_time_s"] == pytest.approx(plain["time_s"], rel=1e-12)
    # with both limits at 100 m/s³ the comfort profile is within 0.5 % of minimum time
    assert s["time_ratio"] < 1.005
    with pytest.raises(pe.InputError, match="max_lateral_jerk_mps3 = 0 must be finite and positive"):
        pe.evaluate(ROUTE, driving={"mode": "comfort", "max_lateral_jerk_mps3": 0})


def test_size_follows_the_driving():
    fastest = pe.size([ROUTE])["routes"][0]
    gentle = pe.size([ROUTE], driving="comfort")["routes"][0]
    assert gentle["error"] is None, gentle["error"]
    assert gentle["peak_motoring_force_n"] < fastest["peak_motoring_force_n"]
    assert gentle["time_s"] > fastest["time_s"]
