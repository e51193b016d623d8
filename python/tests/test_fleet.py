"""pe.Fleet: pods a simulator steps. Feeding evaluate's own trace into
``advance`` gives evaluate's energies; ``step`` moves pods itself; a bad
step raises and moves no pod."""

import numpy as np
import pytest

import prt_energy as pe

ROUTES = [
    pe.Route.from_elements([
        {"type": "line", "length_m": 40, "grade_permille": 20},
        {"type": "clothoid", "length_m": 10, "end_radius_m": 15, "direction": "left"},
        {"type": "arc", "length_m": 20, "radius_m": 15, "direction": "left"},
        {"type": "clothoid", "length_m": 10, "start_radius_m": 15, "direction": "left"},
        {"type": "line", "length_m": 60, "grade_permille": -10},
    ], id="curved"),
    pe.Route.from_waypoints(np.array([[0, 0, 0], [40, 5, 0.5], [80, 30, 1.5], [120, 30, 1.0]]), id="spline"),
]
ENERGIES = ["energy_net_j", "energy_motoring_j", "energy_braking_j", "energy_kinetic_j",
            "energy_aero_j", "energy_loss_j", "energy_grade_j"]


def test_feeding_evaluates_trace_into_advance_gives_its_energies():
    for headwind in (0.0, 4.0):
        results = [pe.evaluate(r, headwind_mps=headwind) for r in ROUTES]
        fleet = pe.Fleet(ROUTES, headwind_mps=headwind)
        pods = [fleet.add(r.id) for r in ROUTES]
        assert pods == [0, 1] and len(fleet) == 2
        traces = [r.trace for r in results]
        n = max(len(t["t_s"]) for t in traces)
        for k in range(1, n):
            # a pod whose trace has ended stands where it arrived (dt > 0, no motion)
            dt = np.array([t["t_s"][min(k, len(t["t_s"]) - 1)] - t["t_s"][min(k - 1, len(t["t_s"]) - 1)]
                           or 1.0 for t in traces])
            s = np.array([t["s_m"][min(k, len(t["s_m"]) - 1)] for t in traces])
            v = np.array([t["speed_mps"][min(k, len(t["speed_mps"]) - 1)] for t in traces])
            powers = fleet.advance(dt, s, v)
            assert set(powers) == {"power_kinetic_w", "power_aero_w", "power_loss_w",
                                   "power_grade_w", "power_traction_w"}
        columns = fleet.columns()
        for i, res in enumerate(results):
            for key in ENERGIES:
                want = res.summary[key]
                assert columns[key][i] == pytest.approx(want, rel=1e-9, abs=1e-6), (res.summary["route_id"], key)
        np.testing.assert_allclose(fleet.energy_net_j, columns["energy_net_j"])


def test_step_moves_pods_itself_and_queries_answer_for_controllers():
    fleet = pe.Fleet(ROUTES[:1])
    fleet.add("curved")
    fleet.add("curved")
    for _ in range(50):
        out = fleet.step(0.1, np.array([1.0, 0.5]))
    np.testing.assert_allclose(fleet.speed_mps, [5.0, 2.5], rtol=1e-9)
    np.testing.assert_allclose(fleet.s_m, [12.5, 6.25], rtol=1e-9)
    assert (out["power_traction_w"] > 0).all()
    assert (fleet.energy_motoring_j > 0).all()
    limit = fleet.speed_limit_mps(np.array([5.0, 65.0]))
    assert limit[0] == pytest.approx(10.0)
    assert limit[1] == pytest.approx(np.sqrt(1.5 * 15), rel=1e-6)
    profile = fleet.minimum_time_speed_mps(0.0)
    np.testing.assert_allclose(profile, 0.0, atol=1e-12)


def test_a_bad_step_raises_and_moves_no_pod():
    fleet = pe.Fleet(ROUTES)
    fleet.add("curved")
    fleet.add("spline")
    fleet.step(1.0, 1.0)
    before = fleet.columns()
    with pytest.raises(pe.PrtEnergyError) as info:
        fleet.advance(1.0, np.array([1.0, 0.1]), np.array([1.0, 1.0]))
    assert "pod 1" in str(info.value)
    after = fleet.columns()
    for key in before:
        np.testing.assert_array_equal(before[key], after[key])
    with pytest.raises(pe.InputError, match="3 values for 2 pods"):
        fleet.step(1.0, np.array([1.0, 1.0, 1.0]))
    with pytest.raises(pe.InputError):
        fleet.add("nowhere")
