//! Reading a scenario: TOML or JSON text and files (strict: unknown fields are errors, a
//! `preset` key names the base the file patches), and dotted `--set` overrides.

use super::config::ScenarioConfig;
use crate::error::{ChannelError, describe_path_error};
use serde_json::Value;
use std::path::Path;

impl ScenarioConfig {
    /// Parses a TOML scenario; `what` names the source in errors.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Self, ChannelError> {
        let v: toml::Value = toml::from_str(text).map_err(|e| ChannelError::Parse {
            what: what.to_string(),
            message: e.to_string(),
        })?;
        Self::from_value(toml_to_json(v), what)
    }

    /// Parses a JSON scenario; `what` names the source in errors.
    pub fn from_json_str(text: &str, what: &str) -> Result<Self, ChannelError> {
        let v: Value = crate::json::parse_strict(text).map_err(|e| ChannelError::Parse {
            what: what.to_string(),
            message: e.to_string(),
        })?;
        Self::from_value(v, what)
    }

    /// Loads a `.toml` or `.json` scenario file (by extension; TOML otherwise).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ChannelError> {
        let path = path.as_ref();
        let what = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ChannelError::Io {
            path: what.clone(),
            source,
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            Self::from_json_str(&text, &what)
        } else {
            Self::from_toml_str(&text, &what)
        }
    }

    /// TOML text of this configuration (every field).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("scenario serialization cannot fail")
    }

    /// Sets one field by its dotted path (`p_max_dbm`, `links.bs_ris.exponent`,
    /// `geometry.ris`), the value written as in TOML (`40`, `[50.0, 10.0, 2.0]`, `false`).
    pub fn set(&mut self, path: &str, value: &str) -> Result<(), ChannelError> {
        crate::params::check_key(path)?;
        let bare_word = !value.is_empty()
            && value
                .chars()
                .all(|c| c.is_ascii_alphabetic() || c == '_' || c == '-')
            && !matches!(value, "true" | "false" | "inf" | "nan");
        let parsed: Value = if bare_word {
            // A word (`vector`) is a string: no quotes needed on a command line.
            Value::String(value.to_string())
        } else {
            toml::from_str::<toml::Table>(&format!("v = {value}"))
                .map_err(|e| ChannelError::invalid(path, format!("cannot parse `{value}`: {e}")))
                .map(|mut t| toml_to_json(t.remove("v").expect("the key just written")))?
        };
        let mut root = serde_json::to_value(&*self).expect("scenario serialization cannot fail");
        // The design table is left out of the serialization while it has its defaults;
        // put it back so that its fields can be set.
        if let Some(obj) = root.as_object_mut() {
            obj.entry("design").or_insert_with(|| {
                serde_json::to_value(crate::scenario::DesignConfig::default())
                    .expect("serializable")
            });
        }
        let mut slot = &mut root;
        for key in path.split('.') {
            let obj = slot.as_object_mut().ok_or_else(|| {
                ChannelError::invalid(path, format!("`{key}` is not inside a table"))
            })?;
            if !obj.contains_key(key) {
                return Err(ChannelError::invalid(
                    path,
                    format!("unknown field `{key}`"),
                ));
            }
            slot = obj.entry(key.to_string()).or_insert(Value::Null);
        }
        // Integers written for float fields (`p_max_dbm=40`) are fine: serde widens them.
        *slot = parsed;
        *self = serde_path_to_error::deserialize(root)
            .map_err(|e| ChannelError::invalid(path, e.inner().to_string()))?;
        Ok(())
    }

    fn from_value(mut v: Value, what: &str) -> Result<Self, ChannelError> {
        let parse_err = |message: String| ChannelError::Parse {
            what: what.to_string(),
            message,
        };
        let obj = v
            .as_object_mut()
            .ok_or_else(|| parse_err("a scenario must be a table of fields".into()))?;
        if let Some(p) = obj.remove("preset") {
            let name = p
                .as_str()
                .ok_or_else(|| parse_err("`preset` must be a string".into()))?;
            let base = ScenarioConfig::preset(name.parse()?);
            let mut merged =
                serde_json::to_value(base).expect("scenario serialization cannot fail");
            merge(&mut merged, v);
            v = merged;
        }
        serde_path_to_error::deserialize(v).map_err(|e| parse_err(describe_path_error(&e)))
    }
}

/// TOML → JSON, keeping the non-finite floats TOML can write (`inf`, `-inf`, `nan`),
/// which JSON numbers cannot hold, as the strings `"inf"`, `"-inf"`, `"nan"`: a field that
/// accepts infinity (`rician_factor`) reads them, any other reports a type error naming it.
fn toml_to_json(v: toml::Value) -> Value {
    match v {
        toml::Value::Float(f) if !f.is_finite() => Value::String(
            if f.is_nan() {
                "nan"
            } else if f > 0.0 {
                "inf"
            } else {
                "-inf"
            }
            .into(),
        ),
        toml::Value::Float(f) => serde_json::json!(f),
        toml::Value::Integer(i) => serde_json::json!(i),
        toml::Value::String(s) => Value::String(s),
        toml::Value::Boolean(b) => Value::Bool(b),
        toml::Value::Datetime(d) => Value::String(d.to_string()),
        toml::Value::Array(a) => Value::Array(a.into_iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => {
            Value::Object(t.into_iter().map(|(k, v)| (k, toml_to_json(v))).collect())
        }
    }
}

/// Deep-merges `patch` into `base` (tables merge, everything else replaces).
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}
