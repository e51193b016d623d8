"""Hardening: every input gets a typed error (never a panic, an abort or an
infinity), numpy values that are not real numbers are refused, synthesized
routes keep to their length bounds, and batch calls stop at a signal."""

import json
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import prt_energy as pe
from conftest import EXAMPLES

# --- synth: typed errors for every input, lengths within the bounds ---------


@pytest.mark.parametrize(
    ("kwargs", "field", "value"),
    [
        ({"max_length_m": 1e9}, "max_length_m", 1e9),
        ({"min_length_m": 2e6, "max_length_m": 3e6}, "min_length_m", 2e6),
        ({"max_length_m": float("inf")}, "max_length_m", math.inf),
        ({"min_length_m": float("nan")}, "min_length_m", None),
        ({"min_length_m": 5.0}, "min_length_m", 5.0),
        ({"min_length_m": 100.0, "max_length_m": 50.0}, "max_length_m", 50.0),
    ],
)
def test_synth_options_are_typed_errors(kwargs, field, value):
    with pytest.raises(pe.InputError) as err:
        pe.synth_routes(5, **kwargs)
    assert err.value.kind == "InvalidSynthOption"
    assert err.value.field == field
    assert field in str(err.value)
    if value is None:
        assert math.isnan(err.value.value)
    else:
        assert err.value.value == value


@pytest.mark.parametrize("count", [10**9, 10**7 + 1, 2**64, 10**30, -1])
def test_synth_counts_are_bounded(count):
    # 10**9 once asked for 96 GB up front and aborted the interpreter
    with pytest.raises(pe.InputError) as err:
        pe.synth_routes(count)
    assert err.value.kind == "InvalidSynthOption"
    assert err.value.field == "count"
    assert "count" in str(err.value)
    assert pe.synth_routes(0) == []


def test_synth_at_the_longest_length_gives_routes_of_that_length():
    # min = max = 1000 km once panicked: the arrival straight overshot the core's limit
    routes = pe.synth_routes(3, seed=2, min_length_m=1e6, max_length_m=1e6)
    for r in routes:
        s = pe.evaluate(r, step_m=2.0, trace=False).summary
        assert s["length_m"] == 1e6, (r.id, s["length_m"])


@pytest.mark.parametrize("seed", [1, 2, 3, 17, 2**63 + 5])
@pytest.mark.parametrize(
    ("min_m", "max_m"),
    [(50.0, 2000.0), (100.0, 600.0), (600.0, 600.0), (10.0, 10.0), (10.0, 25.0), (300.0, 300.25), (1500.0, 9000.0)],
)
def test_every_synthesized_route_is_within_its_bounds(seed, min_m, max_m):
    routes = pe.synth_routes(60, seed, min_length_m=min_m, max_length_m=max_m)
    for d in pe.evaluate_many(routes, step_m=0.25):
        assert d["error"] is None, d
        assert min_m <= d["length_m"] <= max_m, (d["route_id"], d["length_m"])


def test_the_clis_synth_keeps_to_its_bounds_and_never_panics(cli, tmp_path):
    out = tmp_path / "s.json"
    # "Longest route, m": 600 once gave 814 m
    cli("synth", "--routes", 200, "--min-length", 100, "--max-length", 600, "-o", out)
    lengths = [d["length_m"] for d in pe.evaluate_file(out, step_m=0.5)]
    assert len(lengths) == 200 and all(100 <= x <= 600 for x in lengths), max(lengths)
    for args in (["--max-length", "1e9"], ["--min-length", "1000000", "--max-length", "1e7"]):
        run = cli("synth", "--routes", 5, *args, "-o", tmp_path / "x.json", check=False)
        assert run.returncode == 2, run.stderr
        assert "panicked" not in run.stderr and "max_length" in run.stderr.replace("-", "_"), run.stderr
    cli("synth", "--routes", 2, "--min-length", 1000000, "--max-length", 1000000, "-o", tmp_path / "long.json")


