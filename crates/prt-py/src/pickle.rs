//! The pickled state of Route, Vehicle, Limits and LossMap, so that
//! multiprocessing, joblib and Dask can send them to other processes, and
//! the content hash that goes with their `==`.
//!
//! Each class's `__reduce__` gives `(_X_from_state, (state,))`, and the
//! state is plain Python values: tuples, strings, floats, and the long
//! float columns (waypoints, a speed trace) as little-endian f64 bytes,
//! which pickle copies at memory speed and reads back bit for bit. A state
//! is the core value itself, never its JSON input: the JSON form would lose
//! a network route's links (it names them only) and round a heading
//! through degrees, and a loss map's CSV would round its curvatures
//! through 1/R. The first item of every state is [`STATE_VERSION`], so
//! that a state this build does not know is refused by name rather than
//! misread.

use prt_core::driving::{DrivingSpec, RouteDriving};
use prt_core::geometry::{Direction, Element, ElementKind, Link, Pose};
use prt_core::{
    Geometry, Limits as CoreLimits, LossMap as CoreLossMap, OutOfRange, Route as CoreRoute,
    SpeedTrace, Vehicle as CoreVehicle,
};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList, PyTuple};

use crate::error::{input, to_py};
use crate::geometry::Route;
use crate::loss_map::LossMap;
use crate::vehicle::{Limits, Vehicle};

/// The layout of the states below; a change to it is a new number.
const STATE_VERSION: u32 = 1;

/// The reconstructors, for the module to export (pickle looks them up by
/// name in `prt_energy._prt`).
pub fn add_functions(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_route_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_vehicle_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_limits_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_loss_map_from_state, m)?)?;
    Ok(())
}

/// The `__hash__` of a value made of what `__eq__` compares, so that equal
/// objects hash alike (the classes are frozen: their hash never changes).
pub fn content_hash(value: &impl std::hash::Hash) -> u64 {
    use std::hash::Hasher;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    value.hash(&mut h);
    h.finish()
}

/// Numbers as hash keys that agree with `==`: -0.0 as 0.0 (equal, other
/// bits); a NaN, equal to nothing, may hash as it likes.
pub fn float_keys(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| (x + 0.0).to_bits()).collect()
}

/// `(constructor, (state,))`, what `__reduce__` returns.
fn reduce<'py>(
    py: Python<'py>,
    constructor: &str,
    state: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let f = py.import("prt_energy._prt")?.getattr(constructor)?;
    (f, (state,)).into_pyobject(py)
}

/// An InputError for a state that is not one this build wrote.
fn bad_state(class: &str, what: impl std::fmt::Display) -> PyErr {
    input(format!("cannot unpickle a {class}: {what}"))
}

/// The state's version checked, and its fields.
fn fields<'py>(class: &str, state: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let tuple = state
        .cast::<PyTuple>()
        .map_err(|_| bad_state(class, "its state is not a tuple"))?;
    let version: u32 = tuple
        .get_item(0)
        .and_then(|v| v.extract())
        .map_err(|_| bad_state(class, "its state has no version"))?;
    if version != STATE_VERSION {
        return Err(bad_state(
            class,
            format!(
                "its state is version {version}, this build reads version {STATE_VERSION} \
                 (pickle and unpickle with the same prt_energy)"
            ),
        ));
    }
    Ok(tuple.iter().skip(1).collect())
}

/// A field of a state as `T`, or an error naming the class and the field.
fn field<'py, T: FromPyObjectOwned<'py>>(
    class: &str,
    fields: &[Bound<'py, PyAny>],
    index: usize,
    name: &str,
) -> PyResult<T> {
    let item = fields
        .get(index)
        .ok_or_else(|| bad_state(class, format!("its state has no {name}")))?;
    match item.extract::<T>() {
        Ok(value) => Ok(value),
        Err(e) => {
            let e: PyErr = e.into();
            Err(bad_state(class, format!("{name}: {e}")))
        }
    }
}

fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    let mut buf = Vec::with_capacity(values.len() * 8);
    for v in values {
        buf.extend_from_slice(&v.to_le_bytes());
    }
    PyBytes::new(py, &buf)
}

fn f64s_of_bytes(class: &str, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let bytes = obj
        .cast::<PyBytes>()
        .map_err(|_| bad_state(class, format!("{name}: not bytes")))?
        .as_bytes();
    if bytes.len() % 8 != 0 {
        return Err(bad_state(
            class,
            format!("{name}: {} bytes, not a whole number of f64", bytes.len()),
        ));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect())
}

