//! Conversions between Python objects and core values, in one place.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::error::input;

/// Any array-like as a C-contiguous float64 numpy array (lists, ints,
/// strided views are converted; what numpy cannot convert is an InputError).
pub fn f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if obj.is_none() {
        return Err(input(format!("{name}: None is not a number")));
    }
    let np = py.import("numpy")?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    // asarray keeps a scalar 0-d (ascontiguousarray would make it 1-d)
    let arr = np
        .getattr("asarray")?
        .call((obj,), Some(&kwargs))
        .map_err(|e| {
            input(format!(
                "{name}: cannot be read as an array of numbers ({})",
                e.value(py)
            ))
        })?;
    arr.cast_into::<PyArrayDyn<f64>>()
        .map_err(|e| input(format!("{name}: {e}")))
}

/// Points of shape (n, 2) or (n, 3) as [x, y, z] rows.
pub fn points(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let arr = f64_array(py, obj, "points")?;
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || !(shape[1] == 2 || shape[1] == 3) {
        return Err(input(format!(
            "points: shape {shape:?}, expected (n, 2) or (n, 3)"
        )));
    }
    let ro = arr.readonly();
    let flat = ro.as_slice().map_err(|e| input(format!("points: {e}")))?;
    let dim = shape[1];
    Ok(flat
        .chunks(dim)
        .map(|c| [c[0], c[1], if dim == 3 { c[2] } else { 0.0 }])
        .collect())
}

/// A Python object (dict, list, …) as JSON, through the json module, so the
/// core's serde types (and their messages on unknown keys) read it.
pub fn to_json(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    // numpy scalars (np.int64, np.float32) are not JSON: pass them as floats
    let kwargs = PyDict::new(py);
    kwargs.set_item("default", py.get_type::<pyo3::types::PyFloat>())?;
    kwargs.set_item("allow_nan", false)?;
    let text: String = py
        .import("json")?
        .getattr("dumps")?
        .call((obj,), Some(&kwargs))
        .map_err(|e| {
            input(format!(
                "{what}: holds a NaN or infinite number, or a value that is not JSON ({})",
                e.value(py)
            ))
        })?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| input(format!("{what}: {e}")))
}

/// A JSON value as a Python object (numbers, strings, None, lists, dicts).
pub fn from_json<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) if n.is_i64() => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_json(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, from_json(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// A summary as a dict of SI fields with `"error": None`.
pub fn summary_dict<'py>(
    py: Python<'py>,
    summary: &prt_core::Summary,
) -> PyResult<Bound<'py, PyDict>> {
    let value = serde_json::to_value(summary).map_err(|e| input(e.to_string()))?;
    let dict = from_json(py, &value)?.cast_into::<PyDict>()?;
    dict.set_item("error", py.None())?;
    Ok(dict)
}

/// A failed route: every summary key None but the id, and the error text.
pub fn failure_dict<'py>(
    py: Python<'py>,
    route_id: &str,
    error: &str,
) -> PyResult<Bound<'py, PyDict>> {
    // the keys of a summary, all None
    let dict = PyDict::new(py);
    let keys =
        serde_json::to_value(prt_core::Summary::default()).map_err(|e| input(e.to_string()))?;
    for key in keys.as_object().expect("a summary is an object").keys() {
        dict.set_item(key, py.None())?;
    }
    dict.set_item("route_id", route_id)?;
    dict.set_item("error", error)?;
    Ok(dict)
}

/// A trace as a dict of 1-D float64 arrays.
pub fn trace_dict<'py>(py: Python<'py>, trace: &prt_core::Trace) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let columns: [(&str, &Vec<f64>); 11] = [
        ("s_m", &trace.s_m),
        ("t_s", &trace.t_s),
        ("speed_mps", &trace.speed_mps),
        ("accel_mps2", &trace.accel_mps2),
        ("curvature_per_m", &trace.curvature_per_m),
        ("grade", &trace.grade),
        ("power_kinetic_w", &trace.power_kinetic_w),
        ("power_aero_w", &trace.power_aero_w),
        ("power_loss_w", &trace.power_loss_w),
        ("power_grade_w", &trace.power_grade_w),
        ("power_traction_w", &trace.power_traction_w),
    ];
    for (name, column) in columns {
        dict.set_item(name, PyArray1::from_slice(py, column))?;
    }
    Ok(dict)
}
