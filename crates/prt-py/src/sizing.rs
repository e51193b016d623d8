//! `size` and `size_file`: the core's sizing (`prt_core::sizing`) of many
//! routes on rayon with the GIL released, returned as dicts and arrays.

use numpy::PyArray1;
use prt_core::batch::{self, Settings, SettingsOverrides};
use prt_core::network::{ParsedRoute, RouteSource};
use prt_core::sizing::{ROUTE_SIZING_FIELDS, SizedRoute, Sizer, SizingReport, SizingSpec};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::from_json;
use crate::error::{argument_input, input, to_py};
use crate::geometry::Route;
use crate::interrupt;
use crate::loss_map::LossMap;
use crate::power::checked_settings;
use crate::vehicle::{Limits, Vehicle};

/// The `sizing` argument: a dict of the input's "sizing" object (None: the
/// defaults), read as the input file's is, unknown keys refused.
fn spec_of(py: Python<'_>, sizing: Option<&Bound<'_, PyAny>>) -> PyResult<Option<SizingSpec>> {
    let Some(obj) = sizing.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let text: String = py
        .import("json")?
        .call_method1("dumps", (obj,))
        .map_err(|e| argument_input("sizing", format!("sizing: not JSON ({})", e.value(py))))?
        .extract()?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| argument_input("sizing", format!("sizing: {e}")))
}

/// Sizes `routes` on `pool` on a worker thread, the GIL released; Ctrl-C
/// stops it within a route and raises KeyboardInterrupt.
fn run(
    py: Python<'_>,
    threads: Option<usize>,
    routes: &[ParsedRoute],
    settings: &Settings,
    spec: SizingSpec,
) -> PyResult<(Vec<SizedRoute>, SizingReport)> {
    let pool = batch::thread_pool(threads).map_err(to_py)?;
    interrupt::run(py, |stop| {
        let mut sizer = Sizer::new(spec, true)?;
        let sized = pool.install(|| sizer.size(routes, settings, &|| !stop.requested()));
        Ok::<_, prt_core::Error>((sized, sizer.finish()?))
    })?
    .map_err(to_py)
}

/// A core value as serde_json gave it, as Python objects.
fn json_dict<'py>(
    py: Python<'py>,
    value: serde_json::Result<serde_json::Value>,
) -> PyResult<Bound<'py, PyAny>> {
    from_json(py, &value.map_err(|e| input(e.to_string()))?)
}

/// Optional numbers as a float64 array, None as NaN.
fn column<'py>(
    py: Python<'py>,
    values: impl Iterator<Item = Option<f64>>,
) -> Bound<'py, PyArray1<f64>> {
    let v: Vec<f64> = values.map(|x| x.unwrap_or(f64::NAN)).collect();
    PyArray1::from_vec(py, v)
}

/// `{"routes": [...], "batch": {...}, "fleet": {...}, "envelope": {...},
/// "load": {...}}`: the CLI's JSON, and its envelope and load as arrays
/// (the load's `"sections"`: each section's `load_w` by name).
fn report_dict<'py>(
    py: Python<'py>,
    sized: &[SizedRoute],
    report: &SizingReport,
) -> PyResult<Bound<'py, PyDict>> {
    let routes = PyList::empty(py);
    for s in sized {
        let item = match &s.result {
            Ok(r) => {
                let d = json_dict(py, serde_json::to_value(r))?.cast_into::<PyDict>()?;
                d.set_item("error", py.None())?;
                d
            }
            Err(err) => {
                let d = PyDict::new(py);
                for key in ROUTE_SIZING_FIELDS {
                    d.set_item(key, py.None())?;
                }
                d.set_item("route_id", &s.route_id)?;
                d.set_item("error", err.to_string())?;
                d
            }
        };
        routes.append(item)?;
    }
    let out = PyDict::new(py);
    out.set_item("routes", routes)?;
    out.set_item("batch", json_dict(py, serde_json::to_value(&report.batch))?)?;
    out.set_item("fleet", json_dict(py, serde_json::to_value(&report.fleet))?)?;
    let env = PyDict::new(py);
    let rows = report.envelope.as_deref().unwrap_or_default();
    env.set_item(
        "speed_bin_lo_mps",
        column(py, rows.iter().map(|r| Some(r.speed_bin_lo_mps))),
    )?;
    env.set_item(
        "speed_bin_hi_mps",
        column(py, rows.iter().map(|r| Some(r.speed_bin_hi_mps))),
    )?;
    env.set_item(
        "max_motoring_force_n",
        column(py, rows.iter().map(|r| r.max_motoring_force_n)),
    )?;
    env.set_item(
        "max_braking_force_n",
        column(py, rows.iter().map(|r| r.max_braking_force_n)),
    )?;
    env.set_item(
        "p95_motoring_force_n",
        column(py, rows.iter().map(|r| r.p95_motoring_force_n)),
    )?;
    let segments: Vec<i64> = rows.iter().map(|r| r.segments as i64).collect();
    env.set_item("segments", PyArray1::from_vec(py, segments))?;
    out.set_item("envelope", env)?;
    let (t, w): (Vec<f64>, Vec<f64>) = report.load.rows().into_iter().unzip();
    let load = PyDict::new(py);
    load.set_item("t_s", PyArray1::from_vec(py, t))?;
    load.set_item("load_w", PyArray1::from_vec(py, w))?;
    // each section's load_w over the same bins ({} without sections)
    let sections = PyDict::new(py);
    for name in report.load.sections.keys() {
        let w = report.load.section_loads_w(Some(name)).unwrap_or_default();
        sections.set_item(name, PyArray1::from_vec(py, w))?;
    }
    load.set_item("sections", sections)?;
    out.set_item("load", load)?;
    Ok(out)
}

