"""Route: waypoints from lists and arrays of any layout, elements as dicts."""

import json
import math

import numpy as np
import pytest

import prt_energy as pe


def test_waypoints_from_list_and_arrays_agree():
    pts = [[0, 0], [40, 5], [80, 30]]
    base = pe.evaluate(pe.Route.from_waypoints(pts, id="a"), trace=False).summary
    for arr in (
        np.array(pts, dtype=np.float64),
        np.array(pts, dtype=np.int32),  # converted
        np.asfortranarray(np.array(pts, dtype=np.float64)),  # not C-contiguous
        np.array([[0, 0, 9], [40, 5, 9], [80, 30, 9]], dtype=np.float64)[:, :2],  # a strided view
    ):
        got = pe.evaluate(pe.Route.from_waypoints(arr, id="a"), trace=False).summary
        assert got == base


def test_waypoints_with_elevation_have_grade():
    r = pe.Route.from_waypoints(np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 3.0]]), id="up")
    t = r.sample(0.5)
    assert t["grade"][10] == pytest.approx(0.03)
    s = pe.evaluate(r, trace=False).summary
    assert s["energy_grade_j"] == pytest.approx(1332 * 9.80665 * 3.0, rel=1e-12)


@pytest.mark.parametrize(
    "points, message",
    [
        ([[0, 0]], 'route "w": 1 waypoint(s) given, at least 2 are needed'),
        ([[0, 0], [1, float("nan")]], 'route "w": waypoint 1 has a non-finite coordinate y = NaN'),
        ([[0, 0], [5, 0], [5, 0]], 'route "w": waypoint 2 (5, 0) is 0e0 m from waypoint 1'),
        ([[0, 0, 0, 0], [1, 1, 1, 1]], r"points: shape \[2, 4\], expected \(n, 2\) or \(n, 3\)"),
        ([0, 1, 2], r"points: shape \[3\], expected"),
        ([[0, 0], [1]], "points: cannot be read as an array of numbers"),
        ([["a", "b"], [1, 2]], "points: cannot be read as an array of numbers"),
    ],
)
def test_bad_waypoints(points, message):
    with pytest.raises(pe.InputError, match=message.replace("(", r"\(").replace(")", r"\)") if "shape" not in message else message):
        pe.evaluate(pe.Route.from_waypoints(points, id="w"))


def test_elements_as_dicts_and_their_errors():
    r = pe.Route.from_elements(
        [{"type": "line", "length_m": 10}, {"type": "arc", "length_m": 5 * math.pi, "radius_m": 5, "direction": "left"}],
        id="e",
        start={"x_m": 1, "y_m": 2, "heading_deg": 90},
    )
    t = r.sample(0.1)
    assert t["x_m"][0] == 1 and t["y_m"][0] == 2
    assert t["heading_rad"][-1] == pytest.approx(math.pi / 2 + math.pi)
    with pytest.raises(pe.InputError, match='route "e": element 1: unknown field `radius`'):
        pe.Route.from_elements([{"type": "line", "length_m": 10}, {"type": "arc", "length_m": 5, "radius": 5}], id="e")
    with pytest.raises(pe.InputError, match=r'route "e" \(#0\): element 0: arc needs radius_m'):
        pe.Route.from_elements([{"type": "arc", "length_m": 5, "direction": "left"}], id="e")
    with pytest.raises(pe.InputError, match="element 0 .line.: length_m = -1 must be finite and positive"):
        pe.evaluate(pe.Route.from_elements([{"type": "line", "length_m": -1}], id="e"))


def test_json_round_trip():
    r = pe.synth_routes(3, seed=2)[1]
    back = pe.Route.from_json(r.to_json())
    assert pe.evaluate(back, trace=False).summary == pe.evaluate(r, trace=False).summary
    assert pe.Route.from_json(json.loads(r.to_json())).id == r.id
    assert repr(r).startswith("Route(")


def test_numpy_scalars_and_nan_in_elements():
    r = pe.Route.from_elements([{"type": "line", "length_m": np.int64(50)}, {"type": "arc", "length_m": np.float32(10.0),
                                 "radius_m": np.float64(20), "direction": "left"}], id="np")
    assert pe.evaluate(r, trace=False).summary["length_m"] == pytest.approx(60.0)
    with pytest.raises(pe.InputError, match="NaN or infinite"):
        pe.Route.from_elements([{"type": "line", "length_m": float("nan")}])
