//! One route read from its JSON text straight into typed values: waypoints
//! into `[f64; 3]` points, elements into [`ElementSpec`]s, keys matched in
//! place, with no [`serde_json::Value`] tree (a dense route's waypoints as
//! values cost an allocation a point and most of its setup time).
//!
//! This reader accepts a route only if the [`Value`]-based reading would
//! accept it and give the same route: every key once (each object's keys
//! are tracked), no unknown key, every number an f64, nothing after the
//! object, and only the plain forms (a route with waypoints, elements or
//! links, not two of them). It refuses the rest with no message of its
//! own: the caller then reads the text as before, which gives the error
//! users already know (with its key path, its element index, its line and
//! column), and reads the rare forms this one leaves out (a route written
//! as an array).
//!
//! A key added to the input must therefore be added here as well as to the
//! reading by values (`spec.rs`): a key this reader does not know makes it
//! refuse the route, so every file with the new key would still be read,
//! correctly, but by the slower way. The hand reader of the plainest
//! routes (`plain.rs`) accepts only `id` and `waypoints`, so it needs no
//! change. Tests here and in `input/mod.rs` hold the readers to the same
//! routes and inputs.
//!
//! [`Value`]: serde_json::Value

use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

use super::spec::{
    ElementSpec, InputSpec, LinkSpec, NodeSpec, StartSpec, StationPairs, StationSpec, VehicleSpec,
    geometry_of,
};
use super::strict::StrictValue;
use crate::driving::{DrivingSpec, RouteDriving};
use crate::error::RouteId;
use crate::geometry::{Direction, Geometry, Route};
use crate::network::Network;
use crate::profile::Limits;

/// The route in `text`, or `None` where the reading by values must decide
/// (an error, or a form this reader leaves to it).
pub(super) fn route(
    text: &str,
    index: usize,
    network: Option<&Network>,
    dir: &Path,
) -> Option<Route> {
    let mut de = serde_json::Deserializer::from_str(text);
    let fields = de.deserialize_map(RouteVisitor).ok()?;
    de.end().ok()?;
    fields.into_route(index, network, dir)
}

/// A whole JSON input read in one pass, its routes typed: the input's other
/// keys (as an [`InputSpec`] without `routes`) and each route's keys.
pub(super) struct TypedInput {
    pub spec: InputSpec,
    pub routes: Option<Vec<RouteFields>>,
}

/// `text` as a whole input in one pass, or `None` where anything in it is
/// not of the plain typed forms (then [`super::parse_spec`] reads it, each
/// route's text on its own, as before). The keys other than `routes` are
/// [`InputSpec`]'s own types, so they read as they do there.
///
/// One pass over the text, where reading each route's text first (to keep
/// one route's fault from the others) scans every byte twice. Where every
/// route is only an id and waypoints, [`super::plain`] reads the routes by
/// hand and serde the rest of the keys, from their own text.
pub(super) fn input(text: &str) -> Option<TypedInput> {
    plain_input(text.as_bytes()).or_else(|| serde_input(text))
}

/// [`input`] where every route is only an id and waypoints, from bytes not
/// yet known to be UTF-8 (taken, they are: see [`super::plain`]); `None`
/// for any other input, which [`serde_input`] then reads once the caller has
/// checked its text.
pub(super) fn plain_input(text: &[u8]) -> Option<TypedInput> {
    let plain = super::plain::input(text)?;
    let whole: Whole = serde_json::from_str(&plain.others).ok()?;
    let routes = plain
        .routes
        .into_iter()
        .map(|(id, points)| RouteFields {
            id: Some(id.to_owned()),
            waypoints: Some(points),
            ..RouteFields::default()
        })
        .collect();
    Some(whole.with_routes(Some(routes)))
}

/// [`input`] by serde alone, where [`plain_input`] does not read the text.
pub(super) fn serde_input(text: &str) -> Option<TypedInput> {
    if !text.trim_start().starts_with('{') {
        return None;
    }
    let mut whole: Whole = serde_json::from_str(text).ok()?;
    let routes = whole
        .routes
        .take()
        .map(|r| r.into_iter().map(|r| r.0).collect());
    Some(whole.with_routes(routes))
}

