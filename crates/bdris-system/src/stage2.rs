//! Stage 2 (P5): the power-splitting ratios in closed form (model.md).
//!
//! Every user's R^o_m and R^p_m depend on β_m alone and increase with it, and the EH
//! constraint (eq. 31) reads β_m ≤ 1 − Ψ_m / (Σ_i s_m(v_i) + σ²). Hence
//! β_m* = min(1, 1 − Ψ_m / (Σ_i s_m(v_i) + σ²)); when that bound is ≤ 0 the EH target is
//! unreachable with these precoders.

use crate::eval::user_terms;
use crate::{CVec, Instance};

/// A user whose EH target cannot be met with the given precoders.
#[derive(Clone, Debug, PartialEq)]
pub struct EhShortfall {
    /// The user (0-based).
    pub user: usize,
    /// Ψ_m, W.
    pub required_w: f64,
    /// Worst-case incoming RF power Σ_i s_m(v_i) + σ², W.
    pub available_w: f64,
}

/// β* for precoders `streams` = [v₀, v₁, …, v_M] and equivalent channels `h`, with Ψ.
pub fn optimal_beta(
    inst: &Instance,
    h: &[CVec],
    streams: &[&CVec],
    psi: f64,
) -> Result<Vec<f64>, EhShortfall> {
    let p = inst.params();
    h.iter()
        .enumerate()
        .map(|(u, hu)| {
            let t = user_terms(hu, streams, p.csi_error_ratio);
            let rf_in = t.s.iter().sum::<f64>() + p.noise_w;
            let bound = 1.0 - psi / rf_in;
            if bound > 0.0 {
                Ok(bound.min(1.0))
            } else {
                Err(EhShortfall {
                    user: u,
                    required_w: psi,
                    available_w: rf_in,
                })
            }
        })
        .collect()
}
