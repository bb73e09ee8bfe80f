//! A design: precoders, power-splitting ratios and the scattering matrix, and its JSON
//! file (`model.md`: `{"v0": K, "v": M×K, "beta": [M], "theta": L×L, …}`).

use crate::error::SystemError;
use crate::{CMat, CVec, Instance};
use bdris_channel::json::{CMatJson, CVecJson};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The optimization variables of (P1) except the common-rate split, which is derived.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// Common-stream precoder v₀ ∈ ℂᴷ.
    pub v0: CVec,
    /// Private-stream precoders v_m ∈ ℂᴷ.
    pub v: Vec<CVec>,
    /// Power-splitting ratios β_m ∈ [0, 1] (share of power sent to information decoding).
    pub beta: Vec<f64>,
    /// Scattering matrix Θ ∈ ℂ^{L×L}.
    pub theta: CMat,
}

/// A design in its JSON layout (`v0`, `v`, `beta`, `theta`, optionally `common_rates`
/// and `sum_rate_bps_hz`): the part of a solution file that holds the design. Other
/// report fields (evaluation, trace) may follow and are ignored on read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignJson {
    v0: CVecJson,
    v: CMatJson,
    beta: Vec<f64>,
    theta: CMatJson,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    common_rates: Option<Vec<f64>>,
    /// Written by [`Design::to_json_value`] when asked; never read (the sum-rate of a
    /// file is its report's).
    #[serde(default, skip_deserializing, skip_serializing_if = "Option::is_none")]
    sum_rate_bps_hz: Option<f64>,
}

impl Design {
    /// Checks sizes against an instance and that every number is finite.
    pub fn check(&self, inst: &Instance) -> Result<(), SystemError> {
        let (k, l, m) = (inst.k(), inst.l(), inst.m());
        let finite_vec = |name: &str, v: &CVec, n: usize| -> Result<(), SystemError> {
            if v.len() != n {
                return Err(SystemError::invalid(
                    name,
                    format!("expected {n} entries, found {}", v.len()),
                ));
            }
            if v.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
                return Err(SystemError::invalid(name, "entries must be finite"));
            }
            Ok(())
        };
        finite_vec("v0", &self.v0, k)?;
        if self.v.len() != m {
            return Err(SystemError::invalid(
                "v",
                format!("expected {m} rows, found {}", self.v.len()),
            ));
        }
        for (i, vi) in self.v.iter().enumerate() {
            finite_vec(&format!("v[{i}]"), vi, k)?;
        }
        if self.beta.len() != m {
            return Err(SystemError::invalid(
                "beta",
                format!("expected {m} entries, found {}", self.beta.len()),
            ));
        }
        if let Some(i) = self.beta.iter().position(|b| !b.is_finite()) {
            return Err(SystemError::invalid(format!("beta[{i}]"), "must be finite"));
        }
        if self.theta.shape() != (l, l) {
            return Err(SystemError::invalid(
                "theta",
                format!(
                    "expected {l}×{l}, found {}×{}",
                    self.theta.nrows(),
                    self.theta.ncols()
                ),
            ));
        }
        if self
            .theta
            .iter()
            .any(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            return Err(SystemError::invalid("theta", "entries must be finite"));
        }
        Ok(())
    }

    /// The precoders in stream order [v₀, v₁, …, v_M] (common first), as the stages
    /// take them.
    pub fn streams(&self) -> Vec<CVec> {
        std::iter::once(self.v0.clone())
            .chain(self.v.iter().cloned())
            .collect()
    }

    /// [`Design::streams`] by reference.
    pub fn stream_refs(&self) -> Vec<&CVec> {
        std::iter::once(&self.v0).chain(self.v.iter()).collect()
    }

    /// Sets the precoders from [v₀, v₁, …, v_M].
    ///
    /// # Panics
    /// If `streams` is empty (there is always a common stream, zero in SDMA).
    pub fn set_streams(&mut self, streams: Vec<CVec>) {
        let mut it = streams.into_iter();
        self.v0 = it.next().expect("at least the common stream");
        self.v = it.collect();
    }

    /// Total transmit power Σ ‖v_i‖².
    pub fn power(&self) -> f64 {
        self.v0.norm_squared() + self.v.iter().map(|v| v.norm_squared()).sum::<f64>()
    }

    /// Parses a design from JSON, checking it against `inst`.
    pub fn from_json_str(text: &str, inst: &Instance, what: &str) -> Result<Self, SystemError> {
        let f: DesignJson =
            serde_json::from_str(text).map_err(|e| SystemError::invalid(what, e.to_string()))?;
        f.to_design(inst)
    }

    /// A design file read without an instance: its sizes are its own (K from v₀, M from
    /// the rows of v, L from Θ), checked to agree with each other and every entry finite.
    /// What [`Design::from_json_str`] adds is the check against an instance's sizes.
    ///
    /// ```
    /// use bdris_system::{CMat, Design, C64};
    /// let d = Design {
    ///     v0: [C64::new(1.0, 0.0), C64::new(0.0, 0.5)].into_iter().collect::<Vec<_>>().into(),
    ///     v: vec![vec![C64::new(0.25, 0.0); 2].into()],
    ///     beta: vec![0.5],
    ///     theta: CMat::identity(3, 3),
    /// };
    /// let text = d.to_json_value(None, None).to_string();
    /// assert_eq!(Design::from_json_str_alone(&text, "mem").unwrap(), d);
    /// ```
    pub fn from_json_str_alone(text: &str, what: &str) -> Result<Self, SystemError> {
        let f: DesignJson =
            serde_json::from_str(text).map_err(|e| SystemError::invalid(what, e.to_string()))?;
        f.to_design_alone()
    }

    /// Reads a design file.
    pub fn load(path: impl AsRef<Path>, inst: &Instance) -> Result<Self, SystemError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SystemError::invalid(path.display().to_string(), e.to_string()))?;
        Design::from_json_str(&text, inst, &path.display().to_string())
    }

    /// JSON with the design and the given report fields (e.g. common rates, sum rate).
    pub fn to_json_value(
        &self,
        common_rates: Option<Vec<f64>>,
        sum_rate: Option<f64>,
    ) -> serde_json::Value {
        let mut f = DesignJson::of(self, common_rates);
        f.sum_rate_bps_hz = sum_rate;
        serde_json::to_value(f).expect("design serialization cannot fail")
    }
}

