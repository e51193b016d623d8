"""Route.from_geojson: a path, text, a dict or a __geo_interface__, each
the routes of its waypoint twin; bad features and lon/lat files refused."""

import json
import pathlib

import pytest

import prt_energy as pe

from conftest import EXAMPLES

GEOJSON = EXAMPLES / "guideways.geojson"
TWIN = EXAMPLES / "guideways.json"


def twins():
    return [pe.Route.from_json(r) for r in json.loads(TWIN.read_text())["routes"]]


class Layer:
    """What a GIS layer object (a geopandas GeoDataFrame) offers."""

    def __init__(self, mapping):
        self.__geo_interface__ = mapping


@pytest.mark.parametrize(
    "source",
    [
        lambda: str(GEOJSON),
        lambda: GEOJSON,
        lambda: GEOJSON.read_text(),
        lambda: json.loads(GEOJSON.read_text()),
        lambda: Layer(json.loads(GEOJSON.read_text())),
    ],
    ids=["str path", "pathlib", "text", "dict", "geo_interface"],
)
def test_every_source_gives_the_waypoint_twins(source):
    routes = pe.Route.from_geojson(source())
    assert [r.id for r in routes] == ["depot-loop", "hill", "ramp"]
    for got, want in zip(routes, twins()):
        assert got.to_json() == want.to_json()
        assert got.max_speed_mps == want.max_speed_mps
        assert pe.evaluate(got, trace=False).summary == pe.evaluate(want, trace=False).summary


def test_evaluate_file_reads_geojson_as_the_cli_does(cli, tmp_path):
    out = tmp_path / "out.json"
    cli("eval", GEOJSON, "--json", out, "-q")
    records = json.loads(out.read_text())
    py = pe.evaluate_file(GEOJSON)
    assert [p["route_id"] for p in py] == [r["route_id"] for r in records]
    for rec, p in zip(records, py):
        assert rec["energy_net_kj"] == p["energy_net_j"] / 1000
    assert py == pe.evaluate_file(TWIN)


def collection(features, crs="EPSG:25832"):
    doc = {"type": "FeatureCollection", "features": features}
    if crs:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    return doc


def line(coords, **props):
    return {"type": "Feature", "properties": props, "geometry": {"type": "LineString", "coordinates": coords}}


def test_a_bad_feature_raises_with_its_index_and_id():
    doc = collection([line([[0, 0], [100, 0]], id="ok"), line([[0, 0]], id="short")])
    with pytest.raises(pe.InputError, match=r'route "short" \(#1\): GeoJSON feature 1: LineString has 1 position'):
        pe.Route.from_geojson(doc)
    doc = collection([line([[0, 0, 1], [100, 0, 2]], id="both", grade_permille=10)])
    with pytest.raises(pe.InputError, match="both Z heights and property grade_permille"):
        pe.Route.from_geojson(doc)
    with pytest.raises(pe.InputError, match="NaN or infinite"):
        pe.Route.from_geojson(collection([line([[0, 0], [float("inf"), 0]], id="inf")]))


def test_evaluate_file_fails_only_the_bad_features(tmp_path):
    doc = collection([line([[0, 0], [100, 0]], id="ok"), {"type": "Feature", "properties": {"id": "pt"},
                                                          "geometry": {"type": "Point", "coordinates": [0, 0]}}])
    path = tmp_path / "r.geojson"
    path.write_text(json.dumps(doc))
    out = pe.evaluate_file(path)
    assert out[0]["error"] is None and out[0]["length_m"] == 100
    assert out[1]["error"].startswith('route "pt" (#1): GeoJSON feature 1: geometry is a Point')


@pytest.mark.parametrize("crs", ["EPSG:4326", "urn:ogc:def:crs:OGC:1.3:CRS84", None])
def test_longitude_latitude_is_refused_with_how_to_reproject(crs):
    doc = collection([line([[11.57, 48.13], [11.58, 48.14]], id="munich")], crs=crs)
    with pytest.raises(pe.InputError, match=r'route "munich" \(#0\): GeoJSON feature 0: coordinates .*longitude/latitude') as e:
        pe.Route.from_geojson(doc)
    assert "ogr2ogr -t_srs EPSG:" in str(e.value) and "QGIS" in str(e.value)


def test_what_is_not_a_feature_collection_is_refused(tmp_path):
    with pytest.raises(pe.InputError, match="must be a FeatureCollection"):
        pe.Route.from_geojson({"type": "Feature", "geometry": None, "properties": {}})
    with pytest.raises(pe.InputError, match="missing.geojson"):
        pe.Route.from_geojson(tmp_path / "missing.geojson")
    with pytest.raises(TypeError):
        pe.Route.from_geojson(5)


def test_a_nan_that_python_wrote_fails_only_its_feature(tmp_path, cli):
    doc = collection([line([[0, 0], [float("nan"), 0]], id="nan"), line([[0, 0], [100, 0]], id="ok")])
    path = tmp_path / "nan.geojson"
    path.write_text(json.dumps(doc))  # json writes the bare word NaN, which JSON has not
    out = pe.evaluate_file(path)
    assert out[0]["error"] == ('route "nan" (#0): GeoJSON feature 0: holds NaN, which is not a number in JSON; '
                               "coordinates and properties must be finite numbers")
    assert out[1]["error"] is None
    run = cli("eval", path, "-q", check=False)
    assert run.returncode == 1 and 'route "nan" (#0): GeoJSON feature 0: holds NaN' in run.stderr
