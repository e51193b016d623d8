//! GeoJSON input: a FeatureCollection whose LineString features are the
//! routes, as GIS tools (QGIS, ArcGIS, ogr2ogr) export drawn guideways.
//!
//! ```json
//! {"type": "FeatureCollection",
//!  "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::25832"}},
//!  "features": [
//!    {"type": "Feature", "properties": {"id": "a", "max_speed_mps": 8},
//!     "geometry": {"type": "LineString", "coordinates": [[0, 0], [50, 10], [120, 0]]}},
//!    {"type": "Feature", "properties": {"id": "b", "grade_permille": 20},
//!     "geometry": {"type": "LineString", "coordinates": [[0, 0, 3], [80, 0, 4.5]]}}]}
//! ```
//!
//! - **Coordinates** are metres of a projected CRS. Each position is a
//!   waypoint: `[x, y]` at height 0, or `[x, y, z]` with Z the height, as
//!   in the JSON input's `"waypoints"`; a feature's route is the same value
//!   as its waypoint twin (the same numbers read the same way).
//! - **Properties** (all optional, others ignored: a GIS layer carries
//!   attributes of its own): `id`, a string or an integer (written in
//!   decimal); without one, the feature's own `"id"` member, else `#N`
//!   (N its place in `features`). `max_speed_mps`, a number, as in JSON.
//!   `grade_permille`, a number: for a LineString without Z, a steady
//!   grade from height 0 at the first position, each next height the last
//!   plus grade × the plan (x, y) distance between them; with Z it is an
//!   error, since the heights already fix the grade.
//! - **Geographic coordinates are refused**, never projected: a `"crs"`
//!   member naming a geographic CRS (EPSG:4326 or CRS84 in any usual
//!   spelling, and the other common ones in [`GEOGRAPHIC_EPSG`]), or no
//!   `"crs"` and every coordinate of the collection within longitude and
//!   latitude bounds. Each feature is then its route's error, saying to
//!   reproject. Coordinates of a local grid that happen to lie within those
//!   bounds are read once a `"crs"` member names the projected CRS.
//! - **A malformed feature fails only its own route**, named by its index
//!   and id: not a Feature, a geometry other than LineString, fewer than two
//!   positions, positions of two or four coordinates mixed, a number beyond
//!   f64, a bare `NaN` or `Infinity` (not JSON, but what Python's json
//!   module writes), a property of the wrong type. A file that is not JSON,
//!   or not a FeatureCollection, is refused whole.
//!
//! Settings come from `--config` (a JSON file without routes), as for
//! JSON Lines. The file is read as JSON input is: at most
//! [`super::MAX_JSON_BYTES`] by bytes read, given up by a [`Cancel`].

use std::path::Path;

use serde::Deserialize;
use serde_json::Value;
use serde_json::value::RawValue;

use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::Route;
use crate::network::ParsedRoute;
use crate::read::Cancel;

/// EPSG codes of geographic CRSs refused by name: WGS 84 (4326, and 4979
/// with heights), ETRS89 (4258), NAD83 (4269), GDA94 (4283), GDA2020
/// (7844), NZGD2000 (4167), SIRGAS 2000 (4674), JGD2011 (6668), CGCS2000
/// (4490), ED50 (4230).
pub const GEOGRAPHIC_EPSG: [u32; 11] = [
    4326, 4979, 4258, 4269, 4283, 7844, 4167, 4674, 6668, 4490, 4230,
];

/// Whether a path names GeoJSON input: `.geojson` (any case).
pub fn is_geojson(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("geojson"))
}

