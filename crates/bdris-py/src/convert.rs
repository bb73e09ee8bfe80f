//! numpy arrays ↔ nalgebra matrices, JSON ↔ Python objects, keyword arguments ↔ `--set`
//! pairs, and the errors of the Rust crates as Python exceptions.

use bdris_system::{C64, CMat, CVec};
use numpy::ndarray::{Array1, Array2};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};

/// A `ValueError` with the message of a Rust error (which starts with the field name),
/// a runaway echoed key or value clipped.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(bdris_channel::clip_long_words(&e.to_string()))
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

/// A 2-D complex128 array as a matrix (a float64 array is taken as its real part, exactly);
/// errors name `field`.
pub fn matrix(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<CMat> {
    if let Ok(arr) = obj.cast::<PyArray2<C64>>() {
        let ro = arr.readonly();
        let a = ro.as_array();
        let (r, c) = a.dim();
        return Ok(CMat::from_fn(r, c, |i, j| a[(i, j)]));
    }
    if let Ok(arr) = obj.cast::<PyArray2<f64>>() {
        let ro = arr.readonly();
        let a = ro.as_array();
        let (r, c) = a.dim();
        return Ok(CMat::from_fn(r, c, |i, j| C64::new(a[(i, j)], 0.0)));
    }
    Err(PyValueError::new_err(format!(
        "{field}: expected a 2-D numpy array of dtype complex128 (or float64), got {} (convert with numpy.asarray(x, dtype=complex))",
        describe(obj)
    )))
}

/// A 1-D complex128 array as a vector (a float64 array is taken as its real part);
/// errors name `field`.
pub fn vector(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<CVec> {
    if let Ok(arr) = obj.cast::<PyArray1<C64>>() {
        let ro = arr.readonly();
        return Ok(CVec::from_iterator(ro.len(), ro.as_array().iter().copied()));
    }
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        let ro = arr.readonly();
        return Ok(CVec::from_iterator(
            ro.len(),
            ro.as_array().iter().map(|&x| C64::new(x, 0.0)),
        ));
    }
    Err(PyValueError::new_err(format!(
        "{field}: expected a 1-D numpy array of dtype complex128 (or float64), got {} (convert with numpy.asarray(x, dtype=complex))",
        describe(obj)
    )))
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

/// G (L × K), h_r (M × L) and f (M × K) agree, or an error naming all three shapes
/// (and the one that looks transposed): checked together, so a transposed G is not
/// blamed on h_r.
pub fn check_shapes(g: &CMat, h_r: &[CVec], f: &[CVec]) -> PyResult<()> {
    let (l, k) = g.shape();
    let m = h_r.len();
    let hr_cols = h_r.first().map_or(l, |v| v.len());
    let f_cols = f.first().map_or(k, |v| v.len());
    if hr_cols == l && f.len() == m && f_cols == k {
        return Ok(());
    }
    let hint = if hr_cols == k && f_cols == l {
        " (G looks transposed: pass G.T)"
    } else if m == l && hr_cols == f.len() && f_cols == k {
        " (h_r looks transposed: pass h_r.T)"
    } else if f.len() == k && f_cols == m && hr_cols == l {
        " (f looks transposed: pass f.T)"
    } else {
        ""
    };
    Err(PyValueError::new_err(format!(
        "G must be L × K, h_r M × L and f M × K; got G ({l}, {k}), h_r ({m}, {hr_cols}), f ({}, {f_cols}){hint}",
        f.len()
    )))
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
            // The names the reprs use are not fields: say which field each one is.
            let field = match key.as_str() {
                "K" => Some("bs_antennas"),
                "L" => Some("ris_elements"),
                "M" => Some("users"),
                _ => None,
            };
            if let Some(f) = field {
                return Err(PyValueError::new_err(format!(
                    "{key}: not a scenario field; {key} is `{f}` (K, L, M are bs_antennas, ris_elements, users)"
                )));
            }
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
    // A Python string stays a string (TOML-quoted): `p_max_dbm="30"` is refused as the
    // number field it names, `design__error_model="vector"` is accepted.
    if let Ok(s) = v.cast::<PyString>() {
        let s = s.to_string();
        return Ok(format!(
            "\"{}\"",
            s.replace('\\', "\\\\").replace('"', "\\\"")
        ));
    }
    Ok(v.str()?.to_string())
}
