//! `evaluate`, its `Result`, and `power_breakdown` for simulators.

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use prt_core::{Evaluation, Settings, SettingsOverrides, VehicleState};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{driving_arg, f64_array, speed_trace_arg, trace_dict};
use crate::error::{input, to_py};
use crate::frame::summary_dict;
use crate::geometry::Route;
use crate::loss_map::LossMap;
use crate::vehicle::{Limits, Vehicle};

/// The settings from the optional Python arguments over the defaults (the
/// paper's vehicle and map, default limits), checked once for the whole call.
pub fn checked_settings(
    py: Python<'_>,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
    limits: Option<&Limits>,
    headwind_mps: f64,
    step_m: f64,
    driving: Option<&Bound<'_, PyAny>>,
) -> PyResult<Settings> {
    let (driving_mode, driving) = driving_arg(py, driving)?;
    Settings::default()
        .with_overrides(SettingsOverrides {
            vehicle: vehicle.map(|v| v.0),
            loss_map: loss_map.map(|m| m.0.clone()),
            limits: limits.map(|l| l.0),
            headwind_mps: Some(headwind_mps),
            step_m: Some(step_m),
            driving_mode,
            driving,
        })
        .map_err(to_py)
}

/// One route's result: ``summary`` (a dict of SI figures) and ``trace``
/// (a dict of per-sample numpy arrays, or None when not asked for).
#[pyclass(frozen, module = "prt_energy", name = "Result")]
pub struct RouteResult(pub Evaluation, std::sync::OnceLock<Py<PyDict>>);

#[pymethods]
impl RouteResult {
    /// route_id, length_m, time_s, mean_speed_mps, max_speed_mps,
    /// max_lateral_accel_mps2, energy_net_j, energy_motoring_j,
    /// energy_braking_j, energy_aero_j, energy_loss_j, energy_grade_j,
    /// peak_power_w, mean_power_w, peak_factor, … and error (None).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        summary_dict(py, &self.0)
    }

    /// s_m, t_s, speed_mps, accel_mps2, curvature_per_m, grade and the
    /// powers power_kinetic_w, power_aero_w, power_loss_w, power_grade_w,
    /// power_traction_w (each held from its sample to the next); None if
    /// evaluated with ``trace=False``.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(t) = self.0.trace.as_ref() else {
            return Ok(None);
        };
        // built once: the arrays are copied out of the core on first access only
        if self.1.get().is_none() {
            let dict = trace_dict(py, t)?.unbind();
            let _ = self.1.set(dict);
        }
        Ok(self.1.get().map(|d| d.bind(py).clone()))
    }

    /// A matplotlib Figure of the trace: ``kind`` is speed, power,
    /// traction, curvature or grade (``prt_energy.plot.plot_result``; needs
    /// matplotlib: ``pip install prt-energy[plot]``).
    #[pyo3(signature = (kind="speed"))]
    fn plot<'py>(slf: &Bound<'py, Self>, kind: &str) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        py.import("prt_energy.plot")?
            .getattr("plot_result")?
            .call1((slf, kind))
    }

    fn __repr__(&self) -> String {
        let s = &self.0.summary;
        format!(
            "Result({:?}: {:.1} m in {:.1} s, {:.1} kJ, peak {:.2} kW)",
            s.route_id,
            s.length_m,
            s.time_s,
            s.energy_net_j / 1e3,
            s.peak_power_w / 1e3
        )
    }
}

/// Drives a route and splits its traction power into kinetic, aerodynamic,
/// loss-map and grade parts (eq. 5–8). By default it is driven by the
/// minimum-time profile; ``speed_trace`` (a dict of ``t_s`` or ``s_m``, and
/// ``speed_mps``, numpy arrays or sequences) drives it as given, and
/// ``driving`` (a mode's name, or a dict of ``mode`` and its parameters as
/// the input file's ``"driving"``) chooses another mode.
#[pyfunction]
#[pyo3(signature = (route, vehicle=None, loss_map=None, limits=None, headwind_mps=0.0, step_m=0.1, trace=true, *, speed_trace=None, driving=None))]
#[allow(clippy::too_many_arguments)] // the Python keywords
pub fn evaluate(
    py: Python<'_>,
    route: &Route,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
    limits: Option<&Limits>,
    #[pyo3(from_py_with = crate::convert::arg::headwind_mps)] headwind_mps: f64,
    #[pyo3(from_py_with = crate::convert::arg::step_m)] step_m: f64,
    trace: bool,
    speed_trace: Option<&Bound<'_, PyAny>>,
    driving: Option<&Bound<'_, PyAny>>,
) -> PyResult<RouteResult> {
    let s = checked_settings(py, vehicle, loss_map, limits, headwind_mps, step_m, driving)?;
    let r = match speed_trace.filter(|t| !t.is_none()) {
        Some(t) => {
            let trace = speed_trace_arg(py, t)?;
            trace.validate(&route.0.id).map_err(to_py)?;
            let mut r = route.0.clone();
            r.driving.speed_trace = Some(trace);
            std::borrow::Cow::Owned(r)
        }
        None => std::borrow::Cow::Borrowed(&route.0),
    };
    let eval = py
        .detach(|| prt_core::evaluate_as_given(&r, &s, trace))
        .map_err(to_py)?;
    Ok(RouteResult(eval, std::sync::OnceLock::new()))
}