/// What keeps one feature from being a route.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum GeoJsonFault {
    /// The entry is not a GeoJSON Feature: serde_json's or the geojson
    /// crate's message, at a line and column of the file (0, 0 if unknown).
    NotFeature {
        message: String,
        line: usize,
        column: usize,
    },
    /// `"geometry": null`.
    NoGeometry,
    /// A geometry of another type (`"Point"`, `"MultiLineString"`).
    NotLineString { found: &'static str },
    /// A LineString of fewer than two positions.
    TooFewPositions { found: usize },
    /// A position of other than two or three coordinates, or of another
    /// number than the first position's.
    PositionDimension {
        position: usize,
        found: usize,
        expected: usize,
    },
    /// A coordinate that is not a finite number.
    NonFinite { position: usize, value: f64 },
    /// `NaN`, `Infinity` or `-Infinity` where a number goes (not JSON,
    /// but what Python's json module writes).
    NotANumber { word: &'static str },
    /// A property of the wrong type: `expected` says what it takes.
    BadProperty {
        key: &'static str,
        expected: &'static str,
        found: String,
    },
    /// Both Z heights and `grade_permille`.
    HeightsAndGrade,
    /// Longitude and latitude: `crs` is what the collection's `"crs"` names,
    /// `None` when it has none and every coordinate lies within their bounds.
    Geographic { crs: Option<String> },
}

impl std::fmt::Display for GeoJsonFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::error::Num;
        match self {
            GeoJsonFault::NotFeature {
                message,
                line,
                column,
            } => {
                write!(f, "not a GeoJSON Feature: {message}")?;
                if *line > 0 {
                    write!(f, " at line {line} column {column}")?;
                }
                Ok(())
            }
            GeoJsonFault::NoGeometry => {
                f.write_str("has no geometry (null); a route is a LineString")
            }
            GeoJsonFault::NotLineString { found } => write!(
                f,
                "geometry is a {found}; a route is a LineString (split a MultiLineString into one feature a line)"
            ),
            GeoJsonFault::TooFewPositions { found } => write!(
                f,
                "LineString has {found} position{}; a route needs at least 2",
                if *found == 1 { "" } else { "s" }
            ),
            GeoJsonFault::PositionDimension {
                position,
                found,
                expected,
            } => write!(
                f,
                "position {position} has {found} coordinates, expected {expected} ([x, y] or [x, y, z], like position 0)"
            ),
            GeoJsonFault::NonFinite { position, value } => write!(
                f,
                "position {position} has the coordinate {}, not a finite number",
                Num(*value)
            ),
            GeoJsonFault::NotANumber { word } => write!(
                f,
                "holds {word}, which is not a number in JSON; coordinates and properties must be finite numbers"
            ),
            GeoJsonFault::BadProperty {
                key,
                expected,
                found,
            } => write!(f, "property {key} must be {expected}, found {found}"),
            GeoJsonFault::HeightsAndGrade => f.write_str(
                "has both Z heights and property grade_permille; give the heights or the grade, not both",
            ),
            GeoJsonFault::Geographic { crs } => {
                match crs {
                    Some(name) => write!(
                        f,
                        "coordinates are longitude/latitude (the collection's crs is {name}), not metres"
                    )?,
                    None => f.write_str(
                        "coordinates look like longitude/latitude (no crs, and every coordinate lies within ±180, ±90), not metres",
                    )?,
                }
                f.write_str(
                    "; reproject the file to a projected CRS in metres first, e.g. `ogr2ogr -t_srs EPSG:xxxx out.geojson in.geojson` with your area's UTM zone or national grid, or QGIS's Export > Save Features As with such a CRS",
                )?;
                if crs.is_none() {
                    f.write_str(
                        " (metres of a local grid: name its CRS in a \"crs\" member)",
                    )?;
                }
                Ok(())
            }
        }
    }
}

impl GeoJsonFault {
    /// The feature key whose value is wrong, if the fault names one.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            GeoJsonFault::BadProperty { key, .. } => Some(key),
            GeoJsonFault::HeightsAndGrade => Some("grade_permille"),
            GeoJsonFault::NotFeature { .. } | GeoJsonFault::NotANumber { .. } => None,
            GeoJsonFault::Geographic { crs: Some(_) } => Some("crs"),
            _ => Some("geometry"),
        }
    }

    /// The number that is wrong, if the fault names one.
    pub fn value(&self) -> Option<f64> {
        match self {
            GeoJsonFault::NonFinite { value, .. } => Some(*value),
            _ => None,
        }
    }
}

