//! The schema of a scenario file and the `default` and `paper` presets (every default of
//! `model.md`).

use crate::array::ArrayConfig;
use crate::error::ChannelError;
use crate::geometry::GeometryConfig;
use crate::link::LinkParams;
use serde::{Deserialize, Serialize};

/// Named starting points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The paper's values with noise −80 dBm and ϑ = −160 dBm (feasible; see model.md).
    Default,
    /// The same with the paper's ϑ = −28 dBm, which is infeasible in its own geometry.
    Paper,
}

impl std::str::FromStr for Preset {
    type Err = ChannelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "default" => Ok(Preset::Default),
            "paper" => Ok(Preset::Paper),
            other => Err(ChannelError::invalid(
                "preset",
                format!("unknown preset `{other}` (expected `default` or `paper`)"),
            )),
        }
    }
}

/// Energy-harvesting configuration (powers in the units their names say).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EhConfig {
    /// `false` removes the EH constraint (target 0 W).
    pub enabled: bool,
    /// Sigmoid steepness c, 1/W.
    pub c: f64,
    /// Sigmoid turn-on point d, W.
    pub d_w: f64,
    /// Saturation power C, W.
    pub c_max_w: f64,
    /// Harvested DC target ϑ, dBm.
    pub threshold_dbm: f64,
}

/// The three kinds of link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinksConfig {
    /// BS → RIS (G).
    pub bs_ris: LinkParams,
    /// RIS → user (h_r).
    pub ris_user: LinkParams,
    /// BS → user, direct (f).
    pub bs_user: LinkParams,
}

/// A scenario as written in a file. Build a [`Scenario`](crate::Scenario) from it with
/// [`ScenarioConfig::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// BS antennas K.
    pub bs_antennas: usize,
    /// RIS elements L.
    pub ris_elements: usize,
    /// URA shape `[L_y, L_z]`; the most square factorization of L when absent.
    #[serde(default)]
    pub ris_shape: Option<[usize; 2]>,
    /// Users M.
    pub users: usize,
    /// Transmit power budget, dBm.
    pub p_max_dbm: f64,
    /// Antenna noise σ², dBm.
    pub noise_dbm: f64,
    /// Decoding-circuit noise σ_d², dBm.
    pub noise_dec_dbm: f64,
    /// Bandwidth, Hz.
    pub bandwidth_hz: f64,
    /// QoS target per user, Mbit/s.
    pub r_min_mbps: f64,
    /// CSI error ratio ϱ ∈ [0, 1).
    pub csi_error_ratio: f64,
    /// Energy harvesting.
    pub eh: EhConfig,
    /// Positions.
    pub geometry: GeometryConfig,
    /// Array orientations.
    pub arrays: ArrayConfig,
    /// Path loss and Rician factors.
    pub links: LinksConfig,
    /// Design-problem settings that are not channel parameters (the error model).
    /// Optional in files; written only when not the default.
    #[serde(default, skip_serializing_if = "DesignConfig::is_default")]
    pub design: DesignConfig,
}

/// Design-problem settings of a scenario (`[design]` in a file).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignConfig {
    /// What the CSI error bound bounds: `covariance` (Lemma 1, default) or `vector`.
    #[serde(default)]
    pub error_model: crate::params::ErrorModel,
}

impl DesignConfig {
    /// True when every field has its default.
    pub fn is_default(&self) -> bool {
        *self == DesignConfig::default()
    }
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        ScenarioConfig::preset(Preset::Default)
    }
}

impl ScenarioConfig {
    /// The values of a preset (model.md, "Scenario defaults" and "Presets").
    pub fn preset(p: Preset) -> Self {
        let link = |exponent, rician_factor| LinkParams {
            path_loss_ref: 1e-3,
            exponent,
            rician_factor,
        };
        ScenarioConfig {
            bs_antennas: 3,
            ris_elements: 30,
            ris_shape: None,
            users: 4,
            p_max_dbm: 30.0,
            noise_dbm: -80.0,
            noise_dec_dbm: -80.0,
            bandwidth_hz: 1e6,
            r_min_mbps: 0.1,
            csi_error_ratio: 0.01,
            eh: EhConfig {
                enabled: true,
                c: 6400.0,
                d_w: 0.003,
                c_max_w: 2e-4,
                threshold_dbm: match p {
                    Preset::Default => -160.0,
                    Preset::Paper => -28.0,
                },
            },
            geometry: GeometryConfig::default(),
            arrays: ArrayConfig::default(),
            links: LinksConfig {
                bs_ris: link(2.0, 5.0),
                ris_user: link(2.5, 5.0),
                bs_user: link(4.0, 3.0),
            },
            design: DesignConfig::default(),
        }
    }
}