// ---- Route ----

const ROUTE: &str = "Route";

pub fn route_reduce<'py>(py: Python<'py>, route: &CoreRoute) -> PyResult<Bound<'py, PyTuple>> {
    let spec = match &route.driving.spec {
        Some(spec) => Some(serde_json::to_string(spec).map_err(|e| input(e.to_string()))?),
        None => None,
    };
    let trace = match &route.driving.speed_trace {
        None => py.None().into_bound(py),
        Some(SpeedTrace::Distance { s_m, speed_mps }) => {
            ("s_m", f64_bytes(py, s_m), f64_bytes(py, speed_mps))
                .into_pyobject(py)?
                .into_any()
        }
        Some(SpeedTrace::Time { t_s, speed_mps }) => {
            ("t_s", f64_bytes(py, t_s), f64_bytes(py, speed_mps))
                .into_pyobject(py)?
                .into_any()
        }
    };
    let state = (
        STATE_VERSION,
        route.id.as_str(),
        route.max_speed_mps,
        geometry_state(py, &route.geometry)?,
        spec,
        trace,
    )
        .into_pyobject(py)?
        .into_any();
    reduce(py, "_route_from_state", state)
}

fn direction_name(d: Direction) -> &'static str {
    match d {
        Direction::Left => "left",
        Direction::Right => "right",
    }
}

fn geometry_state<'py>(py: Python<'py>, geometry: &Geometry) -> PyResult<Bound<'py, PyAny>> {
    Ok(match geometry {
        Geometry::Waypoints(points) => ("waypoints", f64_bytes(py, points.as_flattened()))
            .into_pyobject(py)?
            .into_any(),
        Geometry::Elements { start, elements } => {
            let items = PyList::empty(py);
            for e in elements {
                let item = match e.kind {
                    ElementKind::Line => {
                        ("line", e.length_m, e.grade_permille).into_pyobject(py)?
                    }
                    ElementKind::Arc {
                        radius_m,
                        direction,
                    } => (
                        "arc",
                        e.length_m,
                        e.grade_permille,
                        radius_m,
                        direction_name(direction),
                    )
                        .into_pyobject(py)?,
                    ElementKind::Clothoid {
                        start_radius_m,
                        end_radius_m,
                        direction,
                    } => (
                        "clothoid",
                        e.length_m,
                        e.grade_permille,
                        start_radius_m,
                        end_radius_m,
                        direction_name(direction),
                    )
                        .into_pyobject(py)?,
                };
                items.append(item)?;
            }
            let pose = (start.x_m, start.y_m, start.z_m, start.heading_rad);
            ("elements", pose, items).into_pyobject(py)?.into_any()
        }
        Geometry::Chain(links) => {
            let items = PyList::empty(py);
            for link in links {
                items.append((
                    link.id.as_str(),
                    geometry_state(py, &link.geometry)?,
                    link.max_speed_mps,
                    link.section.as_deref(),
                ))?;
            }
            ("chain", items).into_pyobject(py)?.into_any()
        }
    })
}

/// Rebuilds a pickled Route (see `Route.__reduce__`).
#[pyfunction]
fn _route_from_state(state: &Bound<'_, PyAny>) -> PyResult<Route> {
    let f = fields(ROUTE, state)?;
    let id: String = field(ROUTE, &f, 0, "id")?;
    let max_speed_mps: Option<f64> = field(ROUTE, &f, 1, "max_speed_mps")?;
    let geometry = geometry_of_state(f.get(2).ok_or_else(|| bad_state(ROUTE, "no geometry"))?)?;
    let spec: Option<String> = field(ROUTE, &f, 3, "driving")?;
    let spec: Option<DrivingSpec> = match spec {
        Some(text) => Some(
            serde_json::from_str(&text).map_err(|e| bad_state(ROUTE, format!("driving: {e}")))?,
        ),
        None => None,
    };
    let trace = f.get(4).ok_or_else(|| bad_state(ROUTE, "no speed trace"))?;
    let speed_trace = if trace.is_none() {
        None
    } else {
        let (axis, along, speed): (String, Bound<'_, PyAny>, Bound<'_, PyAny>) = trace
            .extract()
            .map_err(|e: PyErr| bad_state(ROUTE, format!("speed trace: {e}")))?;
        let along = f64s_of_bytes(ROUTE, "speed trace", &along)?;
        let speed_mps = f64s_of_bytes(ROUTE, "speed trace", &speed)?;
        Some(match axis.as_str() {
            "s_m" => SpeedTrace::Distance {
                s_m: along,
                speed_mps,
            },
            "t_s" => SpeedTrace::Time {
                t_s: along,
                speed_mps,
            },
            other => return Err(bad_state(ROUTE, format!("speed trace axis {other:?}"))),
        })
    };
    Ok(Route(CoreRoute {
        id,
        geometry,
        max_speed_mps,
        driving: RouteDriving { spec, speed_trace },
    }))
}