# --- power_breakdown: never an infinity, implausible states refused --------


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ({"accel_mps2": 1e308}, "accel_mps2"),
        ({"accel_mps2": -1e308}, "accel_mps2"),
        ({"grade": 1e308}, "grade"),
        ({"grade": 1e6}, "grade"),
        ({"grade": -1.5}, "grade"),
        ({"headwind_mps": 1e200}, "headwind_mps"),
        ({"curvature_rate_per_m_s": 1e308}, "curvature_rate_per_m_s"),
    ],
)
def test_power_breakdown_refuses_implausible_states(args, field):
    state = {"speed_mps": 5.0, "accel_mps2": 0.5, "curvature_per_m": 0.01, **args}
    with pytest.raises(pe.InputError) as err:
        pe.power_breakdown(**state)
    assert err.value.field == field
    assert field in str(err.value)
    assert err.value.value == args[field]
    assert len(str(err.value)) < 200, str(err.value)
    # in an array, the element is named
    arrays = {k: np.array([v, v, v]) if k == field else v for k, v in state.items()}
    arrays[field][:2] = 0.0
    with pytest.raises(pe.InputError, match=f"^element 2: {field} = "):
        pe.power_breakdown(**arrays)


def test_power_breakdown_results_are_finite_or_an_error():
    # a vehicle with absurd numbers gives an infinite power: an error naming it
    heavy = pe.Vehicle(mass_kg=1e306)
    with pytest.raises(pe.InputError) as err:
        pe.power_breakdown(5.0, 100.0, 0.0, vehicle=heavy)
    assert err.value.field == "power_kinetic_w"
    assert err.value.kind == "NonFiniteBreakdown"
    assert "not finite" in str(err.value)
    assert math.isfinite(pe.power_breakdown(5.0, 0.0, 0.0, vehicle=heavy)["power_traction_w"])
    with pytest.raises(pe.InputError, match="^element 1: power_kinetic_w = inf is not finite"):
        pe.power_breakdown(np.array([5.0, 5.0]), np.array([0.0, 100.0]), 0.0, vehicle=heavy)
    # an extrapolating map far outside gives no infinity either
    wide = pe.LossMap.preset("eco-mobility", extrapolate=True)
    for speed in (1e6, 1e200):
        with pytest.raises(pe.InputError) as err:
            pe.power_breakdown(speed, 0.0, 0.0, loss_map=wide)
        assert err.value.field == "speed_mps"
    with pytest.raises(pe.InputError) as err:
        pe.power_breakdown(5.0, 0.0, 1e300, loss_map=wide)
    assert err.value.field == "curvature_per_m"


def test_power_breakdown_still_takes_plausible_extremes():
    p = pe.power_breakdown(15.0, 9.81, 1 / 3, 50.0, 1.0, 50.0)
    assert all(math.isfinite(v) for v in p.values())
    p = pe.power_breakdown(0.0, -50.0, -1 / 3, -50.0, -1.0, -50.0)
    assert all(math.isfinite(v) for v in p.values())
    wide = pe.LossMap.preset("eco-mobility", extrapolate=True)
    assert math.isfinite(pe.power_breakdown(40.0, 0.0, 0.5, loss_map=wide)["power_traction_w"])


# --- numpy values that are not real numbers --------------------------------


def _not_real_inputs():
    masked = np.ma.masked_array([5.0, 1e9, 6.0], mask=[False, True, False])
    return {
        "complex array": np.array([5.0 + 1j, 6.0]),
        "complex zero imaginary": np.array([5.0 + 0j, 6.0 + 0j]),
        "complex scalar": np.complex128(5.0 + 2j),
        "complex64": np.array([5.0, 6.0], dtype=np.complex64),
        "masked array": masked,
        "masked nothing": np.ma.masked_array([5.0, 6.0, 7.0], mask=False),
        "bool array": np.array([True, False]),
        "bool scalar": np.True_,
        "text array": np.array(["5", "6"]),
        "object array": np.array([5.0, None], dtype=object),
        "datetime": np.array(["2024-01-01"], dtype="datetime64[D]"),
    }


