//! A user's worst-case useful and interfering powers under either error model, the
//! worst-case rate and the optimal common-rate split.

use crate::CVec;
use bdris_channel::ErrorModel;

/// Worst-case power terms of one user for every stream: s_i = |hᴴv_i|² − δ²‖v_i‖²,
/// q_i = |hᴴv_i|² + δ²‖v_i‖², with δ² = ϱ‖h‖².
#[derive(Clone, Debug)]
pub struct UserTerms {
    /// ‖h‖².
    pub gain: f64,
    /// δ².
    pub delta2: f64,
    /// Worst-case useful powers s_i (stream 0 is the common stream).
    pub s: Vec<f64>,
    /// Worst-case interfering powers q_i.
    pub q: Vec<f64>,
}

/// The worst-case terms of a user with channel `h` for `streams` = [v₀, …, v_M], with
/// δ² = ϱ‖h‖² (`csi_error_ratio` ϱ) read under `model`:
/// covariance s_i = |hᴴv_i|² − δ²‖v_i‖², q_i = |hᴴv_i|² + δ²‖v_i‖² (Lemma 1);
/// vector s_i = (max(0, |hᴴv_i| − δ‖v_i‖))², q_i = (|hᴴv_i| + δ‖v_i‖)² (the exact
/// minimum and maximum of |(h + Δh)ᴴ v_i|² over ‖Δh‖ ≤ δ).
///
/// ```
/// use bdris_system::eval::user_terms;
/// use bdris_system::{C64, CVec};
/// use bdris_channel::ErrorModel;
///
/// let h = CVec::from_vec(vec![C64::new(3.0, 0.0), C64::new(0.0, 4.0)]); // ‖h‖ = 5
/// let v = CVec::from_vec(vec![C64::new(1.0, 0.0), C64::new(0.0, 0.0)]); // hᴴv = 3
/// // ϱ = 0.04: δ² = 1, δ = 1.
/// let cov = user_terms(&h, &[&v], 0.04, ErrorModel::Covariance);
/// assert!((cov.s[0] - 8.0).abs() < 1e-12 && (cov.q[0] - 10.0).abs() < 1e-12);
/// let vec = user_terms(&h, &[&v], 0.04, ErrorModel::Vector);
/// assert!((vec.s[0] - 4.0).abs() < 1e-12 && (vec.q[0] - 16.0).abs() < 1e-12);
/// ```
pub fn user_terms(
    h: &CVec,
    streams: &[&CVec],
    csi_error_ratio: f64,
    model: ErrorModel,
) -> UserTerms {
    let gain = h.norm_squared();
    let delta2 = csi_error_ratio * gain;
    let (mut s, mut q) = (
        Vec::with_capacity(streams.len()),
        Vec::with_capacity(streams.len()),
    );
    for v in streams {
        let a = h.dotc(v).norm_sqr();
        let pw = v.norm_squared();
        let (si, qi) = vector_or_covariance_terms(a, pw, delta2, model);
        s.push(si);
        q.push(qi);
    }
    UserTerms { gain, delta2, s, q }
}

/// The worst-case useful and interfering powers (s, q) of one stream with
/// a = |hᴴv|², pw = ‖v‖² and δ² under `model` (see [`user_terms`]).
#[inline]
pub fn vector_or_covariance_terms(a: f64, pw: f64, delta2: f64, model: ErrorModel) -> (f64, f64) {
    match model {
        ErrorModel::Covariance => (a - delta2 * pw, a + delta2 * pw),
        ErrorModel::Vector => {
            let (r, e) = (a.sqrt(), (delta2 * pw).sqrt());
            let low = (r - e).max(0.0);
            (low * low, (r + e) * (r + e))
        }
    }
}

/// Worst-case rate log2(1 + β s / (β I + σ̄²)), 0 for s ≤ 0.
pub fn wc_rate(beta: f64, s: f64, interference: f64, noise_bar: f64) -> f64 {
    if s <= 0.0 {
        0.0
    } else {
        (beta * s / (beta * interference + noise_bar)).ln_1p() / std::f64::consts::LN_2
    }
}

/// The common-rate split: deficits plus an equal share of the margin. Returns the shares
/// and the margin.
pub fn split_common(r_common: &[f64], r_private: &[f64], r_min: f64) -> (Vec<f64>, f64) {
    let m = r_common.len() as f64;
    let min_o = r_common.iter().copied().fold(f64::INFINITY, f64::min);
    let deficits: Vec<f64> = r_private.iter().map(|&rp| (r_min - rp).max(0.0)).collect();
    let margin = min_o - deficits.iter().sum::<f64>();
    let share = margin.max(0.0) / m;
    (deficits.iter().map(|d| d + share).collect(), margin)
}
