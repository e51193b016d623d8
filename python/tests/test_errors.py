"""Exceptions carry the core error's data as attributes, typed in the stub."""

import json

import numpy as np
import pytest

import prt_energy as pe


def test_an_outside_map_error_names_route_field_value_and_position():
    route = pe.Route.from_elements(
        [{"type": "arc", "length_m": 5, "radius_m": 2, "direction": "left"}, {"type": "line", "length_m": 20}],
        id="r17",
    )
    with pytest.raises(pe.OutsideLossMapError) as err:
        pe.evaluate(route)
    e = err.value
    assert e.kind == "CurvatureOutsideLossMap"
    assert e.route_id == "r17"
    assert e.field == "radius_m"
    assert e.value == 2.0
    assert e.s_m == pytest.approx(0.05)  # the first segment's middle; the message rounds it
    assert str(e) == 'route "r17": radius 2 m at s = 0.1 m is below the loss map\'s smallest radius 3 m'


def test_an_element_error_names_its_route_and_field():
    with pytest.raises(pe.InputError) as err:
        pe.Route.from_elements([{"type": "arc", "length_m": 5, "direction": "left"}], id="q")
    assert err.value.route_id == "q"
    assert err.value.field == "radius_m"
    assert err.value.kind == "MissingElementField"


def test_a_network_without_a_path_is_a_network_error(tmp_path):
    net = {
        "nodes": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 50, "y_m": 0}],
        "links": [{"id": "ab", "from": "a", "to": "b", "elements": [{"type": "line", "length_m": 50}]}],
        "stations": [{"id": "A", "node": "a"}, {"id": "B", "node": "b"}],
        "station_pairs": [["B", "A"], ["A", "B"]],
    }
    path = tmp_path / "net.json"
    path.write_text(json.dumps(net))
    out = pe.evaluate_file(path)
    assert [r["route_id"] for r in out] == ["B->A", "A->B"]
    assert out[1]["error"] is None
    assert "no path along the one-way links from station \"B\"" in out[0]["error"]


def test_a_vectorised_error_names_the_element_and_keeps_its_data():
    with pytest.raises(pe.OutsideLossMapError) as err:
        pe.power_breakdown(speed_mps=np.array([3.0, 16.0]), accel_mps2=0.0, curvature_per_m=0.0)
    e = err.value
    assert str(e).startswith("element 1: ")
    assert e.kind == "StateOutsideLossMap"
    assert e.field == "speed_mps"
    assert e.value == 16.0
    assert e.route_id is None and e.s_m is None


def test_every_exception_has_the_attributes_even_when_the_bindings_raise_it():
    with pytest.raises(pe.InputError) as err:
        pe.Route.from_waypoints(np.zeros((3, 4)))
    for name in ("kind", "route_id", "field", "value", "s_m"):
        assert hasattr(err.value, name)
    assert issubclass(pe.NetworkError, pe.InputError)
