"""Route, Vehicle, Limits and LossMap pickle to equal objects, at every
protocol, through a spawned multiprocessing pool and joblib, and an
unpickled route evaluates to the identical summary."""

import multiprocessing
import pickle

import joblib
import numpy as np
import pytest

import prt_energy as pe

CUSTOM_MAP = """# a custom map: radii 40 and 8 m, one cell not simulated
speed_mps,inf,40,8
2,50,61.5,90
6,400,455.25,-
12,1600,1720.125,2100
"""


def routes():
    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.uniform(4.0, 9.0, size=(40, 2)), axis=0)
    z = np.linspace(0.0, 2.5, 40)[:, None]
    return [
        pe.Route.from_waypoints(np.hstack([xy, z]), id="dense-3d", max_speed_mps=8.5),
        pe.Route.from_waypoints([[0, 0], [40, 5], [80, 30]], id="flat"),
        pe.Route.from_elements(
            [
                {"type": "line", "length_m": 20, "grade_permille": 15},
                {"type": "clothoid", "length_m": 6, "start_radius_m": None, "end_radius_m": 12, "direction": "left"},
                {"type": "arc", "length_m": 10, "radius_m": 12, "direction": "right"},
                {"type": "clothoid", "length_m": 6, "start_radius_m": 12, "end_radius_m": None, "direction": "right"},
                {"type": "line", "length_m": 30, "grade_permille": -7.25},
            ],
            id="elements",
            # a heading that degrees would not give back bit for bit
            start={"x_m": 1.5, "y_m": -2.0, "z_m": 0.25, "heading_deg": 33.3},
        ),
        pe.Route.from_json(
            {
                "id": "traced",
                "waypoints": [[0, 0], [60, 0]],
                "driving": {"mode": "drive_loop", "dt_s": 0.02},
                "speed_trace": {"t_s": [0, 5, 10, 15], "speed_mps": [0, 6, 6, 0]},
            }
        ),
        pe.Route.from_json(
            {"id": "by-distance", "waypoints": [[0, 0], [50, 0]], "speed_trace": {"s_m": [0, 25, 50], "speed_mps": [0, 5, 0]}}
        ),
    ]


@pytest.fixture
def custom_map(tmp_path):
    path = tmp_path / "custom.csv"
    path.write_text(CUSTOM_MAP)
    loss_map = pe.LossMap.from_csv(path, extrapolate=True)
    path.unlink()  # the copy must carry the grid, not the path
    return loss_map


def settings_objects(custom_map):
    return [
        pe.Vehicle(mass_kg=1412.5, drag_coefficient=0.41),
        pe.Vehicle.preset("eco-mobility"),
        pe.Limits(max_speed_mps=9.5, max_lateral_accel_mps2=1.25, max_accel_mps2=0.9, max_decel_mps2=1.1),
        pe.LossMap.preset("eco-mobility"),
        pe.LossMap.preset("eco-mobility", extrapolate=True),
        custom_map,
    ]


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_every_object_pickles_to_an_equal_one_at_every_protocol(protocol, custom_map):
    for obj in routes() + settings_objects(custom_map):
        copy = pickle.loads(pickle.dumps(obj, protocol=protocol))
        assert type(copy) is type(obj)
        assert copy == obj, obj
        assert hash(copy) == hash(obj)
        assert repr(copy) == repr(obj)


def test_equality_compares_content(custom_map):
    a, b = routes()[:2]
    assert a != b and a != "dense-3d" and not (a == 1)
    assert pe.Route.from_waypoints([[0, 0], [1, 0]], id="a") == pe.Route.from_waypoints(np.array([[0.0, 0.0], [1.0, 0.0]]), id="a")
    assert pe.Route.from_waypoints([[0, 0], [1, 0]], id="a") != pe.Route.from_waypoints([[0, 0], [1, 0]], id="b")
    assert pe.Limits() == pe.Limits() and pe.Limits() != pe.Limits(max_speed_mps=9)
    assert pe.LossMap.preset("eco-mobility") != pe.LossMap.preset("eco-mobility", extrapolate=True)
    assert custom_map != pe.LossMap.preset("eco-mobility", extrapolate=True)
    # equal objects hash alike, so they stay usable in sets and as dict keys
    objs = routes() + settings_objects(custom_map)
    assert len(set(objs) | {pickle.loads(pickle.dumps(o)) for o in objs}) == len(objs)
    zero, minus_zero = pe.Vehicle(yaw_inertia_kgm2=0.0), pe.Vehicle(yaw_inertia_kgm2=-0.0)
    assert zero == minus_zero and hash(zero) == hash(minus_zero)


