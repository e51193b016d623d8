//! `Vehicle` and `Limits`.

use prt_core::{Limits as CoreLimits, Vehicle as CoreVehicle, VehiclePatch};
use pyo3::prelude::*;

use crate::error::to_py;

/// The vehicle: mass, rotating masses, yaw inertia, aerodynamics (SI units).
///
/// ``Vehicle(mass_kg=1400)`` starts from the "eco-mobility" preset (the
/// paper's vehicle) and replaces the fields given; ``Vehicle.preset(name)``
/// is a shipped preset as it is.
#[pyclass(frozen, module = "prt_energy", name = "Vehicle")]
#[derive(Clone)]
pub struct Vehicle(pub CoreVehicle);

#[pymethods]
impl Vehicle {
    #[new]
    #[pyo3(signature = (*, mass_kg=None, rotating_mass_factor=None, yaw_inertia_kgm2=None, wheelbase_m=None,
                        frontal_area_m2=None, drag_coefficient=None, air_density_kgpm3=None, preset="eco-mobility"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = crate::convert::arg::or_none::mass_kg)] mass_kg: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::rotating_mass_factor)]
        rotating_mass_factor: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::yaw_inertia_kgm2)]
        yaw_inertia_kgm2: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::wheelbase_m)] wheelbase_m: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::frontal_area_m2)]
        frontal_area_m2: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::drag_coefficient)]
        drag_coefficient: Option<f64>,
        #[pyo3(from_py_with = crate::convert::arg::or_none::air_density_kgpm3)]
        air_density_kgpm3: Option<f64>,
        preset: &str,
    ) -> PyResult<Self> {
        let patch = VehiclePatch {
            mass_kg,
            rotating_mass_factor,
            yaw_inertia_kgm2,
            wheelbase_m,
            frontal_area_m2,
            drag_coefficient,
            air_density_kgpm3,
        };
        let base = CoreVehicle::preset(preset).map_err(to_py)?;
        Ok(Vehicle(base.patched(&patch).map_err(to_py)?))
    }

    /// A shipped preset by name ("eco-mobility").
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(Vehicle(CoreVehicle::preset(name).map_err(to_py)?))
    }

    /// m_p: the vehicle with its passengers, kg.
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.0.mass_kg
    }
    /// k_W: the rotating-mass factor.
    #[getter]
    fn rotating_mass_factor(&self) -> f64 {
        self.0.rotating_mass_factor
    }
    /// J_Y: the yaw moment of inertia, kg m².
    #[getter]
    fn yaw_inertia_kgm2(&self) -> f64 {
        self.0.yaw_inertia_kgm2
    }
    /// The axle spacing, m.
    #[getter]
    fn wheelbase_m(&self) -> f64 {
        self.0.wheelbase_m
    }
    /// S_0, m².
    #[getter]
    fn frontal_area_m2(&self) -> f64 {
        self.0.frontal_area_m2
    }
    /// c_x.
    #[getter]
    fn drag_coefficient(&self) -> f64 {
        self.0.drag_coefficient
    }
    /// ρ, kg/m³.
    #[getter]
    fn air_density_kgpm3(&self) -> f64 {
        self.0.air_density_kgpm3
    }

    fn __repr__(&self) -> String {
        let v = &self.0;
        format!(
            "Vehicle(mass_kg={}, rotating_mass_factor={}, yaw_inertia_kgm2={}, wheelbase_m={}, frontal_area_m2={}, \
             drag_coefficient={}, air_density_kgpm3={})",
            v.mass_kg,
            v.rotating_mass_factor,
            v.yaw_inertia_kgm2,
            v.wheelbase_m,
            v.frontal_area_m2,
            v.drag_coefficient,
            v.air_density_kgpm3
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
    }

    fn __hash__(&self) -> u64 {
        let v = &self.0;
        crate::pickle::content_hash(&crate::pickle::float_keys(&[
            v.mass_kg,
            v.rotating_mass_factor,
            v.yaw_inertia_kgm2,
            v.wheelbase_m,
            v.frontal_area_m2,
            v.drag_coefficient,
            v.air_density_kgpm3,
        ]))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        crate::pickle::vehicle_reduce(py, &self.0)
    }
}

/// The driving limits, m/s and m/s². The lateral limit is the paper's
/// 1.5 m/s²; acceleration and braking default to 1.0 m/s², a passenger-
/// comfort value (the paper does not print its own).
#[pyclass(frozen, module = "prt_energy", name = "Limits")]
#[derive(Clone)]
pub struct Limits(pub CoreLimits);

#[pymethods]
impl Limits {
    #[new]
    #[pyo3(signature = (*, max_speed_mps=10.0, max_lateral_accel_mps2=1.5, max_accel_mps2=1.0, max_decel_mps2=1.0))]
    fn new(
        #[pyo3(from_py_with = crate::convert::arg::max_speed_mps)] max_speed_mps: f64,
        #[pyo3(from_py_with = crate::convert::arg::max_lateral_accel_mps2)] max_lateral_accel_mps2: f64,
        #[pyo3(from_py_with = crate::convert::arg::max_accel_mps2)] max_accel_mps2: f64,
        #[pyo3(from_py_with = crate::convert::arg::max_decel_mps2)] max_decel_mps2: f64,
    ) -> PyResult<Self> {
        let limits = CoreLimits {
            max_speed_mps,
            max_lateral_accel_mps2,
            max_accel_mps2,
            max_decel_mps2,
        };
        limits.validate().map_err(to_py)?;
        Ok(Limits(limits))
    }

    #[getter]
    fn max_speed_mps(&self) -> f64 {
        self.0.max_speed_mps
    }
    #[getter]
    fn max_lateral_accel_mps2(&self) -> f64 {
        self.0.max_lateral_accel_mps2
    }
    #[getter]
    fn max_accel_mps2(&self) -> f64 {
        self.0.max_accel_mps2
    }
    #[getter]
    fn max_decel_mps2(&self) -> f64 {
        self.0.max_decel_mps2
    }

    fn __repr__(&self) -> String {
        let l = &self.0;
        format!(
            "Limits(max_speed_mps={}, max_lateral_accel_mps2={}, max_accel_mps2={}, max_decel_mps2={})",
            l.max_speed_mps, l.max_lateral_accel_mps2, l.max_accel_mps2, l.max_decel_mps2
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
    }

    fn __hash__(&self) -> u64 {
        let l = &self.0;
        crate::pickle::content_hash(&crate::pickle::float_keys(&[
            l.max_speed_mps,
            l.max_lateral_accel_mps2,
            l.max_accel_mps2,
            l.max_decel_mps2,
        ]))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        crate::pickle::limits_reduce(py, &self.0)
    }
}
