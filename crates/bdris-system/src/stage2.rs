//! Stage 2 (P5): the power-splitting ratios in closed form (model.md).
//!
//! Every user's R^o_m and R^p_m depend on β_m alone and increase with it, and the EH
//! constraint (eq. 31) reads β_m ≤ 1 − Ψ_m / (Σ_i s_m(v_i) + σ²). Hence
//! β_m* = min(1, 1 − Ψ_m / (Σ_i s_m(v_i) + σ²)); when that bound is ≤ 0 the EH target is
//! unreachable with these precoders.

use crate::eval::user_terms;
use crate::{CVec, Context};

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

/// β ≤ `beta` with (1 − β) S ≥ Ψ in floating point. When Ψ/S is below the spacing of
/// floats near 1 (Ψ = 1e-19 W against S = 1e-8 W at 135 dBm), 1 − Ψ/S rounds to 1 and
/// the harvested share (1 − β) S to 0: the design would miss its EH target by 100 %.
/// Stepping β down one float at a time restores it (a few steps at most); designs whose
/// share is short only by round-off (relative 1e-12) keep their β.
fn representable_beta(beta: f64, rf_in: f64, psi: f64) -> f64 {
    let mut b = beta;
    if (1.0 - b) * rf_in >= psi * (1.0 - 1e-12) {
        return b;
    }
    while b > 0.0 && (1.0 - b) * rf_in < psi {
        b = f64::from_bits(b.to_bits() - 1);
    }
    b
}

/// β* for precoders `streams` = [v₀, v₁, …, v_M] and equivalent channels `h`, with Ψ.
pub fn optimal_beta(cx: &Context, h: &[CVec], streams: &[&CVec]) -> Result<Vec<f64>, EhShortfall> {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    h.iter()
        .enumerate()
        .map(|(u, hu)| {
            let t = user_terms(hu, streams, p.csi_error_ratio, p.worst_case_model());
            let rf_in = t.s.iter().sum::<f64>() + p.noise_w;
            let bound = 1.0 - psi / rf_in;
            if bound > 0.0 {
                Ok(representable_beta(bound.min(1.0), rf_in, psi))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// 1 − Ψ/S rounds to 1 when Ψ/S < 2⁻⁵³; the returned β still leaves Ψ for the
    /// harvester, and an ordinary β is untouched.
    #[test]
    fn beta_leaves_the_eh_share_representable() {
        let (s, psi) = (1e-8, 1e-26);
        assert_eq!(1.0 - psi / s, 1.0);
        let b = representable_beta(1.0, s, psi);
        assert!(b < 1.0 && (1.0 - b) * s >= psi, "{b}");
        assert!(1.0 - b < 1e-15, "only the float spacing is given up");
        let ordinary = 1.0 - 1e-3 / 2.0;
        assert_eq!(representable_beta(ordinary, 2.0, 1e-3), ordinary);
    }

    /// The step stops at the first β whose share is exactly Ψ (S = 4, Ψ = 2⁻⁵⁰: β = 1 −
    /// 2⁻⁵² after two steps from 1, (1 − β) S = Ψ exactly), not one float later; and it
    /// never goes below 0, where no β meets Ψ (S < Ψ, which `optimal_beta` reports
    /// before asking).
    #[test]
    fn beta_steps_stop_at_the_first_float_that_leaves_psi() {
        let (s, psi) = (4.0, 4.0 * f64::EPSILON); // f64::EPSILON = 2⁻⁵²
        assert_eq!(representable_beta(1.0, s, psi), 1.0 - f64::EPSILON);
        assert_eq!((1.0 - (1.0 - f64::EPSILON)) * s, psi);
        assert_eq!(
            representable_beta(0.0, 1.0, 2.0).to_bits(),
            0.0f64.to_bits()
        );
    }
}
