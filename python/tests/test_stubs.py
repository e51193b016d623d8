"""The type stub matches the compiled module (mypy's stubtest)."""

import subprocess
import sys


def test_stub_matches_the_module():
    run = subprocess.run([sys.executable, "-m", "mypy.stubtest", "prt_energy"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