/// The collection's own members; the features are read one by one.
#[derive(Deserialize)]
struct Collection<'a> {
    #[serde(rename = "type")]
    kind: Option<String>,
    #[serde(borrow)]
    features: Option<Vec<&'a RawValue>>,
    #[serde(default)]
    crs: Option<Value>,
}

/// A feature's ids alone, read from an entry that is not a Feature.
#[derive(Deserialize)]
struct IdsOnly {
    id: Option<Value>,
    properties: Option<PropertyId>,
}

#[derive(Deserialize)]
struct PropertyId {
    id: Option<Value>,
}

/// A feature read as far as it goes: its id, and its positions or fault.
struct Read {
    id: String,
    body: std::result::Result<Body, GeoJsonFault>,
}

struct Body {
    points: Vec<[f64; 3]>,
    max_speed_mps: Option<f64>,
}

/// Every route of a GeoJSON file, in the order of its features (see the
/// module docs), read as JSON input is read (at most [`super::MAX_JSON_BYTES`]).
pub fn routes_from_path(path: &Path, cancel: &Cancel) -> Result<Vec<ParsedRoute>> {
    let text = super::read_text(path, cancel)?;
    routes_from_str(&text, &path.display().to_string(), cancel)
}

/// Every route of GeoJSON text; `source_name` names it in errors. The
/// features not yet read when `cancel` says so are not read, and the whole
/// is [`ErrorKind::Cancelled`].
pub fn routes_from_str(text: &str, source_name: &str, cancel: &Cancel) -> Result<Vec<ParsedRoute>> {
    let source_name = source_name.to_owned();
    if text.trim().is_empty() {
        return Err(ErrorKind::EmptyInput { source_name }.into());
    }
    // Python's json module writes NaN and Infinity bare, which JSON has
    // not: quoted, they fail only the features that hold them
    let quoted: Option<String>;
    let (collection, text): (Collection, &str) = match serde_json::from_str(text) {
        Ok(c) => (c, text),
        Err(e) => {
            quoted = quote_non_finite(text);
            match &quoted {
                Some(q) => (
                    serde_json::from_str(q).map_err(|_| invalid_json(&source_name, &e))?,
                    q.as_str(),
                ),
                None => return Err(invalid_json(&source_name, &e).into()),
            }
        }
    };
    let features = match (collection.kind.as_deref(), collection.features) {
        (Some("FeatureCollection"), Some(features)) => features,
        (kind, _) => {
            return Err(ErrorKind::NotFeatureCollection {
                source_name,
                found: kind.map(str::to_owned),
            }
            .into());
        }
    };
    let mut read = Vec::with_capacity(features.len());
    for (index, raw) in features.iter().enumerate() {
        if index % 1024 == 0 && cancel.is_cancelled() {
            return Err(ErrorKind::Cancelled.into());
        }
        read.push(read_feature(raw, index, text));
    }
    let geographic = match &collection.crs {
        Some(crs @ Value::Object(_)) => crs_name(crs)
            .filter(|name| names_geographic(name))
            .map(|name| Some(name.to_owned())),
        _ => within_lon_lat(&read).then_some(None),
    };
    Ok(read
        .into_iter()
        .enumerate()
        .map(|(index, r)| {
            let body = match (&geographic, r.body) {
                (Some(crs), Ok(_)) => Err(GeoJsonFault::Geographic { crs: crs.clone() }),
                (_, body) => body,
            };
            match body {
                Ok(body) => Ok(Route {
                    max_speed_mps: body.max_speed_mps,
                    ..Route::from_waypoints(r.id, body.points)
                }),
                Err(fault) => {
                    let route = RouteId::route(r.id.as_str());
                    Err((
                        r.id,
                        ErrorKind::GeoJsonFeature {
                            route,
                            index,
                            fault,
                        }
                        .into(),
                    ))
                }
            }
        })
        .collect())
}

fn invalid_json(source_name: &str, e: &serde_json::Error) -> ErrorKind {
    let (line, column, message) = super::split_json_error(e);
    ErrorKind::InvalidJson {
        source_name: source_name.to_owned(),
        line,
        column,
        message,
    }
}