impl DesignJson {
    /// `d` in its JSON layout, with the common-rate split if given.
    pub fn of(d: &Design, common_rates: Option<Vec<f64>>) -> Self {
        DesignJson {
            v0: CVecJson::from_vec(&d.v0),
            v: CMatJson::from_rows(&d.v),
            beta: d.beta.clone(),
            theta: CMatJson::from_mat(&d.theta),
            common_rates,
            sum_rate_bps_hz: None,
        }
    }

    /// The number of elements L (the rows of Θ).
    pub fn l(&self) -> usize {
        self.theta.re.len()
    }

    /// The common-rate split, if the file has one.
    pub fn common_rates(&self) -> Option<&[f64]> {
        self.common_rates.as_deref()
    }

    /// The design, checked against `inst` (sizes, finite entries).
    pub fn to_design(&self, inst: &Instance) -> Result<Design, SystemError> {
        let (k, l, m) = (inst.k(), inst.l(), inst.m());
        let d = Design {
            v0: self.v0.to_vec("v0", k)?,
            v: self.v.to_rows("v", m, k)?,
            beta: self.beta.clone(),
            theta: self.theta.to_mat("theta", l, l)?,
        };
        d.check(inst)?;
        Ok(d)
    }

    /// The design with its own sizes (K from v₀, M from the rows of v, L from Θ), checked
    /// to agree with each other and every entry finite: [`DesignJson::to_design`]
    /// without an instance.
    pub fn to_design_alone(&self) -> Result<Design, SystemError> {
        let (k, m, l) = (self.v0.re.len(), self.v.re.len(), self.theta.re.len());
        let d = Design {
            v0: self.v0.to_vec("v0", k)?,
            v: self.v.to_rows("v", m, k)?,
            beta: self.beta.clone(),
            theta: self.theta.to_mat("theta", l, l)?,
        };
        if d.beta.len() != m {
            return Err(SystemError::invalid(
                "beta",
                format!(
                    "expected {m} entries (one per row of v), found {}",
                    d.beta.len()
                ),
            ));
        }
        if let Some(i) = d.beta.iter().position(|b| !b.is_finite()) {
            return Err(SystemError::invalid(format!("beta[{i}]"), "must be finite"));
        }
        Ok(d)
    }
}
