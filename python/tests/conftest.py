"""Shared fixtures: the repository, the shipped examples, the CLI binary."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "data" / "examples"


def cli_binary() -> pathlib.Path:
    """The prt-energy binary: $PRT_ENERGY_BIN, or the workspace's debug or release build."""
    env = os.environ.get("PRT_ENERGY_BIN")
    candidates = [pathlib.Path(env)] if env else [REPO / "target" / "debug" / "prt-energy", REPO / "target" / "release" / "prt-energy"]
    for c in candidates:
        if c.exists():
            return c
    pytest.fail("the prt-energy binary is not built (cargo build -p prt-cli); set PRT_ENERGY_BIN")


@pytest.fixture(scope="session")
def cli():
    binary = cli_binary()

    def run(*args, check=True):
        return subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, check=check)

    return run
