//! `LossMap`.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use prt_core::{LossMap as CoreLossMap, OutOfRange};
use pyo3::prelude::*;

use crate::error::to_py;

/// The map of additional power loss P_D(v, R) (the paper's Tables 1 and 2),
/// looked up bilinearly in speed and curvature. Outside it a lookup is an
/// OutsideLossMapError unless ``extrapolate=True``.
#[pyclass(frozen, module = "prt_energy", name = "LossMap")]
#[derive(Clone)]
pub struct LossMap(pub CoreLossMap);

fn policy(extrapolate: bool) -> OutOfRange {
    if extrapolate {
        OutOfRange::Extrapolate
    } else {
        OutOfRange::Error
    }
}

#[pymethods]
impl LossMap {
    /// A shipped map by name ("eco-mobility").
    #[staticmethod]
    #[pyo3(signature = (name, *, extrapolate=false))]
    fn preset(name: &str, extrapolate: bool) -> PyResult<Self> {
        Ok(LossMap(
            CoreLossMap::preset(name)
                .map_err(to_py)?
                .with_out_of_range(policy(extrapolate)),
        ))
    }

    /// A map from a CSV file: header ``speed_mps,inf,150,...`` (radii in m,
    /// ``inf`` the straight), rows of speed in m/s and losses in W, ``-`` for
    /// cells not simulated.
    #[staticmethod]
    #[pyo3(signature = (path, *, extrapolate=false))]
    fn from_csv(path: std::path::PathBuf, extrapolate: bool) -> PyResult<Self> {
        Ok(LossMap(
            CoreLossMap::from_csv_path(path)
                .map_err(to_py)?
                .with_out_of_range(policy(extrapolate)),
        ))
    }

    /// The speed axis, m/s (0 first: the implied row of zeros).
    #[getter]
    fn speeds_mps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.speeds_mps())
    }

    /// The curvature axis, 1/m (0 first: the straight).
    #[getter]
    fn curvatures_per_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.0.curvatures_per_m())
    }

    /// Which cells of the table the source gave, a bool array indexed
    /// ``[speed index, curvature index]`` like the two axes: False where a
    /// ``-`` cell was filled by the map's rule (the implied row of zeros at
    /// 0 m/s counts as given).
    #[getter]
    fn given<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let (rows, cols) = (self.0.speeds_mps().len(), self.0.curvatures_per_m().len());
        let flat: Vec<bool> = (0..rows)
            .flat_map(|i| (0..cols).map(move |j| self.0.cell_given(i, j)))
            .collect();
        PyArray1::from_vec(py, flat).reshape([rows, cols])
    }

    #[getter]
    fn max_speed_mps(&self) -> f64 {
        self.0.max_speed_mps()
    }

    #[getter]
    fn min_radius_m(&self) -> f64 {
        self.0.min_radius_m()
    }

    /// The additional power loss in W at a speed (m/s) and a curvature (1/m, either sign).
    fn power_loss_w(
        &self,
        #[pyo3(from_py_with = crate::convert::arg::speed_mps)] speed_mps: f64,
        #[pyo3(from_py_with = crate::convert::arg::curvature_per_m)] curvature_per_m: f64,
    ) -> PyResult<f64> {
        self.0
            .checked_loss_w(speed_mps, curvature_per_m)
            .map_err(|outside| to_py(outside.into()))
    }

    fn __repr__(&self) -> String {
        format!(
            "LossMap({:?}, speeds up to {} m/s, radii down to {} m)",
            self.0.name(),
            self.0.max_speed_mps(),
            self.0.min_radius_m()
        )
    }

    /// Equal when the grid, the given cells, the name and the policy
    /// outside the map are.
    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
    }

    /// The name's and the axes' hash (equal maps hash alike).
    fn __hash__(&self) -> u64 {
        let keys = crate::pickle::float_keys(self.0.speeds_mps());
        crate::pickle::content_hash(&(self.0.name(), keys))
    }

    /// Pickles the grid itself, so the copy needs no file (see the
    /// `pickle` module).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        crate::pickle::loss_map_reduce(py, &self.0)
    }
}
