//! A batch's summaries as named figures: one dict a route, or one column a
//! figure for ``as_frame=True`` (built into a pandas DataFrame by
//! `prt_energy.frame`), both read straight from the core's `Summary` and
//! `DrivingReport`, with no JSON between.
//!
//! The frame has every column whatever the routes' modes, so that every
//! call, and every Dask partition, has the same columns and dtypes: a
//! mode's own figures are missing on the rows of other modes.

use numpy::PyArray1;
use prt_core::Summary;
use prt_core::batch::Outcome;
use prt_core::driving::DrivingReport;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// How a column is held: float64 (NaN where missing), a count (pandas'
/// nullable Int64), or text (missing where it does not apply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Float,
    Count,
    Text,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Float => "float",
            Kind::Count => "count",
            Kind::Text => "text",
        }
    }
}

/// One figure of a route.
#[derive(Debug, Clone, Copy)]
enum Cell {
    Float(f64),
    Count(usize),
    Text(&'static str),
}

type SummaryField = (&'static str, fn(&Summary) -> Cell);

/// The summary's figures after `route_id`, in the order of its fields.
const SUMMARY_FIELDS: [SummaryField; 18] = [
    ("length_m", |s| Cell::Float(s.length_m)),
    ("time_s", |s| Cell::Float(s.time_s)),
    ("mean_speed_mps", |s| Cell::Float(s.mean_speed_mps)),
    ("max_speed_mps", |s| Cell::Float(s.max_speed_mps)),
    ("max_lateral_accel_mps2", |s| {
        Cell::Float(s.max_lateral_accel_mps2)
    }),
    ("max_accel_mps2", |s| Cell::Float(s.max_accel_mps2)),
    ("max_decel_mps2", |s| Cell::Float(s.max_decel_mps2)),
    ("energy_net_j", |s| Cell::Float(s.energy_net_j)),
    ("energy_motoring_j", |s| Cell::Float(s.energy_motoring_j)),
    ("energy_braking_j", |s| Cell::Float(s.energy_braking_j)),
    ("energy_kinetic_j", |s| Cell::Float(s.energy_kinetic_j)),
    ("energy_aero_j", |s| Cell::Float(s.energy_aero_j)),
    ("energy_loss_j", |s| Cell::Float(s.energy_loss_j)),
    ("energy_grade_j", |s| Cell::Float(s.energy_grade_j)),
    ("peak_power_w", |s| Cell::Float(s.peak_power_w)),
    ("mean_power_w", |s| Cell::Float(s.mean_power_w)),
    ("peak_factor", |s| Cell::Float(s.peak_factor)),
    ("sample_count", |s| Cell::Count(s.sample_count)),
];

/// What the driving modes report beside the summary (after `mode`), every
/// mode's figures in one list: the frame's columns between `mode` and
/// `error`.
const REPORT_COLUMNS: [(&str, Kind); 12] = [
    ("samples_over_speed_limit", Kind::Count),
    ("max_speed_error_mps", Kind::Float),
    ("max_overspeed_mps", Kind::Float),
    ("stop_error_m", Kind::Float),
    ("steps", Kind::Count),
    ("reference", Kind::Text),
    ("reference_time_s", Kind::Float),
    ("reference_energy_net_j", Kind::Float),
    ("time_ratio", Kind::Float),
    ("energy_ratio", Kind::Float),
    ("max_jerk_mps3", Kind::Float),
    ("max_lateral_jerk_mps3", Kind::Float),
];

/// Calls `f` with the mode's name (as `"mode"`) and then each figure the
/// driving reports, by the names of the CLI's JSON record.
fn for_each_report_cell(report: &DrivingReport, mut f: impl FnMut(&'static str, Cell)) {
    let against = |f: &mut dyn FnMut(&'static str, Cell), a: &prt_core::driving::Against| {
        f("reference_time_s", Cell::Float(a.reference_time_s));
        f(
            "reference_energy_net_j",
            Cell::Float(a.reference_energy_net_j),
        );
        f("time_ratio", Cell::Float(a.time_ratio));
        f("energy_ratio", Cell::Float(a.energy_ratio));
    };
    match report {
        DrivingReport::MinimumTime => f("mode", Cell::Text("minimum_time")),
        DrivingReport::SpeedTrace {
            samples_over_speed_limit,
        } => {
            f("mode", Cell::Text("speed_trace"));
            f(
                "samples_over_speed_limit",
                Cell::Count(*samples_over_speed_limit),
            );
        }
        DrivingReport::DriveLoop {
            max_speed_error_mps,
            max_overspeed_mps,
            stop_error_m,
            steps,
            reference,
            against: a,
        } => {
            f("mode", Cell::Text("drive_loop"));
            f("max_speed_error_mps", Cell::Float(*max_speed_error_mps));
            f("max_overspeed_mps", Cell::Float(*max_overspeed_mps));
            f("stop_error_m", Cell::Float(*stop_error_m));
            f("steps", Cell::Count(*steps));
            f("reference", Cell::Text(reference));
            against(&mut f, a);
        }
        DrivingReport::Comfort {
            max_jerk_mps3,
            max_lateral_jerk_mps3,
            against: a,
        } => {
            f("mode", Cell::Text("comfort"));
            f("max_jerk_mps3", Cell::Float(*max_jerk_mps3));
            f("max_lateral_jerk_mps3", Cell::Float(*max_lateral_jerk_mps3));
            against(&mut f, a);
        }
    }
}

fn cell_object<'py>(py: Python<'py>, cell: Cell) -> PyResult<Bound<'py, PyAny>> {
    Ok(match cell {
        // a figure that is not finite (the peak factor of a downhill run) is None, as in JSON
        Cell::Float(x) if !x.is_finite() => py.None().into_bound(py),
        Cell::Float(x) => x.into_pyobject(py)?.into_any(),
        Cell::Count(n) => n.into_pyobject(py)?.into_any(),
        Cell::Text(t) => t.into_pyobject(py)?.into_any(),
    })
}

/// A summary as a dict of SI figures, the driving's mode and its own
/// figures, and `"error": None`.
pub fn summary_dict<'py>(
    py: Python<'py>,
    evaluation: &prt_core::Evaluation,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &evaluation.summary;
    let dict = PyDict::new(py);
    dict.set_item("route_id", &s.route_id)?;
    for (name, get) in SUMMARY_FIELDS {
        dict.set_item(name, cell_object(py, get(s))?)?;
    }
    let mut result = Ok(());
    for_each_report_cell(&evaluation.driving, |name, cell| {
        if result.is_ok() {
            result = cell_object(py, cell).and_then(|v| dict.set_item(name, v));
        }
    });
    result?;
    dict.set_item("error", py.None())?;
    Ok(dict)
}