def test_a_custom_loss_map_keeps_its_grid_and_its_filled_cell(custom_map):
    copy = pickle.loads(pickle.dumps(custom_map))
    np.testing.assert_array_equal(copy.speeds_mps, custom_map.speeds_mps)
    np.testing.assert_array_equal(copy.curvatures_per_m, custom_map.curvatures_per_m)
    np.testing.assert_array_equal(copy.given, custom_map.given)
    assert not copy.given[2, 2]  # the '-' at 6 m/s, 8 m
    for v, k in [(4.0, 0.06), (6.0, 0.125), (12.5, 0.01)]:  # the last beyond the map: extrapolated
        assert copy.power_loss_w(v, k) == custom_map.power_loss_w(v, k)


def test_an_unpickled_route_evaluates_to_the_identical_summary(custom_map):
    vehicle, _, limits, *_ = settings_objects(custom_map)
    for route in routes():
        copy = pickle.loads(pickle.dumps(route))
        for loss_map in (None, custom_map, pickle.loads(pickle.dumps(custom_map))):
            one = pe.evaluate(route, vehicle=vehicle, limits=limits, loss_map=loss_map, step_m=0.25, trace=False).summary
            two = pe.evaluate(
                copy,
                vehicle=pickle.loads(pickle.dumps(vehicle)),
                limits=pickle.loads(pickle.dumps(limits)),
                loss_map=loss_map,
                step_m=0.25,
                trace=False,
            ).summary
            assert two == one and one["error"] is None, route.id


def test_objects_cross_a_spawned_pool_and_evaluate_there_as_here(custom_map):
    objs = routes() + settings_objects(custom_map)
    vehicle, _, limits, *_ = settings_objects(custom_map)
    here = pe.evaluate_many(routes(), vehicle, custom_map, limits, step_m=0.5, threads=1)
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        # tuple([obj]) in the child sends obj there and back
        back = pool.map(tuple, [[o] for o in objs])
        there = pool.apply(pe.evaluate_many, (routes(), vehicle, custom_map, limits), {"step_m": 0.5, "threads": 1})
    assert [b[0] for b in back] == objs
    assert there == here


def test_joblib_sends_them_to_its_workers(custom_map):
    vehicle, _, limits, *_ = settings_objects(custom_map)
    rs = routes()
    chunks = [rs[:2], rs[2:]]
    out = joblib.Parallel(n_jobs=2, backend="loky")(
        joblib.delayed(pe.evaluate_many)(c, vehicle, custom_map, limits, step_m=0.5, threads=1) for c in chunks
    )
    assert out[0] + out[1] == pe.evaluate_many(rs, vehicle, custom_map, limits, step_m=0.5, threads=1)


def test_a_state_from_another_build_is_refused_by_name():
    route = routes()[0]
    constructor, (state,) = route.__reduce__()
    with pytest.raises(pe.InputError, match=r"cannot unpickle a Route: its state is version 99"):
        constructor((99,) + state[1:])
    with pytest.raises(pe.InputError, match="cannot unpickle a Route: waypoints: 7 bytes"):
        constructor(state[:3] + (("waypoints", b"\0" * 7),) + state[4:])
    constructor, (state,) = pe.LossMap.preset("eco-mobility").__reduce__()
    with pytest.raises(pe.InputError, match=r"grid's speed_mps axis"):
        constructor(state[:2] + ([0.0, 2.0, 1.0],) + state[3:])
    constructor, (state,) = pe.Vehicle().__reduce__()
    with pytest.raises(pe.InputError, match="mass_kg"):
        constructor((state[0], -1.0) + state[2:])


def test_a_route_along_network_links_keeps_its_links():
    # the Python API makes no link route (those come from a network file), so
    # one is made from a state: a waypoint link, then an element link from its end
    make, (state,) = pe.Route.from_waypoints([[0, 0], [1, 0]], id="x").__reduce__()
    link_a = ("L1", ("waypoints", np.array([[0, 0, 0], [25, 0, 0.2], [50, 0, 0.5]], dtype="<f8").tobytes()), 7.5, "north")
    link_b = ("L2", ("elements", (50.0, 0.0, 0.5, 0.0), [("line", 30.0, 0.0), ("arc", 15.7, 0.0, 20.0, "left")]), None, None)
    route = make((state[0], "A->B", None, ("chain", [link_a, link_b]), None, None))
    assert repr(route) == 'Route("A->B", 2 links)'
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        copy = pickle.loads(pickle.dumps(route, protocol=protocol))
        assert copy == route
    one = pe.evaluate(route, step_m=0.25, trace=False).summary
    assert one["error"] is None and one["length_m"] > 95
    assert pe.evaluate(copy, step_m=0.25, trace=False).summary == one
    # the link's own speed limit is kept: it caps the route's top speed
    slow = make((state[0], "A->B", None, ("chain", [link_a[:2] + (3.0, None), link_b]), None, None))
    assert pe.evaluate(slow, step_m=0.25, trace=False).summary["time_s"] > one["time_s"]
