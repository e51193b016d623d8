//! Python bindings of prt-core: thin wrappers and conversions only. The
//! modules mirror the core's: `vehicle`, `loss_map`, `geometry` (Route),
//! `power` (evaluate, power_breakdown), `batch` (evaluate_many,
//! evaluate_file, synth_routes), `sizing` (size, size_file), `fleet` (Fleet,
//! for simulators that step pods); `convert` and
//! `error` hold the one place each for conversions and exceptions;
//! `interrupt` runs the long calls so that a signal stops them; `pickle`
//! holds the state each class pickles to; `frame` the columns of
//! ``as_frame=True``.

// no input may panic the interpreter: every fallible step is an error, and
// any that cannot fail says why beside an `#[allow]`
#![deny(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

use pyo3::prelude::*;

mod batch;
mod convert;
mod error;
mod fleet;
mod frame;
mod geometry;
mod interrupt;
mod loss_map;
mod pickle;
mod power;
mod sizing;
mod vehicle;

#[pymodule]
fn _prt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<vehicle::Vehicle>()?;
    m.add_class::<vehicle::Limits>()?;
    m.add_class::<loss_map::LossMap>()?;
    m.add_class::<geometry::Route>()?;
    m.add_class::<power::RouteResult>()?;
    m.add_class::<fleet::Fleet>()?;
    m.add_function(wrap_pyfunction!(power::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(power::power_breakdown, m)?)?;
    m.add_function(wrap_pyfunction!(batch::evaluate_many, m)?)?;
    m.add_function(wrap_pyfunction!(batch::evaluate_file, m)?)?;
    m.add_function(wrap_pyfunction!(batch::synth_routes, m)?)?;
    m.add_function(wrap_pyfunction!(sizing::size, m)?)?;
    m.add_function(wrap_pyfunction!(sizing::size_file, m)?)?;
    pickle::add_functions(m)?;
    m.add("PrtEnergyError", py.get_type::<error::PrtEnergyError>())?;
    error::declare_attributes(py)?;
    m.add("InputError", py.get_type::<error::InputError>())?;
    m.add("NetworkError", py.get_type::<error::NetworkError>())?;
    m.add(
        "OutsideLossMapError",
        py.get_type::<error::OutsideLossMapError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
