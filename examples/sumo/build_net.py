"""Regenerate prt.net.xml from the plain files beside it (prt.nod.xml, prt.edg.xml).

    python examples/sumo/build_net.py

runs the netconvert of the eclipse-sumo wheel (or $SUMO_HOME's) as

    netconvert --node-files prt.nod.xml --edge-files prt.edg.xml \
        --output-file prt.net.xml --no-turnarounds --offset.disable-normalization \
        --junctions.corner-detail 0 --output.original-names false

The nodes and the edges' shape points carry heights (z), which netconvert
keeps, so the lanes' shapes are 3-D and SUMO's slope follows the hill.
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def netconvert() -> str:
    """The netconvert binary: the eclipse-sumo wheel's, $SUMO_HOME's, or the one on PATH."""
    homes = []
    try:
        import sumo  # the eclipse-sumo wheel

        homes.append(pathlib.Path(sumo.SUMO_HOME))
    except ImportError:
        pass
    if os.environ.get("SUMO_HOME"):
        homes.append(pathlib.Path(os.environ["SUMO_HOME"]))
    for home in homes:
        binary = home / "bin" / "netconvert"
        if binary.exists():
            return str(binary)
    found = shutil.which("netconvert")
    if found:
        return found
    sys.exit("netconvert not found: pip install eclipse-sumo, or set SUMO_HOME")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description="Regenerate prt.net.xml from prt.nod.xml and prt.edg.xml.")
    parser.add_argument("--output", type=pathlib.Path, default=HERE / "prt.net.xml",
                        help="where to write the network (default: prt.net.xml beside this script)")
    out = parser.parse_args(argv).output.resolve()
    subprocess.run(
        [
            netconvert(),
            "--node-files", "prt.nod.xml",
            "--edge-files", "prt.edg.xml",
            "--output-file", str(out) if out != HERE / "prt.net.xml" else "prt.net.xml",
            "--no-turnarounds",
            "--offset.disable-normalization",
            "--junctions.corner-detail", "0",
            "--output.original-names", "false",
        ],
        cwd=HERE,
        check=True,
    )


if __name__ == "__main__":
    main()