/// The bare words of non-finite numbers that writers outside JSON put
/// where a number goes.
const NON_FINITE_WORDS: [&str; 3] = ["-Infinity", "Infinity", "NaN"];

/// `text` with every `NaN`, `Infinity` and `-Infinity` outside a string
/// quoted (`"NaN"`), or `None` if it has none.
fn quote_non_finite(text: &str) -> Option<String> {
    let mut out = String::with_capacity(text.len() + 16);
    let (mut in_string, mut escaped, mut found) = (false, false, false);
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(word) = NON_FINITE_WORDS.iter().find(|w| rest.starts_with(**w)) {
            out.push('"');
            out.push_str(word);
            out.push('"');
            rest = &rest[word.len()..];
            found = true;
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    found.then_some(out)
}

/// One entry of `features` (a slice of `text`), as far as it reads.
fn read_feature(raw: &RawValue, index: usize, text: &str) -> Read {
    let fallback = || format!("#{index}");
    let feature: ::geojson::Feature = match serde_json::from_str(raw.get()) {
        Ok(f) => f,
        Err(e) => {
            // the id, if the entry is at least an object that has one (the
            // rest is skipped unread: a number beyond f64 there is no bar)
            let id = serde_json::from_str::<IdsOnly>(raw.get())
                .ok()
                .and_then(|v| {
                    let property = v.properties.and_then(|p| p.id);
                    id_of(property.as_ref(), v.id.as_ref()).ok().flatten()
                })
                .unwrap_or_else(fallback);
            let (line, column) = position_in(text, raw.get(), &e);
            let quoted = NON_FINITE_WORDS
                .iter()
                .find(|w| raw.get().contains(&format!("\"{w}\"")));
            let fault = match quoted {
                Some(word) => GeoJsonFault::NotANumber { word },
                None => GeoJsonFault::NotFeature {
                    message: super::split_json_error(&e).2,
                    line,
                    column,
                },
            };
            return Read {
                id,
                body: Err(fault),
            };
        }
    };
    let own_id = feature.id.as_ref().map(|id| match id {
        ::geojson::feature::Id::String(s) => Value::String(s.clone()),
        ::geojson::feature::Id::Number(n) => Value::Number(n.clone()),
    });
    let props = feature.properties.as_ref();
    let (id, id_fault) = match id_of(props.and_then(|p| p.get("id")), own_id.as_ref()) {
        Ok(id) => (id.unwrap_or_else(fallback), None),
        Err(fault) => (fallback(), Some(fault)),
    };
    let body = match id_fault {
        Some(fault) => Err(fault),
        None => body_of(&feature),
    };
    Read { id, body }
}

/// The route id of a feature: its `id` property, else its own `id`
/// member; a string, or an integer written in decimal.
fn id_of(
    property: Option<&Value>,
    member: Option<&Value>,
) -> std::result::Result<Option<String>, GeoJsonFault> {
    let read = |v: &Value| match v {
        Value::String(s) => Ok(Some(s.clone())),
        Value::Number(n) if n.is_i64() || n.is_u64() => Ok(Some(n.to_string())),
        Value::Null => Ok(None),
        other => Err(GeoJsonFault::BadProperty {
            key: "id",
            expected: "a string or an integer",
            found: other.to_string(),
        }),
    };
    match property.map(read).transpose()?.flatten() {
        Some(id) => Ok(Some(id)),
        // a member that is not a string or integer is the geojson crate's
        // to refuse: here it is one of those
        None => Ok(member.and_then(|v| read(v).ok().flatten())),
    }
}

/// A feature's positions and top speed, or why it is no route.
fn body_of(feature: &::geojson::Feature) -> std::result::Result<Body, GeoJsonFault> {
    let props = feature.properties.as_ref();
    let number = |key: &'static str| match props.and_then(|p| p.get(key)) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Number(n)) => Ok(n.as_f64()),
        // a bare NaN or Infinity, quoted to read the file, or written so
        Some(Value::String(w)) if NON_FINITE_WORDS.contains(&w.as_str()) => {
            Err(GeoJsonFault::NotANumber {
                word: NON_FINITE_WORDS
                    .iter()
                    .find(|x| **x == w)
                    .copied()
                    .unwrap_or("NaN"),
            })
        }
        Some(other) => Err(GeoJsonFault::BadProperty {
            key,
            expected: "a number",
            found: other.to_string(),
        }),
    };
    let max_speed_mps = number("max_speed_mps")?;
    let grade_permille = number("grade_permille")?;
    let Some(geometry) = &feature.geometry else {
        return Err(GeoJsonFault::NoGeometry);
    };
    let ::geojson::GeometryValue::LineString { coordinates } = &geometry.value else {
        return Err(GeoJsonFault::NotLineString {
            found: geometry.value.type_name(),
        });
    };
    if coordinates.len() < 2 {
        return Err(GeoJsonFault::TooFewPositions {
            found: coordinates.len(),
        });
    }
    let dim = coordinates[0].len();
    let mut points = Vec::with_capacity(coordinates.len());
    for (k, p) in coordinates.iter().enumerate() {
        let p = p.as_slice();
        if !(p.len() == 2 || p.len() == 3) || p.len() != dim {
            return Err(GeoJsonFault::PositionDimension {
                position: k,
                found: p.len(),
                expected: if k == 0 { 2 } else { dim },
            });
        }
        if let Some(&value) = p.iter().find(|x| !x.is_finite()) {
            return Err(GeoJsonFault::NonFinite { position: k, value });
        }
        points.push([p[0], p[1], p.get(2).copied().unwrap_or(0.0)]);
    }
    if let Some(grade) = grade_permille {
        if dim == 3 {
            return Err(GeoJsonFault::HeightsAndGrade);
        }
        for k in 1..points.len() {
            let [x0, y0, z0] = points[k - 1];
            let [x, y, _] = points[k];
            points[k][2] = z0 + grade / 1000.0 * (x - x0).hypot(y - y0);
        }
    }
    Ok(Body {
        points,
        max_speed_mps,
    })
}

