//! numpy arrays ↔ nalgebra matrices, JSON ↔ Python objects, keyword arguments ↔ `--set`
//! pairs, and the errors of the Rust crates as Python exceptions.

use bdris_system::{C64, CMat, CVec};
use numpy::ndarray::{Array1, Array2};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};

/// A `ValueError` with the message of a Rust error (which starts with the field name).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The dtype of an array-like, for error messages.
fn dtype_of(obj: &Bound<'_, PyAny>) -> String {
    obj.getattr("dtype")
        .and_then(|d| d.str())
        .map(|s| s.to_string())
        .unwrap_or_else(|_| {
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "?".into())
        })
}

/// A 2-D complex128 array as a matrix; errors name `field`.
pub fn matrix(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<CMat> {
    let arr = obj.cast::<PyArray2<C64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{field}: expected a 2-D numpy array of dtype complex128, got {} (convert with numpy.asarray(x, dtype=complex))",
            describe(obj)
        ))
    })?;
    let ro = arr.readonly();
    let a = ro.as_array();
    let (r, c) = a.dim();
    Ok(CMat::from_fn(r, c, |i, j| a[(i, j)]))
}

/// A 1-D complex128 array as a vector; errors name `field`.
pub fn vector(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<CVec> {
    let arr = obj.cast::<PyArray1<C64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{field}: expected a 1-D numpy array of dtype complex128, got {} (convert with numpy.asarray(x, dtype=complex))",
            describe(obj)
        ))
    })?;
    let ro = arr.readonly();
    Ok(CVec::from_iterator(ro.len(), ro.as_array().iter().copied()))
}

/// A 1-D float64 array or a sequence of floats; errors name `field`.
pub fn reals(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        return Ok(arr.readonly().as_array().to_vec());
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{field}: expected a 1-D float64 array or a list of floats, got {}",
            describe(obj)
        ))
    })
}

fn describe(obj: &Bound<'_, PyAny>) -> String {
    match obj.getattr("shape") {
        Ok(shape) => format!(
            "an array of shape {} and dtype {}",
            shape.str().map(|s| s.to_string()).unwrap_or_default(),
            dtype_of(obj)
        ),
        Err(_) => format!("a {}", dtype_of(obj)),
    }
}

/// The rows of a 2-D array as vectors (row m of `h_r` is h_{r,m}).
pub fn rows(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<CVec>> {
    let m = matrix(field, obj)?;
    Ok((0..m.nrows()).map(|i| m.row(i).transpose()).collect())
}

/// A matrix as a 2-D complex128 array (row-major, as numpy prints it).
pub fn to_array2<'py>(py: Python<'py>, m: &CMat) -> Bound<'py, PyArray2<C64>> {
    let a = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    PyArray2::from_owned_array(py, a)
}

/// Vectors as the rows of a 2-D complex128 array.
pub fn rows_to_array2<'py>(
    py: Python<'py>,
    rows: &[CVec],
    width: usize,
) -> Bound<'py, PyArray2<C64>> {
    let a = Array2::from_shape_fn((rows.len(), width), |(i, j)| rows[i][j]);
    PyArray2::from_owned_array(py, a)
}

/// A vector as a 1-D complex128 array.
pub fn to_array1<'py>(py: Python<'py>, v: &CVec) -> Bound<'py, PyArray1<C64>> {
    PyArray1::from_owned_array(py, Array1::from_iter(v.iter().copied()))
}

/// Reals as a 1-D float64 array.
pub fn reals_to_array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_owned_array(py, Array1::from_vec(v.to_vec()))
}

/// A JSON value as Python objects (dict, list, float, int, str, bool, None).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => PyInt::new(py, i).into_any(),
            (None, Some(f)) => PyFloat::new(py, f).into_any(),
            _ => PyString::new(py, &n.to_string()).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Keyword arguments and an optional dict as `--set` pairs: `eh__threshold_dbm=-150`
/// becomes `eh.threshold_dbm = -150`; booleans are `true`/`false`, lists as TOML
/// arrays, anything else by `str()`.
pub fn overrides(
    dict: Option<&Bound<'_, PyDict>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<(String, String)>> {
    let mut out = Vec::new();
    for d in [dict, kwargs].into_iter().flatten() {
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyValueError::new_err("override keys must be strings"))?;
            out.push((key.replace("__", "."), setting_text(&v)?));
        }
    }
    Ok(out)
}

fn setting_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.into());
    }
    if let Ok(list) = v.cast::<PyList>() {
        let parts = list
            .iter()
            .map(|x| setting_text(&x))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", parts.join(", ")));
    }
    if let Ok(f) = v.cast::<PyFloat>() {
        let x = f.value();
        // Python writes inf as `inf` and 1e-05 as `1e-05`, both valid TOML; repr keeps
        // every digit.
        return Ok(if x.is_finite() {
            format!("{x:?}")
        } else {
            x.to_string()
        });
    }
    Ok(v.str()?.to_string())
}
