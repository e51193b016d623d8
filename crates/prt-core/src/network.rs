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

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::batch::{DEFAULT_STEP_M, Settings};
use crate::error::{Error, Result, RouteId};
use crate::geometry::{Direction, Element, ElementKind, Geometry, Pose, Route};
use crate::loss_map::LossMap;
use crate::profile::Limits;
use crate::vehicle::{Vehicle, VehiclePatch};

/// A vehicle in the input: a preset name, or fields over the default preset
/// (with an optional `"preset"` key naming another base).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum VehicleSpec {
    Preset(String),
    Fields(VehicleFields),
}

/// A vehicle object: the fields of [`Vehicle`], each optional, and a base preset.
/// (Written out rather than flattened: serde cannot deny unknown keys through a flatten.)
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFields {
    #[serde(default)]
    pub preset: Option<String>,
    #[serde(default)]
    pub mass_kg: Option<f64>,
    #[serde(default)]
    pub rotating_mass_factor: Option<f64>,
    #[serde(default)]
    pub yaw_inertia_kgm2: Option<f64>,
    #[serde(default)]
    pub wheelbase_m: Option<f64>,
    #[serde(default)]
    pub frontal_area_m2: Option<f64>,
    #[serde(default)]
    pub drag_coefficient: Option<f64>,
    #[serde(default)]
    pub air_density_kgpm3: Option<f64>,
}

impl VehicleFields {
    fn patch(&self) -> VehiclePatch {
        VehiclePatch {
            mass_kg: self.mass_kg,
            rotating_mass_factor: self.rotating_mass_factor,
            yaw_inertia_kgm2: self.yaw_inertia_kgm2,
            wheelbase_m: self.wheelbase_m,
            frontal_area_m2: self.frontal_area_m2,
            drag_coefficient: self.drag_coefficient,
            air_density_kgpm3: self.air_density_kgpm3,
        }
    }
}

/// The top-level keys other than the routes (also the `--config` file).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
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

/// A whole input file: the keys of [`SettingsSpec`] and the routes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct InputFile {
    /// Free text for people; not read.
    #[serde(default)]
    #[allow(dead_code)]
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
    routes: Vec<Value>,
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

    fn to_element(&self, route: &str, route_index: usize, index: usize) -> Result<Element> {
        let bad = |reason: String| Error::InvalidRoute {
            route: RouteId::from(route),
            index: route_index,
            reason: format!("element {index}: {reason}"),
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

    /// The route, or an error naming it and its index in the input.
    pub fn to_route(&self, index: usize) -> Result<Route> {
        let bad = |reason: String| Error::InvalidRoute {
            route: RouteId::from(self.id.as_str()),
            index,
            reason,
        };
        let geometry = match (&self.waypoints, &self.elements) {
            (Some(_), Some(_)) => {
                return Err(bad("has both waypoints and elements; give one".into()));
            }
            (None, None) => return Err(bad("needs waypoints or elements".into())),
            (Some(points), None) => {
                if self.start.is_some() {
                    return Err(bad("start goes with elements, not waypoints".into()));
                }
                let dim = points.first().map_or(2, Vec::len);
                let mut out = Vec::with_capacity(points.len());
                for (k, p) in points.iter().enumerate() {
                    if !(p.len() == 2 || p.len() == 3) || p.len() != dim {
                        return Err(Error::WaypointDimension {
                            route: RouteId::from(self.id.as_str()),
                            index: k,
                            found: p.len(),
                            expected: if k == 0 { 2 } else { dim },
                        });
                    }
                    out.push([p[0], p[1], p.get(2).copied().unwrap_or(0.0)]);
                }
                Geometry::Waypoints(out)
            }
            (None, Some(elements)) => {
                let els = elements
                    .iter()
                    .enumerate()
                    .map(|(k, e)| e.to_element(&self.id, index, k))
                    .collect::<Result<Vec<_>>>()?;
                let s = self.start.unwrap_or_default();
                let start = Pose {
                    x_m: s.x_m,
                    y_m: s.y_m,
                    z_m: s.z_m,
                    heading_rad: s.heading_deg.to_radians(),
                };
                Geometry::Elements {
                    start,
                    elements: els,
                }
            }
        };
        Ok(Route {
            id: self.id.clone(),
            geometry,
            max_speed_mps: self.max_speed_mps,
        })
    }

    /// Reads one route object, naming the route (if its id is readable) and index on error.
    pub fn from_value(value: Value, index: usize) -> Result<RouteSpec> {
        let id = value.get("id").and_then(Value::as_str).map(str::to_owned);
        serde_json::from_value(value).map_err(|e| Error::InvalidRoute {
            route: RouteId(id.unwrap_or_else(|| format!("#{index}"))),
            index,
            reason: e.to_string(),
        })
    }
}

impl SettingsSpec {
    /// The settings, with a loss-map path resolved against `base_dir`.
    pub fn resolve(&self, base_dir: &Path) -> Result<Settings> {
        let mut settings = Settings::default();
        if let Some(spec) = &self.vehicle {
            settings.vehicle = match spec {
                VehicleSpec::Preset(name) => Vehicle::preset(name)?,
                VehicleSpec::Fields(f) => {
                    let base = match &f.preset {
                        Some(name) => Vehicle::preset(name)?,
                        None => Vehicle::eco_mobility(),
                    };
                    base.patched(&f.patch())?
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
                return Err(Error::InvalidParameter {
                    field: "headwind_mps",
                    value: w,
                });
            }
            settings.headwind_mps = w;
        }
        settings.step_m = self.step_m.unwrap_or(DEFAULT_STEP_M);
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

/// A parsed input: settings, and each route or the error that keeps it from running.
#[derive(Debug, Clone)]
pub struct Input {
    pub settings: Settings,
    pub routes: Vec<std::result::Result<Route, (String, Error)>>,
}

impl Input {
    /// Reads a JSON input file; a loss-map path in it is relative to the file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Input> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Input::from_json_str(&text, &path.display().to_string(), &base)
    }

    /// Parses JSON text; `source_name` names it in errors.
    pub fn from_json_str(text: &str, source_name: &str, base_dir: &Path) -> Result<Input> {
        let file: InputFile = serde_json::from_str(text).map_err(|e| Error::InvalidInput {
            source_name: source_name.to_owned(),
            reason: e.to_string(),
        })?;
        let spec = SettingsSpec {
            vehicle: file.vehicle,
            loss_map: file.loss_map,
            limits: file.limits,
            headwind_mps: file.headwind_mps,
            step_m: file.step_m,
        };
        let settings = spec.resolve(base_dir)?;
        let routes = file
            .routes
            .into_iter()
            .enumerate()
            .map(|(index, value)| {
                let fallback_id = value
                    .get("id")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_owned();
                RouteSpec::from_value(value, index)
                    .and_then(|spec| spec.to_route(index))
                    .map_err(|e| {
                        (
                            if fallback_id.is_empty() {
                                format!("#{index}")
                            } else {
                                fallback_id
                            },
                            e,
                        )
                    })
            })
            .collect();
        Ok(Input { settings, routes })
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
        let err = parse(r#"{"vehicles": []}"#).unwrap_err().to_string();
        assert!(err.contains("unknown field `vehicles`"), "{err}");
    }

    #[test]
    fn spec_round_trips_routes() {
        for route in crate::synth::routes(10, 3, &Default::default()) {
            let spec = RouteSpec::from_route(&route);
            let json = serde_json::to_string(&spec).unwrap();
            let back: RouteSpec = serde_json::from_str(&json).unwrap();
            assert_eq!(back.to_route(0).unwrap(), route);
        }
    }
}