/// A failed route: every summary key and `mode` None, the id, and the error text.
pub fn failure_dict<'py>(
    py: Python<'py>,
    route_id: &str,
    error: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("route_id", route_id)?;
    for (name, _) in SUMMARY_FIELDS {
        dict.set_item(name, py.None())?;
    }
    dict.set_item("mode", py.None())?;
    dict.set_item("error", error)?;
    Ok(dict)
}

/// One column being filled, every row missing until set.
enum Column {
    Float(Vec<f64>),
    Count(Vec<i64>, Vec<bool>),
    Text(Vec<Option<String>>),
}

impl Column {
    fn missing(kind: Kind, rows: usize) -> Column {
        match kind {
            Kind::Float => Column::Float(vec![f64::NAN; rows]),
            Kind::Count => Column::Count(vec![0; rows], vec![true; rows]),
            Kind::Text => Column::Text(vec![None; rows]),
        }
    }

    fn set(&mut self, row: usize, cell: Cell) {
        match (self, cell) {
            (Column::Float(v), Cell::Float(x)) => v[row] = x,
            (Column::Count(v, missing), Cell::Count(n)) => {
                // a count is at most a route's samples or steps, far below 2^63
                v[row] = i64::try_from(n).unwrap_or(i64::MAX);
                missing[row] = false;
            }
            (Column::Text(v), Cell::Text(t)) => v[row] = Some(t.to_owned()),
            // the lists above give each name one kind; a mismatch would be
            // a bug in them, and leaves the cell missing rather than wrong
            _ => {}
        }
    }

