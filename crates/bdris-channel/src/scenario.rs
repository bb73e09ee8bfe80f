//! Scenario configuration: every default of `model.md`, the `default` and `paper`
//! presets, TOML/JSON loading with strict checking, and the validated [`Scenario`] that
//! draws realizations.
//!
//! A scenario file either names a base preset (`preset = "default"`), and then lists only
//! the fields it changes, or gives every field. Unknown fields are rejected everywhere.
//!
//! ```toml
//! preset = "default"
//! p_max_dbm = 40.0
//! ris_elements = 64
//! [links.ris_user]
//! path_loss_ref = 1e-3
//! exponent = 2.2
//! rician_factor = 5.0
//! ```

use crate::array::{ArrayConfig, Ula, Ura, most_square, unit};
use crate::error::{ChannelError, finite, non_negative, positive};
use crate::geometry::{GeometryConfig, Point3, direction, distance};
use crate::instance::Instance;
use crate::link::LinkParams;
use crate::params::{EhParams, SystemParams};
use crate::rng::StreamRng;
use crate::units::{dbm_to_w, mbps_to_bps_hz};
use crate::{CMat, CVec};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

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

/// A scenario as written in a file. Build a [`Scenario`] from it with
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
        }
    }

    /// Parses a TOML scenario; `what` names the source in errors.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Self, ChannelError> {
        let v: Value = toml::from_str(text).map_err(|e| ChannelError::Parse {
            what: what.to_string(),
            message: e.to_string(),
        })?;
        Self::from_value(v, what)
    }

    /// Parses a JSON scenario; `what` names the source in errors.
    pub fn from_json_str(text: &str, what: &str) -> Result<Self, ChannelError> {
        let v: Value = serde_json::from_str(text).map_err(|e| ChannelError::Parse {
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
        let parsed: Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .map_err(|e| ChannelError::invalid(path, format!("cannot parse `{value}`: {e}")))
            .and_then(|t| {
                serde_json::to_value(&t["v"])
                    .map_err(|e| ChannelError::invalid(path, e.to_string()))
            })?;
        let mut root = serde_json::to_value(&*self).expect("scenario serialization cannot fail");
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
        serde_path_to_error::deserialize(v).map_err(|e| parse_err(describe(&e)))
    }

    /// Checks every value and converts to SI units.
    pub fn validate(&self) -> Result<Scenario, ChannelError> {
        let c = self;
        for (name, n) in [
            ("bs_antennas", c.bs_antennas),
            ("ris_elements", c.ris_elements),
            ("users", c.users),
        ] {
            if n == 0 {
                return Err(ChannelError::invalid(name, "must be ≥ 1"));
            }
        }
        let (n_y, n_z) = match c.ris_shape {
            None => most_square(c.ris_elements),
            Some([y, z]) => {
                if y * z != c.ris_elements {
                    return Err(ChannelError::invalid(
                        "ris_shape",
                        format!(
                            "{y} × {z} = {} does not equal ris_elements = {}",
                            y * z,
                            c.ris_elements
                        ),
                    ));
                }
                (y, z)
            }
        };
        for (name, x) in [
            ("p_max_dbm", c.p_max_dbm),
            ("noise_dbm", c.noise_dbm),
            ("noise_dec_dbm", c.noise_dec_dbm),
        ] {
            finite(name, x)?;
        }
        positive("bandwidth_hz", c.bandwidth_hz)?;
        non_negative("r_min_mbps", c.r_min_mbps)?;
        if c.eh.enabled {
            finite("eh.threshold_dbm", c.eh.threshold_dbm)?;
        }
        non_negative("geometry.user_radius", c.geometry.user_radius)?;
        for (name, p) in [
            ("geometry.bs", &c.geometry.bs),
            ("geometry.ris", &c.geometry.ris),
            ("geometry.user_center", &c.geometry.user_center),
        ] {
            for (i, &x) in p.iter().enumerate() {
                finite(&format!("{name}[{i}]"), x)?;
            }
        }
        if distance(&c.geometry.bs, &c.geometry.ris) == 0.0 {
            return Err(ChannelError::invalid(
                "geometry.ris",
                "coincides with geometry.bs",
            ));
        }
        let axis = |name: &str, a: &Point3| {
            unit(a).ok_or_else(|| ChannelError::invalid(name, "must be a non-zero finite vector"))
        };
        let bs_axis = axis("arrays.bs_axis", &c.arrays.bs_axis)?;
        let ris_y = axis("arrays.ris_axis_y", &c.arrays.ris_axis_y)?;
        let ris_z = axis("arrays.ris_axis_z", &c.arrays.ris_axis_z)?;
        c.links.bs_ris.validate("links.bs_ris")?;
        c.links.ris_user.validate("links.ris_user")?;
        c.links.bs_user.validate("links.bs_user")?;
        let params = SystemParams {
            p_max_w: dbm_to_w(c.p_max_dbm),
            noise_w: dbm_to_w(c.noise_dbm),
            noise_dec_w: dbm_to_w(c.noise_dec_dbm),
            r_min_bps_hz: mbps_to_bps_hz(c.r_min_mbps, c.bandwidth_hz),
            bandwidth_hz: c.bandwidth_hz,
            csi_error_ratio: c.csi_error_ratio,
            eh: EhParams {
                c: c.eh.c,
                d: c.eh.d_w,
                c_max_w: c.eh.c_max_w,
                threshold_w: if c.eh.enabled {
                    dbm_to_w(c.eh.threshold_dbm)
                } else {
                    0.0
                },
            },
        };
        // Field names in SI form would confuse a user who wrote dBm: re-map the prefix.
        params.validate("").map_err(|e| match e {
            ChannelError::InvalidField { field, reason } => ChannelError::InvalidField {
                field: match field.as_str() {
                    "eh.threshold_w" => "eh.threshold_dbm".into(),
                    "eh.d" => "eh.d_w".into(),
                    _ => field,
                },
                reason,
            },
            other => other,
        })?;
        Ok(Scenario {
            config: c.clone(),
            bs_array: Ula {
                n: c.bs_antennas,
                axis: bs_axis,
            },
            ris_array: Ura {
                n_y,
                n_z,
                axis_y: ris_y,
                axis_z: ris_z,
            },
            params,
        })
    }
}

/// "field.path: message" from a path-tracking deserializer error.
pub(crate) fn describe(e: &serde_path_to_error::Error<serde_json::Error>) -> String {
    let path = e.path().to_string();
    if path == "." || path.is_empty() {
        e.inner().to_string()
    } else {
        format!("{path}: {}", e.inner())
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

/// A validated scenario: it cannot hold NaN, zero sizes or inconsistent shapes.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    config: ScenarioConfig,
    bs_array: Ula,
    ris_array: Ura,
    params: SystemParams,
}

/// One drawn realization: user positions and the instance they give.
#[derive(Clone, Debug, PartialEq)]
pub struct Realization {
    /// User positions, m.
    pub users: Vec<Point3>,
    /// Channels and parameters.
    pub instance: Instance,
}

impl Scenario {
    /// The configuration it was built from.
    pub fn config(&self) -> &ScenarioConfig {
        &self.config
    }
    /// The BS array.
    pub fn bs_array(&self) -> &Ula {
        &self.bs_array
    }
    /// The RIS array.
    pub fn ris_array(&self) -> &Ura {
        &self.ris_array
    }
    /// Parameters in SI units.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }

    /// Draws realization `index` of `seed`: a pure function of the two.
    ///
    /// Order of draws on the ChaCha20 stream (fixed, part of the reproducibility
    /// promise): the M user positions (radius, angle), then G's NLoS entries column by
    /// column, then each h_{r,m}, then each f_m.
    pub fn realize(&self, seed: u64, index: u64) -> Realization {
        let mut rng = StreamRng::new(seed, index);
        let g = &self.config.geometry;
        let users: Vec<Point3> = (0..self.config.users)
            .map(|_| g.draw_user(&mut rng))
            .collect();
        let links = &self.config.links;

        // G = a_RIS(arrival from BS) a_BS(departure to RIS)ᴴ.
        let a_ris = self.ris_array.steering(&direction(&g.ris, &g.bs));
        let a_bs = self.bs_array.steering(&direction(&g.bs, &g.ris));
        let los_g = &a_ris * a_bs.adjoint();
        let gm = links.bs_ris.draw(&los_g, distance(&g.bs, &g.ris), &mut rng);

        let column = |v: CVec| CMat::from_column_slice(v.len(), 1, v.as_slice());
        let h_r: Vec<CVec> = users
            .iter()
            .map(|u| {
                let los = column(self.ris_array.steering(&direction(&g.ris, u)));
                links
                    .ris_user
                    .draw(&los, distance(&g.ris, u), &mut rng)
                    .column(0)
                    .into_owned()
            })
            .collect();
        let f: Vec<CVec> = users
            .iter()
            .map(|u| {
                let los = column(self.bs_array.steering(&direction(&g.bs, u)));
                links
                    .bs_user
                    .draw(&los, distance(&g.bs, u), &mut rng)
                    .column(0)
                    .into_owned()
            })
            .collect();
        let instance = Instance::new(gm, h_r, f, self.params)
            .expect("a validated scenario draws finite channels of consistent sizes");
        Realization { users, instance }
    }
}
