//! Many routes at once, on rayon with the GIL released.

use prt_core::batch::{self, Outcome, Settings, SettingsOverrides};
use prt_core::network::Input;
use prt_core::synth::{self, SynthOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{failure_dict, summary_dict};
use crate::error::to_py;
use crate::geometry::Route;
use crate::loss_map::LossMap;
use crate::power::checked_settings;
use crate::vehicle::{Limits, Vehicle};

fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    batch::thread_pool(threads).map_err(to_py)
}

/// Routes per chunk between checks for Ctrl-C.
const CHUNK_ROUTES: usize = 256;

/// Evaluates in chunks with the GIL released, checking between chunks for a
/// KeyboardInterrupt (or any pending signal handler's exception).
fn run_interruptible(
    py: Python<'_>,
    pool: &rayon::ThreadPool,
    routes: &[std::result::Result<prt_core::Route, (String, prt_core::Error)>],
    settings: &Settings,
) -> PyResult<Vec<Outcome>> {
    let mut out = Vec::with_capacity(routes.len());
    for (k, chunk) in routes.chunks(CHUNK_ROUTES).enumerate() {
        let mut part = py.detach(|| pool.install(|| batch::evaluate_all(chunk, settings, false)));
        for o in &mut part {
            o.index += k * CHUNK_ROUTES;
        }
        out.extend(part);
        py.check_signals()?;
    }
    Ok(out)
}

fn outcomes_to_list<'py>(py: Python<'py>, outcomes: &[Outcome]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for o in outcomes {
        let item: Bound<'py, PyDict> = match &o.result {
            Ok(e) => summary_dict(py, &e.summary)?,
            Err(err) => failure_dict(py, &o.route_id, &err.to_string())?,
        };
        list.append(item)?;
    }
    Ok(list)
}

/// Evaluates many routes in parallel (all cores unless ``threads``) and
/// returns their summaries in input order; a route that fails is a dict
/// with its route_id, its ``error`` text and None elsewhere, in its place.
#[pyfunction]
#[pyo3(signature = (routes, vehicle=None, loss_map=None, limits=None, headwind_mps=0.0, step_m=0.1, threads=None))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn evaluate_many<'py>(
    py: Python<'py>,
    routes: Vec<PyRef<'py, Route>>,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
    limits: Option<&Limits>,
    headwind_mps: f64,
    step_m: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let s = checked_settings(vehicle, loss_map, limits, headwind_mps, step_m)?;
    let routes: Vec<_> = routes.iter().map(|r| Ok(r.0.clone())).collect();
    let pool = pool(threads)?;
    let outcomes = run_interruptible(py, &pool, &routes, &s)?;
    outcomes_to_list(py, &outcomes)
}

/// Evaluates an input file of the CLI's format (JSON, or ``.jsonl`` with one
/// route per line and settings from ``config``), like ``prt-energy eval``;
/// ``step_m`` and ``headwind_mps`` override the file. Returns the summaries
/// in input order, failed routes in place.
#[pyfunction]
#[pyo3(signature = (path, *, config=None, step_m=None, headwind_mps=None, threads=None))]
pub fn evaluate_file<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    config: Option<std::path::PathBuf>,
    step_m: Option<f64>,
    headwind_mps: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let parsed = py
        .detach(|| Input::from_path(&path, config.as_deref()))
        .map_err(to_py)?;
    let settings = parsed
        .settings
        .with_overrides(SettingsOverrides {
            step_m,
            headwind_mps,
            ..SettingsOverrides::default()
        })
        .map_err(to_py)?;
    let pool = pool(threads)?;
    let outcomes =
        py.detach(|| pool.install(|| batch::evaluate_all(&parsed.routes, &settings, false)));
    outcomes_to_list(py, &outcomes)
}

/// ``count`` random but plausible candidate routes, deterministic for a
/// seed (the same as ``prt-energy synth``), of lengths between
/// ``min_length_m`` (at least 10) and ``max_length_m``.
#[pyfunction]
#[pyo3(signature = (count, seed=1, *, min_length_m=50.0, max_length_m=2000.0))]
pub fn synth_routes(
    count: usize,
    seed: u64,
    min_length_m: f64,
    max_length_m: f64,
) -> PyResult<Vec<Route>> {
    let options = SynthOptions::with_lengths(min_length_m, max_length_m).map_err(to_py)?;
    Ok(synth::routes(count, seed, &options)
        .into_iter()
        .map(Route)
        .collect())
}
