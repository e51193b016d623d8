//! The JSON input: settings and routes, as the CLI and the Python
//! `evaluate_file` read them.
//!
//! ```json
//! {
//!   "vehicle": "eco-mobility",            // or {"mass_kg": 1400, ...}: overrides the preset
//!   "loss_map": "eco-mobility",           // or a CSV path, relative to the JSON file
//!   "limits": {"max_speed_mps": 10},
//!   "headwind_mps": 0.0,
//!   "step_m": 0.1,
//!   "routes": [
//!     {"id": "a", "waypoints": [[0, 0], [50, 10], [120, 0]]},
//!     {"id": "b", "elements": [{"type": "line", "length_m": 20},
//!                              {"type": "arc", "length_m": 15, "radius_m": 10, "direction": "left"}],
//!      "max_speed_mps": 8}
//!   ]
//! }
//! ```
//!
//! Every key is optional except `routes`; `description` is free text for people. Unknown keys are errors, so a typo
//! never falls back to a default. Each route is read on its own: a bad route
//! gives an error for that route (with its id and index) and the others
//! still run.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::batch::{DEFAULT_STEP_M, Settings};
use crate::error::{Error, ErrorKind, Result, RouteId};
use crate::geometry::{
    Direction, Element, ElementKind, Geometry, JOINT_GAP_TOLERANCE_M, Link, Pose, Route, link_ends,
};
use crate::loss_map::LossMap;
use crate::profile::Limits;
use crate::vehicle::{Vehicle, VehiclePatch};

/// A vehicle in the input: a preset name, or fields over the default preset
/// (with an optional `"preset"` key naming another base).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "Value")]
pub enum VehicleSpec {
    Preset(String),
    Fields {
        preset: Option<String>,
        patch: VehiclePatch,
    },
}

// Read by hand rather than as an untagged enum, whose only message is
// "data did not match any variant": a typo in a field must be named.
impl TryFrom<Value> for VehicleSpec {
    type Error = String;
    fn try_from(v: Value) -> std::result::Result<Self, String> {
        match v {
            Value::String(name) => Ok(VehicleSpec::Preset(name)),
            Value::Object(mut fields) => {
                let preset = match fields.remove("preset") {
                    None => None,
                    Some(Value::String(name)) => Some(name),
                    Some(other) => {
                        return Err(format!(
                            "vehicle: preset must be a preset name, found {other}"
                        ));
                    }
                };
                // the vehicle's own fields, unknown keys refused
                let patch = serde_json::from_value(Value::Object(fields))
                    .map_err(|e| format!("vehicle: {e}"))?;
                Ok(VehicleSpec::Fields { preset, patch })
            }
            other => Err(format!(
                "vehicle: expected a preset name or an object of vehicle fields, found {other}"
            )),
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
}

/// One alignment element as written in JSON.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    #[serde(rename = "type")]
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_radius_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<Direction>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grade_permille: Option<f64>,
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
}

impl ElementSpec {
    /// The JSON form of an element.
    pub fn from_element(e: &Element) -> ElementSpec {
        let grade = (e.grade_permille != 0.0).then_some(e.grade_permille);
        let base = ElementSpec {
            length_m: Some(e.length_m),
            grade_permille: grade,
            ..Default::default()
        };
        match e.kind {
            ElementKind::Line => ElementSpec {
                kind: "line".into(),
                ..base
            },
            ElementKind::Arc {
                radius_m,
                direction,
            } => ElementSpec {
                kind: "arc".into(),
                radius_m: Some(radius_m),
                direction: Some(direction),
                ..base
            },
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => ElementSpec {
                kind: "clothoid".into(),
                start_radius_m,
                end_radius_m,
                direction: Some(direction),
                ..base
            },
        }
    }

