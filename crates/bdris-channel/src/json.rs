//! Complex vectors and matrices in the interchange JSON of `model.md`:
//! matrices `{"re": [[…]], "im": [[…]]}` row-major, vectors `{"re": […], "im": […]}`.
//! Conversions back check every size and every entry and name the field on failure.

use crate::error::ChannelError;
use crate::{C64, CMat, CVec};
use serde::{Deserialize, Serialize};

/// A complex matrix as JSON: real and imaginary parts, row-major.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CMatJson {
    /// Real parts, one inner array per row.
    pub re: Vec<Vec<f64>>,
    /// Imaginary parts, one inner array per row.
    pub im: Vec<Vec<f64>>,
}

/// A complex vector as JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CVecJson {
    /// Real parts.
    pub re: Vec<f64>,
    /// Imaginary parts.
    pub im: Vec<f64>,
}

impl CMatJson {
    /// From a matrix.
    pub fn from_mat(a: &CMat) -> Self {
        CMatJson {
            re: (0..a.nrows())
                .map(|i| (0..a.ncols()).map(|j| a[(i, j)].re).collect())
                .collect(),
            im: (0..a.nrows())
                .map(|i| (0..a.ncols()).map(|j| a[(i, j)].im).collect())
                .collect(),
        }
    }

    /// From rows (row `m` is `rows[m]`).
    pub fn from_rows(rows: &[CVec]) -> Self {
        CMatJson {
            re: rows
                .iter()
                .map(|r| r.iter().map(|z| z.re).collect())
                .collect(),
            im: rows
                .iter()
                .map(|r| r.iter().map(|z| z.im).collect())
                .collect(),
        }
    }

    /// To a `rows × cols` matrix, checking sizes and finiteness.
    pub fn to_mat(&self, field: &str, rows: usize, cols: usize) -> Result<CMat, ChannelError> {
        let r = self.to_rows(field, rows, cols)?;
        Ok(CMat::from_fn(rows, cols, |i, j| r[i][j]))
    }

    /// To `rows` vectors of length `cols`, checking sizes and finiteness.
    pub fn to_rows(
        &self,
        field: &str,
        rows: usize,
        cols: usize,
    ) -> Result<Vec<CVec>, ChannelError> {
        for (part, data) in [("re", &self.re), ("im", &self.im)] {
            if data.len() != rows {
                return Err(ChannelError::Dimension {
                    field: format!("{field}.{part} (rows)"),
                    expected: rows,
                    found: data.len(),
                });
            }
            for (i, row) in data.iter().enumerate() {
                let name = if part == "re" {
                    format!("{field}[{i}]")
                } else {
                    format!("{field}[{i}].im")
                };
                if row.len() != cols {
                    return Err(ChannelError::Dimension {
                        field: name,
                        expected: cols,
                        found: row.len(),
                    });
                }
                if let Some(j) = row.iter().position(|x| !x.is_finite()) {
                    return Err(ChannelError::invalid(
                        format!("{field}[{i}][{j}].{part}"),
                        format!("must be finite, got {}", crate::error::num(row[j])),
                    ));
                }
            }
        }
        Ok((0..rows)
            .map(|i| CVec::from_fn(cols, |j, _| C64::new(self.re[i][j], self.im[i][j])))
            .collect())
    }
}

impl CVecJson {
    /// From a vector.
    pub fn from_vec(v: &CVec) -> Self {
        CVecJson {
            re: v.iter().map(|z| z.re).collect(),
            im: v.iter().map(|z| z.im).collect(),
        }
    }

    /// To a vector of length `n`, checking size and finiteness.
    pub fn to_vec(&self, field: &str, n: usize) -> Result<CVec, ChannelError> {
        for (part, data) in [("re", &self.re), ("im", &self.im)] {
            if data.len() != n {
                return Err(ChannelError::Dimension {
                    field: format!("{field}.{part}"),
                    expected: n,
                    found: data.len(),
                });
            }
            if let Some(j) = data.iter().position(|x| !x.is_finite()) {
                return Err(ChannelError::invalid(
                    format!("{field}[{j}].{part}"),
                    format!("must be finite, got {}", crate::error::num(data[j])),
                ));
            }
        }
        Ok(CVec::from_fn(n, |j, _| C64::new(self.re[j], self.im[j])))
    }
}

/// Parses JSON text into a `Value`, refusing duplicate keys in any object (serde_json
/// keeps the last one silently, so `{"p_max_dbm": 30, "p_max_dbm": 40}` would be read as
/// 40 without a word).
pub(crate) fn parse_strict(text: &str) -> Result<serde_json::Value, serde_json::Error> {
    use serde::de::{Error as _, MapAccess, SeqAccess, Visitor};
    use serde_json::Value;
    struct Strict(Value);
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = Strict;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a JSON value")
        }
        fn visit_bool<E>(self, b: bool) -> Result<Strict, E> {
            Ok(Strict(Value::Bool(b)))
        }
        fn visit_i64<E>(self, x: i64) -> Result<Strict, E> {
            Ok(Strict(x.into()))
        }
        fn visit_u64<E>(self, x: u64) -> Result<Strict, E> {
            Ok(Strict(x.into()))
        }
        fn visit_f64<E>(self, x: f64) -> Result<Strict, E> {
            Ok(Strict(serde_json::json!(x)))
        }
        fn visit_str<E>(self, s: &str) -> Result<Strict, E> {
            Ok(Strict(Value::String(s.to_string())))
        }
        fn visit_unit<E>(self) -> Result<Strict, E> {
            Ok(Strict(Value::Null))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Strict, A::Error> {
            let mut v = Vec::new();
            while let Some(Strict(x)) = a.next_element()? {
                v.push(x);
            }
            Ok(Strict(Value::Array(v)))
        }
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Strict, A::Error> {
            let mut obj = serde_json::Map::new();
            while let Some(k) = m.next_key::<String>()? {
                if obj.contains_key(&k) {
                    return Err(A::Error::custom(format!("duplicate key `{k}`")));
                }
                let Strict(v) = m.next_value()?;
                obj.insert(k, v);
            }
            Ok(Strict(Value::Object(obj)))
        }
    }
    impl<'de> serde::Deserialize<'de> for Strict {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_any(V)
        }
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let Strict(v) = serde::Deserialize::deserialize(&mut de)?;
    de.end()?;
    Ok(v)
}
