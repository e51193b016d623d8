"""evaluate and power_breakdown: the closed-form cases and Table 2 from Python."""

import math

import numpy as np
import pytest

import prt_energy as pe

# Table 2: V [m/s] -> P_W1 [kW] (no wind), P_W2 [kW] (25 km/h head wind)
TABLE2_AERO = {0.1: (0.000, 0.006), 0.5: (0.000, 0.034), 1: (0.001, 0.077), 1.5: (0.004, 0.131),
               2: (0.010, 0.196), 2.5: (0.019, 0.273), 5: (0.153, 0.874), 7.5: (0.517, 1.917),
               10: (1.225, 3.517), 12.5: (2.392, 5.788), 15: (4.134, 8.847)}


def test_table2_aerodynamic_power_to_the_printed_digit():
    for v, (pw1, pw2) in TABLE2_AERO.items():
        calm = pe.power_breakdown(v, 0.0, 0.0)["power_aero_w"]
        windy = pe.power_breakdown(v, 0.0, 0.0, headwind_mps=25 / 3.6)["power_aero_w"]
        assert round(calm / 1000, 3) == pw1, v
        assert round(windy / 1000, 3) == pw2, v


def test_trapezoid_500m_takes_60s():
    r = pe.Route.from_elements([{"type": "line", "length_m": 500}], id="s")
    res = pe.evaluate(r)
    assert res.summary["time_s"] == pytest.approx(60.0, rel=1e-12)
    assert res.summary["max_speed_mps"] == 10.0
    tr = res.trace
    assert set(tr) == {"s_m", "t_s", "speed_mps", "accel_mps2", "curvature_per_m", "grade", "power_kinetic_w",
                       "power_aero_w", "power_loss_w", "power_grade_w", "power_traction_w"}
    assert all(a.dtype == np.float64 and a.ndim == 1 and len(a) == 5001 for a in tr.values())
    parts = tr["power_kinetic_w"] + tr["power_aero_w"] + tr["power_loss_w"] + tr["power_grade_w"]
    np.testing.assert_allclose(parts, tr["power_traction_w"], rtol=1e-12, atol=1e-9)
    energy = np.sum(tr["power_traction_w"][:-1] * np.diff(tr["t_s"]))
    assert energy == pytest.approx(res.summary["energy_net_j"], rel=1e-9)


def test_triangle_closed_form():
    s = pe.evaluate(pe.Route.from_elements([{"type": "line", "length_m": 30}]), trace=False).summary
    assert s["time_s"] == pytest.approx(2 * math.sqrt(30), rel=1e-12)
    assert s["max_speed_mps"] == pytest.approx(math.sqrt(30), rel=1e-12)


def test_constant_radius_arc_at_the_lateral_limit():
    r = 20.0
    s = pe.evaluate(pe.Route.from_elements([{"type": "arc", "length_m": 200, "radius_m": r, "direction": "right"}]), trace=False).summary
    v = math.sqrt(1.5 * r)
    assert s["max_speed_mps"] == pytest.approx(v, rel=1e-12)
    assert s["time_s"] == pytest.approx(200 / v + v, rel=1e-9)
    assert s["max_lateral_accel_mps2"] == pytest.approx(1.5, rel=1e-12)


def test_settings_are_used():
    r = pe.Route.from_elements([{"type": "line", "length_m": 300}])
    base = pe.evaluate(r, trace=False).summary
    heavy = pe.evaluate(r, vehicle=pe.Vehicle(mass_kg=2000), trace=False).summary
    slow = pe.evaluate(r, limits=pe.Limits(max_speed_mps=5), trace=False).summary
    windy = pe.evaluate(r, headwind_mps=5, trace=False).summary
    assert heavy["peak_power_w"] > base["peak_power_w"]
    assert slow["max_speed_mps"] == 5 and slow["time_s"] > base["time_s"]
    assert windy["energy_aero_j"] > 2 * base["energy_aero_j"]
    assert pe.evaluate(r, trace=False).trace is None
    with pytest.raises(pe.InputError, match="step_m = 0 must be finite and positive"):
        pe.evaluate(r, step_m=0)


def test_outside_the_loss_map_is_typed():
    tight = pe.Route.from_elements([{"type": "line", "length_m": 34.2}, {"type": "arc", "length_m": 5, "radius_m": 2.1, "direction": "right"},
                                    {"type": "line", "length_m": 10}], id="r17")
    with pytest.raises(pe.OutsideLossMapError, match="^route \"r17\": radius 2.1 m at s = 34.2 m is below the loss map's smallest radius 3 m$"):
        pe.evaluate(tight)
    with pytest.raises(pe.PrtEnergyError):
        pe.evaluate(tight)


