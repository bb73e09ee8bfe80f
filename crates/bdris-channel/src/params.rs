//! System parameters in SI units, as stored in instance files (`params` of `model.md`).

use crate::error::{ChannelError, finite, non_negative, positive};
use serde::{Deserialize, Serialize};

/// Parameters of the sigmoid (non-linear) energy-harvesting model, paper eqs. 12–13:
/// `Λ(E) = C / (1 + exp(−c (E − d)))`, harvested `(Λ(E) − C D) / (1 − D)`,
/// `D = 1 / (1 + exp(c d))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EhParams {
    /// Steepness c, 1/W.
    pub c: f64,
    /// Turn-on point d, W.
    pub d: f64,
    /// Saturation power C, W.
    pub c_max_w: f64,
    /// Harvested-power target ϑ, W. 0 switches the constraint off.
    pub threshold_w: f64,
}

/// What the CSI error bound δ_m bounds, and so what "worst case" means for a design.
///
/// - `Covariance` (the paper's Lemma 1, the default): the channel covariance
///   h_m h_mᴴ + ΔH_m with ‖ΔH_m‖₂ ≤ δ_m². Worst-case useful and interfering powers
///   |h_mᴴ v|² ∓ δ_m² ‖v‖².
/// - `Vector` (the error the paper states): the channel h_m + Δh_m with ‖Δh_m‖ ≤ δ_m.
///   Worst-case useful power (max(0, |h_mᴴ v| − δ_m ‖v‖))², interfering power
///   (|h_mᴴ v| + δ_m ‖v‖)², each term at its own worst error (a safe, conservative
///   bound on the SINR and on the harvested power).
///
/// It is a property of the design problem, not of the channel: `--set
/// design.error_model=vector` applies to a given instance too.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorModel {
    /// ‖ΔH_m‖₂ ≤ δ_m² (Lemma 1; the paper's figures).
    #[default]
    Covariance,
    /// ‖Δh_m‖ ≤ δ_m (the paper's stated error).
    Vector,
}

impl ErrorModel {
    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ErrorModel::Covariance => "covariance",
            ErrorModel::Vector => "vector",
        }
    }

    /// True for the default (so files of covariance designs keep their old layout).
    pub fn is_covariance(&self) -> bool {
        *self == ErrorModel::Covariance
    }
}

impl std::fmt::Display for ErrorModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ErrorModel {
    type Err = ChannelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "covariance" => Ok(ErrorModel::Covariance),
            "vector" => Ok(ErrorModel::Vector),
            other => Err(ChannelError::invalid(
                "design.error_model",
                format!("unknown `{other}` (expected covariance or vector)"),
            )),
        }
    }
}

/// Everything but the channels that defines a problem instance (all SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemParams {
    /// Transmit power budget P_max, W.
    pub p_max_w: f64,
    /// Antenna noise σ², W.
    pub noise_w: f64,
    /// Information-decoding circuit noise σ_d², W.
    pub noise_dec_w: f64,
    /// QoS target R_min, bit/s/Hz.
    pub r_min_bps_hz: f64,
    /// Bandwidth, Hz (used only to report Mbit/s).
    pub bandwidth_hz: f64,
    /// CSI error ratio ϱ ∈ [0, 1): δ_m² = ϱ ‖h_m‖².
    pub csi_error_ratio: f64,
    /// Energy-harvesting model.
    pub eh: EhParams,
    /// What δ_m bounds (`design.error_model`); absent in files means covariance.
    #[serde(default, skip_serializing_if = "ErrorModel::is_covariance")]
    pub error_model: ErrorModel,
}

/// A dotted key must name a field: no empty part (`""`, `"a..b"`, `"."`).
pub(crate) fn check_key(key: &str) -> Result<(), ChannelError> {
    if key.split('.').any(|part| part.trim().is_empty()) {
        return Err(ChannelError::invalid(
            if key.is_empty() { "(empty key)" } else { key },
            "a key is one or more field names joined by dots, e.g. p_max_dbm or links.bs_ris.exponent",
        ));
    }
    Ok(())
}

/// The scenario keys that describe how channels are drawn, not the instance's parameters:
/// meaningless for a given instance (`--instance`).
const SCENARIO_ONLY: &[&str] = &[
    "bs_antennas",
    "ris_elements",
    "ris_shape",
    "users",
    "geometry",
    "arrays",
    "links",
];