@pytest.mark.parametrize("name", list(_not_real_inputs()))
def test_power_breakdown_refuses_arrays_that_are_not_real_numbers(name):
    value = _not_real_inputs()[name]
    for arg in ("speed_mps", "accel_mps2", "grade"):
        state = {"speed_mps": 5.0, "accel_mps2": 0.0, "curvature_per_m": 0.0, arg: value}
        with pytest.raises(pe.InputError) as err:
            pe.power_breakdown(**state)
        assert str(err.value).startswith(f"{arg}: "), str(err.value)
        assert err.value.kind == "InvalidArgument" and err.value.field == arg


@pytest.mark.parametrize("name", ["complex array", "masked array", "masked nothing", "bool array", "text array"])
def test_waypoints_refuse_arrays_that_are_not_real_numbers(name):
    points = {
        "complex array": np.array([[0, 0], [10, 1j], [20, 0]]),
        "masked array": np.ma.masked_array([[0.0, 0.0], [10.0, 5.0], [20.0, 0.0]], mask=[[0, 0], [0, 1], [0, 0]]),
        "masked nothing": np.ma.masked_array([[0.0, 0.0], [10.0, 5.0], [20.0, 0.0]]),
        "bool array": np.array([[False, False], [True, True], [True, False]]),
        "text array": np.array([["0", "0"], ["10", "5"], ["20", "0"]]),
    }[name]
    with pytest.raises(pe.InputError, match="^points: ") as err:
        pe.Route.from_waypoints(points)
    assert err.value.field == "points"


def test_integer_and_other_real_arrays_are_converted():
    ints = pe.power_breakdown(np.array([5, 6], dtype=np.int32), np.int64(0), 0)
    floats = pe.power_breakdown(np.array([5.0, 6.0]), 0.0, 0.0)
    for key in floats:
        np.testing.assert_array_equal(ints[key], floats[key])
    f32 = pe.power_breakdown(np.array([5.0, 6.0], dtype=np.float32), np.uint8(0), 0.0)
    np.testing.assert_array_equal(f32["power_aero_w"], floats["power_aero_w"])
    strided = np.array([5.0, 0.0, 6.0, 0.0])[::2]
    np.testing.assert_array_equal(pe.power_breakdown(strided, 0, 0)["power_aero_w"], floats["power_aero_w"])
    r = pe.Route.from_waypoints(np.array([[0, 0], [10, 5], [20, 0]], dtype=np.int16))
    assert r.sample(1.0)["s_m"][-1] > 20


def test_element_dicts_refuse_numpy_values_that_are_not_real_numbers():
    arc = {"type": "arc", "length_m": 10.0, "radius_m": 20.0, "direction": "left"}
    assert pe.Route.from_elements([{**arc, "radius_m": np.float32(20.0), "length_m": np.int64(10)}]).id == "route"
    for bad in (np.complex128(20 + 5j), np.complex64(20), np.ma.masked):
        with pytest.raises(pe.InputError, match="elements"):
            pe.Route.from_elements([{**arc, "radius_m": bad}])
    with pytest.raises(pe.InputError, match="start"):
        pe.Route.from_elements([arc], start={"x_m": np.complex128(1 + 1j)})