    fn to_element(&self, who: &RouteId, index: usize) -> Result<Element> {
        let bad = |reason: String| {
            Error::from(ErrorKind::InvalidRoute {
                route: who.clone(),
                index: None,
                reason: format!("element {index}: {reason}"),
            })
        };
        let kind = self.kind.as_str();
        let length_m = self
            .length_m
            .ok_or_else(|| bad(format!("{kind} needs length_m")))?;
        let direction = || {
            self.direction
                .ok_or_else(|| bad(format!("{kind} needs direction (\"left\" or \"right\")")))
        };
        let reject = |field: &str, present: bool| {
            if present {
                Err(bad(format!("{kind} has no field {field}")))
            } else {
                Ok(())
            }
        };
        let kind = match kind {
            "line" => {
                reject("radius_m", self.radius_m.is_some())?;
                reject("start_radius_m", self.start_radius_m.is_some())?;
                reject("end_radius_m", self.end_radius_m.is_some())?;
                reject("direction", self.direction.is_some())?;
                ElementKind::Line
            }
            "arc" => {
                reject("start_radius_m", self.start_radius_m.is_some())?;
                reject("end_radius_m", self.end_radius_m.is_some())?;
                let radius_m = self
                    .radius_m
                    .ok_or_else(|| bad("arc needs radius_m".into()))?;
                ElementKind::Arc {
                    radius_m,
                    direction: direction()?,
                }
            }
            "clothoid" => {
                reject(
                    "radius_m (use start_radius_m and end_radius_m)",
                    self.radius_m.is_some(),
                )?;
                if self.start_radius_m.is_none() && self.end_radius_m.is_none() {
                    return Err(bad(
                        "clothoid needs start_radius_m or end_radius_m (null means straight)"
                            .into(),
                    ));
                }
                ElementKind::Clothoid {
                    start_radius_m: self.start_radius_m,
                    end_radius_m: self.end_radius_m,
                    direction: direction()?,
                }
            }
            other => {
                return Err(bad(format!(
                    "unknown type {other:?}; expected \"line\", \"arc\" or \"clothoid\""
                )));
            }
        };
        Ok(Element {
            kind,
            length_m,
            grade_permille: self.grade_permille.unwrap_or(0.0),
        })
    }
}

impl RouteSpec {
    /// The JSON form of a route.
    pub fn from_route(route: &Route) -> RouteSpec {
        let mut spec = RouteSpec {
            id: route.id.clone(),
            max_speed_mps: route.max_speed_mps,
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
    /// that follow links look them up in `network`.
    pub fn to_route(&self, index: usize, network: Option<&Network>) -> Result<Route> {
        let bad = |reason: String| {
            Error::from(ErrorKind::InvalidRoute {
                route: RouteId::from(self.id.as_str()),
                index: Some(index),
                reason,
            })
        };
        if let Some(ids) = &self.links {
            if self.waypoints.is_some() || self.elements.is_some() || self.start.is_some() {
                return Err(bad("has links and its own geometry; give one".into()));
            }
            let network = network
                .ok_or_else(|| bad("follows links, but the input has no \"links\"".into()))?;
            let links = network.chain(ids).map_err(bad)?;
            return Ok(Route {
                id: self.id.clone(),
                geometry: Geometry::Chain(links),
                max_speed_mps: self.max_speed_mps,
            });
        }
        let geometry = geometry_of(
            &RouteId::from(self.id.as_str()),
            self.waypoints.as_deref(),
            self.elements.as_deref(),
            self.start,
            None,
        )
        .map_err(|e| match e.into_kind() {
            ErrorKind::InvalidRoute { route, reason, .. } => Error::from(ErrorKind::InvalidRoute {
                route,
                index: Some(index),
                reason,
            }),
            other => other.into(),
        })?;
        Ok(Route {
            id: self.id.clone(),
            geometry,
            max_speed_mps: self.max_speed_mps,
        })
    }

    /// Reads one route object, naming the route (if its id is readable) and index on error.
    pub fn from_value(value: Value, index: usize) -> Result<RouteSpec> {
        let id = value.get("id").and_then(Value::as_str).map(str::to_owned);
        serde_json::from_value(value).map_err(|e| {
            Error::from(ErrorKind::InvalidRoute {
                route: RouteId::route(id.unwrap_or_else(|| format!("#{index}"))),
                index: Some(index),
                reason: e.to_string(),
            })
        })
    }
}

/// The geometry of a route or a link from its JSON parts. `origin` is the
/// link's from-node: elements start there.
fn geometry_of(
    who: &RouteId,
    waypoints: Option<&[Vec<f64>]>,
    elements: Option<&[ElementSpec]>,
    start: Option<StartSpec>,
    origin: Option<[f64; 3]>,
) -> Result<Geometry> {
    let bad = |reason: String| {
        Error::from(ErrorKind::InvalidRoute {
            route: who.clone(),
            index: None,
            reason,
        })
    };
    match (waypoints, elements) {
        (Some(_), Some(_)) => Err(bad("has both waypoints and elements; give one".into())),
        (None, None) => Err(bad("needs waypoints or elements".into())),
        (Some(points), None) => {
            if start.is_some() {
                return Err(bad("start goes with elements, not waypoints".into()));
            }
            let dim = points.first().map_or(2, Vec::len);
            let mut out = Vec::with_capacity(points.len());
            for (k, p) in points.iter().enumerate() {
                if !(p.len() == 2 || p.len() == 3) || p.len() != dim {
                    return Err(ErrorKind::WaypointDimension {
                        route: who.clone(),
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
                .map(|(k, e)| e.to_element(who, k))
                .collect::<Result<Vec<_>>>()?;
            let s = start.unwrap_or_default();
            let (x_m, y_m, z_m) = match origin {
                Some([x, y, z]) => {
                    if start.is_some_and(|s| s.x_m != 0.0 || s.y_m != 0.0 || s.z_m != 0.0) {
                        return Err(bad(
                            "a link's elements start at its from-node; give only start.heading_deg"
                                .into(),
                        ));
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
    pub fn resolve(&self, base_dir: &Path) -> Result<Settings> {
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
                    LossMap::from_csv_path(base_dir.join(map))?
                }
                Err(e) => return Err(e),
            };
        }
        if let Some(limits) = self.limits {
            limits.validate()?;
            settings.limits = limits;
        }
        if let Some(w) = self.headwind_mps {
            if !w.is_finite() {
                return Err(ErrorKind::InvalidParameter {
                    field: "headwind_mps",
                    value: w,
                }
                .into());
            }
            settings.headwind_mps = w;
        }
        settings.step_m = self.step_m.unwrap_or(DEFAULT_STEP_M);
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements: Option<Vec<ElementSpec>>,
    /// For elements: `{"heading_deg": ...}`; the position is the from-node's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed_mps: Option<f64>,
}

/// A station at a node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    pub id: String,
    pub node: String,
}

/// Which station pairs become routes: `"all"` (every ordered pair) or a list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
#[serde(try_from = "Value")]
pub enum StationPairs {
    All(String),
    List(Vec<[String; 2]>),
}

impl TryFrom<Value> for StationPairs {
    type Error = String;
    fn try_from(v: Value) -> std::result::Result<Self, String> {
        match v {
            Value::String(word) => Ok(StationPairs::All(word)),
            Value::Array(_) => serde_json::from_value(v)
                .map(StationPairs::List)
                .map_err(|e| {
                    format!(
                        "station_pairs: expected \"all\" or a list of [from, to] station ids ({e})"
                    )
                }),
            other => Err(format!(
                "station_pairs: expected \"all\" or a list of [from, to] station ids, found {other}"
            )),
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
}

impl InputSpec {
    fn settings(&self) -> SettingsSpec {
        SettingsSpec {
            vehicle: self.vehicle.clone(),
            loss_map: self.loss_map.clone(),
            limits: self.limits,
            headwind_mps: self.headwind_mps,
            step_m: self.step_m,
        }
    }

    /// The network, if the input has one.
    fn network(&self) -> Result<Option<Network>> {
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

/// A link ready to drive: its geometry, ends and length.
#[derive(Debug, Clone)]
struct ResolvedLink {
    link: Link,
    from: String,
    to: String,
    length_m: f64,
}

/// The guideway network: nodes, one-way links (a directed graph), stations.
#[derive(Debug, Clone, Default)]
pub struct Network {
    links: HashMap<String, std::result::Result<ResolvedLink, String>>,
    /// Per node: the usable links leaving it, in input order.
    outgoing: HashMap<String, Vec<String>>,
    /// Every link's from-node, usable or not.
    link_from: HashMap<String, String>,
    stations: Vec<(String, std::result::Result<String, String>)>,
}

impl Network {
    /// Checks every link (known nodes, geometry that starts at its from-node
    /// and ends at its to-node); a bad link is kept with its error, so only
    /// the routes that use it fail.
    pub fn new(
        nodes: &[NodeSpec],
        links: &[LinkSpec],
        stations: &[StationSpec],
    ) -> Result<Network> {
        let mut node_at: HashMap<&str, [f64; 3]> = HashMap::new();
        for (k, n) in nodes.iter().enumerate() {
            for (axis, v) in [("x_m", n.x_m), ("y_m", n.y_m), ("z_m", n.z_m)] {
                if !v.is_finite() {
                    return Err(ErrorKind::InvalidNetwork {
                        reason: format!("node {:?} (#{k}): {axis} = {v} must be finite", n.id),
                    }
                    .into());
                }
            }
            if node_at
                .insert(n.id.as_str(), [n.x_m, n.y_m, n.z_m])
                .is_some()
            {
                return Err(ErrorKind::InvalidNetwork {
                    reason: format!("node id {:?} is used twice", n.id),
                }
                .into());
            }
        }
        let mut net = Network::default();
        for l in links {
            if net.links.contains_key(&l.id) {
                return Err(ErrorKind::InvalidNetwork {
                    reason: format!("link id {:?} is used twice", l.id),
                }
                .into());
            }
            let resolved = resolve_link(l, &node_at);
            net.link_from.insert(l.id.clone(), l.from.clone());
            if resolved.is_ok() {
                net.outgoing
                    .entry(l.from.clone())
                    .or_default()
                    .push(l.id.clone());
            }
            net.links.insert(l.id.clone(), resolved);
        }
        for st in stations {
            let node = if node_at.contains_key(st.node.as_str()) {
                Ok(st.node.clone())
            } else {
                Err(format!(
                    "station {:?} is at node {:?}, which is not in \"nodes\"",
                    st.id, st.node
                ))
            };
            if net.stations.iter().any(|(id, _)| *id == st.id) {
                return Err(ErrorKind::InvalidNetwork {
                    reason: format!("station id {:?} is used twice", st.id),
                }
                .into());
            }
            net.stations.push((st.id.clone(), node));
        }
        Ok(net)
    }

    /// The links with these ids, in order, or why not.
    pub fn chain(&self, ids: &[String]) -> std::result::Result<Vec<Link>, String> {
        if ids.is_empty() {
            return Err("links is empty".into());
        }
        let mut out = Vec::with_capacity(ids.len());
        for (k, id) in ids.iter().enumerate() {
            let link = match self.links.get(id) {
                None => return Err(format!("link {id:?} is not in \"links\"")),
                Some(Err(e)) => return Err(e.clone()),
                Some(Ok(l)) => l,
            };
            if k > 0 {
                let prev = &self.links[&ids[k - 1]].as_ref().expect("checked above");
                if prev.to != link.from {
                    return Err(format!(
                        "link {:?} ends at node {:?}, but the next link {id:?} starts at node {:?}",
                        ids[k - 1],
                        prev.to,
                        link.from
                    ));
                }
            }
            out.push(link.link.clone());
        }
        Ok(out)
    }

    /// The ordered station pairs to evaluate.
    fn pairs(&self, pairs: &StationPairs) -> std::result::Result<Vec<(String, String)>, String> {
        match pairs {
            StationPairs::All(word) if word == "all" => Ok(self
                .stations
                .iter()
                .flat_map(|(a, _)| {
                    self.stations
                        .iter()
                        .filter(move |(b, _)| b != a)
                        .map(move |(b, _)| (a.clone(), b.clone()))
                })
                .collect()),
            StationPairs::All(word) => Err(format!(
                "station_pairs = {word:?}: expected \"all\" or a list of [from, to] pairs"
            )),
            StationPairs::List(list) => {
                Ok(list.iter().map(|[a, b]| (a.clone(), b.clone())).collect())
            }
        }
    }

    /// The shortest path (by length) from station `a` to station `b`, as link ids.
    pub fn shortest_path(&self, a: &str, b: &str) -> std::result::Result<Vec<String>, String> {
        let node = |id: &str| match self.stations.iter().find(|(s, _)| s == id) {
            None => Err(format!("station {id:?} is not in \"stations\"")),
            Some((_, Err(e))) => Err(e.clone()),
            Some((_, Ok(n))) => Ok(n.clone()),
        };
        let (start, goal) = (node(a)?, node(b)?);
        if start == goal {
            return Err(format!(
                "stations {a:?} and {b:?} are at the same node {start:?}"
            ));
        }
        // Dijkstra over nodes; ties broken by input order, so the result is deterministic
        let mut dist: HashMap<&str, f64> = HashMap::new();
        let mut via: HashMap<&str, &str> = HashMap::new();
        let mut heap = BinaryHeap::new();
        dist.insert(start.as_str(), 0.0);
        heap.push(Reverse((OrderedF64(0.0), start.as_str())));
        while let Some(Reverse((OrderedF64(d), n))) = heap.pop() {
            if n == goal {
                break;
            }
            if d > dist[n] {
                continue;
            }
            for lid in self.outgoing.get(n).into_iter().flatten() {
                let Some(Ok(link)) = self.links.get(lid) else {
                    continue;
                };
                let nd = d + link.length_m;
                if dist.get(link.to.as_str()).is_none_or(|&old| nd < old) {
                    dist.insert(link.to.as_str(), nd);
                    via.insert(link.to.as_str(), lid.as_str());
                    heap.push(Reverse((OrderedF64(nd), link.to.as_str())));
                }
            }
        }
        if !via.contains_key(goal.as_str()) {
            // say which broken links would have been on the way
            let mut broken: Vec<(&String, &String)> = self
                .links
                .iter()
                .filter_map(|(id, l)| l.as_ref().err().map(|e| (id, e)))
                .filter(|(id, _)| {
                    self.link_from
                        .get(*id)
                        .is_some_and(|f| dist.contains_key(f.as_str()))
                })
                .collect();
            broken.sort();
            let why: String = broken
                .iter()
                .map(|(_, e)| format!("; unusable: {e}"))
                .collect();
            return Err(format!(
                "no path along the one-way links from station {a:?} (node {start:?}) to station {b:?} (node {goal:?}){why}"
            ));
        }
        let mut path = Vec::new();
        let mut n = goal.as_str();
        while n != start {
            let lid = via[n];
            path.push(lid.to_owned());
            n = self.links[lid].as_ref().expect("on a path").from.as_str();
        }
        path.reverse();
        Ok(path)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct OrderedF64(f64);
impl Eq for OrderedF64 {}
impl PartialOrd for OrderedF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrderedF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

fn resolve_link(
    l: &LinkSpec,
    node_at: &HashMap<&str, [f64; 3]>,
) -> std::result::Result<ResolvedLink, String> {
    let who = RouteId::link(&l.id);
    let from = *node_at
        .get(l.from.as_str())
        .ok_or_else(|| format!("{who}: from-node {:?} is not in \"nodes\"", l.from))?;
    let to = *node_at
        .get(l.to.as_str())
        .ok_or_else(|| format!("{who}: to-node {:?} is not in \"nodes\"", l.to))?;
    if let Some(v) = l.max_speed_mps
        && !(v.is_finite() && v > 0.0)
    {
        return Err(ErrorKind::InvalidRouteSpeed {
            route: who,
            value: v,
        }
        .to_string());
    }
    let geometry = geometry_of(
        &who,
        l.waypoints.as_deref(),
        l.elements.as_deref(),
        l.start,
        Some(from),
    )
    .map_err(|e| e.to_string())?;
    let link = Link {
        id: l.id.clone(),
        geometry,
        max_speed_mps: l.max_speed_mps,
    };
    let (start, end, length_m) = link_ends(&link).map_err(|e| e.to_string())?;
    let far = |p: [f64; 3], q: [f64; 3]| (p[0] - q[0]).hypot(p[1] - q[1]).hypot(p[2] - q[2]);
    if far(start, from) > JOINT_GAP_TOLERANCE_M {
        return Err(format!(
            "{who}: its geometry starts at ({}, {}, {}), {:.3} m from its from-node {:?} at ({}, {}, {})",
            start[0],
            start[1],
            start[2],
            far(start, from),
            l.from,
            from[0],
            from[1],
            from[2]
        ));
    }
    if far(end, to) > JOINT_GAP_TOLERANCE_M {
        return Err(format!(
            "{who}: its geometry ends at ({:.3}, {:.3}, {:.3}), {:.3} m from its to-node {:?} at ({}, {}, {})",
            end[0],
            end[1],
            end[2],
            far(end, to),
            l.to,
            to[0],
            to[1],
            to[2]
        ));
    }
    Ok(ResolvedLink {
        link,
        from: l.from.clone(),
        to: l.to.clone(),
        length_m,
    })
}

/// A parsed input: settings, and each route or the error that keeps it from running.
#[derive(Debug, Clone)]
pub struct Input {
    pub settings: Settings,
    pub routes: Vec<std::result::Result<Route, (String, Error)>>,
}

impl Input {
    /// Reads a JSON input file, or JSON Lines (one route object per line) if
    /// its name ends in `.jsonl` or `.ndjson`; `config` holds settings (and a
    /// network) as a JSON file without routes. Keys in the input override the
    /// config's. Paths in either are relative to the file they are in.
    pub fn from_path(path: impl AsRef<Path>, config: Option<&Path>) -> Result<Input> {
        let path = path.as_ref();
        let base = |p: &Path| {
            p.parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."))
        };
        let (spec, base_dir) = match config {
            Some(cfg) => read_config(cfg)?,
            None => (InputSpec::default(), base(path)),
        };
        let name = path.display().to_string();
        if is_json_lines(path) {
            let mut lines = LineRoutes::from_spec(path, spec, &base_dir)?;
            let mut routes = Vec::new();
            loop {
                let chunk = lines.next_chunk(65_536)?;
                if chunk.is_empty() {
                    break;
                }
                routes.extend(chunk);
            }
            return Ok(Input {
                settings: lines.settings,
                routes,
            });
        }
        let text = read_text(path)?;
        let own = parse_spec(&text, &name)?;
        let own_has_map = own.loss_map.is_some();
        let merged = merge(spec, own);
        Input::from_spec(
            merged,
            &name,
            &if own_has_map || config.is_none() {
                base(path)
            } else {
                base_dir
            },
        )
    }

    /// Parses JSON text; `source_name` names it in errors.
    pub fn from_json_str(text: &str, source_name: &str, base_dir: &Path) -> Result<Input> {
        Input::from_spec(parse_spec(text, source_name)?, source_name, base_dir)
    }

    /// Builds settings, the network and the routes from a parsed input.
    pub fn from_spec(spec: InputSpec, source_name: &str, base_dir: &Path) -> Result<Input> {
        if spec.routes.is_none() && spec.links.is_none() {
            return Err(ErrorKind::InvalidInput {
                source_name: source_name.to_owned(),
                reason: "needs \"routes\", or a network with \"links\"".into(),
            }
            .into());
        }
        let settings = spec.settings().resolve(base_dir)?;
        let network = spec.network()?;
        // on the current rayon pool: a big batch's routes parse side by side
        use rayon::prelude::*;
        let parsed: Vec<_> = spec
            .routes
            .unwrap_or_default()
            .par_iter()
            .enumerate()
            .map(|(index, raw)| {
                // the text is valid JSON, but only here does its nesting meet
                // serde_json's recursion limit: that refuses the whole input,
                // as a parse of the whole file at once did
                serde_json::from_str::<Value>(raw.get())
                    .map(|value| parse_route(value, index, network.as_ref()))
                    .map_err(|e| (index, e))
            })
            .collect();
        let mut routes = Vec::with_capacity(parsed.len());
        for route in parsed {
            match route {
                Ok(route) => routes.push(route),
                Err((index, e)) => {
                    return Err(ErrorKind::InvalidInput {
                        source_name: source_name.to_owned(),
                        reason: format!("routes[{index}]: {e} (of that route's text)"),
                    }
                    .into());
                }
            }
        }
        if let (Some(net), Some(pairs)) = (&network, &spec.station_pairs) {
            let pairs = net
                .pairs(pairs)
                .map_err(|reason| Error::from(ErrorKind::InvalidNetwork { reason }))?;
            for (a, b) in pairs {
                let index = routes.len();
                routes.push(pair_route(net, &a, &b, index));
            }
        }
        Ok(Input { settings, routes })
    }
}

/// The largest JSON (not JSON Lines) input read, bytes: it is read whole,
/// and its routes, parsed, take a few times its size (a 17 MB batch of
/// 10,000 routes peaks at 59 MB).
pub const MAX_JSON_BYTES: u64 = 256_000_000;

/// The longest JSON Lines line read, bytes (a route of about a million waypoints).
pub const MAX_LINE_BYTES: u64 = 64 << 20;

/// Whether a path names JSON Lines input (one route object per line): `.jsonl` or `.ndjson`.
pub fn is_json_lines(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e == "jsonl" || e == "ndjson")
}

/// JSON Lines input read a chunk at a time, so a batch of millions of routes
/// runs in bounded memory: one route object per line, settings (and a
/// network, whose station pairs come after the lines) from a config.
pub struct LineRoutes {
    pub settings: Settings,
    network: Option<Network>,
    reader: std::io::BufReader<std::fs::File>,
    path: PathBuf,
    line_no: usize,
    index: usize,
    pairs: Option<Vec<(String, String)>>,
    /// 0 while lines remain; then 1 + the next station pair to emit.
    pairs_next: usize,
    buf: Vec<u8>,
}

impl LineRoutes {
    /// Opens `path`; settings and a network come from `config` (a JSON file without routes).
    pub fn open(path: &Path, config: Option<&Path>) -> Result<LineRoutes> {
        let (spec, base_dir) = match config {
            Some(cfg) => read_config(cfg)?,
            None => (InputSpec::default(), PathBuf::from(".")),
        };
        LineRoutes::from_spec(path, spec, &base_dir)
    }

    fn from_spec(path: &Path, spec: InputSpec, base_dir: &Path) -> Result<LineRoutes> {
        let io = |e: std::io::Error| {
            Error::from(ErrorKind::Io {
                path: path.to_owned(),
                reason: e.to_string(),
            })
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if meta.is_dir() {
            return Err(ErrorKind::Io {
                path: path.to_owned(),
                reason: "is a directory, not a file".into(),
            }
            .into());
        }
        let settings = spec.settings().resolve(base_dir)?;
        let network = spec.network()?;
        let pairs = match (&network, &spec.station_pairs) {
            (Some(net), Some(p)) => Some(
                net.pairs(p)
                    .map_err(|reason| Error::from(ErrorKind::InvalidNetwork { reason }))?,
            ),
            _ => None,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        Ok(LineRoutes {
            settings,
            network,
            reader: std::io::BufReader::with_capacity(1 << 20, file),
            path: path.to_owned(),
            line_no: 0,
            index: 0,
            pairs,
            pairs_next: 0,
            buf: Vec::new(),
        })
    }

    /// The next routes (at most `max`), each parsed or with the error that
    /// keeps it from running; empty at the end of the input.
    pub fn next_chunk(
        &mut self,
        max: usize,
    ) -> Result<Vec<std::result::Result<Route, (String, Error)>>> {
        let mut out = Vec::with_capacity(max.min(65_536));
        while out.len() < max && self.pairs_next == 0 {
            let line = next_line(&mut self.reader, &mut self.buf).map_err(|e| {
                Error::from(ErrorKind::Io {
                    path: self.path.clone(),
                    reason: format!("line {}: {e}", self.line_no + 1),
                })
            })?;
            let Some(too_long) = line else {
                // the lines are done; the station pairs of the config's network follow
                self.pairs_next = 1;
                break;
            };
            self.line_no += 1;
            let index = self.index;
            let fail = |reason: String| {
                let id = format!("#{index}");
                Err((
                    id.clone(),
                    Error::from(ErrorKind::InvalidRoute {
                        route: RouteId::route(id),
                        index: Some(index),
                        reason,
                    }),
                ))
            };
            if too_long {
                self.index += 1;
                out.push(fail(format!(
                    "line {} is longer than {} MiB",
                    self.line_no,
                    MAX_LINE_BYTES >> 20
                )));
                continue;
            }
            let line = match std::str::from_utf8(&self.buf) {
                Ok(text) => text.trim(),
                Err(e) => {
                    self.index += 1;
                    out.push(fail(format!("line {}: not UTF-8 text ({e})", self.line_no)));
                    continue;
                }
            };
            if line.is_empty() {
                continue;
            }
            self.index += 1;
            let route = match serde_json::from_str::<Value>(line) {
                Ok(v) if v.is_object() => parse_route(v, index, self.network.as_ref()),
                Ok(_) => fail(format!("line {}: not a JSON object", self.line_no)),
                Err(e) => fail(format!("line {}: {e}", self.line_no)),
            };
            out.push(route);
        }
        if let (Some(net), Some(pairs)) = (&self.network, &self.pairs) {
            // the station pairs, a chunk at a time like the lines
            while out.len() < max && self.pairs_next > 0 && self.pairs_next <= pairs.len() {
                let (a, b) = &pairs[self.pairs_next - 1];
                let index = self.index;
                self.index += 1;
                self.pairs_next += 1;
                out.push(pair_route(net, a, b, index));
            }
        }
        Ok(out)
    }
}

impl LineRoutes {
    /// How many routes the input holds: its lines that are not blank, and
    /// the config's station pairs. Reads the file through once more (the
    /// lines are not parsed), for outputs that must know the count up front.
    pub fn count_routes(&self) -> Result<u64> {
        let io = |e: std::io::Error| {
            Error::from(ErrorKind::Io {
                path: self.path.clone(),
                reason: e.to_string(),
            })
        };
        // a pipe read here would be empty for the run itself
        if !std::fs::metadata(&self.path).map_err(io)?.is_file() {
            return Err(ErrorKind::Io {
                path: self.path.clone(),
                reason: "is not a regular file, and its routes must be counted before the run"
                    .into(),
            }
            .into());
        }
        let file = std::fs::File::open(&self.path).map_err(io)?;
        let mut reader = std::io::BufReader::with_capacity(1 << 20, file);
        let (mut buf, mut count) = (Vec::new(), 0u64);
        while let Some(too_long) = next_line(&mut reader, &mut buf).map_err(io)? {
            if too_long || !is_blank(&buf) {
                count += 1;
            }
        }
        Ok(count + self.pairs.as_ref().map_or(0, |p| p.len() as u64))
    }
}

/// Reads the next line into `buf`, at most [`MAX_LINE_BYTES`] of it (the rest
/// of a longer one is skipped): `None` at the end, else whether it was cut.
fn next_line(
    reader: &mut impl std::io::BufRead,
    buf: &mut Vec<u8>,
) -> std::io::Result<Option<bool>> {
    use std::io::{BufRead, Read};
    buf.clear();
    let read = (&mut *reader)
        .take(MAX_LINE_BYTES + 1)
        .read_until(b'\n', buf)?;
    if read == 0 {
        return Ok(None);
    }
    let too_long = buf.len() as u64 > MAX_LINE_BYTES && buf.last() != Some(&b'\n');
    if too_long {
        let mut rest = Vec::new();
        loop {
            rest.clear();
            let n = (&mut *reader).take(1 << 20).read_until(b'\n', &mut rest)?;
            if n == 0 || rest.last() == Some(&b'\n') {
                break;
            }
        }
    }
    Ok(Some(too_long))
}

/// Whether a line holds nothing but white space (text that is not UTF-8 is
/// not blank): the lines `next_chunk` skips.
fn is_blank(line: &[u8]) -> bool {
    std::str::from_utf8(line).is_ok_and(|text| text.trim().is_empty())
}

/// One route object of the input, or the error that keeps it from running
/// with the id to report it under (its own if readable, else its index).
fn parse_route(
    value: Value,
    index: usize,
    network: Option<&Network>,
) -> std::result::Result<Route, (String, Error)> {
    let id = value
        .get("id")
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty())
        .map_or_else(|| format!("#{index}"), str::to_owned);
    RouteSpec::from_value(value, index)
        .and_then(|r| r.to_route(index, network))
        .map_err(|e| (id, e))
}

/// A config file: settings and a network, no routes, and the folder its paths are relative to.
fn read_config(cfg: &Path) -> Result<(InputSpec, PathBuf)> {
    let spec = parse_spec(&read_text(cfg)?, &cfg.display().to_string())?;
    if spec.routes.is_some() {
        return Err(ErrorKind::InvalidInput {
            source_name: cfg.display().to_string(),
            reason: "a config file holds settings and a network, not routes".into(),
        }
        .into());
    }
    let base = cfg
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    Ok((spec, base))
}

/// The route between two stations along the shortest path, or why not.
fn pair_route(
    net: &Network,
    a: &str,
    b: &str,
    index: usize,
) -> std::result::Result<Route, (String, Error)> {
    let id = format!("{a}->{b}");
    net.shortest_path(a, b)
        .and_then(|path| net.chain(&path))
        .map(|links| Route {
            id: id.clone(),
            geometry: Geometry::Chain(links),
            max_speed_mps: None,
        })
        .map_err(|reason| {
            (
                id.clone(),
                Error::from(ErrorKind::InvalidRoute {
                    route: RouteId::route(&id),
                    index: Some(index),
                    reason,
                }),
            )
        })
}

fn read_text(path: &Path) -> Result<String> {
    let meta = std::fs::metadata(path).map_err(|e| {
        Error::from(ErrorKind::Io {
            path: path.to_owned(),
            reason: e.to_string(),
        })
    })?;
    if meta.is_dir() {
        return Err(ErrorKind::Io {
            path: path.to_owned(),
            reason: "is a directory, not a file".into(),
        }
        .into());
    }
    if meta.len() > MAX_JSON_BYTES {
        return Err(ErrorKind::Io {
            path: path.to_owned(),
            reason: format!(
                "is {} MB; a JSON input is read whole, so above {} MB give JSON Lines (.jsonl, one route per line), which is streamed",
                meta.len() / 1_000_000,
                MAX_JSON_BYTES / 1_000_000
            ),
        }.into());
    }
    std::fs::read_to_string(path).map_err(|e| {
        Error::from(ErrorKind::Io {
            path: path.to_owned(),
            reason: e.to_string(),
        })
    })
}

fn parse_spec(text: &str, source_name: &str) -> Result<InputSpec> {
    if text.trim().is_empty() {
        return Err(ErrorKind::InvalidInput {
            source_name: source_name.to_owned(),
            reason: "is empty".into(),
        }
        .into());
    }
    if !text.trim_start().starts_with('{') {
        return Err(ErrorKind::InvalidInput {
            source_name: source_name.to_owned(),
            reason:
                "must hold one JSON object {...} (for one route per line, name the file .jsonl)"
                    .into(),
        }
        .into());
    }
    serde_json::from_str(text).map_err(|e| {
        Error::from(ErrorKind::InvalidInput {
            source_name: source_name.to_owned(),
            reason: e.to_string(),
        })
    })
}

/// `over`'s keys replace `base`'s.
fn merge(base: InputSpec, over: InputSpec) -> InputSpec {
    InputSpec {
        description: over.description.or(base.description),
        vehicle: over.vehicle.or(base.vehicle),
        loss_map: over.loss_map.or(base.loss_map),
        limits: over.limits.or(base.limits),
        headwind_mps: over.headwind_mps.or(base.headwind_mps),
        step_m: over.step_m.or(base.step_m),
        routes: over.routes.or(base.routes),
        nodes: over.nodes.or(base.nodes),
        links: over.links.or(base.links),
        stations: over.stations.or(base.stations),
        station_pairs: over.station_pairs.or(base.station_pairs),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Input> {
        Input::from_json_str(text, "test.json", Path::new("."))
    }

    #[test]
    fn routes_of_both_kinds_and_settings() {
        let input = parse(
            r#"{"vehicle": {"mass_kg": 1500}, "limits": {"max_speed_mps": 8}, "step_m": 0.2, "headwind_mps": 2,
                "routes": [{"id": "a", "waypoints": [[0, 0], [10, 0], [20, 5]]},
                           {"id": "b", "elements": [{"type": "line", "length_m": 10},
                             {"type": "clothoid", "length_m": 5, "end_radius_m": 20, "direction": "right", "grade_permille": 5}],
                            "max_speed_mps": 6}]}"#,
        )
        .unwrap();
        assert_eq!(input.settings.vehicle.mass_kg, 1500.0);
        assert_eq!(input.settings.vehicle.drag_coefficient, 0.37);
        assert_eq!(input.settings.limits.max_speed_mps, 8.0);
        assert_eq!(input.settings.limits.max_lateral_accel_mps2, 1.5);
        assert_eq!(input.settings.step_m, 0.2);
        let b = input.routes[1].as_ref().unwrap();
        assert_eq!(b.max_speed_mps, Some(6.0));
        let Geometry::Elements { elements, .. } = &b.geometry else {
            panic!()
        };
        assert_eq!(
            elements[1],
            Element::clothoid(5.0, None, Some(20.0), Direction::Right).with_grade_permille(5.0)
        );
    }

    #[test]
    fn a_bad_route_does_not_spoil_the_others() {
        let input = parse(
            r#"{"routes": [{"id": "ok", "waypoints": [[0, 0], [10, 0]]},
                           {"id": "typo", "waypoint": [[0, 0], [10, 0]]},
                           {"id": "arc", "elements": [{"type": "arc", "length_m": 5, "direction": "left"}]},
                           {"waypoints": []},
                           {"id": "dim", "waypoints": [[0, 0], [1, 2, 3]]},
                           {"id": "kind", "elements": [{"type": "spiral", "length_m": 5}]}]}"#,
        )
        .unwrap();
        assert!(input.routes[0].is_ok());
        let msg = |k: usize| input.routes[k].as_ref().unwrap_err().1.to_string();
        assert!(
            msg(1).starts_with("route \"typo\" (#1): unknown field `waypoint`"),
            "{}",
            msg(1)
        );
        assert_eq!(msg(2), "route \"arc\" (#2): element 0: arc needs radius_m");
        assert!(
            msg(3).starts_with("route \"#3\" (#3): missing field `id`"),
            "{}",
            msg(3)
        );
        assert_eq!(
            msg(4),
            "route \"dim\": waypoint 1 has 3 coordinates, expected 2 like waypoint 0"
        );
        assert!(msg(5).contains("unknown type \"spiral\""), "{}", msg(5));
    }

    #[test]
    fn a_vehicle_object_may_name_its_base_preset() {
        let input =
            parse(r#"{"vehicle": {"preset": "eco-mobility", "wheelbase_m": 3}, "routes": []}"#)
                .unwrap();
        assert_eq!(input.settings.vehicle.wheelbase_m, 3.0);
        assert_eq!(input.settings.vehicle.mass_kg, 1332.0);
        let err = parse(r#"{"vehicle": {"preset": 5}, "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("vehicle: preset must be a preset name, found 5"),
            "{err}"
        );
        let err = parse(r#"{"vehicle": {"preset": "pod"}, "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert_eq!(err, "unknown vehicle preset \"pod\"; known: eco-mobility");
    }

    #[test]
    fn unknown_top_level_keys_are_errors() {
        let err = parse(r#"{"routes": [], "step": 0.1}"#)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("test.json: unknown field `step`"), "{err}");
        let err = parse(r#"{"limits": {"max_sped_mps": 3}, "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown field `max_sped_mps`"), "{err}");
        let err = parse(r#"{"vehicle": "tesla", "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert_eq!(err, "unknown vehicle preset \"tesla\"; known: eco-mobility");
        let err = parse(r#"{"vehicle": {"mas_kg": 1}, "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("vehicle: unknown field `mas_kg`"), "{err}");
        let err = parse(r#"{"vehicle": 7, "routes": []}"#)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("vehicle: expected a preset name or an object of vehicle fields, found 7"),
            "{err}"
        );
        let err = parse(r#"{"vehicles": []}"#).unwrap_err().to_string();
        assert!(err.contains("unknown field `vehicles`"), "{err}");
    }

    #[test]
    fn spec_round_trips_routes() {
        for route in crate::synth::routes(10, 3, &Default::default()) {
            let spec = RouteSpec::from_route(&route);
            let json = serde_json::to_string(&spec).unwrap();
            let back: RouteSpec = serde_json::from_str(&json).unwrap();
            assert_eq!(back.to_route(0, None).unwrap(), route);
        }
    }
}

#[cfg(test)]
mod network_tests {
    use super::*;

    /// A 100 m x 60 m one-way loop, counter-clockwise, corners of R = 10 m,
    /// with nodes where each straight begins and ends; stations on three of them.
    fn loop_network(extra: &str) -> String {
        let q = std::f64::consts::FRAC_PI_2 * 10.0;
        format!(
            r#"{{"nodes": [{{"id": "a", "x": 0, "y": 0}}, {{"id": "b", "x": 80, "y": 0}},
                          {{"id": "c", "x": 90, "y": 10}}, {{"id": "d", "x": 90, "y": 50}},
                          {{"id": "e", "x": 80, "y": 60}}, {{"id": "f", "x": 0, "y": 60}},
                          {{"id": "g", "x": -10, "y": 50}}, {{"id": "h", "x": -10, "y": 10}}],
                "links": [
                  {{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [80, 0]], "max_speed_mps": 6}},
                  {{"id": "bc", "from": "b", "to": "c", "start": {{"heading_deg": 0}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "cd", "from": "c", "to": "d", "waypoints": [[90, 10], [90, 50]]}},
                  {{"id": "de", "from": "d", "to": "e", "start": {{"heading_deg": 90}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "ef", "from": "e", "to": "f", "start": {{"heading_deg": 180}}, "elements": [{{"type": "line", "length_m": 80}}]}},
                  {{"id": "fg", "from": "f", "to": "g", "start": {{"heading_deg": 180}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "gh", "from": "g", "to": "h", "waypoints": [[-10, 50], [-10, 10]]}},
                  {{"id": "ha", "from": "h", "to": "a", "start": {{"heading_deg": 270}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}}
                  {extra}],
                "stations": [{{"id": "S1", "node": "a"}}, {{"id": "S2", "node": "c"}}, {{"id": "S3", "node": "e"}}],
                "station_pairs": "all"}}"#
        )
    }

    #[test]
    fn station_pairs_follow_the_shortest_one_way_path() {
        let input = Input::from_json_str(&loop_network(""), "net.json", Path::new(".")).unwrap();
        assert_eq!(input.routes.len(), 6);
        let ids: Vec<&str> = input
            .routes
            .iter()
            .map(|r| r.as_ref().unwrap().id.as_str())
            .collect();
        assert_eq!(
            ids,
            ["S1->S2", "S1->S3", "S2->S1", "S2->S3", "S3->S1", "S3->S2"]
        );
        let s1s2 = input.routes[0].as_ref().unwrap();
        let Geometry::Chain(links) = &s1s2.geometry else {
            panic!()
        };
        assert_eq!(
            links.iter().map(|l| l.id.as_str()).collect::<Vec<_>>(),
            ["ab", "bc"]
        );
        // S2 -> S1 goes the long way round: the links are one-way
        let s2s1 = input.routes[2].as_ref().unwrap();
        let Geometry::Chain(links) = &s2s1.geometry else {
            panic!()
        };
        assert_eq!(links.len(), 6);
        // round the counter-clockwise loop the heading only grows, by three quarter turns in all,
        // across joints of splines (headings in (-pi, pi]) and elements (headings from the input)
        let t = s2s1.sample(0.1).unwrap();
        for w in t.heading_rad.windows(2) {
            assert!(
                w[1] - w[0] >= -1e-12 && w[1] - w[0] <= 0.1 * t.step_m + 1e-12,
                "heading jumps {} -> {}",
                w[0],
                w[1]
            );
        }
        let turned = t.heading_rad.last().unwrap() - t.heading_rad[0];
        assert!(
            (turned - 1.5 * std::f64::consts::PI).abs() < 1e-9,
            "{turned}"
        );
        let track = s1s2.sample(0.1).unwrap();
        let q = std::f64::consts::FRAC_PI_2 * 10.0;
        assert!((track.length_m - (80.0 + q)).abs() < 1e-9);
        // the joint at s = 80: the arc begins there, and the heading is continuous
        assert_eq!(track.limit_curvature_per_m[800], 0.1);
        assert!((track.heading_rad.last().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert!(
            (track.x_m.last().unwrap() - 90.0).abs() < 1e-6
                && (track.y_m.last().unwrap() - 10.0).abs() < 1e-6
        );
        // link ab keeps its own 6 m/s
        let p = crate::minimum_time(&track, &crate::Limits::default()).unwrap();
        assert!(p.speed_mps[..800].iter().all(|&v| v <= 6.0 + 1e-12));
        assert_eq!(p.speed_mps[400], 6.0);
    }

    #[test]
    fn bad_links_fail_only_the_routes_that_use_them() {
        // a link that misses its to-node; a route through it, and a route naming a missing link
        let extra = r#", {"id": "ax", "from": "a", "to": "c", "waypoints": [[0, 0], [50, 5]]}"#;
        let text = loop_network(extra).replace(
            r#""station_pairs": "all""#,
            r#""station_pairs": [["S1", "S2"]], "routes": [{"id": "r1", "links": ["ax"]}, {"id": "r2", "links": ["ab", "zz"]}, {"id": "r3", "links": ["ab", "cd"]}]"#,
        );
        let input = Input::from_json_str(&text, "net.json", Path::new(".")).unwrap();
        let err = |k: usize| input.routes[k].as_ref().unwrap_err().1.to_string();
        assert!(
            err(0).starts_with(
                "route \"r1\" (#0): link \"ax\": its geometry ends at (50.000, 5.000, 0.000)"
            ),
            "{}",
            err(0)
        );
        assert!(err(0).contains("from its to-node \"c\""), "{}", err(0));
        assert_eq!(err(1), "route \"r2\" (#1): link \"zz\" is not in \"links\"");
        assert_eq!(
            err(2),
            "route \"r3\" (#2): link \"ab\" ends at node \"b\", but the next link \"cd\" starts at node \"c\""
        );
        assert!(input.routes[3].is_ok(), "the station pair still runs");
    }

    #[test]
    fn a_kink_between_links_is_named() {
        // d -> e drawn heading west instead of north: a 90° kink after c -> d
        let text = loop_network("").replace(
            r#""start": {"heading_deg": 90}"#,
            r#""start": {"heading_deg": 180}"#,
        );
        let input = Input::from_json_str(&text, "net.json", Path::new(".")).unwrap();
        // the link itself no longer reaches e, so its routes fail there first
        let failed: Vec<String> = input
            .routes
            .iter()
            .filter_map(|r| r.as_ref().err())
            .map(|e| e.1.to_string())
            .collect();
        assert!(
            failed.iter().all(|e| e.contains("link \"de\"")),
            "{failed:?}"
        );
        // a kink proper: two links that meet at a node at an angle
        let kinked = r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 10, "y": 0}, {"id": "c", "x": 10, "y": 10}],
            "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [10, 0]]},
                      {"id": "bc", "from": "b", "to": "c", "waypoints": [[10, 0], [10, 10]]}],
            "routes": [{"id": "k", "links": ["ab", "bc"]}]}"#;
        let input = Input::from_json_str(kinked, "k.json", Path::new(".")).unwrap();
        let route = input.routes[0].as_ref().unwrap();
        let err = route.sample(0.1).unwrap_err().to_string();
        assert_eq!(
            err,
            "route \"k\": link \"ab\" ends 0 m and 90° away from where link \"bc\" begins (at most 0.05 m and 3°)"
        );
    }

    #[test]
    fn unreachable_and_unknown_stations_are_per_route_errors() {
        let text = r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 50, "y": 0}],
            "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [50, 0]]}],
            "stations": [{"id": "A", "node": "a"}, {"id": "B", "node": "b"}, {"id": "Z", "node": "nowhere"}],
            "station_pairs": [["A", "B"], ["B", "A"], ["A", "Z"], ["A", "Q"]]}"#;
        let input = Input::from_json_str(text, "n.json", Path::new(".")).unwrap();
        assert!(input.routes[0].is_ok());
        let err = |k: usize| input.routes[k].as_ref().unwrap_err().1.to_string();
        assert!(
            err(1).contains("no path along the one-way links from station \"B\""),
            "{}",
            err(1)
        );
        assert!(
            err(2).contains("station \"Z\" is at node \"nowhere\", which is not in \"nodes\""),
            "{}",
            err(2)
        );
        assert!(
            err(3).contains("station \"Q\" is not in \"stations\""),
            "{}",
            err(3)
        );
    }
}
