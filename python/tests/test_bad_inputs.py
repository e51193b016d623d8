"""The bad-input catalogue (tests/bad_inputs/catalogue.json) from Python.

evaluate_file gives the CLI's outcome for each case: an input that cannot
be used raises InputError with the CLI's message; a bad route comes back in
place with that message while the good route still runs.
"""

import json

import pytest

import prt_energy as pe
from conftest import REPO

CATALOGUE = json.loads((REPO / "tests" / "bad_inputs" / "catalogue.json").read_text())["cases"]


@pytest.mark.parametrize("case", CATALOGUE, ids=[c["name"] for c in CATALOGUE])
def test_catalogue_case(case, tmp_path):
    path = tmp_path / "case.json"
    path.write_text(case["text"])
    if case["exit"] == 2:
        with pytest.raises(pe.InputError) as err:
            pe.evaluate_file(path)
        assert case["message"] in str(err.value)
        return
    out = pe.evaluate_file(path)
    good = [d for d in out if d["route_id"] == "good"]
    bad = [d for d in out if d["error"] is not None]
    assert len(good) == 1 and good[0]["error"] is None and good[0]["energy_net_j"] > 0
    assert len(bad) == 1 and case["message"] in bad[0]["error"], bad
    assert bad[0]["energy_net_j"] is None


def test_the_catalogue_is_large():
    assert len(CATALOGUE) >= 40