    fn into_py<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self {
            Column::Float(v) => PyArray1::from_vec(py, v).into_any(),
            Column::Count(v, missing) => {
                (PyArray1::from_vec(py, v), PyArray1::from_vec(py, missing))
                    .into_pyobject(py)?
                    .into_any()
            }
            Column::Text(v) => PyList::new(py, v)?.into_any(),
        })
    }
}

/// Every column of the frame, in order, with its kind.
fn frame_columns() -> impl Iterator<Item = (&'static str, Kind)> {
    let summary = SUMMARY_FIELDS.iter().map(|&(name, get)| {
        let kind = match get(&Summary::default()) {
            Cell::Float(_) => Kind::Float,
            Cell::Count(_) => Kind::Count,
            Cell::Text(_) => Kind::Text,
        };
        (name, kind)
    });
    std::iter::once(("route_id", Kind::Text))
        .chain(summary)
        .chain(std::iter::once(("mode", Kind::Text)))
        .chain(REPORT_COLUMNS)
        .chain(std::iter::once(("error", Kind::Text)))
}

/// The outcomes as a list of `(name, kind, values)`, one a column in the
/// frame's order: kind "float" with a float64 array, "count" with a pair
/// of an int64 array and its bool mask of missing values, "text" with a
/// list of str or None. `prt_energy.frame.summary_frame` makes the
/// DataFrame of it.
pub fn outcome_columns<'py>(py: Python<'py>, outcomes: &[Outcome]) -> PyResult<Bound<'py, PyList>> {
    let rows = outcomes.len();
    let names: Vec<(&str, Kind)> = frame_columns().collect();
    let mut columns: Vec<Column> = names
        .iter()
        .map(|&(_, k)| Column::missing(k, rows))
        .collect();
    let index = |name: &str| names.iter().position(|&(n, _)| n == name);
    let (route_id, error) = (index("route_id"), index("error"));
    for (row, o) in outcomes.iter().enumerate() {
        if let Some(c) = route_id
            && let Column::Text(v) = &mut columns[c]
        {
            v[row] = Some(o.route_id.clone());
        }
        match &o.result {
            Ok(e) => {
                // the summary's columns follow route_id, in SUMMARY_FIELDS' order
                for (k, (_, get)) in SUMMARY_FIELDS.iter().enumerate() {
                    columns[1 + k].set(row, get(&e.summary));
                }
                for_each_report_cell(&e.driving, |name, cell| {
                    if let Some(c) = index(name) {
                        columns[c].set(row, cell);
                    }
                });
            }
            Err(err) => {
                if let Some(c) = error
                    && let Column::Text(v) = &mut columns[c]
                {
                    v[row] = Some(err.to_string());
                }
            }
        }
    }
    let list = PyList::empty(py);
    for ((name, kind), column) in names.into_iter().zip(columns) {
        list.append(PyTuple::new(
            py,
            [
                name.into_pyobject(py)?.into_any(),
                kind.name().into_pyobject(py)?.into_any(),
                column.into_py(py)?,
            ],
        )?)?;
    }
    Ok(list)
}

/// ``as_frame=True``'s DataFrame of `outcomes` (ImportError naming the
/// extra without pandas).
pub fn outcome_frame<'py>(py: Python<'py>, outcomes: &[Outcome]) -> PyResult<Bound<'py, PyAny>> {
    let columns = outcome_columns(py, outcomes)?;
    py.import("prt_energy.frame")?
        .getattr("summary_frame")?
        .call1((columns,))
}
