//! Conversions between Python objects and core values, in one place.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyComplex, PyDict, PyFloat, PyInt, PyList};

use crate::error::{argument_input, input};

/// Any array-like of real numbers as a C-contiguous float64 numpy array:
/// float and integer arrays, lists, numbers and strided views are
/// converted. Refused, as an InputError naming the argument, are what
/// would lose information or give numbers that were never numbers: complex
/// values (even with a zero imaginary part: give `.real`), masked arrays
/// (whose mask would be dropped: fill or compress them), booleans, text,
/// dates and times, and object arrays (a list holding None or Python
/// objects numpy does not make numbers of), and what numpy cannot read.
pub fn f64_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if obj.is_none() {
        return Err(argument_input(
            name,
            format!("{name}: None is not a number"),
        ));
    }
    let np = py.import("numpy")?;
    if obj.is_instance(&np.getattr("ma")?.getattr("MaskedArray")?)? {
        return Err(argument_input(
            name,
            format!(
                "{name}: a masked array, whose mask would be lost; give its values \
             (numpy.ma.filled, or .compressed() to drop the masked ones)"
            ),
        ));
    }
    let cannot_read = |e: PyErr| {
        argument_input(
            name,
            format!(
                "{name}: cannot be read as an array of numbers ({})",
                e.value(py)
            ),
        )
    };
    // first as numpy sees it, to refuse what is not real numbers by its kind
    let seen = np.getattr("asarray")?.call1((obj,)).map_err(cannot_read)?;
    let dtype = seen.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let refused = match kind.as_str() {
        "f" | "i" | "u" => None,
        "c" => Some("complex numbers; give the real part (.real) if that is what is meant"),
        "b" => Some("booleans, not numbers"),
        "U" | "S" => Some("text, not numbers"),
        "M" | "m" => Some("dates or times, not numbers"),
        "O" => {
            Some("Python objects that are not all numbers (None, or values numpy does not convert)")
        }
        _ => Some("not numbers"),
    };
    if let Some(what) = refused {
        return Err(argument_input(
            name,
            format!(
                "{name}: cannot be read as an array of numbers: it holds {what} (dtype {})",
                dtype.str()?
            ),
        ));
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    // asarray keeps a scalar 0-d (ascontiguousarray would make it 1-d)
    let arr = np
        .getattr("asarray")?
        .call((seen,), Some(&kwargs))
        .map_err(cannot_read)?;
    arr.cast_into::<PyArrayDyn<f64>>()
        .map_err(|e| argument_input(name, format!("{name}: {e}")))
}