fn direction_of(name: &str) -> PyResult<Direction> {
    match name {
        "left" => Ok(Direction::Left),
        "right" => Ok(Direction::Right),
        other => Err(bad_state(ROUTE, format!("direction {other:?}"))),
    }
}

fn geometry_of_state(state: &Bound<'_, PyAny>) -> PyResult<Geometry> {
    let tuple = state
        .cast::<PyTuple>()
        .map_err(|_| bad_state(ROUTE, "its geometry is not a tuple"))?;
    let kind: String = tuple
        .get_item(0)
        .and_then(|k| k.extract())
        .map_err(|_| bad_state(ROUTE, "its geometry has no kind"))?;
    let items: Vec<Bound<'_, PyAny>> = tuple.iter().skip(1).collect();
    match kind.as_str() {
        "waypoints" => {
            let flat = f64s_of_bytes(
                ROUTE,
                "waypoints",
                items
                    .first()
                    .ok_or_else(|| bad_state(ROUTE, "no waypoints"))?,
            )?;
            if flat.len() % 3 != 0 {
                return Err(bad_state(
                    ROUTE,
                    "waypoints: not a whole number of [x, y, z]",
                ));
            }
            Ok(Geometry::Waypoints(
                flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            ))
        }
        "elements" => {
            let (x_m, y_m, z_m, heading_rad): (f64, f64, f64, f64) =
                field(ROUTE, &items, 0, "start")?;
            let list: Vec<Bound<'_, PyAny>> = field(ROUTE, &items, 1, "elements")?;
            let elements = list
                .iter()
                .map(element_of_state)
                .collect::<PyResult<Vec<_>>>()?;
            Ok(Geometry::Elements {
                start: Pose {
                    x_m,
                    y_m,
                    z_m,
                    heading_rad,
                },
                elements,
            })
        }
        "chain" => {
            let list: Vec<Bound<'_, PyAny>> = field(ROUTE, &items, 0, "links")?;
            let links = list
                .iter()
                .map(|item| {
                    let (id, geometry, max_speed_mps, section): (
                        String,
                        Bound<'_, PyAny>,
                        Option<f64>,
                        Option<String>,
                    ) = item
                        .extract()
                        .map_err(|e: PyErr| bad_state(ROUTE, format!("link: {e}")))?;
                    Ok(std::sync::Arc::new(Link {
                        id,
                        geometry: geometry_of_state(&geometry)?,
                        max_speed_mps,
                        section,
                    }))
                })
                .collect::<PyResult<Vec<_>>>()?;
            Ok(Geometry::Chain(links))
        }
        other => Err(bad_state(ROUTE, format!("geometry kind {other:?}"))),
    }
}

fn element_of_state(item: &Bound<'_, PyAny>) -> PyResult<Element> {
    let parts: Vec<Bound<'_, PyAny>> = item
        .extract()
        .map_err(|e: PyErr| bad_state(ROUTE, format!("element: {e}")))?;
    let kind: String = field(ROUTE, &parts, 0, "element type")?;
    let length_m: f64 = field(ROUTE, &parts, 1, "length_m")?;
    let grade_permille: f64 = field(ROUTE, &parts, 2, "grade_permille")?;
    let kind = match kind.as_str() {
        "line" => ElementKind::Line,
        "arc" => ElementKind::Arc {
            radius_m: field(ROUTE, &parts, 3, "radius_m")?,
            direction: direction_of(&field::<String>(ROUTE, &parts, 4, "direction")?)?,
        },
        "clothoid" => ElementKind::Clothoid {
            start_radius_m: field(ROUTE, &parts, 3, "start_radius_m")?,
            end_radius_m: field(ROUTE, &parts, 4, "end_radius_m")?,
            direction: direction_of(&field::<String>(ROUTE, &parts, 5, "direction")?)?,
        },
        other => return Err(bad_state(ROUTE, format!("element type {other:?}"))),
    };
    Ok(Element {
        kind,
        length_m,
        grade_permille,
    })
}

