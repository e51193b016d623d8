"""size and size_file: the sizing of routes, the same numbers as `prt-energy size`."""

import json
import math

import numpy as np
import pytest

import prt_energy as pe


def straight(length_m, id):
    return pe.Route.from_elements([{"type": "line", "length_m": length_m}], id=id)


def test_size_returns_dicts_and_arrays():
    routes = [straight(100, "short"), straight(300, "long")]
    out = pe.size(routes, {"fleet": {"headway_s": 5}})
    assert [r["route_id"] for r in out["routes"]] == ["short", "long"]
    long = out["routes"][1]
    assert long["error"] is None
    assert long["sc_energy_j"] > out["routes"][0]["sc_energy_j"] > 0
    # the C formula with the default 400 V and 200 V
    assert math.isclose(long["sc_capacitance_f"], 2 * long["sc_energy_j"] / (400**2 - 200**2), rel_tol=1e-12)
    assert out["batch"]["sc_energy_j"] == {"route_id": "long", "value": long["sc_energy_j"]}
    assert out["fleet"]["pods"] == 2
    assert out["fleet"]["rolling_mean_3600s_w"] is None
    env = out["envelope"]
    assert env["speed_bin_lo_mps"][:3].tolist() == [0.0, 0.5, 1.0]
    assert env["segments"].dtype == np.int64 and env["segments"].sum() > 0
    load = out["load"]
    assert load["t_s"].shape == load["load_w"].shape
    # the load's energy is the pods' draws: at most their peak, never negative
    assert load["load_w"].min() >= 0
    assert math.isclose(load["load_w"].max(), out["fleet"]["peak_load_w"], rel_tol=1e-12)


def test_no_supercapacitor_and_bad_sizing():
    out = pe.size([straight(100, "a")], {"supercapacitor": None})
    assert out["routes"][0]["sc_energy_j"] is None
    assert out["routes"][0]["no_sc_supply_power_w"] > 0
    with pytest.raises(pe.InputError, match=r"sizing: supply.efficiency = 1.5 must be in \(0, 1\]") as e:
        pe.size([straight(100, "a")], {"supply": {"efficiency": 1.5}})
    assert e.value.field == "supply.efficiency" and e.value.value == 1.5
    with pytest.raises(pe.InputError, match="unknown field `suply`") as e:
        pe.size([straight(100, "a")], {"suply": {}})
    assert e.value.field == "sizing"
    with pytest.raises(pe.InputError, match='route "b" is not a route of the batch'):
        pe.size([straight(100, "a")], {"fleet": {"departures": [{"route": "b", "t_s": 0}]}})


def test_a_route_that_runs_the_supercapacitor_empty_is_its_error():
    out = pe.size([straight(300, "long")], {"supply": {"max_power_w": 2000}, "supercapacitor": {"capacitance_f": 0.01}})
    r = out["routes"][0]
    assert "runs out at t = " in r["error"] and r["peak_power_w"] is None
    assert out["batch"]["failed"] == 1


def test_size_file_is_the_cli(tmp_path, cli):
    text = json.dumps({
        "sizing": {"supply": {"max_power_w": 6000}},
        "routes": [{"id": "a", "elements": [{"type": "line", "length_m": 150}]},
                   {"id": "b", "elements": [{"type": "line", "length_m": 40}, {"type": "arc", "length_m": 15, "radius_m": 20, "direction": "left"}]}],
    })
    inp = tmp_path / "in.json"
    inp.write_text(text)
    out = tmp_path / "out.json"
    cli("size", inp, "--json", out, "-q")
    from_cli = json.loads(out.read_text())
    from_py = pe.size_file(inp)
    for c, p in zip(from_cli["routes"], from_py["routes"]):
        assert c == p
    assert from_cli["batch"] == from_py["batch"]
    assert from_cli["fleet"] == from_py["fleet"]
    # the argument replaces the file's object
    other = pe.size_file(inp, sizing={"supply": {"max_power_w": 3000}})
    assert other["routes"][0]["sc_energy_j"] > from_py["routes"][0]["sc_energy_j"]


def test_the_load_per_section_adds_up_to_the_whole(tmp_path, cli):
    net = {
        "sizing": {"fleet": {"headway_s": 4}},
        "nodes": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 120, "y_m": 0}, {"id": "c", "x_m": 300, "y_m": 0}],
        "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [120, 0]], "section": "west"},
                  {"id": "bc", "from": "b", "to": "c", "waypoints": [[120, 0], [300, 0]], "section": "east"}],
        "routes": [{"id": "across", "links": ["ab", "bc"]}, {"id": "east", "links": ["bc"]}],
    }
    inp = tmp_path / "net.json"
    inp.write_text(json.dumps(net))
    out = pe.size_file(inp)
    fleet = out["fleet"]
    assert sorted(fleet["sections"]) == ["east", "west"]
    assert fleet["sections"]["west"]["pods"] == 1 and fleet["sections"]["east"]["pods"] == 2
    assert fleet["unsectioned"]["peak_load_w"] == 0
    load = out["load"]
    parts = load["sections"]["east"] + load["sections"]["west"]
    assert parts.shape == load["load_w"].shape
    np.testing.assert_allclose(parts, load["load_w"], rtol=1e-9, atol=1e-9)
    assert math.isclose(load["sections"]["west"].max(), fleet["sections"]["west"]["peak_load_w"], rel_tol=1e-12)
    # the CLI's JSON has the same fleet
    js = tmp_path / "out.json"
    cli("size", inp, "--json", js, "-q")
    assert json.loads(js.read_text())["fleet"] == fleet
    # routes without sections: none
    plain = pe.size([straight(100, "a")])
    assert plain["fleet"]["sections"] == {} and plain["fleet"]["unsectioned"] is None
    assert plain["load"]["sections"] == {}
