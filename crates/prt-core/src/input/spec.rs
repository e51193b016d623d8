//! The serde types of the JSON input, and their conversion to core values.

use serde::de::{Deserializer, Error as _};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

use super::strict::StrictValue;
use crate::driving::{DrivingSpec, RouteDriving};
use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::{Direction, Element, ElementKind, Geometry, Pose, Route};
use crate::loss_map::LossMap;
use crate::network::Network;
use crate::profile::Limits;
use crate::vehicle::{Vehicle, VehiclePatch};
use crate::{DEFAULT_STEP_M, Settings};

/// A vehicle in the input: a preset name, or fields over the default preset
/// (with an optional `"preset"` key naming another base).
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleSpec {
    Preset(String),
    Fields {
        preset: Option<String>,
        patch: VehiclePatch,
    },
}

// Read by hand rather than as an untagged enum, whose only message is
// "data did not match any variant": a typo in a field must be named.
impl<'de> Deserialize<'de> for VehicleSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        // keys given once, as in the derived types
        match StrictValue::deserialize(d)?.0 {
            Value::String(name) => Ok(VehicleSpec::Preset(name)),
            Value::Object(mut fields) => {
                let preset = match fields.remove("preset") {
                    None => None,
                    Some(Value::String(name)) => Some(name),
                    Some(other) => {
                        return Err(D::Error::custom(format_args!(
                            "vehicle: preset must be a preset name, found {other}"
                        )));
                    }
                };
                // the vehicle's own fields, unknown keys refused
                let patch = serde_json::from_value(Value::Object(fields))
                    .map_err(|e| D::Error::custom(format_args!("vehicle: {e}")))?;
                Ok(VehicleSpec::Fields { preset, patch })
            }
            other => Err(D::Error::custom(format_args!(
                "vehicle: expected a preset name or an object of vehicle fields, found {other}"
            ))),
        }
    }
}

/// The top-level keys other than the routes (also the `--config` file).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettingsSpec {
    #[serde(default)]
    pub vehicle: Option<VehicleSpec>,
    #[serde(default)]
    pub loss_map: Option<String>,
    #[serde(default)]
    pub limits: Option<Limits>,
    #[serde(default)]
    pub headwind_mps: Option<f64>,
    #[serde(default)]
    pub step_m: Option<f64>,
    #[serde(default)]
    pub driving: Option<DrivingSpec>,
}

/// One alignment element as written in JSON, by its `"type"`.
///
/// The keys a type needs are Options too: a missing one is then an error
/// that names the element's type and index ([`ErrorKind::MissingElementField`])
/// rather than serde's bare "missing field". `grade_permille` defaults to 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ElementSpec {
    Line {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        length_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        grade_permille: Option<f64>,
    },
    Arc {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        length_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        radius_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<Direction>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        grade_permille: Option<f64>,
    },
    /// `null` (or no key) for a radius is straight; one of the two is needed.
    Clothoid {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        length_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        start_radius_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end_radius_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<Direction>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        grade_permille: Option<f64>,
    },
}

/// Each element type's keys besides `"type"`, as [`ElementSpec`] reads
/// them (a test holds the two together): they name a key of another type
/// in its error.
const ELEMENT_FIELDS: [(&str, &[&str]); 3] = [
    ("line", &["length_m", "grade_permille"]),
    (
        "arc",
        &["length_m", "radius_m", "direction", "grade_permille"],
    ),
    (
        "clothoid",
        &[
            "length_m",
            "start_radius_m",
            "end_radius_m",
            "direction",
            "grade_permille",
        ],
    ),
];

/// The keys of any element type.
const ANY_ELEMENT_FIELD: [&str; 6] = [
    "length_m",
    "radius_m",
    "start_radius_m",
    "end_radius_m",
    "direction",
    "grade_permille",
];

impl ElementSpec {
    /// The JSON form of an element.
    pub fn from_element(e: &Element) -> ElementSpec {
        let length_m = Some(e.length_m);
        let grade_permille = (e.grade_permille != 0.0).then_some(e.grade_permille);
        match e.kind {
            ElementKind::Line => ElementSpec::Line {
                length_m,
                grade_permille,
            },
            ElementKind::Arc {
                radius_m,
                direction,
            } => ElementSpec::Arc {
                length_m,
                radius_m: Some(radius_m),
                direction: Some(direction),
                grade_permille,
            },
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => ElementSpec::Clothoid {
                length_m,
                start_radius_m,
                end_radius_m,
                direction: Some(direction),
                grade_permille,
            },
        }
    }

