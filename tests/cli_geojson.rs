//! `prt-energy eval routes.geojson`: the shipped example against its
//! waypoint twin, settings from --config, bad features, geographic files.

mod cli_support;
use cli_support::{bin, example, run, write};

/// The CSV of `eval INPUT` with `extra` arguments, and the stderr.
fn csv_of(input: &std::path::Path, extra: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("out.csv");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(input)
        .arg("--csv")
        .arg(&csv)
        .arg("-q")
        .args(extra));
    (code, std::fs::read_to_string(&csv).unwrap_or_default(), err)
}

#[test]
fn the_shipped_geojson_gives_its_waypoint_twins_rows_exactly() {
    let (code, geo, err) = csv_of(&example("guideways.geojson"), &[]);
    assert_eq!(code, 0, "{err}");
    let (code, twin, err) = csv_of(&example("guideways.json"), &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(geo.lines().count(), 4, "{geo}");
    assert_eq!(geo, twin);
    let ids: Vec<&str> = geo
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(ids, ["depot-loop", "hill", "ramp"]);
}

#[test]
fn settings_come_from_the_config() {
    let dir = tempfile::tempdir().unwrap();
    let config = write(
        dir.path(),
        "cfg.json",
        r#"{"limits": {"max_speed_mps": 6}, "step_m": 0.2}"#,
    );
    let (code, geo, err) = csv_of(
        &example("guideways.geojson"),
        &["--config".as_ref(), config.as_os_str()],
    );
    assert_eq!(code, 0, "{err}");
    // the twin with the same settings in the file itself
    let twin_text = std::fs::read_to_string(example("guideways.json"))
        .unwrap()
        .replacen('{', r#"{"limits": {"max_speed_mps": 6}, "step_m": 0.2,"#, 1);
    let twin = write(dir.path(), "twin.json", &twin_text);
    let (code, want, err) = csv_of(&twin, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(geo, want);
    let (_, default, _) = csv_of(&example("guideways.geojson"), &[]);
    assert_ne!(geo, default, "the config changed nothing");
    let max_speed: Vec<f64> = geo
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    assert!(max_speed.iter().all(|&v| v <= 6.0), "{geo}");
    // a config with routes is refused, as for JSON Lines
    let bad = write(dir.path(), "bad.json", r#"{"routes": []}"#);
    let (code, _, err) = csv_of(
        &example("guideways.geojson"),
        &["--config".as_ref(), bad.as_os_str()],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("a config file holds settings and a network, not routes"),
        "{err}"
    );
}

const CRS: &str = r#""crs": {"type": "name", "properties": {"name": "EPSG:3857"}}"#;

#[test]
fn a_malformed_feature_fails_only_its_own_route() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "r.geojson",
        &format!(
            r#"{{"type": "FeatureCollection", {CRS}, "features": [
  {{"type": "Feature", "properties": {{"id": "ok"}}, "geometry": {{"type": "LineString", "coordinates": [[0, 0], [300, 0]]}}}},
  {{"type": "Feature", "properties": {{"id": "poly"}}, "geometry": {{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}}}},
  {{"type": "Feature", "properties": {{"id": "short"}}, "geometry": {{"type": "LineString", "coordinates": [[0, 0]]}}}},
  {{"type": "Feature", "properties": {{"id": "huge"}}, "geometry": {{"type": "LineString", "coordinates": [[0, 0], [1e400, 0]]}}}},
  {{"type": "Feature", "properties": {{"id": "typed", "grade_permille": "steep"}}, "geometry": {{"type": "LineString", "coordinates": [[0, 0], [300, 0]]}}}},
  {{"type": "Feature", "properties": {{}}, "geometry": {{"type": "LineString", "coordinates": [[0, 0], [200, 0]]}}}}
]}}"#
        ),
    );
    let (code, csv, err) = csv_of(&input, &[]);
    assert_eq!(code, 1, "{err}");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6, "{csv}");
    assert!(
        rows[0].starts_with("ok,300") && rows[0].ends_with(','),
        "{csv}"
    );
    assert!(rows[5].starts_with("#5,200"), "{csv}");
    for (k, (id, says)) in [
        (
            "poly",
            "geometry is a Polygon; a route is a LineString (split",
        ),
        (
            "short",
            "LineString has 1 position; a route needs at least 2",
        ),
        (
            "huge",
            "not a GeoJSON Feature: number out of range at line 5 column",
        ),
        (
            "typed",
            "property grade_permille must be a number, found \"steep\"",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let k = k + 1;
        let line = format!("route \"{id}\" (#{k}): GeoJSON feature {k}: {says}");
        assert!(err.contains(&line), "{line}\n{err}");
        assert!(rows[k].starts_with(&format!("{id},,")), "{}", rows[k]);
    }
}

#[test]
fn geographic_coordinates_are_refused_with_how_to_reproject() {
    let dir = tempfile::tempdir().unwrap();
    let features = r#"[{"type": "Feature", "properties": {"id": "a"}, "geometry": {"type": "LineString", "coordinates": [[11.57, 48.13], [11.58, 48.14]]}}]"#;
    for (name, crs) in [
        (
            "named.geojson",
            r#""crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:OGC:1.3:CRS84"}},"#,
        ),
        ("bare.geojson", ""),
    ] {
        let input = write(
            dir.path(),
            name,
            &format!(r#"{{"type": "FeatureCollection", {crs} "features": {features}}}"#),
        );
        let (code, csv, err) = csv_of(&input, &[]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains("route \"a\" (#0): GeoJSON feature 0: coordinates"),
            "{err}"
        );
        assert!(err.contains("longitude/latitude"), "{err}");
        assert!(err.contains("ogr2ogr -t_srs EPSG:"), "{err}");
        assert!(csv.lines().nth(1).unwrap().starts_with("a,,"), "{csv}");
    }
    // the same numbers under a projected crs are metres, and run
    let input = write(
        dir.path(),
        "local.geojson",
        &format!(
            r#"{{"type": "FeatureCollection", {CRS}, "features": {}}}"#,
            features.replace("[11.58, 48.14]", "[211.58, 48.14]")
        ),
    );
    let (code, _, err) = csv_of(&input, &[]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_file_that_is_no_feature_collection_is_refused_whole() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "one.geojson",
        r#"{"type": "LineString", "coordinates": [[0, 0], [500, 0]]}"#,
    );
    let (code, csv, err) = csv_of(&input, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "one.geojson: a GeoJSON input must be a FeatureCollection, found type \"LineString\""
        ),
        "{err}"
    );
    assert_eq!(csv, "", "nothing is written");
}

#[test]
fn geojson_in_a_json_file_is_named_for_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(example("guideways.geojson")).unwrap();
    let misnamed = write(dir.path(), "guideways.json", &text);
    let (code, csv, err) = csv_of(&misnamed, &[]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(csv, "");
    assert!(
        err.contains("is GeoJSON (a FeatureCollection): name the file .geojson"),
        "{err}"
    );
    // any other unknown key keeps serde's message with its position
    let other = write(
        dir.path(),
        "other.json",
        r#"{"type": "Feature", "routes": []}"#,
    );
    let (code, _, err) = csv_of(&other, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unknown field `type`") && err.contains("line 1"),
        "{err}"
    );
}
