//! Python exceptions, and the one place core errors become them.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    prt_energy,
    PrtEnergyError,
    PyValueError,
    "Base of every prt_energy error (a ValueError)."
);
create_exception!(
    prt_energy,
    InputError,
    PrtEnergyError,
    "Bad input: a route, element, waypoint, limit, vehicle field, loss-map file or array. \
     The message names the route, the field and the value."
);
create_exception!(
    prt_energy,
    OutsideLossMapError,
    PrtEnergyError,
    "A speed or a curvature outside the loss map (radius below its smallest, speed above its largest)."
);

/// The Python exception for a core error, with the CLI's message.
pub fn to_py(err: prt_core::Error) -> PyErr {
    use prt_core::ErrorKind as E;
    let msg = err.to_string();
    match err.kind() {
        E::CurvatureOutsideLossMap { .. }
        | E::SpeedOutsideLossMap { .. }
        | E::StateOutsideLossMap { .. } => OutsideLossMapError::new_err(msg),
        _ => InputError::new_err(msg),
    }
}

/// An input error with a message of our own.
pub fn input(msg: impl Into<String>) -> PyErr {
    InputError::new_err(msg.into())
}