    /// Reads element `element` of route `route` (at `index` in the input),
    /// naming them on error. A key of another element type is accepted as
    /// `null`, as for a type's own keys, so that a table of mixed elements
    /// can be written with a column per key.
    pub fn from_value(
        mut value: Value,
        route: &RouteId,
        index: Option<usize>,
        element: usize,
    ) -> Result<ElementSpec> {
        if let Value::Object(map) = &mut value
            && let Some(Value::String(kind)) = map.get("type")
        {
            let Some(&(kind, accepted)) = ELEMENT_FIELDS.iter().find(|(k, _)| k == kind) else {
                return Err(ErrorKind::UnknownElementType {
                    route: route.clone(),
                    index,
                    element,
                    found: kind.clone(),
                }
                .into());
            };
            for field in ANY_ELEMENT_FIELD {
                if accepted.contains(&field) {
                    continue;
                }
                match map.get(field) {
                    None => {}
                    Some(Value::Null) => {
                        map.remove(field);
                    }
                    Some(_) => {
                        return Err(ErrorKind::ForeignElementField {
                            route: route.clone(),
                            index,
                            element,
                            kind,
                            field,
                            accepted,
                        }
                        .into());
                    }
                }
            }
        }
        serde_json::from_value(value).map_err(|e| {
            ErrorKind::InvalidElementJson {
                route: route.clone(),
                index,
                element,
                message: e.to_string(),
            }
            .into()
        })
    }

    /// `"line"`, `"arc"` or `"clothoid"`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ElementSpec::Line { .. } => "line",
            ElementSpec::Arc { .. } => "arc",
            ElementSpec::Clothoid { .. } => "clothoid",
        }
    }

    fn to_element(&self, route: &RouteId, index: Option<usize>, element: usize) -> Result<Element> {
        let kind_name = self.kind_name();
        let need = |field: &'static str| {
            crate::Error::from(ErrorKind::MissingElementField {
                route: route.clone(),
                index,
                element,
                kind: kind_name,
                field,
            })
        };
        let (length_m, grade_permille) = match *self {
            ElementSpec::Line {
                length_m,
                grade_permille,
            }
            | ElementSpec::Arc {
                length_m,
                grade_permille,
                ..
            }
            | ElementSpec::Clothoid {
                length_m,
                grade_permille,
                ..
            } => (length_m.ok_or_else(|| need("length_m"))?, grade_permille),
        };
        let kind = match *self {
            ElementSpec::Line { .. } => ElementKind::Line,
            ElementSpec::Arc {
                radius_m,
                direction,
                ..
            } => ElementKind::Arc {
                radius_m: radius_m.ok_or_else(|| need("radius_m"))?,
                direction: direction.ok_or_else(|| need("direction"))?,
            },
            ElementSpec::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
                ..
            } => {
                if start_radius_m.is_none() && end_radius_m.is_none() {
                    return Err(ErrorKind::ClothoidWithoutRadius {
                        route: route.clone(),
                        index,
                        element,
                    }
                    .into());
                }
                ElementKind::Clothoid {
                    start_radius_m,
                    end_radius_m,
                    direction: direction.ok_or_else(|| need("direction"))?,
                }
            }
        };
        Ok(Element {
            kind,
            length_m,
            grade_permille: grade_permille.unwrap_or(0.0),
        })
    }
}

/// Where a route given by elements starts.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartSpec {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub heading_deg: f64,
}

/// One route as written in JSON.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteSpec {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements: Option<Vec<ElementSpec>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed_mps: Option<f64>,
    /// The route's own driving mode ([`crate::driving`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driving: Option<DrivingSpec>,
    /// The route's speed trace: columns, or the path of a CSV relative to
    /// the input file ([`crate::input::speed_trace_from_csv_path`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_trace: Option<Value>,
}

impl RouteSpec {
    /// The JSON form of a route.
    pub fn from_route(route: &Route) -> RouteSpec {
        let mut spec = RouteSpec {
            id: route.id.clone(),
            max_speed_mps: route.max_speed_mps,
            driving: route.driving.spec.clone(),
            speed_trace: route
                .driving
                .speed_trace
                .as_ref()
                .map(super::trace::to_value),
            ..Default::default()
        };
        match &route.geometry {
            Geometry::Waypoints(points) => {
                let flat = points.iter().all(|p| p[2] == 0.0);
                spec.waypoints = Some(
                    points
                        .iter()
                        .map(|p| if flat { p[..2].to_vec() } else { p.to_vec() })
                        .collect(),
                );
            }
            Geometry::Chain(links) => {
                spec.links = Some(links.iter().map(|l| l.id.clone()).collect());
            }
            Geometry::Elements { start, elements } => {
                spec.elements = Some(elements.iter().map(ElementSpec::from_element).collect());
                if *start != Pose::default() {
                    spec.start = Some(StartSpec {
                        x_m: start.x_m,
                        y_m: start.y_m,
                        z_m: start.z_m,
                        heading_deg: start.heading_rad.to_degrees(),
                    });
                }
            }
        }
        spec
    }