impl SystemParams {
    /// Sets one parameter of an existing instance by the name a scenario uses
    /// (`p_max_dbm`, `noise_dbm`, `noise_dec_dbm`, `bandwidth_hz`, `r_min_mbps` (at the
    /// current bandwidth), `csi_error_ratio`, `eh.enabled`, `eh.c`, `eh.d_w`, `eh.c_max_w`,
    /// `eh.threshold_dbm`) or by its SI name in instance files (`p_max_w`, `noise_w`,
    /// `noise_dec_w`, `r_min_bps_hz`, `eh.d`, `eh.threshold_w`). The value is a number
    /// (`inf` accepted where the range allows it) or, for `eh.enabled`, `true`/`false`.
    /// Keys that describe how channels are drawn (sizes, geometry, arrays, links) are
    /// errors: a drawn instance has no such parameter. The result is validated; errors
    /// name the key as typed.
    ///
    /// ```
    /// use bdris_channel::{Preset, ScenarioConfig};
    ///
    /// let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(1, 0).instance;
    /// let mut p = *inst.params();
    /// p.set("p_max_dbm", "40").unwrap();
    /// assert!((p.p_max_w - 10.0).abs() < 1e-12);
    /// assert!(p.set("links.bs_ris.exponent", "2.2").unwrap_err().to_string().contains("--instance"));
    /// assert!(p.set("csi_error_ratio", "1.5").unwrap_err().to_string().starts_with("csi_error_ratio"));
    /// ```
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), ChannelError> {
        use crate::units::{dbm_to_w, mbps_to_bps_hz};
        check_key(key)?;
        let top = key.split('.').next().unwrap_or(key);
        if SCENARIO_ONLY.contains(&top) {
            return Err(ChannelError::invalid(
                key,
                "describes how channels are drawn, which a given instance (--instance) no longer has; draw a new instance from a scenario instead",
            ));
        }
        let value = value.trim();
        let number = || -> Result<f64, ChannelError> {
            value
                .parse::<f64>()
                .map_err(|_| ChannelError::invalid(key, format!("`{value}` is not a number")))
        };
        // A dBm value is a power: one that is 0 W or ∞ in floating point is refused in the
        // user's unit (an EH target of 0 W would switch EH off without a word).
        let watts = || -> Result<f64, ChannelError> {
            let dbm = number()?;
            let w = dbm_to_w(dbm);
            if w > 0.0 && w.is_finite() {
                Ok(w)
            } else {
                Err(ChannelError::invalid(
                    key,
                    format!(
                        "{} dBm is {w} W in floating point: give a power between about −3000 and 3000 dBm",
                        crate::error::num(dbm)
                    ),
                ))
            }
        };
        let mut next = *self;
        match key {
            "p_max_dbm" => next.p_max_w = watts()?,
            "p_max_w" => next.p_max_w = number()?,
            "noise_dbm" => next.noise_w = watts()?,
            "noise_w" => next.noise_w = number()?,
            "noise_dec_dbm" => next.noise_dec_w = watts()?,
            "noise_dec_w" => next.noise_dec_w = number()?,
            "bandwidth_hz" => next.bandwidth_hz = number()?,
            "r_min_mbps" => next.r_min_bps_hz = mbps_to_bps_hz(number()?, self.bandwidth_hz),
            "r_min_bps_hz" => next.r_min_bps_hz = number()?,
            "csi_error_ratio" => next.csi_error_ratio = number()?,
            "design.error_model" | "error_model" => {
                next.error_model = value.trim_matches('"').parse().map_err(|e| match e {
                    ChannelError::InvalidField { reason, .. } => ChannelError::invalid(key, reason),
                    e => e,
                })?
            }
            "eh.c" => next.eh.c = number()?,
            "eh.d_w" | "eh.d" => next.eh.d = number()?,
            "eh.c_max_w" => next.eh.c_max_w = number()?,
            "eh.threshold_dbm" => next.eh.threshold_w = watts()?,
            "eh.threshold_w" => next.eh.threshold_w = number()?,
            "eh.enabled" => match value {
                "false" => next.eh.threshold_w = 0.0,
                "true" if self.eh.threshold_w > 0.0 => {}
                "true" => {
                    return Err(ChannelError::invalid(
                        key,
                        "the instance has no EH target to enable; set eh.threshold_dbm",
                    ));
                }
                other => {
                    return Err(ChannelError::invalid(
                        key,
                        format!("`{other}` is not true or false"),
                    ));
                }
            },
            other => {
                return Err(ChannelError::invalid(
                    other,
                    "unknown parameter (expected p_max_dbm, noise_dbm, noise_dec_dbm, bandwidth_hz, r_min_mbps, csi_error_ratio, design.error_model or eh.*)",
                ));
            }
        }
        next.validate("").map_err(|e| match e {
            ChannelError::InvalidField { reason, .. } => ChannelError::invalid(key, reason),
            e => e,
        })?;
        *self = next;
        Ok(())
    }

    /// The error model the worst cases are computed under: `error_model`, except that
    /// with ϱ = 0 both models are the nominal channel and the covariance arithmetic is
    /// used, so that every design coincides bit for bit with the non-robust one.
    pub fn worst_case_model(&self) -> ErrorModel {
        if self.csi_error_ratio == 0.0 {
            ErrorModel::Covariance
        } else {
            self.error_model
        }
    }

    /// Checks ranges; `prefix` is prepended to field names in errors (e.g. `params`).
    pub fn validate(&self, prefix: &str) -> Result<(), ChannelError> {
        let f = |name: &str| {
            if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            }
        };
        positive(&f("p_max_w"), self.p_max_w)?;
        positive(&f("noise_w"), self.noise_w)?;
        positive(&f("noise_dec_w"), self.noise_dec_w)?;
        non_negative(&f("r_min_bps_hz"), self.r_min_bps_hz)?;
        positive(&f("bandwidth_hz"), self.bandwidth_hz)?;
        let rho = finite(&f("csi_error_ratio"), self.csi_error_ratio)?;
        if !(0.0..1.0).contains(&rho) {
            return Err(ChannelError::invalid(
                f("csi_error_ratio"),
                format!("must lie in [0, 1), got {}", crate::error::num(rho)),
            ));
        }
        positive(&f("eh.c"), self.eh.c)?;
        finite(&f("eh.d"), self.eh.d)?;
        positive(&f("eh.c_max_w"), self.eh.c_max_w)?;
        non_negative(&f("eh.threshold_w"), self.eh.threshold_w)?;
        if self.eh.threshold_w >= self.eh.c_max_w {
            return Err(ChannelError::invalid(
                f("eh.threshold_w"),
                format!(
                    "target {} W is not below the harvester's saturation power C = {} W, so it can never be met",
                    crate::error::num(self.eh.threshold_w),
                    crate::error::num(self.eh.c_max_w)
                ),
            ));
        }
        Ok(())
    }
}
