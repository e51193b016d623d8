//! Many routes at once, on rayon with the GIL released, each call stopped
//! by a signal ([`interrupt`]).

use prt_core::ErrorKind;
use prt_core::batch::{self, Outcome, Settings, SettingsOverrides};
use prt_core::network::Input;
use prt_core::synth::{self, SynthOptions, SynthProblem};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt, PyList};

use crate::error::to_py;
use crate::frame::{failure_dict, outcome_frame, summary_dict};
use crate::geometry::Route;
use crate::interrupt;
use crate::loss_map::LossMap;
use crate::power::checked_settings;
use crate::vehicle::{Limits, Vehicle};

fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    batch::thread_pool(threads).map_err(to_py)
}

/// Evaluates on `pool` on a worker thread, the GIL released, stopping
/// within a route of a signal (KeyboardInterrupt raised, no results).
fn evaluate_interruptible(
    py: Python<'_>,
    pool: &rayon::ThreadPool,
    routes: &[std::result::Result<prt_core::Route, (String, prt_core::Error)>],
    settings: &Settings,
) -> PyResult<Vec<Outcome>> {
    interrupt::run(py, |stop| {
        pool.install(|| {
            batch::evaluate_all_with_progress(routes, settings, false, &|| !stop.requested())
        })
    })
}

fn outcomes_to_list<'py>(py: Python<'py>, outcomes: &[Outcome]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for (k, o) in outcomes.iter().enumerate() {
        let item: Bound<'py, PyDict> = match &o.result {
            Ok(e) => summary_dict(py, e)?,
            Err(err) => failure_dict(py, &o.route_id, &err.to_string())?,
        };
        list.append(item)?;
        if k % CONVERT_CHECK == CONVERT_CHECK - 1 {
            py.check_signals()?;
        }
    }
    Ok(list)
}

/// Results converted to Python objects between checks for a signal.
const CONVERT_CHECK: usize = 10_000;

/// The outcomes as ``as_frame`` asks: a list of dicts, or a DataFrame.
fn outcomes_to_py<'py>(
    py: Python<'py>,
    outcomes: &[Outcome],
    as_frame: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if as_frame {
        outcome_frame(py, outcomes)
    } else {
        Ok(outcomes_to_list(py, outcomes)?.into_any())
    }
}

/// Evaluates many routes in parallel (all cores unless ``threads``) and
/// returns their summaries in input order; a route that fails is a dict
/// with its route_id, its ``error`` text and None elsewhere, in its place.
/// ``as_frame=True`` returns a pandas DataFrame instead, one row a route
/// (``prt_energy.frame``). Ctrl-C stops it within a route and raises
/// KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (routes, vehicle=None, loss_map=None, limits=None, headwind_mps=0.0, step_m=0.1, threads=None, *, driving=None, as_frame=false))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn evaluate_many<'py>(
    py: Python<'py>,
    routes: Vec<PyRef<'py, Route>>,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
    limits: Option<&Limits>,
    #[pyo3(from_py_with = crate::convert::arg::headwind_mps)] headwind_mps: f64,
    #[pyo3(from_py_with = crate::convert::arg::step_m)] step_m: f64,
    threads: Option<usize>,
    driving: Option<&Bound<'py, PyAny>>,
    as_frame: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let s = checked_settings(py, vehicle, loss_map, limits, headwind_mps, step_m, driving)?;
    let routes: Vec<_> = routes.iter().map(|r| Ok(r.0.clone())).collect();
    let pool = pool(threads)?;
    let outcomes = evaluate_interruptible(py, &pool, &routes, &s)?;
    outcomes_to_py(py, &outcomes, as_frame)
}