    /// The route, or an error naming it and its index in the input; routes
    /// that follow links look them up in `network`, and a speed trace's
    /// CSV path is read from `dir`.
    pub fn to_route(&self, index: usize, network: Option<&Network>, dir: &Path) -> Result<Route> {
        let route = RouteId::route(self.id.as_str());
        let geometry = if let Some(ids) = &self.links {
            if self.waypoints.is_some() || self.elements.is_some() || self.start.is_some() {
                return Err(ErrorKind::LinksAndGeometry {
                    route,
                    index: Some(index),
                }
                .into());
            }
            let Some(network) = network else {
                return Err(ErrorKind::NoNetwork {
                    route,
                    index: Some(index),
                }
                .into());
            };
            Geometry::Chain(network.chain(&route, Some(index), ids)?)
        } else {
            geometry_of(
                &route,
                Some(index),
                self.waypoints.as_deref(),
                self.elements.as_deref(),
                self.start,
                None,
            )?
        };
        if let Some(spec) = &self.driving {
            spec.validate().map_err(|inner| ErrorKind::InRoute {
                route: route.clone(),
                inner,
            })?;
        }
        let speed_trace = match &self.speed_trace {
            Some(value) => {
                let trace = super::trace::speed_trace_of(value, &route, dir)?;
                trace.validate(&self.id)?;
                Some(trace)
            }
            None => None,
        };
        Ok(Route {
            id: self.id.clone(),
            geometry,
            max_speed_mps: self.max_speed_mps,
            driving: RouteDriving {
                spec: self.driving.clone(),
                speed_trace,
            },
        })
    }

    /// Reads one route object, naming the route (its id if readable, else
    /// `#index`) and its index on error; an element's error names the
    /// element too.
    pub fn from_value(mut value: Value, index: usize) -> Result<RouteSpec> {
        let id = value.get("id").and_then(Value::as_str).map(str::to_owned);
        let route = RouteId::route(id.unwrap_or_else(|| format!("#{index}")));
        // the elements are read one by one, after the route's own keys
        let elements = match value.get_mut("elements") {
            Some(Value::Array(items)) => Some(std::mem::take(items)),
            _ => None,
        };
        let mut spec: RouteSpec = serde_json::from_value(value).map_err(|e| {
            crate::Error::from(ErrorKind::InvalidRouteJson {
                route: route.clone(),
                index,
                message: e.to_string(),
            })
        })?;
        if let Some(items) = elements {
            spec.elements = Some(
                items
                    .into_iter()
                    .enumerate()
                    .map(|(k, v)| ElementSpec::from_value(v, &route, Some(index), k))
                    .collect::<Result<_>>()?,
            );
        }
        Ok(spec)
    }
}

/// The geometry of a route (at `index` in the input) or a link from its
/// JSON parts. `origin` is the link's from-node: elements start there.
pub(crate) fn geometry_of(
    who: &RouteId,
    index: Option<usize>,
    waypoints: Option<&[Vec<f64>]>,
    elements: Option<&[ElementSpec]>,
    start: Option<StartSpec>,
    origin: Option<[f64; 3]>,
) -> Result<Geometry> {
    let route = who.clone();
    match (waypoints, elements) {
        (Some(_), Some(_)) => Err(ErrorKind::WaypointsAndElements { route, index }.into()),
        (None, None) => Err(ErrorKind::NoGeometry { route, index }.into()),
        (Some(points), None) => {
            if start.is_some() {
                return Err(ErrorKind::StartWithWaypoints { route, index }.into());
            }
            let dim = points.first().map_or(2, Vec::len);
            let mut out = Vec::with_capacity(points.len());
            for (k, p) in points.iter().enumerate() {
                if !(p.len() == 2 || p.len() == 3) || p.len() != dim {
                    return Err(ErrorKind::WaypointDimension {
                        route,
                        index: k,
                        found: p.len(),
                        expected: if k == 0 { 2 } else { dim },
                    }
                    .into());
                }
                out.push([p[0], p[1], p.get(2).copied().unwrap_or(0.0)]);
            }
            Ok(Geometry::Waypoints(out))
        }
        (None, Some(elements)) => {
            let els = elements
                .iter()
                .enumerate()
                .map(|(k, e)| e.to_element(who, index, k))
                .collect::<Result<Vec<_>>>()?;
            let s = start.unwrap_or_default();
            let (x_m, y_m, z_m) = match origin {
                Some([x, y, z]) => {
                    if start.is_some_and(|s| s.x_m != 0.0 || s.y_m != 0.0 || s.z_m != 0.0) {
                        return Err(ErrorKind::StartOnLink { link: route.id }.into());
                    }
                    (x, y, z)
                }
                None => (s.x_m, s.y_m, s.z_m),
            };
            Ok(Geometry::Elements {
                start: Pose {
                    x_m,
                    y_m,
                    z_m,
                    heading_rad: s.heading_deg.to_radians(),
                },
                elements: els,
            })
        }
    }
}

