//! A validated scenario and its realizations: user positions and channels as a pure
//! function of (seed, realization index).

use super::config::ScenarioConfig;
use crate::array::{Ula, Ura};
use crate::geometry::{Point3, direction, distance};
use crate::instance::Instance;
use crate::params::SystemParams;
use crate::rng::StreamRng;
use crate::{CMat, CVec};

/// A validated scenario: it cannot hold NaN, zero sizes or inconsistent shapes.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    // Built only by `ScenarioConfig::validate` (validate.rs).
    pub(super) config: ScenarioConfig,
    pub(super) bs_array: Ula,
    pub(super) ris_array: Ura,
    pub(super) params: SystemParams,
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
    ///
    /// # Examples
    /// ```
    /// use bdris_channel::{Preset, ScenarioConfig};
    ///
    /// let mut config = ScenarioConfig::preset(Preset::Default);
    /// config.set("ris_elements", "16").unwrap();
    /// let scenario = config.validate().unwrap();
    /// let r = scenario.realize(7, 2);
    /// assert_eq!((r.instance.l(), r.instance.k(), r.instance.m()), (16, 3, 4));
    /// assert_eq!(r.users.len(), 4);
    /// assert_eq!(scenario.realize(7, 2), r, "a pure function of (seed, index)");
    /// assert_ne!(scenario.realize(7, 3).instance, r.instance);
    /// ```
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