/// Where in the file a feature's parse error is: its line and column of
/// `text`, from the feature's own (1-based) position in its slice.
fn position_in(text: &str, feature: &str, e: &serde_json::Error) -> (usize, usize) {
    if e.line() == 0 {
        return (0, 0);
    }
    // the slice is `text`'s own bytes: its start is an offset into it
    let start = (feature.as_ptr() as usize).saturating_sub(text.as_ptr() as usize);
    let before = &text[..start.min(text.len())];
    let line0 = before.matches('\n').count() + 1;
    let col0 = before.len() - before.rfind('\n').map_or(0, |k| k + 1);
    if e.line() == 1 {
        (line0, col0 + e.column())
    } else {
        (line0 + e.line() - 1, e.column())
    }
}

/// The name a `"crs"` member gives: `{"type": "name", "properties": {"name": ...}}`.
fn crs_name(crs: &Value) -> Option<&str> {
    crs.get("properties")?.get("name")?.as_str()
}

/// Whether a CRS name is one of the geographic CRSs refused by name, in
/// the spellings GIS tools write: `EPSG:4326`, `urn:ogc:def:crs:EPSG::4326`,
/// `http://www.opengis.net/def/crs/EPSG/0/4326`, `urn:ogc:def:crs:OGC:1.3:CRS84`,
/// `OGC:CRS84`, `CRS:84`, `WGS84`.
pub fn names_geographic(name: &str) -> bool {
    let upper = name.trim().to_ascii_uppercase();
    let compact: String = upper.chars().filter(|c| !c.is_whitespace()).collect();
    if compact.ends_with("CRS84")
        || compact.ends_with("CRS84H")
        || compact.ends_with("CRS:84")
        || compact.ends_with("CRS/84")
        || compact == "WGS84"
    {
        return true;
    }
    if !compact.contains("EPSG") {
        return false;
    }
    let digits: String = compact
        .chars()
        .rev()
        .take_while(char::is_ascii_digit)
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    digits
        .parse::<u32>()
        .is_ok_and(|code| GEOGRAPHIC_EPSG.contains(&code))
}

