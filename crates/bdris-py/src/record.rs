//! Results as small typed objects: an evaluation, a verification, a user's figures. Each
//! reads by attribute (`ev.sum_rate_bps_hz`, `ev.users[0].rate`, `r.qos_outage`) and as
//! the dict it was (`ev["feasible"]`, `"checks" in ev`, `ev.keys()`), converts with
//! `to_dict()`, compares by value (with another record or a dict), pickles and prints its
//! scalar fields.

use crate::convert::json_to_py;
use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

/// A result record (an evaluation, a verification, one user's figures): read its fields
/// as attributes or keys, `to_dict()` for a plain dict.
#[pyclass(module = "bdris", frozen, name = "Record")]
pub struct Record {
    /// What it is, for its repr: `Evaluation`, `Verification`, `User`, …
    kind: String,
    value: serde_json::Map<String, Value>,
}

impl Record {
    /// A record of `kind` from a JSON object (anything else is kept under `value`).
    pub fn new(kind: &str, value: Value) -> Self {
        let value = match value {
            Value::Object(m) => m,
            other => serde_json::Map::from_iter([("value".to_string(), other)]),
        };
        Record {
            kind: kind.to_string(),
            value,
        }
    }

    /// The Python object of field `key`'s value: objects as records (a user of an
    /// evaluation's `users` as a `User`), lists of objects as lists of records.
    fn field<'py>(&self, py: Python<'py>, key: &str, v: &Value) -> PyResult<Bound<'py, PyAny>> {
        let child = |x: &Value| -> PyResult<Bound<'py, PyAny>> {
            match x {
                Value::Object(_) => {
                    Ok(Bound::new(py, Record::new(&kind_of(key), x.clone()))?.into_any())
                }
                _ => json_to_py(py, x),
            }
        };
        match v {
            Value::Object(_) => child(v),
            Value::Array(a) if a.iter().any(Value::is_object) => {
                let items = a.iter().map(child).collect::<PyResult<Vec<_>>>()?;
                Ok(pyo3::types::PyList::new(py, items)?.into_any())
            }
            _ => json_to_py(py, v),
        }
    }
}

/// The kind of a nested record from its field name: `users` → `User`, `checks` →
/// `Checks`.
fn kind_of(key: &str) -> String {
    let singular = key
        .strip_suffix('s')
        .filter(|_| key == "users")
        .unwrap_or(key);
    let mut c = singular.chars();
    match c.next() {
        Some(f) => f
            .to_uppercase()
            .chain(c)
            .collect::<String>()
            .replace('_', ""),
        None => "Record".into(),
    }
}

#[pymethods]
impl Record {
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.value.get(name) {
            Some(v) => self.field(py, name, v),
            None => Err(PyAttributeError::new_err(format!(
                "{} has no field `{name}`; fields: {}",
                self.kind,
                self.value.keys().cloned().collect::<Vec<_>>().join(", ")
            ))),
        }
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.value.get(key) {
            Some(v) => self.field(py, key, v),
            None => Err(PyKeyError::new_err(key.to_string())),
        }
    }

    fn __contains__(&self, key: &str) -> bool {
        self.value.contains_key(key)
    }

    fn __len__(&self) -> usize {
        self.value.len()
    }

    /// The field names, as a dict's keys (also what iterating gives).
    fn keys(&self) -> Vec<String> {
        self.value.keys().cloned().collect()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.keys()
            .into_pyobject(py)?
            .into_any()
            .try_iter()
            .map(Bound::into_any)
    }

    /// (name, value) pairs, as a dict's items.
    fn items<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        self.value
            .iter()
            .map(|(k, v)| Ok((k.clone(), self.field(py, k, v)?)))
            .collect()
    }

    /// The field names, for tab completion.
    fn __dir__(&self) -> Vec<String> {
        let mut names = self.keys();
        names.extend(["keys", "items", "to_dict"].map(String::from));
        names
    }

    /// A plain dict (nested dicts and lists), as `json.dumps` takes it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &Value::Object(self.value.clone()))
    }

    /// Equal to a record or a dict with the same fields and values.
    fn __eq__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        if let Ok(o) = other.cast::<Record>() {
            return Ok(o.get().value == self.value);
        }
        if other.is_instance_of::<PyDict>() {
            return self.to_dict(py)?.eq(other);
        }
        Ok(false)
    }

    /// The scalar fields (numbers, booleans, strings); nested records by name only.
    fn __repr__(&self) -> String {
        let fields: Vec<String> = self
            .value
            .iter()
            .map(|(k, v)| match v {
                Value::Bool(b) => format!("{k}={}", if *b { "True" } else { "False" }),
                Value::Number(n) => format!("{k}={n}"),
                Value::String(s) => format!("{k}='{s}'"),
                Value::Null => format!("{k}=None"),
                Value::Array(a) => format!("{k}=[…{} items]", a.len()),
                Value::Object(_) => format!("{k}=…"),
            })
            .collect();
        format!("{}({})", self.kind, fields.join(", "))
    }

    /// Pickled as its kind and JSON.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let restore = slf.get_type().getattr("_restore")?;
        let r = slf.get();
        Ok((
            restore,
            (r.kind.clone(), Value::Object(r.value.clone()).to_string()),
        ))
    }

    /// The unpickler's constructor.
    #[staticmethod]
    fn _restore(kind: &str, text: &str) -> PyResult<Self> {
        let v: Value = serde_json::from_str(text).map_err(crate::convert::value_error)?;
        Ok(Record::new(kind, v))
    }
}

/// A record of `kind` for a serializable Rust value.
pub fn record<'py>(
    py: Python<'py>,
    kind: &str,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(crate::convert::value_error)?;
    Ok(Bound::new(py, Record::new(kind, v))?.into_any())
}
