//! `Route`.

use numpy::PyArray1;
use prt_core::error::RouteId;
use prt_core::input::{ElementSpec, RouteSpec, StartSpec};
use prt_core::{Geometry, Route as CoreRoute};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_json;
use crate::error::{input, route_input, to_py};
use crate::interrupt;

/// A route between two stops: waypoints through a C2 spline, or alignment
/// elements (line, arc, clothoid) with grades.
#[pyclass(frozen, module = "prt_energy", name = "Route")]
#[derive(Clone)]
pub struct Route(pub CoreRoute);

#[pymethods]
impl Route {
    /// A route through waypoints: a list or an (n, 2) / (n, 3) array of
    /// [x, y] or [x, y, z] in m (real numbers: a complex, masked or
    /// boolean array is refused).
    #[staticmethod]
    #[pyo3(signature = (points, *, id="route", max_speed_mps=None))]
    fn from_waypoints(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        id: &str,
        #[pyo3(from_py_with = crate::convert::arg::or_none::max_speed_mps)] max_speed_mps: Option<
            f64,
        >,
    ) -> PyResult<Self> {
        let pts = crate::convert::points(py, points)?;
        Ok(Route(CoreRoute {
            id: id.to_owned(),
            geometry: Geometry::Waypoints(pts),
            max_speed_mps,
            driving: Default::default(),
        }))
    }

    /// A route of alignment elements, dicts as in the JSON input:
    /// ``{"type": "arc", "length_m": 15, "radius_m": 10, "direction": "left", "grade_permille": 0}``.
    /// ``start`` is ``{"x_m", "y_m", "z_m", "heading_deg"}`` (default: the origin heading along +x).
    #[staticmethod]
    #[pyo3(signature = (elements, *, id="route", max_speed_mps=None, start=None))]
    fn from_elements(
        py: Python<'_>,
        elements: &Bound<'_, PyAny>,
        id: &str,
        #[pyo3(from_py_with = crate::convert::arg::or_none::max_speed_mps)] max_speed_mps: Option<
            f64,
        >,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let serde_json::Value::Array(items) = to_json(py, elements, "elements")? else {
            return Err(route_input(
                id,
                format!("route {id:?}: elements: expected a list of element dicts"),
            ));
        };
        let specs = items
            .into_iter()
            .enumerate()
            .map(|(k, v)| ElementSpec::from_value(v, &RouteId::route(id), None, k).map_err(to_py))
            .collect::<PyResult<Vec<_>>>()?;
        let start: Option<StartSpec> = match start {
            Some(s) => Some(
                serde_json::from_value(to_json(py, s, "start")?)
                    .map_err(|e| route_input(id, format!("route {id:?}: start: {e}")))?,
            ),
            None => None,
        };
        let spec = RouteSpec {
            id: id.to_owned(),
            elements: Some(specs),
            start,
            max_speed_mps,
            ..Default::default()
        };
        Ok(Route(
            spec.to_route(0, None, std::path::Path::new("."))
                .map_err(to_py)?,
        ))
    }

    /// A route object of the JSON input format (a dict, or its JSON text).
    #[staticmethod]
    fn from_json(py: Python<'_>, route: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = match route.extract::<String>() {
            Ok(text) => serde_json::from_str(&text).map_err(|e| input(format!("route: {e}")))?,
            Err(_) => to_json(py, route, "route")?,
        };
        let spec = RouteSpec::from_value(value, 0).map_err(to_py)?;
        Ok(Route(
            spec.to_route(0, None, std::path::Path::new("."))
                .map_err(to_py)?,
        ))
    }

    /// The routes of a GeoJSON FeatureCollection of LineStrings in a
    /// projected CRS in metres, one a feature, in their order: a path
    /// (``str`` or ``os.PathLike``), the text (a ``str`` that begins with
    /// ``{``), a dict, or anything with ``__geo_interface__`` (a geopandas
    /// GeoDataFrame). The features read as ``prt-energy eval
    /// routes.geojson`` reads them (properties ``id``, ``max_speed_mps``,
    /// ``grade_permille``; Z as heights). The first feature that is no
    /// route raises InputError with its index and id, as does a
    /// longitude/latitude file; ``evaluate_file("routes.geojson")`` instead
    /// fails only the bad features' routes.
    #[staticmethod]
    fn from_geojson(py: Python<'_>, source: &Bound<'_, PyAny>) -> PyResult<Vec<Self>> {
        use prt_core::input::geojson;
        let text = match source.extract::<String>() {
            Ok(text) if text.trim_start().starts_with('{') => Some(text),
            Ok(_) => None,
            Err(_) if source.is_instance_of::<PyDict>() => {
                Some(to_json(py, source, "GeoJSON")?.to_string())
            }
            Err(_) if source.hasattr("__geo_interface__")? => {
                let geo = source.getattr("__geo_interface__")?;
                Some(to_json(py, &geo, "__geo_interface__")?.to_string())
            }
            Err(_) => None,
        };
        let parsed = match text {
            Some(text) => geojson::routes_from_str(&text, "GeoJSON", &prt_core::Cancel::never()),
            None => {
                let path: std::path::PathBuf = source.extract()?;
                interrupt::run(py, |stop| {
                    geojson::routes_from_path(&path, &stop.as_cancel())
                })?
            }
        };
        parsed
            .map_err(to_py)?
            .into_iter()
            .map(|r| r.map(Route).map_err(|(_, e)| to_py(e)))
            .collect()
    }

    /// The route in the JSON input format.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&RouteSpec::from_route(&self.0)).map_err(|e| input(e.to_string()))
    }

    #[getter]
    fn id(&self) -> &str {
        &self.0.id
    }

    #[getter]
    fn max_speed_mps(&self) -> Option<f64> {
        self.0.max_speed_mps
    }

    /// The centerline sampled every ``step_m``: a dict of arrays s_m, x_m,
    /// y_m, z_m, heading_rad, curvature_per_m, limit_curvature_per_m, grade.
    /// The samples are where the minimum-time evaluation puts them (for a
    /// route along links, exactly ``step_m`` apart from its start), so they
    /// line up with its trace.
    #[pyo3(signature = (step_m=0.1))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = crate::convert::arg::step_m)] step_m: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let route = self.0.clone();
        let t = py
            .detach(move || route.sample_spaced(step_m, route.minimum_time_spacing()))
            .map_err(to_py)?;
        let d = PyDict::new(py);
        for (name, col) in [
            ("s_m", &t.s_m),
            ("x_m", &t.x_m),
            ("y_m", &t.y_m),
            ("z_m", &t.z_m),
            ("heading_rad", &t.heading_rad),
            ("curvature_per_m", &t.curvature_per_m),
            ("limit_curvature_per_m", &t.limit_curvature_per_m),
            ("grade", &t.grade),
        ] {
            d.set_item(name, PyArray1::from_slice(py, col))?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let kind = match &self.0.geometry {
            Geometry::Waypoints(p) => format!("{} waypoints", p.len()),
            Geometry::Elements { elements, .. } => format!("{} elements", elements.len()),
            Geometry::Chain(links) => format!("{} links", links.len()),
        };
        format!("Route({:?}, {kind})", self.0.id)
    }

    /// Equal when the content is: id, geometry (every number ==), top
    /// speed and driving.
    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
    }

    /// The id's hash: equal routes have equal ids, so they hash alike, and
    /// a route stays usable as a dict key or in a set.
    fn __hash__(&self) -> u64 {
        crate::pickle::content_hash(&self.0.id)
    }

    /// Pickles the route itself, not its JSON (see the `pickle` module).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        crate::pickle::route_reduce(py, &self.0)
    }
}
