//! Reading a scenario: TOML or JSON text and files (a patch on a preset: a `preset` key
//! names the base, `default` when absent; unknown fields are errors), dotted `--set`
//! overrides, and the commented template of `bdris config`.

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

    /// Every field as commented TOML (`bdris config --preset P`): a file to copy and
    /// edit. Reading it back gives this configuration.
    pub fn to_commented_toml(&self, preset: &str) -> String {
        // In the struct's order; the design table is written even at its defaults.
        let mut text = toml::to_string(self).expect("scenario serialization cannot fail");
        if self.design.is_default() {
            text.push_str(&format!(
                "\n[design]\nerror_model = \"{}\"\n",
                self.design.error_model
            ));
        }
        let mut out = format!(
            "# A bdris scenario (the `{preset}` preset). Every field is optional: a field left\n\
             # out keeps the preset's value, and `preset = \"default\"` or `\"paper\"` names the\n\
             # base (default when absent). Unknown fields are errors. Use it with\n\
             # `bdris solve --config FILE` (and `--set KEY=VALUE` on top).\n\
             preset = \"{preset}\"\n\n"
        );
        let mut section = String::new();
        for line in text.lines() {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = name.to_string();
                if let Some(doc) = field_doc(&section) {
                    out.push_str(&format!("# {doc}\n"));
                }
            } else if let Some((key, _)) = line.split_once(" = ") {
                let path = if section.is_empty() {
                    key.to_string()
                } else {
                    format!("{section}.{key}")
                };
                if let Some(doc) = field_doc(&path) {
                    out.push_str(&format!("# {doc}\n"));
                }
            }
            out.push_str(line);
            out.push('\n');
            if line.starts_with("ris_elements = ") && self.ris_shape.is_none() {
                out.push_str(&format!(
                    "# {}\n# ris_shape = [5, 6]\n",
                    field_doc("ris_shape").unwrap_or_default()
                ));
            }
        }
        out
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
            let mut t = toml::from_str::<toml::Table>(&format!("v = {value}"))
                .map_err(|e| ChannelError::invalid(path, format!("cannot parse `{value}`: {e}")))?;
            // A value with a line break could carry a second key (`40\nusers = 9`) that
            // would be dropped: one value only.
            if t.len() != 1 {
                return Err(ChannelError::invalid(
                    path,
                    format!(
                        "`{}`: one value expected (no line breaks)",
                        value.escape_debug()
                    ),
                ));
            }
            toml_to_json(t.remove("v").expect("the key just written"))
        };
        let mut root = serde_json::to_value(&*self).expect("scenario serialization cannot fail");
        // The design table is left out of the serialization while it has its defaults;
        // put it back so that its fields can be set.
        if let Some(obj) = root.as_object_mut() {
            obj.entry("design").or_insert_with(|| {
                serde_json::to_value(super::config::DesignConfig::default()).expect("serializable")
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
        // A file is a patch on a preset (`preset = "…"`, the default preset when absent):
        // fields not given keep the preset's values; unknown fields stay errors.
        let base = match obj.remove("preset") {
            Some(p) => {
                let name = p
                    .as_str()
                    .ok_or_else(|| parse_err("`preset` must be a string".into()))?;
                ScenarioConfig::preset(name.parse()?)
            }
            None => ScenarioConfig::preset(super::config::Preset::Default),
        };
        let mut merged = serde_json::to_value(base).expect("scenario serialization cannot fail");
        if let Value::Object(m) = &mut merged {
            m.entry("design").or_insert_with(|| {
                serde_json::to_value(super::config::DesignConfig::default()).expect("serializable")
            });
        }
        merge(&mut merged, v);
        v = merged;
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

/// One line of documentation per field of the template (units and meaning).
fn field_doc(path: &str) -> Option<&'static str> {
    Some(match path {
        "bs_antennas" => "BS antennas K",
        "ris_elements" => "BD-RIS elements L",
        "ris_shape" => "URA shape [L_y, L_z] (optional; the most square factorization of L)",
        "users" => "single-antenna users M",
        "p_max_dbm" => "transmit power budget P_max, dBm",
        "noise_dbm" => "antenna noise power σ², dBm",
        "noise_dec_dbm" => "information-decoding circuit noise σ_d², dBm",
        "bandwidth_hz" => "bandwidth B, Hz (only to report Mbit/s)",
        "r_min_mbps" => "QoS target per user R_min, Mbit/s at B",
        "csi_error_ratio" => "CSI error ratio ϱ ∈ [0, 1): δ_m² = ϱ ‖h_m‖²",
        "eh" => "energy harvesting: sigmoid Λ(E) = C / (1 + exp(−c (E − d)))",
        "eh.enabled" => "false removes the EH constraint",
        "eh.c" => "steepness c, 1/W",
        "eh.d_w" => "turn-on point d, W",
        "eh.c_max_w" => "saturation power C, W",
        "eh.threshold_dbm" => "harvested DC target ϑ per user, dBm",
        "geometry" => "positions, m (x, y, z)",
        "geometry.bs" => "BS array reference element",
        "geometry.ris" => "RIS array reference element",
        "geometry.user_center" => "centre of the disc users are dropped in (z: their height)",
        "geometry.user_radius" => "radius of that disc, m",
        "arrays" => "array orientations (unit vectors)",
        "arrays.bs_axis" => "axis of the BS's ULA",
        "arrays.ris_axis_y" => "first axis of the RIS's URA (L_y elements)",
        "arrays.ris_axis_z" => "second axis of the RIS's URA (L_z elements)",
        "links.bs_ris" => "BS → RIS link (G): path loss ρ₀ d^(−α), Rician factor ζ",
        "links.ris_user" => "RIS → user links (h_r)",
        "links.bs_user" => "BS → user direct links (f)",
        "links.bs_ris.path_loss_ref"
        | "links.ris_user.path_loss_ref"
        | "links.bs_user.path_loss_ref" => "path loss at 1 m ρ₀ (linear; 1e-3 is −30 dB)",
        "links.bs_ris.exponent" | "links.ris_user.exponent" | "links.bs_user.exponent" => {
            "path-loss exponent α"
        }
        "links.bs_ris.rician_factor"
        | "links.ris_user.rician_factor"
        | "links.bs_user.rician_factor" => "Rician factor ζ (linear; inf: pure line of sight)",
        "design" => "the design problem (not the channel)",
        "design.error_model" => {
            "what δ_m bounds: \"covariance\" (‖ΔH_m‖₂ ≤ δ_m², the paper's Lemma 1) or \"vector\" (‖Δh_m‖ ≤ δ_m)"
        }
        _ => return None,
    })
}