/// The whole input's keys, as serde reads them; `routes` typed route by route.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Whole {
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    vehicle: Option<VehicleSpec>,
    #[serde(default)]
    loss_map: Option<String>,
    #[serde(default)]
    limits: Option<Limits>,
    #[serde(default)]
    headwind_mps: Option<f64>,
    #[serde(default)]
    step_m: Option<f64>,
    #[serde(default)]
    driving: Option<DrivingSpec>,
    #[serde(default)]
    routes: Option<Vec<TypedRoute>>,
    #[serde(default)]
    nodes: Option<Vec<NodeSpec>>,
    #[serde(default)]
    links: Option<Vec<LinkSpec>>,
    #[serde(default)]
    stations: Option<Vec<StationSpec>>,
    #[serde(default)]
    station_pairs: Option<StationPairs>,
    #[serde(default)]
    sizing: Option<crate::sizing::SizingSpec>,
}

/// A route of [`Whole`]'s `routes`, read by [`RouteVisitor`].
struct TypedRoute(RouteFields);

impl<'de> Deserialize<'de> for TypedRoute {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(RouteVisitor).map(TypedRoute)
    }
}

impl Whole {
    /// The input's other keys, with `routes` as given.
    fn with_routes(self, routes: Option<Vec<RouteFields>>) -> TypedInput {
        TypedInput {
            spec: InputSpec {
                description: self.description,
                vehicle: self.vehicle,
                loss_map: self.loss_map,
                limits: self.limits,
                headwind_mps: self.headwind_mps,
                step_m: self.step_m,
                driving: self.driving,
                routes: None,
                nodes: self.nodes,
                links: self.links,
                stations: self.stations,
                station_pairs: self.station_pairs,
                sizing: self.sizing,
            },
            routes,
        }
    }
}

/// A route's keys as read: each is given at most once.
#[derive(Default)]
pub(super) struct RouteFields {
    id: Option<String>,
    waypoints: Option<Vec<[f64; 3]>>,
    elements: Option<Vec<ElementSpec>>,
    links: Option<Vec<String>>,
    start: Option<StartSpec>,
    max_speed_mps: Option<f64>,
    driving: Option<DrivingSpec>,
    speed_trace: Option<Value>,
}

impl RouteFields {
    /// The route as [`super::spec::RouteSpec::to_route`] makes it, for the
    /// plain forms; any error, or any other form, is `None`.
    pub(super) fn into_route(
        self,
        index: usize,
        network: Option<&Network>,
        dir: &Path,
    ) -> Option<Route> {
        let id = self.id?;
        // made only where an error could name it: a route of waypoints,
        // the plainest and most common, has no need of it
        let route = || RouteId::route(id.as_str());
        let geometry = match (self.waypoints, self.elements, self.links) {
            (Some(points), None, None) if self.start.is_none() => Geometry::Waypoints(points),
            (None, Some(elements), None) => geometry_of(
                &route(),
                Some(index),
                None,
                Some(&elements),
                self.start,
                None,
            )
            .ok()?,
            (None, None, Some(ids)) if self.start.is_none() => {
                Geometry::Chain(network?.chain(&route(), Some(index), &ids).ok()?)
            }
            _ => return None,
        };
        if let Some(spec) = &self.driving {
            spec.validate().ok()?;
        }
        let speed_trace = match &self.speed_trace {
            Some(value) => {
                let trace = super::trace::speed_trace_of(value, &route(), dir).ok()?;
                trace.validate(&id).ok()?;
                Some(trace)
            }
            None => None,
        };
        Some(Route {
            id,
            geometry,
            max_speed_mps: self.max_speed_mps,
            driving: RouteDriving {
                spec: self.driving,
                speed_trace,
            },
        })
    }
}

/// A key of a route object.
enum RouteKey {
    Id,
    Waypoints,
    Elements,
    Links,
    Start,
    MaxSpeed,
    Driving,
    SpeedTrace,
    Unknown,
}

impl<'de> Deserialize<'de> for RouteKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Keys;
        impl Visitor<'_> for Keys {
            type Value = RouteKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a route key")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<RouteKey, E> {
                Ok(match key {
                    "id" => RouteKey::Id,
                    "waypoints" => RouteKey::Waypoints,
                    "elements" => RouteKey::Elements,
                    "links" => RouteKey::Links,
                    "start" => RouteKey::Start,
                    "max_speed_mps" => RouteKey::MaxSpeed,
                    "driving" => RouteKey::Driving,
                    "speed_trace" => RouteKey::SpeedTrace,
                    _ => RouteKey::Unknown,
                })
            }
        }
        d.deserialize_identifier(Keys)
    }
}