/// Sizes many routes (all cores unless ``threads``), driven at minimum time
/// or as ``driving`` says (a mode's name or a dict, as for ``evaluate``):
/// the drive characteristic, the supercapacitor on the limited supply and
/// the fleet's substation load, as ``prt-energy size`` does. ``sizing`` is
/// the input's "sizing" object as a dict (None: every default). Returns
/// ``{"routes", "batch", "fleet", "envelope", "load"}``; a route that fails
/// is its ``error`` with None elsewhere, in its place.
#[pyfunction]
#[pyo3(signature = (routes, sizing=None, *, vehicle=None, loss_map=None, limits=None, headwind_mps=0.0, step_m=0.1, threads=None, driving=None))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn size<'py>(
    py: Python<'py>,
    routes: Vec<PyRef<'py, Route>>,
    sizing: Option<&Bound<'py, PyAny>>,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
    limits: Option<&Limits>,
    #[pyo3(from_py_with = crate::convert::arg::headwind_mps)] headwind_mps: f64,
    #[pyo3(from_py_with = crate::convert::arg::step_m)] step_m: f64,
    threads: Option<usize>,
    driving: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = checked_settings(py, vehicle, loss_map, limits, headwind_mps, step_m, driving)?;
    let spec = spec_of(py, sizing)?.unwrap_or_default();
    let routes: Vec<ParsedRoute> = routes.iter().map(|r| Ok(r.0.clone())).collect();
    let (sized, report) = run(py, threads, &routes, &settings, spec)?;
    report_dict(py, &sized, &report)
}

/// Sizes an input file of the CLI's format, with its "sizing" object (or
/// ``sizing``, which replaces it), like ``prt-energy size``; ``step_m``,
/// ``headwind_mps`` and ``driving`` override the file. Returns what :func:`size` returns.
#[pyfunction]
#[pyo3(signature = (path, *, config=None, sizing=None, step_m=None, headwind_mps=None, threads=None, driving=None))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn size_file<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    config: Option<std::path::PathBuf>,
    sizing: Option<&Bound<'py, PyAny>>,
    #[pyo3(from_py_with = crate::convert::arg::or_none::step_m)] step_m: Option<f64>,
    #[pyo3(from_py_with = crate::convert::arg::or_none::headwind_mps)] headwind_mps: Option<f64>,
    threads: Option<usize>,
    driving: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let given = spec_of(py, sizing)?;
    let (driving_mode, driving) = crate::convert::driving_arg(py, driving)?;
    let (routes, settings, spec) = interrupt::run(py, |stop| {
        let cancel = stop.as_cancel();
        let source = RouteSource::open_cancellable(&path, config.as_deref(), &cancel)?;
        let spec = given
            .clone()
            .or_else(|| source.sizing.clone())
            .unwrap_or_default();
        let input = source.into_input_cancellable(&cancel)?;
        let settings = input.settings.with_overrides(SettingsOverrides {
            step_m,
            headwind_mps,
            driving_mode,
            driving,
            ..SettingsOverrides::default()
        })?;
        Ok::<_, prt_core::Error>((input.routes, settings, spec))
    })?
    .map_err(to_py)?;
    let (sized, report) = run(py, threads, &routes, &settings, spec)?;
    report_dict(py, &sized, &report)
}
