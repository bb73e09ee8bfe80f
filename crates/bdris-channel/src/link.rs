//! Rician links with distance-dependent path loss (paper eq. 1):
//! `H = √ρ (√(ζ/(1+ζ)) H_LoS + √(1/(1+ζ)) H_NLoS)`, with `ρ = ρ₀ d^-α`, the LoS part a
//! product of steering vectors and the NLoS part i.i.d. CN(0, 1), so E|H_ij|² = ρ.

use crate::error::{ChannelError, non_negative, positive};
use crate::rng::StreamRng;
use crate::{C64, CMat};
use serde::{Deserialize, Serialize};

/// Large-scale and small-scale parameters of one kind of link.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkParams {
    /// Path loss at 1 m, ρ₀ (linear, e.g. 1e-3 for −30 dB).
    pub path_loss_ref: f64,
    /// Path-loss exponent α.
    pub exponent: f64,
    /// Rician factor ζ (linear). `inf` (TOML, `--set`) or `"inf"` (JSON) makes the link
    /// pure LoS.
    #[serde(with = "f64_or_inf")]
    pub rician_factor: f64,
}

/// A float that may be infinite: a number, or the string `"inf"` / `"infinity"` (JSON
/// numbers cannot be infinite); written back the same way.
mod f64_or_inf {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_infinite() && *x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_f64(*x)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Num {
            F(f64),
            S(String),
        }
        match Num::deserialize(d)? {
            Num::F(x) => Ok(x),
            Num::S(s) if matches!(s.to_ascii_lowercase().as_str(), "inf" | "infinity" | "+inf") => {
                Ok(f64::INFINITY)
            }
            Num::S(s) => Err(serde::de::Error::custom(format!(
                "expected a number or \"inf\", got \"{s}\""
            ))),
        }
    }
}

impl LinkParams {
    /// Large-scale gain ρ₀ d^-α at distance `d` metres.
    pub fn path_loss(&self, d: f64) -> f64 {
        self.path_loss_ref * d.powf(-self.exponent)
    }

    /// The (LoS, NLoS) amplitude weights √(ζ/(1+ζ)), √(1/(1+ζ)).
    pub fn weights(&self) -> (f64, f64) {
        if self.rician_factor.is_infinite() {
            (1.0, 0.0)
        } else {
            let z = self.rician_factor;
            ((z / (1.0 + z)).sqrt(), (1.0 / (1.0 + z)).sqrt())
        }
    }

    pub(crate) fn validate(&self, field: &str) -> Result<(), ChannelError> {
        positive(&format!("{field}.path_loss_ref"), self.path_loss_ref)?;
        // A passive link loses power: ρ₀ > 1 (a gain at 1 m) is a unit slip (dB for a
        // linear value), and ρ₀ far above it overflows the channels' products.
        if self.path_loss_ref > 1.0 {
            return Err(ChannelError::invalid(
                format!("{field}.path_loss_ref"),
                format!(
                    "must be ≤ 1 (a linear gain at 1 m: 1e-3 is −30 dB), got {:e}",
                    self.path_loss_ref
                ),
            ));
        }
        non_negative(&format!("{field}.exponent"), self.exponent)?;
        let z = self.rician_factor;
        if z.is_nan() || z < 0.0 {
            return Err(ChannelError::invalid(
                format!("{field}.rician_factor"),
                format!(
                    "must be ≥ 0 (inf for pure LoS), got {}",
                    crate::error::num(z)
                ),
            ));
        }
        Ok(())
    }

    /// Draws the link matrix for a given LoS matrix (unit-modulus entries) at distance `d`:
    /// the NLoS entries are drawn column by column from `rng`, even for a pure-LoS link,
    /// so that the random stream does not depend on ζ.
    pub fn draw(&self, los: &CMat, d: f64, rng: &mut StreamRng) -> CMat {
        let (wl, wn) = self.weights();
        let amp = self.path_loss(d).sqrt();
        let mut h = CMat::zeros(los.nrows(), los.ncols());
        for j in 0..los.ncols() {
            for i in 0..los.nrows() {
                let nlos = rng.complex_normal();
                h[(i, j)] = (los[(i, j)] * wl + nlos * wn) * C64::from(amp);
            }
        }
        h
    }
}