/// Whether every position of the features that read lies within longitude
/// (±180) and latitude (±90) bounds, and there is at least one.
fn within_lon_lat(read: &[Read]) -> bool {
    let mut any = false;
    for r in read {
        if let Ok(body) = &r.body {
            for &[x, y, _] in &body.points {
                if !(x.abs() <= 180.0 && y.abs() <= 90.0) {
                    return false;
                }
                any = true;
            }
        }
    }
    any
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;

    fn points_of(route: &Route) -> &[[f64; 3]] {
        match &route.geometry {
            Geometry::Waypoints(points) => points,
            _ => panic!("not waypoints"),
        }
    }

    const CRS: &str =
        r#""crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::25832"}}"#;

    fn parse(features: &str) -> Vec<ParsedRoute> {
        let text = format!(r#"{{"type": "FeatureCollection", {CRS}, "features": [{features}]}}"#);
        routes_from_str(&text, "t.geojson", &Cancel::never()).unwrap()
    }

    fn line(props: &str, coords: &str) -> String {
        format!(
            r#"{{"type": "Feature", "properties": {props}, "geometry": {{"type": "LineString", "coordinates": {coords}}}}}"#
        )
    }

    fn message(r: &ParsedRoute) -> String {
        r.as_ref().unwrap_err().1.to_string()
    }

    #[test]
    fn features_are_the_routes_their_waypoint_twins_are() {
        let routes = parse(
            &[
                line(
                    r#"{"id": "a", "max_speed_mps": 8}"#,
                    "[[0, 0], [50, 10.25], [120, 0]]",
                ),
                line(r#"{"id": "b"}"#, "[[0, 0, 3], [80, 0, 4.5]]"),
            ]
            .join(","),
        );
        let twin = super::super::Input::from_json_str(
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0], [50, 10.25], [120, 0]], "max_speed_mps": 8},
                           {"id": "b", "waypoints": [[0, 0, 3], [80, 0, 4.5]]}]}"#,
            "twin.json",
            Path::new("."),
        )
        .unwrap();
        assert_eq!(routes.len(), 2);
        for (got, want) in routes.iter().zip(&twin.routes) {
            assert_eq!(got.as_ref().unwrap(), want.as_ref().unwrap());
        }
    }

    #[test]
    fn ids_come_from_the_property_the_member_or_the_index() {
        let routes = parse(&[
            line(r#"{"id": 17}"#, "[[0, 0], [10, 0]]"),
            r#"{"type": "Feature", "id": "own", "properties": null, "geometry": {"type": "LineString", "coordinates": [[0, 0], [10, 0]]}}"#
                .to_owned(),
            line("{}", "[[0, 0], [10, 0]]"),
            line(r#"{"id": 1.5}"#, "[[0, 0], [10, 0]]"),
        ]
        .join(","));
        assert_eq!(routes[0].as_ref().unwrap().id, "17");
        assert_eq!(routes[1].as_ref().unwrap().id, "own");
        assert_eq!(routes[2].as_ref().unwrap().id, "#2");
        assert_eq!(
            message(&routes[3]),
            "route \"#3\" (#3): GeoJSON feature 3: property id must be a string or an integer, found 1.5"
        );
    }

    #[test]
    fn a_grade_gives_heights_along_the_plan_distance() {
        let routes = parse(&line(
            r#"{"id": "g", "grade_permille": 20}"#,
            "[[0, 0], [30, 40], [30, 140]]",
        ));
        let points = points_of(routes[0].as_ref().unwrap());
        assert_eq!(
            points,
            [[0.0, 0.0, 0.0], [30.0, 40.0, 1.0], [30.0, 140.0, 3.0]]
        );
        let routes = parse(&line(
            r#"{"id": "z", "grade_permille": 20}"#,
            "[[0, 0, 1], [30, 40, 2]]",
        ));
        assert_eq!(
            message(&routes[0]),
            "route \"z\" (#0): GeoJSON feature 0: has both Z heights and property grade_permille; give the heights or the grade, not both"
        );
    }

    #[test]
    fn a_malformed_feature_fails_only_its_own_route() {
        let routes = parse(&[
            line(r#"{"id": "ok"}"#, "[[0, 0], [10, 0]]"),
            r#"{"type": "Feature", "properties": {"id": "pt"}, "geometry": {"type": "Point", "coordinates": [1, 2]}}"#.to_owned(),
            line(r#"{"id": "one"}"#, "[[0, 0]]"),
            line(r#"{"id": "big"}"#, "[[0, 0], [1e999, 0]]"),
            line(r#"{"id": "mixed"}"#, "[[0, 0], [1, 0, 2]]"),
            line(r#"{"id": "v", "max_speed_mps": "fast"}"#, "[[0, 0], [10, 0]]"),
            r#"{"type": "Feature", "properties": {"id": "none"}, "geometry": null}"#.to_owned(),
            r#"[1, 2]"#.to_owned(),
            line(r#"{"id": "four"}"#, "[[0, 0, 0, 0], [1, 0, 0, 0]]"),
        ]
        .join(","));
        assert_eq!(routes.len(), 9);
        assert!(routes[0].is_ok());
        assert_eq!(
            message(&routes[1]),
            "route \"pt\" (#1): GeoJSON feature 1: geometry is a Point; a route is a LineString (split a MultiLineString into one feature a line)"
        );
        assert_eq!(
            message(&routes[2]),
            "route \"one\" (#2): GeoJSON feature 2: LineString has 1 position; a route needs at least 2"
        );
        let big = message(&routes[3]);
        assert!(
            big.starts_with("route \"big\" (#3): GeoJSON feature 3: not a GeoJSON Feature: number out of range at line 1 column"),
            "{big}"
        );
        assert_eq!(
            message(&routes[4]),
            "route \"mixed\" (#4): GeoJSON feature 4: position 1 has 3 coordinates, expected 2 ([x, y] or [x, y, z], like position 0)"
        );
        assert_eq!(
            message(&routes[5]),
            "route \"v\" (#5): GeoJSON feature 5: property max_speed_mps must be a number, found \"fast\""
        );
        assert_eq!(
            message(&routes[6]),
            "route \"none\" (#6): GeoJSON feature 6: has no geometry (null); a route is a LineString"
        );
        assert!(
            message(&routes[7])
                .starts_with("route \"#7\" (#7): GeoJSON feature 7: not a GeoJSON Feature")
        );
        assert!(message(&routes[8]).contains("position 0 has 4 coordinates, expected 2"));
        let e = &routes[5].as_ref().unwrap_err().1;
        assert_eq!(e.route_id(), Some("v"));
        assert_eq!(e.field(), Some("max_speed_mps"));
    }

    #[test]
    fn bare_nan_and_infinity_fail_only_their_features() {
        let text = format!(
            r#"{{"type": "FeatureCollection", {CRS}, "features": [{}, {}, {}]}}"#,
            line(
                r#"{"id": "nan", "name": "NaN \" Infinity"}"#,
                "[[0, 0], [NaN, 1]]"
            ),
            line(r#"{"id": "ok", "name": "NaN"}"#, "[[0, 0], [10, 1]]"),
            line(
                r#"{"id": "inf", "max_speed_mps": -Infinity}"#,
                "[[0, 0], [10, 1]]"
            ),
        );
        let routes = routes_from_str(&text, "t.geojson", &Cancel::never()).unwrap();
        assert_eq!(
            message(&routes[0]),
            "route \"nan\" (#0): GeoJSON feature 0: holds NaN, which is not a number in JSON; coordinates and properties must be finite numbers"
        );
        assert!(routes[1].is_ok());
        assert!(message(&routes[2]).contains("holds -Infinity, which is not a number"));
        assert_eq!(quote_non_finite(r#"{"a": "NaN", "b": [1]}"#), None);
        let err = routes_from_str("{\"type\": NaN", "t.geojson", &Cancel::never()).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::InvalidJson { .. }), "{err}");
    }

    #[test]
    fn a_parse_error_is_placed_in_the_file() {
        let text = "{\"type\": \"FeatureCollection\", \"crs\": {\"type\": \"name\", \"properties\": {\"name\": \"EPSG:3857\"}},\n \"features\": [\n  {\"type\": \"Feature\", \"properties\": {}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [[0, 1e999]]}}]}";
        let routes = routes_from_str(text, "t.geojson", &Cancel::never()).unwrap();
        let m = message(&routes[0]);
        // serde_json places it at the number's last digit
        assert!(
            m.ends_with("number out of range at line 3 column 100"),
            "{m}"
        );
        assert_eq!(&text.lines().nth(2).unwrap()[95..100], "1e999");
    }

    #[test]
    fn geographic_coordinates_are_refused_not_projected() {
        for name in [
            "EPSG:4326",
            "epsg:4326",
            "urn:ogc:def:crs:EPSG::4326",
            "urn:ogc:def:crs:EPSG:6.6:4326",
            "http://www.opengis.net/def/crs/EPSG/0/4326",
            "urn:ogc:def:crs:OGC:1.3:CRS84",
            "urn:ogc:def:crs:OGC::CRS84",
            "http://www.opengis.net/def/crs/OGC/1.3/CRS84",
            "OGC:CRS84",
            "CRS:84",
            "WGS 84",
            "EPSG:4979",
        ] {
            assert!(names_geographic(name), "{name}");
        }
        for name in [
            "EPSG:25832",
            "urn:ogc:def:crs:EPSG::3857",
            "EPSG:43260",
            "local",
        ] {
            assert!(!names_geographic(name), "{name}");
        }
        let feature = line(r#"{"id": "lonlat"}"#, "[[1e5, 0], [1e5, 50]]");
        let text = format!(
            r#"{{"type": "FeatureCollection", "crs": {{"type": "name", "properties": {{"name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}}}, "features": [{feature}]}}"#
        );
        let routes = routes_from_str(&text, "t.geojson", &Cancel::never()).unwrap();
        let m = message(&routes[0]);
        assert!(
            m.starts_with("route \"lonlat\" (#0): GeoJSON feature 0: coordinates are longitude/latitude (the collection's crs is urn:ogc:def:crs:OGC:1.3:CRS84), not metres; reproject"),
            "{m}"
        );
        assert!(m.contains("ogr2ogr -t_srs EPSG:"), "{m}");
        assert!(m.contains("QGIS"), "{m}");
        // no crs: every coordinate within lon/lat bounds is refused, one
        // beyond them reads all
        let two = [
            line(r#"{"id": "a"}"#, "[[10.1, 52.5], [10.2, 52.5]]"),
            line(r#"{"id": "b"}"#, "[[10.1, 52.5], [10.1, 52.6]]"),
        ];
        let text = format!(
            r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
            two.join(",")
        );
        let routes = routes_from_str(&text, "t.geojson", &Cancel::never()).unwrap();
        for (k, r) in routes.iter().enumerate() {
            let m = message(r);
            assert!(
                m.contains(&format!(
                    "(#{k}): GeoJSON feature {k}: coordinates look like longitude/latitude (no crs"
                )),
                "{m}"
            );
            assert!(m.contains("name its CRS in a \"crs\" member"), "{m}");
        }
        let text = text.replace("10.2, 52.5", "1000.2, 52.5");
        let routes = routes_from_str(&text, "t.geojson", &Cancel::never()).unwrap();
        assert!(routes.iter().all(Result::is_ok));
    }

    #[test]
    fn a_file_that_is_no_feature_collection_is_refused_whole() {
        let err =
            routes_from_str(r#"{"type": "Feature"}"#, "t.geojson", &Cancel::never()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.geojson: a GeoJSON input must be a FeatureCollection, found type \"Feature\""
        );
        let err = routes_from_str("{\"type\": ", "t.geojson", &Cancel::never()).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::InvalidJson { .. }), "{err}");
        let err = routes_from_str(
            &format!(
                r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
                line("{}", "[[0, 0], [1e3, 0]]")
            ),
            "t.geojson",
            &Cancel::new(|| true),
        )
        .unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::Cancelled), "{err}");
        assert!(is_geojson(Path::new("a/routes.GeoJSON")));
        assert!(!is_geojson(Path::new("routes.json")));
    }
}