/// Refuses a key given twice (`seen` holds a bit for each key read).
fn once<E: de::Error>(seen: &mut u32, bit: u32) -> Result<(), E> {
    if *seen & (1 << bit) != 0 {
        return Err(E::custom("a key given twice"));
    }
    *seen |= 1 << bit;
    Ok(())
}

struct RouteVisitor;

impl<'de> Visitor<'de> for RouteVisitor {
    type Value = RouteFields;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a route object")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RouteFields, A::Error> {
        let mut r = RouteFields::default();
        let mut seen = 0u32;
        while let Some(key) = map.next_key::<RouteKey>()? {
            match key {
                RouteKey::Id => {
                    once(&mut seen, 0)?;
                    r.id = Some(map.next_value()?);
                }
                RouteKey::Waypoints => {
                    once(&mut seen, 1)?;
                    r.waypoints = map.next_value::<Option<Points>>()?.map(|p| p.0);
                }
                RouteKey::Elements => {
                    once(&mut seen, 2)?;
                    r.elements = map
                        .next_value::<Option<Vec<TypedElement>>>()?
                        .map(|items| items.into_iter().map(|e| e.0).collect());
                }
                RouteKey::Links => {
                    once(&mut seen, 3)?;
                    r.links = map.next_value()?;
                }
                RouteKey::Start => {
                    once(&mut seen, 4)?;
                    // derived: a key given twice is serde's error
                    r.start = map.next_value()?;
                }
                RouteKey::MaxSpeed => {
                    once(&mut seen, 5)?;
                    r.max_speed_mps = map.next_value()?;
                }
                RouteKey::Driving => {
                    once(&mut seen, 6)?;
                    // as a strict value first: the tagged enum's derive
                    // reads through a buffer that would keep a key twice
                    r.driving = match map.next_value::<Option<StrictValue>>()? {
                        Some(v) => Some(DrivingSpec::deserialize(v.0).map_err(de::Error::custom)?),
                        None => None,
                    };
                }
                RouteKey::SpeedTrace => {
                    once(&mut seen, 7)?;
                    r.speed_trace = map.next_value::<Option<StrictValue>>()?.map(|v| v.0);
                }
                RouteKey::Unknown => return Err(de::Error::custom("an unknown key")),
            }
        }
        Ok(r)
    }
}

/// Waypoints `[x, y]` or `[x, y, z]`, all of the first one's dimension.
struct Points(Vec<[f64; 3]>);

impl<'de> Deserialize<'de> for Points {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> Visitor<'de> for Visit {
            type Value = Points;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a list of waypoints")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Points, A::Error> {
                let mut points = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                let mut dim = 0;
                while let Some((p, n)) = seq.next_element_seed(Point)? {
                    if dim == 0 {
                        dim = n;
                    }
                    if n != dim {
                        return Err(de::Error::custom("waypoints of two dimensions"));
                    }
                    points.push(p);
                }
                Ok(Points(points))
            }
        }
        d.deserialize_seq(Visit)
    }
}

/// One waypoint and how many coordinates it has (2 or 3).
struct Point;

impl<'de> DeserializeSeed<'de> for Point {
    type Value = ([f64; 3], usize);

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Point {
    type Value = ([f64; 3], usize);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a waypoint [x, y] or [x, y, z]")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut p = [0.0; 3];
        let mut n = 0;
        while n < 3 {
            match seq.next_element::<f64>()? {
                Some(v) => p[n] = v,
                None => break,
            }
            n += 1;
        }
        if n < 2 || seq.next_element::<IgnoredAny>()?.is_some() {
            return Err(de::Error::custom("a waypoint of another dimension"));
        }
        Ok((p, n))
    }
}

/// An element read by its `"type"`, with the keys of other types only as
/// `null` (as [`ElementSpec::from_value`] reads it).
struct TypedElement(ElementSpec);

/// The keys an element object may have.
#[derive(Clone, Copy, PartialEq)]
enum ElementKey {
    Type,
    Length,
    Radius,
    StartRadius,
    EndRadius,
    Direction,
    Grade,
    Unknown,
}

impl<'de> Deserialize<'de> for ElementKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Keys;
        impl Visitor<'_> for Keys {
            type Value = ElementKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an element key")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<ElementKey, E> {
                Ok(match key {
                    "type" => ElementKey::Type,
                    "length_m" => ElementKey::Length,
                    "radius_m" => ElementKey::Radius,
                    "start_radius_m" => ElementKey::StartRadius,
                    "end_radius_m" => ElementKey::EndRadius,
                    "direction" => ElementKey::Direction,
                    "grade_permille" => ElementKey::Grade,
                    _ => ElementKey::Unknown,
                })
            }
        }
        d.deserialize_identifier(Keys)
    }
}

