"""evaluate_many, evaluate_file, synth_routes, and the same numbers as the CLI."""

import json
import math

import pytest

import prt_energy as pe
from conftest import EXAMPLES


def test_evaluate_many_matches_one_by_one_on_1000_routes():
    routes = pe.synth_routes(1000, seed=5, max_length_m=400)
    many = pe.evaluate_many(routes, step_m=0.25)
    assert [d["route_id"] for d in many] == [r.id for r in routes]
    for r, d in zip(routes[::37], many[::37]):
        one = pe.evaluate(r, step_m=0.25, trace=False).summary
        assert d == one
    assert all(d["error"] is None for d in many)
    single = pe.evaluate_many(routes[:50], step_m=0.25, threads=1)
    assert single == many[:50]


def test_a_failed_route_is_reported_in_place():
    good = pe.Route.from_elements([{"type": "line", "length_m": 100}], id="good")
    tight = pe.Route.from_elements([{"type": "line", "length_m": 30}, {"type": "arc", "length_m": 5, "radius_m": 2, "direction": "left"},
                                    {"type": "line", "length_m": 30}], id="tight")
    out = pe.evaluate_many([good, tight, good])
    assert [d["route_id"] for d in out] == ["good", "tight", "good"]
    assert out[0]["error"] is None and out[2] == out[0]
    assert out[1]["error"].startswith('route "tight": radius 2 m')
    assert out[1]["energy_net_j"] is None and set(out[1]) == set(out[0])


def test_evaluate_file_gives_the_clis_numbers(cli, tmp_path):
    for name in ("paper-test-section.json", "fig8.json", "network.json"):
        out = tmp_path / (name + ".out.json")
        cli("eval", EXAMPLES / name, "--json", out, "-q", "--step", "0.2")
        records = json.loads(out.read_text())
        py = pe.evaluate_file(EXAMPLES / name, step_m=0.2)
        assert [r["route_id"] for r in records] == [p["route_id"] for p in py]
        for rec, p in zip(records, py):
            assert rec["error"] == ""
            for kj in ("energy_net", "energy_motoring", "energy_braking", "energy_aero", "energy_loss", "energy_grade"):
                assert rec[f"{kj}_kj"] == p[f"{kj}_j"] / 1000, (name, kj)
            assert rec["peak_power_kw"] == p["peak_power_w"] / 1000
            assert rec["time_s"] == p["time_s"] and rec["length_m"] == p["length_m"]


def test_python_routes_give_the_clis_numbers_too(cli, tmp_path):
    routes = pe.synth_routes(40, seed=9, max_length_m=500)
    doc = tmp_path / "routes.json"
    doc.write_text(json.dumps({"routes": [json.loads(r.to_json()) for r in routes]}))
    out = tmp_path / "out.json"
    cli("eval", doc, "--json", out, "-q")
    records = json.loads(out.read_text())
    for rec, p in zip(records, pe.evaluate_many(routes)):
        assert rec["energy_net_kj"] == p["energy_net_j"] / 1000
        assert rec["mean_power_kw"] == p["mean_power_w"] / 1000


def test_evaluate_file_errors():
    with pytest.raises(pe.InputError, match="cannot read"):
        pe.evaluate_file(EXAMPLES / "missing.json")
    with pytest.raises(pe.InputError, match="is a directory"):
        pe.evaluate_file(EXAMPLES)


def test_synth_is_deterministic():
    a = [r.to_json() for r in pe.synth_routes(20, seed=4)]
    assert a == [r.to_json() for r in pe.synth_routes(20, seed=4)]
    assert a != [r.to_json() for r in pe.synth_routes(20, seed=5)]
    with pytest.raises(pe.InputError):
        pe.synth_routes(3, min_length_m=100, max_length_m=50)


def test_the_clis_mcap_holds_every_sample(cli, tmp_path):
    from mcap.reader import make_reader

    out = tmp_path / "t.mcap"
    cli("eval", EXAMPLES / "fig8.json", "--mcap", out, "--step", "0.05", "-q")
    route = pe.Route.from_elements(
        [{"type": "arc", "length_m": 5 * math.pi, "radius_m": 5, "direction": "left"},
         {"type": "arc", "length_m": 5 * math.pi, "radius_m": 5, "direction": "right"}], id="fig8-R5")
    trace = pe.evaluate(route, step_m=0.05).trace
    with open(out, "rb") as f:
        reader = make_reader(f)
        msgs = [(ch.topic, json.loads(m.data), m.log_time) for _, ch, m in reader.iter_messages()]
    assert {t for t, _, _ in msgs} == {"/route/fig8-R5"}
    assert len(msgs) == len(trace["s_m"]) == 629
    for k, (_, data, log_time) in enumerate(msgs):
        assert data["s_m"] == trace["s_m"][k]
        assert data["power_traction_kw"] == trace["power_traction_w"][k] / 1000
        assert log_time == round(trace["t_s"][k] * 1e9)
