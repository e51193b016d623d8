//! Python exceptions, and the one place core errors become them.
//!
//! Every exception carries the core error's data as attributes, so that a
//! caller can act on it without parsing the message: `route_id`, `field`,
//! `value`, `s_m` (None where they do not apply) and `kind`, the name of
//! the core's error kind (`"NoPath"`, `"CurvatureOutsideLossMap"`, ...).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    prt_energy,
    PrtEnergyError,
    PyValueError,
    "Base of every prt_energy error (a ValueError). Its attributes route_id, field, value \
     and s_m name what the message names, or are None; kind names the error."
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
    NetworkError,
    InputError,
    "A network that cannot give a route: an unknown node, link or station, links that do \
     not meet, or no path between two stations."
);
create_exception!(
    prt_energy,
    OutsideLossMapError,
    PrtEnergyError,
    "A speed or a curvature outside the loss map (radius below its smallest, speed above its largest)."
);

/// The attributes of [`Attrs`], None on the base class, so that every
/// prt_energy exception has them, however it was raised.
pub fn declare_attributes(py: Python<'_>) -> PyResult<()> {
    let base = py.get_type::<PrtEnergyError>();
    for name in ["kind", "route_id", "field", "value", "s_m"] {
        base.setattr(name, py.None())?;
    }
    Ok(())
}

/// The attributes every prt_energy exception carries.
#[derive(Default)]
struct Attrs<'a> {
    kind: &'a str,
    route_id: Option<&'a str>,
    field: Option<&'a str>,
    value: Option<f64>,
    s_m: Option<f64>,
}

fn with_attrs(err: PyErr, attrs: &Attrs<'_>) -> PyErr {
    Python::attach(|py| {
        let value = err.value(py);
        // setting attributes on a fresh exception instance cannot fail short
        // of memory exhaustion, and then the message alone still goes out
        let _ = value.setattr("kind", attrs.kind);
        let _ = value.setattr("route_id", attrs.route_id);
        let _ = value.setattr("field", attrs.field);
        let _ = value.setattr("value", attrs.value);
        let _ = value.setattr("s_m", attrs.s_m);
    });
    err
}

/// The Python exception for a core error, with the CLI's message.
pub fn to_py(err: prt_core::Error) -> PyErr {
    let msg = err.to_string();
    exception(&err, msg)
}

/// [`to_py`] for the value at `index` of a vectorised call, which the
/// message names first.
pub fn to_py_at(err: prt_core::Error, index: usize) -> PyErr {
    let msg = format!("element {index}: {err}");
    exception(&err, msg)
}

fn exception(err: &prt_core::Error, msg: String) -> PyErr {
    let attrs = Attrs {
        kind: err.kind_name(),
        route_id: err.route_id(),
        field: err.field(),
        value: err.value(),
        s_m: err.s_m(),
    };
    let py_err = if err.is_outside_loss_map() {
        OutsideLossMapError::new_err(msg)
    } else if err.is_network() {
        NetworkError::new_err(msg)
    } else {
        InputError::new_err(msg)
    };
    with_attrs(py_err, &attrs)
}

/// An input error found by the bindings (an array of the wrong shape, a
/// dict that is not a route), with a message of our own.
pub fn input(msg: impl Into<String>) -> PyErr {
    with_attrs(
        InputError::new_err(msg.into()),
        &Attrs {
            kind: "InvalidArgument",
            ..Attrs::default()
        },
    )
}

/// [`input`] about one argument of the call, which `field` names.
pub fn argument_input(field: &str, msg: impl Into<String>) -> PyErr {
    with_attrs(
        InputError::new_err(msg.into()),
        &Attrs {
            kind: "InvalidArgument",
            field: Some(field),
            ..Attrs::default()
        },
    )
}

/// [`input`] about one route.
pub fn route_input(route_id: &str, msg: impl Into<String>) -> PyErr {
    with_attrs(
        InputError::new_err(msg.into()),
        &Attrs {
            kind: "InvalidArgument",
            route_id: Some(route_id),
            ..Attrs::default()
        },
    )
}
