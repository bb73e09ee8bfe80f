//! Validation: every value of a [`ScenarioConfig`] checked and converted to SI units, into
//! a [`Scenario`] that cannot hold a bad value.

use super::config::ScenarioConfig;
use super::realize::Scenario;
use crate::array::{Ula, Ura, most_square, unit};
use crate::error::{ChannelError, finite, non_negative, positive};
use crate::geometry::{Point3, distance};
use crate::params::{EhParams, SystemParams};
use crate::units::{dbm_to_w, mbps_to_bps_hz};

/// The largest surface a scenario may ask for (a solve at L = 2048 already takes minutes).
pub const MAX_RIS_ELEMENTS: usize = 4096;
/// The largest BS array.
pub const MAX_BS_ANTENNAS: usize = 256;
/// The most users.
pub const MAX_USERS: usize = 256;

impl ScenarioConfig {
    /// Checks every value and converts to SI units. Sizes are bounded
    /// ([`MAX_RIS_ELEMENTS`], [`MAX_BS_ANTENNAS`], [`MAX_USERS`]) so that a typo cannot ask
    /// for a 160 GB allocation.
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
        // Sizes a solve can hold: Θ and its CG workspaces are ~10 dense L×L complex
        // matrices (16 bytes an entry), the SDPs are (K+1)-sized per user.
        for (name, n, max) in [
            ("ris_elements", c.ris_elements, MAX_RIS_ELEMENTS),
            ("bs_antennas", c.bs_antennas, MAX_BS_ANTENNAS),
            ("users", c.users, MAX_USERS),
        ] {
            if n > max {
                let gib = 160.0 * (n as f64).powi(2) / f64::powi(2.0, 30);
                return Err(ChannelError::invalid(
                    name,
                    if name == "ris_elements" {
                        format!(
                            "{n} is beyond the supported {max}: Θ and its workspaces alone would need ~{gib:.0} GiB"
                        )
                    } else {
                        format!("{n} is beyond the supported {max}")
                    },
                ));
            }
        }
        let (n_y, n_z) = match c.ris_shape {
            None => most_square(c.ris_elements),
            Some([y, z]) => {
                // Checked: [4611686018427387905, 4] must not wrap around to L.
                if y.checked_mul(z) != Some(c.ris_elements) {
                    return Err(ChannelError::invalid(
                        "ris_shape",
                        format!("{y} × {z} does not equal ris_elements = {}", c.ris_elements),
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
        // A finite dBm value can still be no power at all in W (−1e300 dBm is 0 W, 1e300
        // dBm is ∞): say so in the user's unit.
        // The EH target too while EH is on: 0 W would switch EH off without a word.
        let eh_target =
            c.eh.enabled
                .then_some(("eh.threshold_dbm", c.eh.threshold_dbm));
        for (name, dbm) in [
            ("p_max_dbm", c.p_max_dbm),
            ("noise_dbm", c.noise_dbm),
            ("noise_dec_dbm", c.noise_dec_dbm),
        ]
        .into_iter()
        .chain(eh_target)
        {
            let w = dbm_to_w(dbm);
            if !(w > 0.0 && w.is_finite()) {
                return Err(ChannelError::invalid(
                    name,
                    format!(
                        "{} dBm is {w} W in floating point: give a power between about −3000 and 3000 dBm",
                        crate::error::num(dbm)
                    ),
                ));
            }
        }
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
            error_model: c.design.error_model,
        };
        // Field names in SI form would confuse a user who wrote dBm: re-map the prefix.
        params.validate("").map_err(|e| match e {
            ChannelError::InvalidField { field, reason } => ChannelError::InvalidField {
                field: match field.as_str() {
                    "eh.threshold_w" => "eh.threshold_dbm".into(),
                    "p_max_w" => "p_max_dbm".into(),
                    "noise_w" => "noise_dbm".into(),
                    "noise_dec_w" => "noise_dec_dbm".into(),
                    "r_min_bps_hz" => "r_min_mbps".into(),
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
