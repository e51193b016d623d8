//! `Fleet`: pods that a simulator steps, as prt-core's `Fleet` holds them,
//! with scalars or numpy arrays over the pods in and out.

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use prt_core::fleet::{Column, Fleet as CoreFleet};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::f64_array;
use crate::error::{argument_input, to_py};
use crate::geometry::Route;
use crate::loss_map::LossMap;
use crate::power::checked_settings;
use crate::vehicle::{Limits, Vehicle};

/// The powers a step returns, by the names a trace's powers have.
const POWERS: [Column; 5] = [
    Column::PowerKineticW,
    Column::PowerAeroW,
    Column::PowerLossW,
    Column::PowerGradeW,
    Column::PowerTractionW,
];

/// Pods on the given routes, moved by a simulator (``advance``) or by the
/// library (``step``); each step's power is split as ``evaluate`` splits a
/// segment's, and each pod's energies, time and distance add up. Arguments
/// over the pods are a number (for every pod) or an array of one value per
/// pod. A step that fails (a position going back or past the end, a speed
/// or curvature outside the loss map) raises and moves no pod.
#[pyclass(module = "prt_energy", name = "Fleet")]
pub struct Fleet(CoreFleet);

/// An argument over the pods as the core takes it: one value for all, or
/// one per pod.
fn per_pod(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str, pods: usize) -> PyResult<Vec<f64>> {
    let array = f64_array(py, obj, name)?;
    let values: Vec<f64> = array.readonly().as_array().iter().copied().collect();
    match array.ndim() {
        0 => Ok(values),
        1 if values.len() == pods => Ok(values),
        1 => Err(argument_input(
            name,
            format!("{name}: {} values for {pods} pods", values.len()),
        )),
        d => Err(argument_input(
            name,
            format!("{name}: a {d}-dimensional array; give a number or one value per pod"),
        )),
    }
}

impl Fleet {
    fn column<'py>(&self, py: Python<'py>, column: Column) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.0.len()];
        self.0.column(column, &mut out).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// A per-pod query of the core at positions `s_m` (one per pod, or one
    /// for all), as an array over the pods.
    fn at_positions<'py>(
        &self,
        py: Python<'py>,
        s_m: &Bound<'py, PyAny>,
        query: fn(&CoreFleet, &[f64], &mut [f64]) -> prt_core::Result<()>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = per_pod(py, s_m, "s_m", self.0.len())?;
        let mut out = vec![0.0; self.0.len()];
        query(&self.0, &s, &mut out).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, out))
    }

    fn powers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for column in POWERS {
            dict.set_item(column.name(), self.column(py, column)?)?;
        }
        Ok(dict)
    }
}

#[pymethods]
impl Fleet {
    #[new]
    #[pyo3(signature = (routes, *, vehicle=None, loss_map=None, limits=None, headwind_mps=0.0, step_m=0.1))]
    fn new(
        py: Python<'_>,
        routes: Vec<PyRef<'_, Route>>,
        vehicle: Option<&Vehicle>,
        loss_map: Option<&LossMap>,
        limits: Option<&Limits>,
        #[pyo3(from_py_with = crate::convert::arg::headwind_mps)] headwind_mps: f64,
        #[pyo3(from_py_with = crate::convert::arg::step_m)] step_m: f64,
    ) -> PyResult<Self> {
        let settings = checked_settings(py, vehicle, loss_map, limits, headwind_mps, step_m, None)?;
        let routes = routes.iter().map(|r| r.0.clone()).collect();
        CoreFleet::new(settings, routes).map(Fleet).map_err(to_py)
    }

    /// A pod at the start of the route ``route_id``, at rest; its index.
    fn add(&mut self, py: Python<'_>, route_id: &str) -> PyResult<usize> {
        let fleet = &mut self.0;
        py.detach(|| fleet.add(route_id)).map_err(to_py)
    }

    /// The simulator moved the pods: over ``dt_s`` each went to ``s_m`` and
    /// now goes at ``speed_mps``. Returns the step's powers, a dict of
    /// arrays (power_kinetic_w, power_aero_w, power_loss_w, power_grade_w,
    /// power_traction_w), one value per pod.
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        dt_s: &Bound<'py, PyAny>,
        s_m: &Bound<'py, PyAny>,
        speed_mps: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.0.len();
        let (dt, s, v) = (
            per_pod(py, dt_s, "dt_s", n)?,
            per_pod(py, s_m, "s_m", n)?,
            per_pod(py, speed_mps, "speed_mps", n)?,
        );
        let fleet = &mut self.0;
        py.detach(|| fleet.advance(&dt, &s, &v)).map_err(to_py)?;
        self.powers(py)
    }

    /// The library moves the pods: ``accel_mps2`` for ``dt_s``, each
    /// stopping at standstill and at its track's end. Returns the step's
    /// powers as ``advance`` does.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        dt_s: &Bound<'py, PyAny>,
        accel_mps2: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.0.len();
        let (dt, a) = (
            per_pod(py, dt_s, "dt_s", n)?,
            per_pod(py, accel_mps2, "accel_mps2", n)?,
        );
        let fleet = &mut self.0;
        py.detach(|| fleet.step(&dt, &a)).map_err(to_py)?;
        self.powers(py)
    }

    /// The speed limit at ``s_m`` (one value per pod, or one for all), m/s.
    fn speed_limit_mps<'py>(
        &self,
        py: Python<'py>,
        s_m: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.at_positions(py, s_m, CoreFleet::speed_limits_mps)
    }

    /// The minimum-time profile's speed at ``s_m`` (one value per pod, or
    /// one for all), m/s.
    fn minimum_time_speed_mps<'py>(
        &self,
        py: Python<'py>,
        s_m: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.at_positions(py, s_m, CoreFleet::minimum_time_speeds_mps)
    }

    fn __len__(&self) -> usize {
        self.0.len()
    }

    /// Each pod's position along its track, m.
    #[getter]
    fn s_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::PositionM)
    }

    #[getter]
    fn speed_mps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::SpeedMps)
    }

    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::TimeS)
    }

    #[getter]
    fn distance_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::DistanceM)
    }

    #[getter]
    fn energy_net_j<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::EnergyNetJ)
    }

    #[getter]
    fn energy_motoring_j<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::EnergyMotoringJ)
    }

    #[getter]
    fn energy_braking_j<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.column(py, Column::EnergyBrakingJ)
    }

    /// Every accumulated figure by name (s_m, speed_mps, time_s,
    /// distance_m, energy_*_j, and the last step's power_*_w), one array each.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for column in Column::ALL {
            dict.set_item(column.name(), self.column(py, column)?)?;
        }
        Ok(dict)
    }
}