impl SettingsSpec {
    /// The settings, with a loss-map path resolved against `base_dir`.
    pub fn resolve(&self, base_dir: &std::path::Path) -> Result<Settings> {
        self.resolve_cancellable(base_dir, &crate::Cancel::never())
    }

    /// [`SettingsSpec::resolve`], the loss map's read given up when `cancel`
    /// says so while it blocks (see [`crate::read`]).
    pub fn resolve_cancellable(
        &self,
        base_dir: &std::path::Path,
        cancel: &crate::Cancel,
    ) -> Result<Settings> {
        let mut settings = Settings::default();
        if let Some(spec) = &self.vehicle {
            settings.vehicle = match spec {
                VehicleSpec::Preset(name) => Vehicle::preset(name)?,
                VehicleSpec::Fields { preset, patch } => {
                    let base = match preset {
                        Some(name) => Vehicle::preset(name)?,
                        None => Vehicle::eco_mobility(),
                    };
                    base.patched(patch)?
                }
            };
        }
        if let Some(map) = &self.loss_map {
            settings.loss_map = match LossMap::preset(map) {
                Ok(m) => m,
                Err(_) if map.ends_with(".csv") || map.contains('/') => {
                    LossMap::from_csv_path_cancellable(base_dir.join(map), cancel)?
                }
                Err(e) => return Err(e),
            };
        }
        if let Some(limits) = self.limits {
            limits.validate()?;
            settings.limits = limits;
        }
        if let Some(w) = self.headwind_mps {
            crate::power::check_headwind(w)?;
            settings.headwind_mps = w;
        }
        settings.step_m = self.step_m.unwrap_or(DEFAULT_STEP_M);
        if let Some(driving) = &self.driving {
            settings.driving.spec = driving.clone();
        }
        settings.validate()?;
        Ok(settings)
    }

    /// Keys given in `other` replace these.
    pub fn overridden_by(mut self, other: SettingsSpec) -> SettingsSpec {
        if other.vehicle.is_some() {
            self.vehicle = other.vehicle;
        }
        if other.loss_map.is_some() {
            self.loss_map = other.loss_map;
        }
        if other.limits.is_some() {
            self.limits = other.limits;
        }
        if other.headwind_mps.is_some() {
            self.headwind_mps = other.headwind_mps;
        }
        if other.step_m.is_some() {
            self.step_m = other.step_m;
        }
        if other.driving.is_some() {
            self.driving = other.driving;
        }
        self
    }
}

/// A network node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub id: String,
    #[serde(alias = "x")]
    pub x_m: f64,
    #[serde(alias = "y")]
    pub y_m: f64,
    #[serde(alias = "z", default)]
    pub z_m: f64,
}

/// A one-way guideway link between two nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    pub id: String,
    pub from: String,
    pub to: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Vec<f64>>>,
    /// Each element as JSON with the keys of some element type (else the
    /// input is refused), read as its type by [`ElementSpec::from_value`]
    /// when the link is resolved.
    #[serde(
        default,
        deserialize_with = "link_elements",
        skip_serializing_if = "Option::is_none"
    )]
    pub elements: Option<Vec<Value>>,
    /// For elements: `{"heading_deg": ...}`; the position is the from-node's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed_mps: Option<f64>,
    /// The substation section that feeds the link (`prt-energy size`
    /// reports the load per section); none if not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<String>,
}

