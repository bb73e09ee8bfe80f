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
}

impl SystemParams {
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
                format!("must lie in [0, 1), got {rho}"),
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
                    self.eh.threshold_w, self.eh.c_max_w
                ),
            ));
        }
        Ok(())
    }
}