/// Evaluates an input file of the CLI's format (JSON, or ``.jsonl`` with one
/// route per line and settings from ``config``), like ``prt-energy eval``;
/// ``step_m``, ``headwind_mps`` and ``driving`` (a mode's name, for every
/// route, as ``--driving``) override the file. Returns the summaries
/// in input order, failed routes in place (a DataFrame with
/// ``as_frame=True``, as evaluate_many). Ctrl-C stops it (the read, the
/// parse or the evaluation) within a route and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (path, *, config=None, step_m=None, headwind_mps=None, threads=None, driving=None, as_frame=false))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn evaluate_file<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    config: Option<std::path::PathBuf>,
    #[pyo3(from_py_with = crate::convert::arg::or_none::step_m)] step_m: Option<f64>,
    #[pyo3(from_py_with = crate::convert::arg::or_none::headwind_mps)] headwind_mps: Option<f64>,
    threads: Option<usize>,
    driving: Option<&Bound<'py, PyAny>>,
    as_frame: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let pool = pool(threads)?;
    let (driving_mode, driving) = crate::convert::driving_arg(py, driving)?;
    let outcomes = interrupt::run(py, |stop| {
        let parsed = Input::from_path_cancellable(&path, config.as_deref(), &stop.as_cancel())?;
        let settings = parsed.settings.with_overrides(SettingsOverrides {
            step_m,
            headwind_mps,
            driving_mode,
            driving,
            ..SettingsOverrides::default()
        })?;
        Ok::<_, prt_core::Error>(pool.install(|| {
            batch::evaluate_all_with_progress(&parsed.routes, &settings, false, &|| {
                !stop.requested()
            })
        }))
    })?
    .map_err(to_py)?;
    outcomes_to_py(py, &outcomes, as_frame)
}

/// ``count`` random but plausible candidate routes, deterministic for a
/// seed (the same as ``prt-energy synth``), of lengths between
/// ``min_length_m`` (at least 10) and ``max_length_m`` (at most 1,000 km);
/// ``count`` at most 10 million, and fewer where they would take more than
/// 8 GiB (they are held in memory, about 3 kB a route of the default
/// lengths: at most 2.7 million of them). Made on all cores; Ctrl-C stops
/// it and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (count, seed=1, *, min_length_m=50.0, max_length_m=2000.0))]
pub fn synth_routes<'py>(
    py: Python<'py>,
    count: &Bound<'py, PyAny>,
    seed: u64,
    #[pyo3(from_py_with = crate::convert::arg::min_length_m)] min_length_m: f64,
    #[pyo3(from_py_with = crate::convert::arg::max_length_m)] max_length_m: f64,
) -> PyResult<Bound<'py, PyList>> {
    let options = SynthOptions::with_lengths(min_length_m, max_length_m).map_err(to_py)?;
    let count = route_count(count, &options)?;
    let routes = interrupt::run(py, |stop| {
        synth::checked_routes(count, seed, &options, &|| !stop.requested())
    })?
    .map_err(to_py)?;
    let list = PyList::empty(py);
    for (k, route) in routes.into_iter().enumerate() {
        list.append(Route(route))?;
        if k % CONVERT_CHECK == CONVERT_CHECK - 1 {
            py.check_signals()?;
        }
    }
    Ok(list)
}

/// A route count: a Python int, of at most what the options allow
/// ([`SynthOptions::max_routes`]); a negative or too large one is an
/// InputError naming ``count``.
fn route_count(count: &Bound<'_, PyAny>, options: &SynthOptions) -> PyResult<u64> {
    let err = match count.extract::<u64>() {
        Ok(n) => {
            synth::check_count(n, options).map_err(to_py)?;
            return Ok(n);
        }
        Err(err) => err,
    };
    if !count.is_instance_of::<PyInt>() {
        return Err(err); // a TypeError, as for any int argument
    }
    let negative = count.lt(0)?;
    let value = count.extract::<f64>().unwrap_or(if negative {
        f64::NEG_INFINITY
    } else {
        f64::INFINITY
    });
    let problem = if negative {
        SynthProblem::Negative
    } else {
        SynthProblem::TooMany {
            max: options.max_routes(),
        }
    };
    Err(to_py(
        ErrorKind::InvalidSynthOption {
            field: "count",
            value,
            problem,
        }
        .into(),
    ))
}