@pytest.mark.parametrize(
    "bad", [np.complex128(3 + 4j), np.complex64(3), 3 + 0j, np.True_, True, np.ma.masked], ids=repr
)
def test_number_arguments_refuse_values_that_are_not_real_numbers(bad):
    # float() would drop the imaginary part (with a warning at most), read a mask as a number
    r = pe.Route.from_elements([{"type": "line", "length_m": 100}])
    calls = [
        ("headwind_mps", lambda: pe.evaluate(r, headwind_mps=bad)),
        ("step_m", lambda: pe.evaluate_many([r], step_m=bad)),
        ("step_m", lambda: r.sample(bad)),
        ("headwind_mps", lambda: pe.evaluate_file(EXAMPLES / "fig8.json", headwind_mps=bad)),
        ("max_length_m", lambda: pe.synth_routes(2, max_length_m=bad)),
        ("mass_kg", lambda: pe.Vehicle(mass_kg=bad)),
        ("max_accel_mps2", lambda: pe.Limits(max_accel_mps2=bad)),
        ("max_speed_mps", lambda: pe.Route.from_waypoints([[0, 0], [10, 0]], max_speed_mps=bad)),
        ("speed_mps", lambda: pe.LossMap.preset("eco-mobility").power_loss_w(bad, 0.0)),
    ]
    for name, call in calls:
        with pytest.raises(pe.InputError, match=f"^{name}: .* not a real number") as err:
            call()
        assert err.value.field == name


def test_number_arguments_take_numpy_and_python_numbers():
    from decimal import Decimal

    r = pe.Route.from_elements([{"type": "line", "length_m": 100}])
    base = pe.evaluate(r, headwind_mps=2.0, step_m=0.5, trace=False).summary
    for wind, step in ((np.float32(2.0), np.float64(0.5)), (np.int64(2), Decimal("0.5")), (2, 0.5)):
        assert pe.evaluate(r, headwind_mps=wind, step_m=step, trace=False).summary == base
    assert pe.Limits(max_speed_mps=np.int16(8)).max_speed_mps == 8.0
    assert pe.Vehicle(mass_kg=np.float32(1400)).mass_kg == 1400.0
    assert pe.Vehicle(mass_kg=None).mass_kg == pe.Vehicle().mass_kg
    with pytest.raises(TypeError):
        pe.evaluate(r, headwind_mps="2")  # type: ignore[arg-type]


# --- batch calls stop within a second of a signal ---------------------------

INTERRUPTED = textwrap.dedent(
    """
    import json, os, signal, sys, threading, time
    import prt_energy as pe
    path, call = sys.argv[1], sys.argv[2]
    sent = []
    def fire():
        time.sleep(1.0)
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    calls = {
        # two threads, so the work outlasts the second whatever the machine
        "evaluate_file": lambda: pe.evaluate_file(path, step_m=0.01, threads=2),
        "evaluate_many": lambda: pe.evaluate_many(routes, step_m=0.01, threads=2),
        # a FIFO no one writes: the read blocks until given up
        "evaluate_file_fifo": lambda: pe.evaluate_file(path),
        "synth_routes": lambda: pe.synth_routes(1_000_000),
    }
    routes = pe.synth_routes(2000, seed=1) if call == "evaluate_many" else None
    threading.Thread(target=fire, daemon=True).start()
    started = time.monotonic()
    try:
        out = calls[call]()
    except KeyboardInterrupt:
        latency = time.monotonic() - sent[0]
        # still usable, and from several threads at once
        ok = pe.evaluate_many(pe.synth_routes(20, seed=3), step_m=0.5)
        assert all(d["error"] is None for d in ok)
        print(json.dumps({"latency": latency}))
        sys.exit(0)
    print(json.dumps({"finished_after": time.monotonic() - started, "results": len(out)}))
    sys.exit(1)
    """
)


@pytest.mark.parametrize("call", ["evaluate_file", "evaluate_many", "synth_routes", "evaluate_file_fifo"])
def test_a_batch_call_stops_within_a_second_of_sigint(call, tmp_path):
    path = EXAMPLES / "synth-2000.json"
    if call == "evaluate_file_fifo":
        path = tmp_path / "in.json"
        os.mkfifo(path)
    run = subprocess.run(
        [sys.executable, "-c", INTERRUPTED, str(path), call],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    assert run.returncode == 0, (run.stdout, run.stderr)
    latency = json.loads(run.stdout.strip().splitlines()[-1])["latency"]
    print(f"{call}: KeyboardInterrupt {latency * 1000:.0f} ms after SIGINT")
    assert latency < 1.5, latency