/// A link's elements. Each must have the keys of some element type, of
/// their JSON types, or the input is refused, as for any key out of the
/// input's form; whether they are its own type's keys is checked when the
/// link is resolved, so that an element of an unknown type or with a key of
/// another type is an error of its link, and routes over other links run.
fn link_elements<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<Vec<Value>>, D::Error> {
    // keys given once, as in the derived types
    let Some(items) = Option::<Vec<StrictValue>>::deserialize(d)? else {
        return Ok(None);
    };
    let items: Vec<Value> = items.into_iter().map(|v| v.0).collect();
    for item in &items {
        AnyElement::deserialize(item).map_err(D::Error::custom)?;
    }
    Ok(Some(items))
}

/// The keys of every element type, as [`link_elements`] checks them.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // read to check the form only
struct AnyElement {
    #[serde(rename = "type")]
    kind: String,
    length_m: Option<f64>,
    radius_m: Option<f64>,
    start_radius_m: Option<f64>,
    end_radius_m: Option<f64>,
    direction: Option<Direction>,
    grade_permille: Option<f64>,
}

/// A station at a node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    pub id: String,
    pub node: String,
}

/// Which station pairs become routes: `"all"` (every ordered pair) or a list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum StationPairs {
    All(String),
    List(Vec<[String; 2]>),
}

// Read by hand for a message that says what the key takes.
impl<'de> Deserialize<'de> for StationPairs {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        match StrictValue::deserialize(d)?.0 {
            Value::String(word) => Ok(StationPairs::All(word)),
            v @ Value::Array(_) => serde_json::from_value(v)
                .map(StationPairs::List)
                .map_err(|e| {
                    D::Error::custom(format_args!(
                        "station_pairs: expected \"all\" or a list of [from, to] station ids ({e})"
                    ))
                }),
            other => Err(D::Error::custom(format_args!(
                "station_pairs: expected \"all\" or a list of [from, to] station ids, found {other}"
            ))),
        }
    }
}

/// A whole input file. Every key is optional but `routes` or `links`; a
/// `--config` file has the same keys without `routes`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Free text for people; not read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss_map: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<Limits>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub headwind_mps: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driving: Option<DrivingSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Each route's JSON text, parsed into a route on its own (in parallel,
    /// and so that one bad route is that route's error).
    pub routes: Option<Vec<Box<serde_json::value::RawValue>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nodes: Option<Vec<NodeSpec>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<LinkSpec>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stations: Option<Vec<StationSpec>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station_pairs: Option<StationPairs>,
    /// The `prt-energy size` parameters; not read by an evaluation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sizing: Option<crate::sizing::SizingSpec>,
}

impl InputSpec {
    /// The settings keys.
    pub(crate) fn settings(&self) -> SettingsSpec {
        SettingsSpec {
            vehicle: self.vehicle.clone(),
            loss_map: self.loss_map.clone(),
            limits: self.limits,
            headwind_mps: self.headwind_mps,
            step_m: self.step_m,
            driving: self.driving.clone(),
        }
    }

    /// The network, if the input has one.
    pub(crate) fn network(&self) -> Result<Option<Network>> {
        if !self.has_network() {
            return Ok(None);
        }
        Network::new(
            self.nodes.as_deref().unwrap_or_default(),
            self.links.as_deref().unwrap_or_default(),
            self.stations.as_deref().unwrap_or_default(),
        )
        .map(Some)
    }