/// An element's type.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Line,
    Arc,
    Clothoid,
}

impl<'de> Deserialize<'de> for Kind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Kinds;
        impl Visitor<'_> for Kinds {
            type Value = Kind;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an element type")
            }
            fn visit_str<E: de::Error>(self, kind: &str) -> Result<Kind, E> {
                match kind {
                    "line" => Ok(Kind::Line),
                    "arc" => Ok(Kind::Arc),
                    "clothoid" => Ok(Kind::Clothoid),
                    _ => Err(E::custom("an unknown element type")),
                }
            }
        }
        d.deserialize_str(Kinds)
    }
}

impl<'de> Deserialize<'de> for TypedElement {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> Visitor<'de> for Visit {
            type Value = TypedElement;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an element object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<TypedElement, A::Error> {
                let mut kind = None;
                let mut numbers: [Option<f64>; 5] = [None; 5];
                let mut direction: Option<Direction> = None;
                let mut seen = 0u32;
                while let Some(key) = map.next_key::<ElementKey>()? {
                    once(&mut seen, key as u32)?;
                    let slot = match key {
                        ElementKey::Type => {
                            kind = Some(map.next_value::<Kind>()?);
                            continue;
                        }
                        ElementKey::Direction => {
                            direction = map.next_value()?;
                            continue;
                        }
                        ElementKey::Unknown => return Err(de::Error::custom("an unknown key")),
                        ElementKey::Length => 0,
                        ElementKey::Radius => 1,
                        ElementKey::StartRadius => 2,
                        ElementKey::EndRadius => 3,
                        ElementKey::Grade => 4,
                    };
                    numbers[slot] = map.next_value()?;
                }
                let [
                    length_m,
                    radius_m,
                    start_radius_m,
                    end_radius_m,
                    grade_permille,
                ] = numbers;
                let given = |bit: ElementKey, value: bool| seen & (1 << bit as u32) == 0 || !value;
                // a key of another type only as null, as `from_value` takes it
                let foreign_null = |keys: &[ElementKey], values: &[bool]| {
                    keys.iter().zip(values).all(|(&k, &v)| given(k, v))
                };
                let spec = match kind.ok_or_else(|| de::Error::custom("no type"))? {
                    Kind::Line
                        if foreign_null(
                            &[
                                ElementKey::Radius,
                                ElementKey::StartRadius,
                                ElementKey::EndRadius,
                                ElementKey::Direction,
                            ],
                            &[
                                radius_m.is_some(),
                                start_radius_m.is_some(),
                                end_radius_m.is_some(),
                                direction.is_some(),
                            ],
                        ) =>
                    {
                        ElementSpec::Line {
                            length_m,
                            grade_permille,
                        }
                    }
                    Kind::Arc
                        if foreign_null(
                            &[ElementKey::StartRadius, ElementKey::EndRadius],
                            &[start_radius_m.is_some(), end_radius_m.is_some()],
                        ) =>
                    {
                        ElementSpec::Arc {
                            length_m,
                            radius_m,
                            direction,
                            grade_permille,
                        }
                    }
                    Kind::Clothoid
                        if foreign_null(&[ElementKey::Radius], &[radius_m.is_some()]) =>
                    {
                        ElementSpec::Clothoid {
                            length_m,
                            start_radius_m,
                            end_radius_m,
                            direction,
                            grade_permille,
                        }
                    }
                    _ => return Err(de::Error::custom("a key of another element type")),
                };
                Ok(TypedElement(spec))
            }
        }
        d.deserialize_map(Visit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::spec::RouteSpec;

    /// The reading by values, as `route_from_text` falls back to it.
    fn by_values(text: &str) -> std::result::Result<Route, String> {
        let value = super::super::strict::from_str(text).map_err(|e| format!("{e:?}"))?;
        RouteSpec::from_value(value, 3)
            .and_then(|spec| spec.to_route(3, None, Path::new(".")))
            .map_err(|e| e.to_string())
    }

    /// Routes of every plain form read as the reading by values reads them:
    /// synthesized waypoints (2-D and 3-D) and elements, with a start, a top
    /// speed, a driving mode and a speed trace, and keys of other element
    /// types given as null.
    #[test]
    fn typed_routes_are_the_values_routes() {
        let options = crate::synth::SynthOptions {
            min_length_m: 20.0,
            max_length_m: 600.0,
            waypoint_share: 0.5,
        };
        let mut texts: Vec<String> = crate::synth::routes(60, 4, &options)
            .iter()
            .map(|r| serde_json::to_string(&RouteSpec::from_route(r)).unwrap())
            .collect();
        texts.extend(
            [
                r#"{"id": "flat", "waypoints": [[0, 0], [10, 0.5], [20, -1e-3]], "max_speed_mps": 7}"#,
                r#"{"waypoints": [[0, 0, 1], [10, 0, 1.25]], "id": "z", "speed_trace": null, "links": null}"#,
                r#"{"id": "e", "start": {"x_m": 3, "heading_deg": 90}, "elements": [
                    {"type": "line", "length_m": 5, "radius_m": null, "direction": null},
                    {"length_m": 6, "type": "arc", "radius_m": 20, "direction": "left", "grade_permille": -2,
                     "start_radius_m": null},
                    {"type": "clothoid", "length_m": 4, "start_radius_m": 20, "end_radius_m": null,
                     "direction": "left", "radius_m": null}]}"#,
                r#"{"id": "t", "waypoints": [[0, 0], [100, 0]],
                    "speed_trace": {"t_s": [0, 10, 20], "speed_mps": [0, 8, 0]}}"#,
                r#"{"id": "d", "elements": [{"type": "line", "length_m": 50}],
                    "driving": {"mode": "minimum_time"}}"#,
                r#"{"id": "", "waypoints": []}"#,
                "{\"id\": \"esc\\u00e9\", \"waypoints\": [[0, 0], [1e1, 0]]}",
            ]
            .map(str::to_owned),
        );
        for text in &texts {
            let typed = route(text, 3, None, Path::new("."));
            assert!(typed.is_some(), "{text}");
            assert_eq!(typed.as_ref(), by_values(text).as_ref().ok(), "{text}");
        }
    }

    /// Whatever the reading by values refuses (or reads in a form this reader
    /// leaves out), this reader leaves to it: no route comes from text that
    /// would have been an error.
    #[test]
    fn what_this_reader_leaves_goes_to_the_values() {
        for text in [
            r#"{"id": "a", "id": "b", "waypoints": [[0, 0], [1, 0]]}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "waypoints": [[0, 0], [2, 0]]}"#,
            r#"{"id": "a", "waypoint": [[0, 0], [1, 0]]}"#,
            r#"{"waypoints": [[0, 0], [1, 0]]}"#,
            r#"{"id": 5, "waypoints": [[0, 0], [1, 0]]}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0, 2]]}"#,
            r#"{"id": "a", "waypoints": [[0, 0, 1, 2], [1, 0, 2, 3]]}"#,
            r#"{"id": "a", "waypoints": [[0], [1]]}"#,
            r#"{"id": "a", "waypoints": [[0, "x"], [1, 0]]}"#,
            r#"{"id": "a", "waypoints": [[0, 1e309], [1, 0]]}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]]} x"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "elements": [{"type": "line", "length_m": 1}]}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "start": {"x_m": 1}}"#,
            r#"{"id": "a"}"#,
            r#"{"id": "a", "links": ["l1"]}"#,
            r#"{"id": "a", "elements": [{"type": "line", "length_m": 5, "radius_m": 3}]}"#,
            r#"{"id": "a", "elements": [{"type": "spiral", "length_m": 5}]}"#,
            r#"{"id": "a", "elements": [{"length_m": 5}]}"#,
            r#"{"id": "a", "elements": [{"type": "line", "length_m": 5, "length_m": 6}]}"#,
            r#"{"id": "a", "elements": [{"type": "line", "lenght_m": 5}]}"#,
            r#"{"id": "a", "elements": [{"type": "arc", "length_m": 5, "direction": "left"}]}"#,
            r#"{"id": "a", "elements": [5]}"#,
            r#"{"id": "a", "start": {"x_m": 1, "x_m": 2}, "elements": [{"type": "line", "length_m": 5}]}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "driving": {"mode": "minimum_time", "mode": "comfort"}}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "speed_trace": {"t_s": [0], "t_s": [1]}}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "speed_trace": 5}"#,
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]], "max_speed_mps": "fast"}"#,
            r#"["a", [[0, 0], [1, 0]]]"#,
            "5",
            r#"{"id": "a", "waypoints": [[0, 0], [1, 0]]"#,
        ] {
            assert!(route(text, 3, None, Path::new(".")).is_none(), "{text}");
        }
    }
}
