"""The SUMO example runs, and prt-energy's kinetic + aerodynamic + grade energy
agrees with SUMO's Energy model within 2 % for every pod (net, and motoring).

libsumo and eclipse-sumo come from PyPI into the test venv (scripts/test-all.sh):
the test does not skip without them.
"""

import csv
import subprocess
import sys

from conftest import REPO

EXAMPLE = REPO / "examples" / "sumo" / "run.py"


def test_sumo_example_agrees_with_sumo_energy_model(tmp_path):
    out = tmp_path / "pod_energy.csv"
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), "--csv", str(out)],
        capture_output=True, text=True, cwd=tmp_path, timeout=600,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "within 2 %" in run.stdout
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 8
    for r in rows:
        mech_j = float(r["energy_mechanical_j"])
        sumo_j = float(r["energy_sumo_j"])
        assert mech_j > 10e3, r  # the pods did drive
        assert abs(mech_j - sumo_j) <= 0.02 * abs(sumo_j), r
        motoring_j, sumo_motoring_j = float(r["energy_mechanical_motoring_j"]), float(r["energy_sumo_motoring_j"])
        assert abs(motoring_j - sumo_motoring_j) <= 0.02 * sumo_motoring_j, r
        # the parts add up; the loss map is in the net but not in the comparison
        parts_j = float(r["energy_kinetic_j"]) + float(r["energy_aero_j"]) + float(r["energy_grade_j"])
        assert abs(parts_j - mech_j) <= 1e-9 * abs(mech_j)
        assert abs(parts_j + float(r["energy_loss_j"]) - float(r["energy_net_j"])) <= 1e-6 * float(r["energy_net_j"])
        # SUMO's lane positions map onto the track: the distances agree to the junctions' 0.1 m lanes
        assert abs(float(r["distance_m"]) - float(r["distance_sumo_m"])) < 1.0, r
        assert float(r["distance_m"]) <= float(r["route_length_m"]) + 1e-6


def test_sumo_network_is_built_from_its_plain_files(tmp_path):
    """prt.net.xml is what build_net.py makes of prt.nod.xml and prt.edg.xml (but for the header's date)."""
    out = tmp_path / "prt.net.xml"
    subprocess.run([sys.executable, str(EXAMPLE.parent / "build_net.py"), "--output", str(out)],
                   check=True, capture_output=True, text=True)

    def body(text):
        return [line for line in text.splitlines() if "generated on" not in line and "<output-file " not in line]

    committed = (EXAMPLE.parent / "prt.net.xml").read_text()
    assert body(out.read_text()) == body(committed), "prt.net.xml is stale: python examples/sumo/build_net.py"
    assert 'z="3.00"' in committed  # the hill's heights survived netconvert
