//! The per-solve context: an instance with what every stage derives from it, computed
//! once.

use crate::{CMat, CVec, Instance, SystemError, eh};

/// An instance with what a solve derives from it once: the RF input Ψ at which its
/// harvester yields the EH target ϑ (eq. 32; the same for every user), which Stages 1–3,
/// the feasibility checks and the candidate judges compare against, and the RIS–user
/// channels as one L × M matrix H_r, through which every Θ reaches the users.
///
/// ```
/// use bdris_channel::{Preset, ScenarioConfig};
/// use bdris_system::{Context, eh};
///
/// let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(1, 0).instance;
/// let cx = Context::new(&inst).unwrap();
/// assert_eq!(cx.psi(), eh::psi(&inst.params().eh).unwrap());
/// assert!(bdris_system::feasibility::necessary_conditions(&cx).is_ok());
/// ```
#[derive(Clone, Debug)]
pub struct Context<'a> {
    inst: &'a Instance,
    psi: f64,
    h_r: CMat,
}

impl<'a> Context<'a> {
    /// The context of `inst`; fails when its harvester gives no finite Ψ (the target at
    /// or above the saturation power: [`eh::psi_of`]).
    pub fn new(inst: &'a Instance) -> Result<Self, SystemError> {
        Ok(Context {
            inst,
            psi: eh::psi_of(&inst.params().eh)?,
            h_r: crate::eval::reflected_channels(inst),
        })
    }

    /// The context of `inst` with another Ψ (W, finite and ≥ 0; 0: no EH constraint), to
    /// study a stage on its own; an invalid Ψ is an error naming `psi`.
    pub fn with_psi(inst: &'a Instance, psi: f64) -> Result<Self, SystemError> {
        if !(psi.is_finite() && psi >= 0.0) {
            return Err(SystemError::invalid(
                "psi",
                format!("must be finite and ≥ 0, got {psi}"),
            ));
        }
        Ok(Context {
            inst,
            psi,
            h_r: crate::eval::reflected_channels(inst),
        })
    }

    /// The instance.
    pub fn inst(&self) -> &'a Instance {
        self.inst
    }

    /// Ψ, W: finite and ≥ 0.
    pub fn psi(&self) -> f64 {
        self.psi
    }

    /// H_r = [h_{r,1} … h_{r,M}], L × M.
    pub fn h_r(&self) -> &CMat {
        &self.h_r
    }

    /// The equivalent channels h_m = f_m + Gᴴ Θ h_{r,m} of `theta`
    /// ([`crate::eval::effective_channels`] with H_r formed once).
    pub fn channels(&self, theta: &CMat) -> Vec<CVec> {
        crate::eval::channels_through(self.inst, theta, &self.h_r)
    }
}