    fn has_network(&self) -> bool {
        self.nodes.is_some()
            || self.links.is_some()
            || self.stations.is_some()
            || self.station_pairs.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn element(json: &str) -> Result<ElementSpec> {
        ElementSpec::from_value(
            serde_json::from_str(json).unwrap(),
            &RouteId::route("r"),
            Some(4),
            2,
        )
    }

    /// ELEMENT_FIELDS lists exactly the keys the serde enum reads.
    #[test]
    fn the_field_table_is_the_enums() {
        for (kind, accepted) in ELEMENT_FIELDS {
            for field in ANY_ELEMENT_FIELD {
                let value = if field == "direction" {
                    "\"left\""
                } else {
                    "7"
                };
                let json = format!(r#"{{"type": "{kind}", "{field}": {value}}}"#);
                let read = serde_json::from_str::<ElementSpec>(&json);
                assert_eq!(read.is_ok(), accepted.contains(&field), "{json}: {read:?}");
            }
        }
    }

    #[test]
    fn elements_read_by_type_with_their_defaults() {
        let e = element(r#"{"type": "line", "length_m": 5}"#).unwrap();
        assert_eq!(
            e.to_element(&RouteId::route("r"), None, 0).unwrap(),
            Element::line(5.0)
        );
        // a key of another type as null is absent, as are a type's own
        let e = element(
            r#"{"type": "clothoid", "length_m": 5, "radius_m": null, "start_radius_m": null,
                "end_radius_m": 9, "direction": "left", "grade_permille": null}"#,
        )
        .unwrap();
        assert_eq!(
            e.to_element(&RouteId::route("r"), None, 0).unwrap(),
            Element::clothoid(5.0, None, Some(9.0), Direction::Left)
        );
        let e = element(r#"{"type": "arc", "length_m": 5, "radius_m": 9, "direction": "right", "grade_permille": -3}"#)
            .unwrap();
        assert_eq!(
            e.to_element(&RouteId::route("r"), None, 0).unwrap(),
            Element::arc(5.0, 9.0, Direction::Right).with_grade_permille(-3.0)
        );
    }

    #[test]
    fn element_errors_name_the_route_the_element_and_the_key() {
        let err = element(r#"{"type": "spiral", "length_m": 5}"#).unwrap_err();
        assert!(
            matches!(err.kind(), ErrorKind::UnknownElementType { element: 2, found, .. } if found == "spiral")
        );
        assert_eq!(
            err.to_string(),
            "route \"r\" (#4): element 2: unknown type \"spiral\"; expected \"line\", \"arc\" or \"clothoid\""
        );
        let err = element(r#"{"type": "line", "length_m": 5, "radius_m": 3}"#).unwrap_err();
        assert!(matches!(
            err.kind(),
            ErrorKind::ForeignElementField {
                kind: "line",
                field: "radius_m",
                ..
            }
        ));
        assert_eq!(
            err.to_string(),
            "route \"r\" (#4): element 2: line has no field radius_m (a line has length_m, grade_permille)"
        );
        let err = element(r#"{"type": "clothoid", "length_m": 5, "radius_m": 3}"#).unwrap_err();
        assert!(
            err.to_string()
                .ends_with("clothoid has no field radius_m (use start_radius_m and end_radius_m)"),
            "{err}"
        );
        let err = element(r#"{"type": "line", "lenght_m": 5}"#).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::InvalidElementJson { .. }));
        assert!(
            err.to_string()
                .starts_with("route \"r\" (#4): element 2: unknown field `lenght_m`"),
            "{err}"
        );
        let err = element(r#"{"length_m": 5}"#).unwrap_err();
        assert!(err.to_string().contains("missing field `type`"), "{err}");
        let to = |json: &str| {
            element(json)
                .unwrap()
                .to_element(&RouteId::route("r"), Some(4), 2)
                .unwrap_err()
        };
        let err = to(r#"{"type": "arc", "radius_m": 5, "direction": "left"}"#);
        assert!(matches!(
            err.kind(),
            ErrorKind::MissingElementField {
                kind: "arc",
                field: "length_m",
                ..
            }
        ));
        assert_eq!(
            err.to_string(),
            "route \"r\" (#4): element 2: arc needs length_m"
        );
        assert_eq!(
            to(r#"{"type": "arc", "length_m": 5, "radius_m": 5}"#).to_string(),
            "route \"r\" (#4): element 2: arc needs direction (\"left\" or \"right\")"
        );
        let err = to(r#"{"type": "clothoid", "length_m": 5, "direction": "left"}"#);
        assert!(matches!(
            err.kind(),
            ErrorKind::ClothoidWithoutRadius { element: 2, .. }
        ));
        assert!(
            err.to_string()
                .ends_with("clothoid needs start_radius_m or end_radius_m (null means straight)")
        );
    }

    #[test]
    fn elements_serialize_as_before() {
        let json = |e: Element| serde_json::to_string(&ElementSpec::from_element(&e)).unwrap();
        assert_eq!(
            json(Element::line(5.0).with_grade_permille(2.0)),
            r#"{"type":"line","length_m":5.0,"grade_permille":2.0}"#
        );
        assert_eq!(
            json(Element::arc(5.0, 9.0, Direction::Left)),
            r#"{"type":"arc","length_m":5.0,"radius_m":9.0,"direction":"left"}"#
        );
        assert_eq!(
            json(Element::clothoid(5.0, None, Some(9.0), Direction::Right)),
            r#"{"type":"clothoid","length_m":5.0,"end_radius_m":9.0,"direction":"right"}"#
        );
    }
}