/// The power breakdown of vehicle states, for simulators that move vehicles
/// themselves. Each argument is a number or a 1-D array of real numbers
/// (float or integer: complex, masked, boolean, text and object arrays are
/// refused); arrays must have equal lengths, numbers apply to every
/// element. Returns a dict of power_kinetic_w, power_aero_w, power_loss_w,
/// power_grade_w, power_traction_w: floats if every argument was a number,
/// else arrays. A state must be plausible: speed at most 100 m/s (and
/// inside the loss map), magnitudes of acceleration at most 100 m/s²,
/// grade 1 (1000 ‰), head wind 100 m/s, curvature 10 1/m, its rate
/// 1000 1/(m s); a state outside them, or whose breakdown is not finite,
/// is an error naming the field (and, for arrays, the element).
#[pyfunction]
#[pyo3(signature = (speed_mps, accel_mps2, curvature_per_m, curvature_rate_per_m_s=None, grade=None, headwind_mps=None, *, vehicle=None, loss_map=None))]
#[allow(clippy::too_many_arguments)]
pub fn power_breakdown<'py>(
    py: Python<'py>,
    speed_mps: &Bound<'py, PyAny>,
    accel_mps2: &Bound<'py, PyAny>,
    curvature_per_m: &Bound<'py, PyAny>,
    curvature_rate_per_m_s: Option<&Bound<'py, PyAny>>,
    grade: Option<&Bound<'py, PyAny>>,
    headwind_mps: Option<&Bound<'py, PyAny>>,
    vehicle: Option<&Vehicle>,
    loss_map: Option<&LossMap>,
) -> PyResult<Bound<'py, PyDict>> {
    let zero = 0.0f64.into_pyobject(py)?.into_any();
    let args: [(&str, &Bound<'py, PyAny>); 6] = [
        ("speed_mps", speed_mps),
        ("accel_mps2", accel_mps2),
        ("curvature_per_m", curvature_per_m),
        (
            "curvature_rate_per_m_s",
            curvature_rate_per_m_s.unwrap_or(&zero),
        ),
        ("grade", grade.unwrap_or(&zero)),
        ("headwind_mps", headwind_mps.unwrap_or(&zero)),
    ];
    let mut columns: Vec<Vec<f64>> = Vec::with_capacity(6);
    let mut len: Option<usize> = None;
    let mut any_array = false;
    for (name, obj) in args {
        let arr = f64_array(py, obj, name)?;
        match arr.ndim() {
            0 => columns.push(vec![
                arr.readonly()
                    .as_array()
                    .iter()
                    .copied()
                    .next()
                    .unwrap_or(f64::NAN),
            ]),
            1 => {
                any_array = true;
                let n = arr.len();
                if let Some(m) = len
                    && m != n
                {
                    return Err(input(format!(
                        "{name}: {n} values, but an earlier argument has {m}"
                    )));
                }
                len = Some(n);
                columns.push(
                    arr.readonly()
                        .as_slice()
                        .map_err(|e| input(format!("{name}: {e}")))?
                        .to_vec(),
                );
            }
            d => {
                return Err(input(format!(
                    "{name}: a {d}-D array; give a number or a 1-D array"
                )));
            }
        }
    }
    let n = len.unwrap_or(1);
    let veh = vehicle.map_or_else(prt_core::Vehicle::eco_mobility, |v| v.0);
    let map = loss_map.map_or_else(prt_core::LossMap::eco_mobility, |m| m.0.clone());
    let at = |c: &Vec<f64>, i: usize| if c.len() == 1 { c[0] } else { c[i] };
    let out = py
        .detach(|| {
            let mut out = [(); 5].map(|_| Vec::with_capacity(n));
            for i in 0..n {
                let state = VehicleState {
                    speed_mps: at(&columns[0], i),
                    accel_mps2: at(&columns[1], i),
                    curvature_per_m: at(&columns[2], i),
                    curvature_rate_per_m_s: at(&columns[3], i),
                    grade: at(&columns[4], i),
                    headwind_mps: at(&columns[5], i),
                };
                let p = prt_core::power_breakdown(&veh, &map, &state).map_err(|e| (i, e))?;
                for (k, x) in [
                    p.power_kinetic_w,
                    p.power_aero_w,
                    p.power_loss_w,
                    p.power_grade_w,
                    p.power_traction_w,
                ]
                .into_iter()
                .enumerate()
                {
                    out[k].push(x);
                }
            }
            Ok(out)
        })
        .map_err(|(i, e): (usize, prt_core::Error)| {
            if any_array {
                crate::error::to_py_at(e, i)
            } else {
                to_py(e)
            }
        })?;
    let dict = PyDict::new(py);
    let names = [
        "power_kinetic_w",
        "power_aero_w",
        "power_loss_w",
        "power_grade_w",
        "power_traction_w",
    ];
    for (name, col) in names.into_iter().zip(out) {
        if any_array {
            dict.set_item(name, PyArray1::from_vec(py, col))?;
        } else {
            dict.set_item(name, col[0])?;
        }
    }
    Ok(dict)
}