def test_power_breakdown_vectorised_equals_elementwise():
    rng = np.random.default_rng(3)
    n = 1000
    v = rng.uniform(0, 12, n)
    a = rng.uniform(-1, 1, n)
    k = rng.uniform(-0.1, 0.1, n)
    kd = rng.uniform(-0.01, 0.01, n)
    g = rng.uniform(-0.04, 0.04, n)
    out = pe.power_breakdown(v, a, k, kd, g, 2.0)
    assert all(isinstance(x, np.ndarray) and x.shape == (n,) for x in out.values())
    for i in range(0, n, 97):
        one = pe.power_breakdown(float(v[i]), float(a[i]), float(k[i]), float(kd[i]), float(g[i]), 2.0)
        for key, value in one.items():
            assert isinstance(value, float)
            assert out[key][i] == value, key
    # a list works like an array, numbers broadcast
    listed = pe.power_breakdown(list(v[:5]), 0.5, 0.0)
    arrayed = pe.power_breakdown(v[:5], np.full(5, 0.5), np.zeros(5))
    for key in listed:
        np.testing.assert_array_equal(listed[key], arrayed[key])


def test_power_breakdown_parts_and_errors():
    p = pe.power_breakdown(5.0, 0.5, 1 / 20, 0.01, 0.01)
    omega, eps = 5 / 20, 0.5 / 20 + 5 * 0.01
    assert p["power_kinetic_w"] == pytest.approx(1332 * 1.062 * 5 * 0.5 + 1800 * omega * eps, rel=1e-12)
    assert p["power_loss_w"] == 4010.0
    assert p["power_traction_w"] == pytest.approx(sum(p[k] for k in ("power_kinetic_w", "power_aero_w", "power_loss_w", "power_grade_w")))
    with pytest.raises(pe.OutsideLossMapError, match="speed_mps = 16 is outside the loss map"):
        pe.power_breakdown(16.0, 0.0, 0.0)
    with pytest.raises(pe.OutsideLossMapError, match="^element 2: "):
        pe.power_breakdown(np.array([1.0, 2.0, 20.0]), 0.0, 0.0)
    with pytest.raises(pe.InputError, match="accel_mps2: 2 values, but an earlier argument has 3"):
        pe.power_breakdown(np.ones(3), np.ones(2), 0.0)
    with pytest.raises(pe.InputError, match="grade = NaN must be finite"):
        pe.power_breakdown(1.0, 0.0, 0.0, grade=float("nan"))
    with pytest.raises(pe.InputError, match="2-D array"):
        pe.power_breakdown(np.ones((2, 2)), 0.0, 0.0)
    with pytest.raises(pe.InputError, match="speed_mps = -1 must not be negative"):
        pe.power_breakdown(-1.0, 0.0, 0.0)
    with pytest.raises(pe.InputError, match="cannot be read as an array"):
        pe.power_breakdown("fast", 0.0, 0.0)


def test_help_reads_well():
    for obj in (pe.evaluate, pe.evaluate_many, pe.evaluate_file, pe.power_breakdown, pe.synth_routes, pe.Route, pe.Route.from_waypoints,
                pe.Route.from_elements, pe.Vehicle, pe.Limits, pe.LossMap, pe.LossMap.from_csv, pe.Result, pe.InputError, pe.OutsideLossMapError):
        assert obj.__doc__ and len(obj.__doc__.strip()) > 20, obj


def test_trace_is_built_once_and_settings_checked_once():
    res = pe.evaluate(pe.Route.from_elements([{"type": "line", "length_m": 100}]))
    assert res.trace is res.trace
    with pytest.raises(pe.InputError, match="headwind_mps = NaN must be finite"):
        pe.evaluate_many([pe.Route.from_elements([{"type": "line", "length_m": 100}])], headwind_mps=float("nan"))
    with pytest.raises(pe.InputError, match="step_m = -1 must be finite and positive"):
        pe.evaluate_many([pe.Route.from_elements([{"type": "line", "length_m": 100}])], step_m=-1)
    with pytest.raises(pe.InputError, match="threads = 100000: at most"):
        pe.evaluate_many([], threads=100000)
    with pytest.raises(pe.InputError, match="speed_mps: None is not a number"):
        pe.power_breakdown(None, 0.0, 0.0)  # type: ignore[arg-type]