/// A number argument: a Python or numpy real number (or what `float()`
/// reads, as a Decimal). Refused, as an InputError naming the argument,
/// is what `float()` would silently change: a complex value (its imaginary
/// part dropped), a masked value, and a boolean; what is not a number at
/// all is a TypeError, as for any float argument.
pub fn real(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if let Ok(x) = obj.cast::<PyFloat>() {
        return Ok(x.value()); // a float, np.float64 among them
    }
    let refused = |what: &str| {
        Err(argument_input(
            name,
            format!(
                "{name}: {} is {what}, not a real number",
                obj.repr()
                    .map_or_else(|_| "the value".to_owned(), |r| r.to_string())
            ),
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return refused("a boolean");
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract();
    }
    if obj.is_instance_of::<PyComplex>() {
        return refused("complex");
    }
    let np = obj.py().import("numpy")?;
    if obj.is_instance(&np.getattr("ma")?.getattr("MaskedArray")?)? {
        return refused("a masked value");
    }
    if obj.is_instance(&np.getattr("generic")?)? || obj.is_instance(&np.getattr("ndarray")?)? {
        let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
        match kind.as_str() {
            "f" | "i" | "u" => {}
            "c" => return refused("complex"),
            "b" => return refused("a boolean"),
            _ => return refused("not a number"),
        }
    }
    obj.extract()
}

/// [`real`], or None.
pub fn real_or_none(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Option<f64>> {
    if obj.is_none() {
        Ok(None)
    } else {
        real(obj, name).map(Some)
    }
}

/// The `from_py_with` of each number argument, by its name (so that the
/// error names it): `arg::step_m`, and `arg::or_none::step_m` for one that
/// may be None.
pub mod arg {
    macro_rules! by_name {
        ($convert:path => $ty:ty; $($name:ident),* $(,)?) => {
            $(
                pub fn $name(obj: &pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<$ty> {
                    $convert(obj, stringify!($name))
                }
            )*
        };
    }

    by_name!(super::real => f64;
        headwind_mps, step_m, min_length_m, max_length_m, max_speed_mps,
        max_lateral_accel_mps2, max_accel_mps2, max_decel_mps2, speed_mps, curvature_per_m,
    );

    pub mod or_none {
        by_name!(super::super::real_or_none => Option<f64>;
            headwind_mps, step_m, max_speed_mps, mass_kg, rotating_mass_factor,
            yaw_inertia_kgm2, wheelbase_m, frontal_area_m2, drag_coefficient, air_density_kgpm3,
        );
    }
}

/// Points of shape (n, 2) or (n, 3) as [x, y, z] rows.
pub fn points(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let arr = f64_array(py, obj, "points")?;
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || !(shape[1] == 2 || shape[1] == 3) {
        return Err(argument_input(
            "points",
            format!("points: shape {shape:?}, expected (n, 2) or (n, 3)"),
        ));
    }
    let ro = arr.readonly();
    let flat = ro
        .as_slice()
        .map_err(|e| argument_input("points", format!("points: {e}")))?;
    let dim = shape[1];
    Ok(flat
        .chunks(dim)
        .map(|c| [c[0], c[1], if dim == 3 { c[2] } else { 0.0 }])
        .collect())
}

/// What `json.dumps` makes of a value that is not JSON: a numpy number
/// (np.int64, np.float32, np.bool_, a 0-d array of one) as the Python
/// number it is, any other object through `float()` as before (Decimal,
/// Fraction); a complex or masked value is refused, as a TypeError the
/// caller turns into an InputError.
#[pyfunction]
fn json_default<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let type_name = || {
        obj.get_type()
            .name()
            .map_or_else(|_| "value".to_owned(), |n| n.to_string())
    };
    if obj.is_instance(&np.getattr("ma")?.getattr("MaskedArray")?)? {
        return Err(PyTypeError::new_err(format!(
            "a masked value ({}) is not a number",
            type_name()
        )));
    }
    let numpy_value = obj.is_instance(&np.getattr("generic")?)?
        || (obj.is_instance(&np.getattr("ndarray")?)?
            && obj.getattr("ndim")?.extract::<usize>()? == 0);
    if numpy_value {
        let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
        let builtins = py.import("builtins")?;
        return match kind.as_str() {
            "b" => builtins.getattr("bool")?.call1((obj,)),
            "i" | "u" => builtins.getattr("int")?.call1((obj,)),
            "f" => builtins.getattr("float")?.call1((obj,)),
            _ => Err(PyTypeError::new_err(format!(
                "a {} is not a real number",
                type_name()
            ))),
        };
    }
    if obj.is_instance_of::<pyo3::types::PyComplex>() {
        return Err(PyTypeError::new_err("a complex is not a real number"));
    }
    py.get_type::<pyo3::types::PyFloat>().call1((obj,))
}

/// A Python object (dict, list, …) as JSON, through the json module, so the
/// core's serde types (and their messages on unknown keys) read it.
pub fn to_json(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    // numpy scalars (np.int64, np.float32) are not JSON: pass them as numbers
    let kwargs = PyDict::new(py);
    kwargs.set_item("default", wrap_pyfunction!(json_default, py)?)?;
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

/// The `driving=` argument: a mode's name, or a dict of a mode and its
/// parameters as the input's `"driving"` object has them.
pub fn driving_arg(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<(
    Option<prt_core::driving::Mode>,
    Option<prt_core::driving::DrivingSpec>,
)> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok((None, None));
    };
    if let Ok(name) = obj.extract::<String>() {
        let mode = prt_core::driving::Mode::from_name(&name).map_err(crate::error::to_py)?;
        return Ok((Some(mode), None));
    }
    let value = to_json(py, obj, "driving")?;
    let spec = serde_json::from_value(value)
        .map_err(|e| argument_input("driving", format!("driving: {e}")))?;
    Ok((None, Some(spec)))
}

/// The `speed_trace=` argument: a dict of ``t_s`` (or ``s_m``) and
/// ``speed_mps``, each an array or sequence of numbers.
pub fn speed_trace_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<prt_core::SpeedTrace> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        argument_input(
            "speed_trace",
            "speed_trace: expected a dict of t_s (or s_m) and speed_mps arrays",
        )
    })?;
    let keys: Vec<String> = dict
        .keys()
        .iter()
        .map(|k| k.str().map(|s| s.to_string()))
        .collect::<PyResult<_>>()?;
    let axis = prt_core::speed_trace::axis_of_keys(keys.iter().map(String::as_str))
        .map_err(|problem| argument_input("speed_trace", format!("speed_trace: {problem}")))?;
    let column = |key: &str| -> PyResult<Vec<f64>> {
        let Some(item) = dict.get_item(key)? else {
            return Err(argument_input(
                "speed_trace",
                format!("speed_trace: {key} is missing"),
            ));
        };
        let array = f64_array(py, &item, key)?;
        let values = array.readonly();
        Ok(values.as_array().iter().copied().collect())
    };
    let speed_mps = column("speed_mps")?;
    Ok(prt_core::SpeedTrace::from_columns(
        axis,
        column(axis)?,
        speed_mps,
    ))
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
    // a driving's own columns, in SI like the rest
    for column in &trace.extra {
        dict.set_item(column.name, PyArray1::from_slice(py, &column.values))?;
    }
    Ok(dict)
}
