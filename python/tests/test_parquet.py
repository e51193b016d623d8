"""eval --parquet and --traces-parquet read back with pyarrow and pandas:
typed SI columns, equal to evaluate_file's figures and the trace CSVs."""

import csv

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

import prt_energy as pe

from conftest import EXAMPLES

COLUMNS = [
    "route_id", "length_m", "time_s", "mean_speed_mps", "max_speed_mps", "max_lateral_accel_mps2",
    "energy_net_j", "energy_motoring_j", "energy_braking_j", "energy_aero_j", "energy_loss_j",
    "energy_grade_j", "peak_power_w", "mean_power_w", "peak_factor", "error",
]


def routes_file(tmp_path):
    """The shipped GeoJSON plus one route that fails, as JSON input."""
    text = (EXAMPLES / "guideways.json").read_text()
    bad = '{"id": "bad", "waypoints": [[0, 0], [0, 0]]},\n    '
    path = tmp_path / "in.json"
    path.write_text(text.replace('"routes": [\n    ', '"routes": [\n    ' + bad, 1))
    return path


def test_the_rows_read_back_typed_with_pyarrow_and_pandas(cli, tmp_path):
    src = routes_file(tmp_path)
    out = tmp_path / "rows.parquet"
    assert cli("eval", src, "--parquet", out, "-q", check=False).returncode == 1
    table = pq.read_table(out)
    assert table.schema.names == COLUMNS
    for field in table.schema:
        want = pa.string() if field.name in ("route_id", "error") else pa.float64()
        assert field.type == want, field.name
    assert table.schema.field("route_id").nullable is False
    py = pe.evaluate_file(src)
    rows = table.to_pylist()
    assert [r["route_id"] for r in rows] == ["bad", "depot-loop", "hill", "ramp"]
    for row, want in zip(rows, py):
        for name in COLUMNS[1:-1]:
            assert row[name] == want[name], (row["route_id"], name)
        assert row["error"] == want["error"]
    assert rows[0]["error"].startswith('route "bad"') and rows[0]["energy_net_j"] is None
    assert rows[1]["error"] is None

    frame = pd.read_parquet(out)
    assert list(frame.columns) == COLUMNS
    assert frame["energy_net_j"].dtype == "float64"
    assert frame["energy_net_j"].isna().tolist() == [True, False, False, False]
    assert frame["error"].isna().tolist() == [False, True, True, True]
    assert frame.set_index("route_id").loc["hill", "energy_net_j"] == py[2]["energy_net_j"]


def test_every_trace_is_one_table_with_a_route_id(cli, tmp_path):
    src = routes_file(tmp_path)
    out, folder = tmp_path / "traces.parquet", tmp_path / "traces"
    cli("eval", src, "--traces-parquet", out, "--traces", folder, "-q", check=False)
    table = pq.read_table(out)
    assert table.schema.names[0] == "route_id"
    assert "power_traction_w" in table.schema.names and "reference_speed_mps" in table.schema.names
    frame = pd.read_parquet(out)
    assert frame["route_id"].unique().tolist() == ["depot-loop", "hill", "ramp"]
    assert frame["reference_speed_mps"].isna().all()  # no route runs the drive loop
    for route_id, samples in frame.groupby("route_id", sort=False):
        with open(folder / f"{route_id}.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        assert len(samples) == len(rows)
        assert samples["s_m"].tolist() == [float(r["s_m"]) for r in rows]
        assert (samples["power_traction_w"] / 1000).tolist() == [float(r["power_traction_kw"]) for r in rows]
    assert pq.ParquetFile(out).metadata.num_rows == len(frame)