// ---- Vehicle, Limits ----

pub fn vehicle_reduce<'py>(py: Python<'py>, v: &CoreVehicle) -> PyResult<Bound<'py, PyTuple>> {
    let state = (
        STATE_VERSION,
        v.mass_kg,
        v.rotating_mass_factor,
        v.yaw_inertia_kgm2,
        v.wheelbase_m,
        v.frontal_area_m2,
        v.drag_coefficient,
        v.air_density_kgpm3,
    )
        .into_pyobject(py)?
        .into_any();
    reduce(py, "_vehicle_from_state", state)
}

/// Rebuilds a pickled Vehicle, its fields checked as `Vehicle(...)` checks them.
#[pyfunction]
fn _vehicle_from_state(state: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
    const V: &str = "Vehicle";
    let f = fields(V, state)?;
    let v = CoreVehicle {
        mass_kg: field(V, &f, 0, "mass_kg")?,
        rotating_mass_factor: field(V, &f, 1, "rotating_mass_factor")?,
        yaw_inertia_kgm2: field(V, &f, 2, "yaw_inertia_kgm2")?,
        wheelbase_m: field(V, &f, 3, "wheelbase_m")?,
        frontal_area_m2: field(V, &f, 4, "frontal_area_m2")?,
        drag_coefficient: field(V, &f, 5, "drag_coefficient")?,
        air_density_kgpm3: field(V, &f, 6, "air_density_kgpm3")?,
    };
    v.validate().map_err(to_py)?;
    Ok(Vehicle(v))
}

pub fn limits_reduce<'py>(py: Python<'py>, l: &CoreLimits) -> PyResult<Bound<'py, PyTuple>> {
    let state = (
        STATE_VERSION,
        l.max_speed_mps,
        l.max_lateral_accel_mps2,
        l.max_accel_mps2,
        l.max_decel_mps2,
    )
        .into_pyobject(py)?
        .into_any();
    reduce(py, "_limits_from_state", state)
}

/// Rebuilds pickled Limits, checked as `Limits(...)` checks them.
#[pyfunction]
fn _limits_from_state(state: &Bound<'_, PyAny>) -> PyResult<Limits> {
    const L: &str = "Limits";
    let f = fields(L, state)?;
    let limits = CoreLimits {
        max_speed_mps: field(L, &f, 0, "max_speed_mps")?,
        max_lateral_accel_mps2: field(L, &f, 1, "max_lateral_accel_mps2")?,
        max_accel_mps2: field(L, &f, 2, "max_accel_mps2")?,
        max_decel_mps2: field(L, &f, 3, "max_decel_mps2")?,
    };
    limits.validate().map_err(to_py)?;
    Ok(Limits(limits))
}

// ---- LossMap ----

pub fn loss_map_reduce<'py>(py: Python<'py>, m: &CoreLossMap) -> PyResult<Bound<'py, PyTuple>> {
    let state = (
        STATE_VERSION,
        m.name(),
        m.speeds_mps().to_vec(),
        m.curvatures_per_m().to_vec(),
        f64_bytes(py, m.power_grid_w()),
        m.given_grid().to_vec(),
        m.out_of_range() == OutOfRange::Extrapolate,
    )
        .into_pyobject(py)?
        .into_any();
    reduce(py, "_loss_map_from_state", state)
}

/// Rebuilds a pickled LossMap from its grid (not from the file it was read
/// from, which the other process may not have), checked as a file is.
#[pyfunction]
fn _loss_map_from_state(state: &Bound<'_, PyAny>) -> PyResult<LossMap> {
    const M: &str = "LossMap";
    let f = fields(M, state)?;
    let name: String = field(M, &f, 0, "name")?;
    let power_w = f64s_of_bytes(
        M,
        "power grid",
        f.get(3).ok_or_else(|| bad_state(M, "no power grid"))?,
    )?;
    let extrapolate: bool = field(M, &f, 5, "extrapolate")?;
    let map = CoreLossMap::from_grid(
        &name,
        field(M, &f, 1, "speeds_mps")?,
        field(M, &f, 2, "curvatures_per_m")?,
        power_w,
        field(M, &f, 4, "given")?,
    )
    .map_err(to_py)?;
    Ok(LossMap(map.with_out_of_range(if extrapolate {
        OutOfRange::Extrapolate
    } else {
        OutOfRange::Error
    })))
}
