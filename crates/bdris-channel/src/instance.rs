//! One problem instance: channels and parameters, and its JSON file (schema in
//! `model.md`: `{"K", "L", "M", "G": L×K, "h_r": M×L, "f": M×K, "params": {…}}`).
//!
//! An [`Instance`] can only be built through [`Instance::new`] or the loaders, which check
//! every dimension and every entry, so code above never re-validates.

use crate::error::ChannelError;
use crate::json::CMatJson;
use crate::params::SystemParams;
use crate::{CMat, CVec};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Channels of one realization plus the system parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    g: CMat,
    h_r: Vec<CVec>,
    f: Vec<CVec>,
    params: SystemParams,
}

/// The file layout. Unknown top-level fields (metadata a tool may add) are ignored, except
/// one that differs from a field only in case (`Params`, `k`): a typo, refused; unknown
/// fields inside `params` are rejected, since there a typo changes the problem.
#[derive(Serialize, Deserialize)]
struct InstanceFile {
    #[serde(rename = "K")]
    k: usize,
    #[serde(rename = "L")]
    l: usize,
    #[serde(rename = "M")]
    m: usize,
    #[serde(rename = "G")]
    g: CMatJson,
    h_r: CMatJson,
    f: CMatJson,
    params: SystemParams,
}

impl Instance {
    /// Builds an instance, checking that `G` is L×K, every `h_r[m]` has L entries, every
    /// `f[m]` has K entries, all entries are finite and the parameters are valid.
    pub fn new(
        g: CMat,
        h_r: Vec<CVec>,
        f: Vec<CVec>,
        params: SystemParams,
    ) -> Result<Self, ChannelError> {
        let (l, k) = g.shape();
        let m = h_r.len();
        if l == 0 || k == 0 {
            return Err(ChannelError::invalid(
                "G",
                format!("must be non-empty, got {l}×{k}"),
            ));
        }
        if m == 0 {
            return Err(ChannelError::invalid("h_r", "needs at least one user"));
        }
        if f.len() != m {
            return Err(ChannelError::Dimension {
                field: "f (rows, one per user)".into(),
                expected: m,
                found: f.len(),
            });
        }
        if let Some(idx) = g.iter().position(|z| !usable(z)) {
            return Err(ChannelError::invalid(
                format!("G[{}][{}]", idx % l, idx / l),
                unusable(&g[idx]),
            ));
        }
        for (name, rows, n) in [("h_r", &h_r, l), ("f", &f, k)] {
            for (i, v) in rows.iter().enumerate() {
                if v.len() != n {
                    return Err(ChannelError::Dimension {
                        field: format!("{name}[{i}]"),
                        expected: n,
                        found: v.len(),
                    });
                }
                if let Some(j) = v.iter().position(|z| !usable(z)) {
                    return Err(ChannelError::invalid(
                        format!("{name}[{i}][{j}]"),
                        unusable(&v[j]),
                    ));
                }
            }
        }
        params.validate("params")?;
        Ok(Instance { g, h_r, f, params })
    }

    /// BS antennas K.
    pub fn k(&self) -> usize {
        self.g.ncols()
    }
    /// RIS elements L.
    pub fn l(&self) -> usize {
        self.g.nrows()
    }
    /// Users M.
    pub fn m(&self) -> usize {
        self.h_r.len()
    }
    /// BS→RIS channel G, L×K.
    pub fn g(&self) -> &CMat {
        &self.g
    }
    /// RIS→user channels h_{r,m}, each of length L.
    pub fn h_r(&self) -> &[CVec] {
        &self.h_r
    }
    /// BS→user channels f_m, each of length K.
    pub fn f(&self) -> &[CVec] {
        &self.f
    }
    /// System parameters.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }

    /// The same channels with other (validated) parameters.
    pub fn with_params(&self, params: SystemParams) -> Result<Self, ChannelError> {
        params.validate("params")?;
        Ok(Instance {
            params,
            ..self.clone()
        })
    }

    /// Parses and validates an instance from JSON text; `what` names the source in errors.
    pub fn from_json_str(text: &str, what: &str) -> Result<Self, ChannelError> {
        let parse_err = |message: String| ChannelError::Parse {
            what: what.to_string(),
            message,
        };
        let value: serde_json::Value =
            crate::json::parse_strict(text).map_err(|e| parse_err(e.to_string()))?;
        const FIELDS: [&str; 7] = ["K", "L", "M", "G", "h_r", "f", "params"];
        if let Some(obj) = value.as_object() {
            for key in obj.keys().filter(|k| !FIELDS.contains(&k.as_str())) {
                if let Some(field) = FIELDS.iter().find(|f| f.eq_ignore_ascii_case(key)) {
                    return Err(parse_err(format!(
                        "`{key}`: did you mean `{field}`? (field names are case-sensitive)"
                    )));
                }
            }
        }
        let file: InstanceFile = serde_path_to_error::deserialize(value)
            .map_err(|e| parse_err(crate::error::describe_path_error(&e)))?;
        let g = file.g.to_mat("G", file.l, file.k)?;
        let h_r = file.h_r.to_rows("h_r", file.m, file.l)?;
        let f = file.f.to_rows("f", file.m, file.k)?;
        Instance::new(g, h_r, f, file.params)
    }

    /// Serializes to the JSON schema (floats written with round-trip precision).
    pub fn to_json_string(&self) -> String {
        let file = InstanceFile {
            k: self.k(),
            l: self.l(),
            m: self.m(),
            g: CMatJson::from_mat(&self.g),
            h_r: CMatJson::from_rows(&self.h_r),
            f: CMatJson::from_rows(&self.f),
            params: self.params,
        };
        serde_json::to_string(&file).expect("instance serialization cannot fail")
    }

    /// Reads and validates an instance file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ChannelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ChannelError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Instance::from_json_str(&text, &path.display().to_string())
    }

    /// Writes the instance file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ChannelError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json_string()).map_err(|source| ChannelError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

/// The largest channel amplitude accepted: physical gains are far below 1, and squares,
/// products with P_max and sums over L must stay finite in every stage (a 1e308 entry
/// overflowed inside the SDP).
pub const MAX_CHANNEL_ENTRY: f64 = 1e50;

fn usable(z: &crate::C64) -> bool {
    z.re.is_finite() && z.im.is_finite() && z.norm() <= MAX_CHANNEL_ENTRY
}

fn unusable(z: &crate::C64) -> String {
    if z.re.is_finite() && z.im.is_finite() {
        format!(
            "|{} + {}i| = {:e} is beyond the supported {MAX_CHANNEL_ENTRY:e}",
            crate::error::num(z.re),
            crate::error::num(z.im),
            z.norm()
        )
    } else {
        "must be finite".into()
    }
}
