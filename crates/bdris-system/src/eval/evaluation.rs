//! The full evaluation of a design: rates, split, harvesting, every slack and check.

use super::channels::effective_channels;
use super::terms::{UserTerms, split_common, user_terms, wc_rate};
use crate::design::Design;
use crate::eh;
use crate::error::SystemError;
use crate::{C64, CMat, CVec, Instance};
use bdris_manifold::faer_bridge::{SEQ, view};
use serde::{Deserialize, Serialize};

/// Tolerance of the feasibility checks (relative where a scale exists).
pub const CHECK_TOL: f64 = 1e-6;

/// ‖ΘΘᴴ − I‖_F. The product is faer's (sequential), several times faster than nalgebra's
/// complex product at large L, and the evaluator runs after every stage. A diagonal Θ (a
/// single-connected RIS) skips the O(L³) product: ΘΘᴴ is then diag(|θ_l|²), and the O(L²) test for zero
/// off-diagonals is what it costs.
pub fn unitarity_error(theta: &CMat) -> f64 {
    let n = theta.nrows();
    if n == theta.ncols() && is_diagonal(theta) {
        let sum: f64 = (0..n)
            .map(|l| (theta[(l, l)].norm_sqr() - 1.0).powi(2))
            .sum();
        return sum.sqrt();
    }
    let t = view(theta);
    // ΘΘᴴ is Hermitian (for any shape of Θ): its lower triangle (half the product), the
    // strictly lower entries counted twice.
    use faer::linalg::matmul::triangular::{BlockStructure, matmul};
    let mut tt = faer::Mat::<C64>::zeros(n, n);
    matmul(
        tt.as_mut(),
        BlockStructure::TriangularLower,
        faer::Accum::Replace,
        t,
        BlockStructure::Rectangular,
        t.adjoint(),
        BlockStructure::Rectangular,
        C64::new(1.0, 0.0),
        SEQ,
    );
    let (mut diag, mut off) = (0.0, 0.0);
    for j in 0..n {
        diag += (tt[(j, j)].re - 1.0).powi(2) + tt[(j, j)].im.powi(2);
        for i in j + 1..n {
            off += tt[(i, j)].norm_sqr();
        }
    }
    (diag + 2.0 * off).sqrt()
}

/// Every off-diagonal entry of the square `a` is exactly zero.
fn is_diagonal(a: &CMat) -> bool {
    let n = a.nrows();
    let zero = C64::new(0.0, 0.0);
    a.as_slice()
        .iter()
        .enumerate()
        .all(|(k, z)| k % n == k / n || *z == zero)
}

/// Per-user figures of an evaluation (the field names of the cross-check files).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UserEvaluation {
    /// Worst-case common-stream rate R^o_m, bit/s/Hz.
    #[serde(rename = "R_common_bps_hz")]
    pub r_common: f64,
    /// Worst-case private rate R^p_m, bit/s/Hz.
    #[serde(rename = "R_private_bps_hz")]
    pub r_private: f64,
    /// Common-rate share r^c_m of the optimal split.
    #[serde(rename = "common_rate_bps_hz")]
    pub common_rate: f64,
    /// r^c_m + R^p_m.
    #[serde(rename = "rate_bps_hz")]
    pub rate: f64,
    /// β_m.
    pub beta: f64,
    /// δ_m².
    pub delta2: f64,
    /// ‖h_m‖².
    pub gain_h2: f64,
    /// Worst-case incoming RF power Σ_i s_m(v_i) + σ², W.
    pub rf_in_w: f64,
    /// Power sent to the harvester, (1 − β_m) rf_in, W.
    pub eh_rf_w: f64,
    /// Ψ_m, W.
    pub psi_w: f64,
    /// Harvested DC power, dBm (−∞ with no power at the harvester, which JSON writes as
    /// `null` and reads back as −∞).
    #[serde(deserialize_with = "null_is_minus_infinity")]
    pub eh_dc_dbm: f64,
    /// The worst-case useful power of the common stream is negative.
    pub neg_common_signal: bool,
    /// The worst-case useful power of the private stream is negative.
    pub neg_private_signal: bool,
}

fn null_is_minus_infinity<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
}

/// Constraint slacks (≥ 0 when satisfied).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Slacks {
    /// rate_m − R_min.
    pub qos: Vec<f64>,
    /// R^o_m − Σ_k r^c_k.
    pub common_rate: Vec<f64>,
    /// P_max − Σ ‖v_i‖², W.
    pub power_w: f64,
    /// Ê_m − Ψ_m, W.
    pub eh_w: Vec<f64>,
    /// (Ê_m − Ψ_m) / Ψ_m (Ê_m − Ψ_m when Ψ_m = 0).
    pub eh_rel: Vec<f64>,
    /// ‖Θ Θᴴ − I‖_F.
    pub unitarity_err_fro: f64,
}

/// Which constraints hold (within [`CHECK_TOL`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// QoS.
    pub qos: bool,
    /// Common-rate decodability.
    pub common_rate: bool,
    /// r^c ≥ 0.
    pub common_rates_nonneg: bool,
    /// Power budget.
    pub power: bool,
    /// Energy harvesting.
    pub eh: bool,
    /// 0 ≤ β ≤ 1.
    pub beta_range: bool,
    /// Θ unitary.
    pub unitary: bool,
    /// Worst-case useful powers non-negative.
    pub signal_terms_nonneg: bool,
}

/// The full evaluation of a design on an instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Sum-rate with the optimal split, min_m R^o_m + Σ_m R^p_m (bit/s/Hz).
    pub sum_rate_bps_hz: f64,
    /// The same in Mbit/s.
    pub sum_rate_mbps: f64,
    /// Per-user figures.
    pub users: Vec<UserEvaluation>,
    /// Slacks.
    pub slack: Slacks,
    /// Checks.
    pub checks: Checks,
    /// All checks hold.
    pub feasible: bool,
    /// min_m R^o_m − Σ_m max(0, R_min − R^p_m): what is left of the common rate after
    /// covering every QoS deficit (negative: the QoS targets cannot all be met).
    pub split_margin_bps_hz: f64,
}

/// Evaluates a design: worst-case rates, split, harvesting and every constraint.
///
/// # Examples
/// The starting design of Algorithm 1 evaluated on the default instance:
/// ```
/// use bdris_channel::{Preset, ScenarioConfig};
/// use bdris_system::{CMat, ao::initial_design, evaluate};
///
/// let inst = ScenarioConfig::preset(Preset::Default).validate().unwrap().realize(1, 0).instance;
/// let d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
/// let ev = evaluate(&inst, &d).unwrap();
/// // The sum-rate is the smallest common rate plus the private rates (eq. 21).
/// let min_common = ev.users.iter().map(|u| u.r_common).fold(f64::INFINITY, f64::min);
/// let private: f64 = ev.users.iter().map(|u| u.r_private).sum();
/// assert!((ev.sum_rate_bps_hz - (min_common + private)).abs() < 1e-12);
/// assert!(ev.checks.power && ev.checks.unitary);
/// ```
pub fn evaluate(inst: &Instance, d: &Design) -> Result<Evaluation, SystemError> {
    evaluate_with(inst, d, None)
}

/// [`evaluate`], with ‖ΘΘᴴ − I‖_F given when the caller knows it (the same Θ as an
/// evaluated design: Stages 1 and 2 leave Θ alone, so they skip the O(L³) check).
pub(super) fn evaluate_with(
    inst: &Instance,
    d: &Design,
    unitarity: Option<f64>,
) -> Result<Evaluation, SystemError> {
    d.check(inst)?;
    let p = inst.params();
    let psi = eh::psi_of(&p.eh)?;
    let h = effective_channels(inst, &d.theta);
    let streams: Vec<&CVec> = std::iter::once(&d.v0).chain(d.v.iter()).collect();
    let m = inst.m();
    let mut users = Vec::with_capacity(m);
    for (u, hu) in h.iter().enumerate() {
        let UserTerms { gain, delta2, s, q } =
            user_terms(hu, &streams, p.csi_error_ratio, p.worst_case_model());
        let beta = d.beta[u];
        let nb = beta * p.noise_w + p.noise_dec_w;
        let q_all: f64 = q[1..].iter().sum();
        let r_common = wc_rate(beta, s[0], q_all, nb);
        let r_private = wc_rate(beta, s[u + 1], q_all - q[u + 1], nb);
        let rf_in = s.iter().sum::<f64>() + p.noise_w;
        let eh_rf = (1.0 - beta) * rf_in;
        let dc = eh::harvested(&p.eh, eh_rf);
        users.push(UserEvaluation {
            r_common,
            r_private,
            common_rate: 0.0,
            rate: 0.0,
            beta,
            delta2,
            gain_h2: gain,
            rf_in_w: rf_in,
            eh_rf_w: eh_rf,
            psi_w: psi,
            eh_dc_dbm: bdris_channel::units::w_to_dbm(dc),
            neg_common_signal: s[0] < 0.0,
            neg_private_signal: s[u + 1] < 0.0,
        });
    }
    let ro: Vec<f64> = users.iter().map(|x| x.r_common).collect();
    let rp: Vec<f64> = users.iter().map(|x| x.r_private).collect();
    let (shares, margin) = split_common(&ro, &rp, p.r_min_bps_hz);
    let total_shares: f64 = shares.iter().sum();
    for (x, c) in users.iter_mut().zip(&shares) {
        x.common_rate = *c;
        x.rate = c + x.r_private;
    }
    let min_o = ro.iter().copied().fold(f64::INFINITY, f64::min);
    let sum_rate = min_o + rp.iter().sum::<f64>();
    let unitarity_err_fro = unitarity.unwrap_or_else(|| unitarity_error(&d.theta));
    let slack = Slacks {
        qos: users.iter().map(|x| x.rate - p.r_min_bps_hz).collect(),
        common_rate: ro.iter().map(|r| r - total_shares).collect(),
        power_w: p.p_max_w - d.power(),
        eh_w: users.iter().map(|x| x.eh_rf_w - psi).collect(),
        eh_rel: users
            .iter()
            .map(|x| {
                if psi > 0.0 {
                    (x.eh_rf_w - psi) / psi
                } else {
                    x.eh_rf_w - psi
                }
            })
            .collect(),
        unitarity_err_fro,
    };
    let checks = Checks {
        qos: slack.qos.iter().all(|s| *s >= -CHECK_TOL),
        common_rate: slack.common_rate.iter().all(|s| *s >= -CHECK_TOL),
        common_rates_nonneg: shares.iter().all(|c| *c >= 0.0),
        power: slack.power_w >= -CHECK_TOL * p.p_max_w,
        eh: slack.eh_rel.iter().all(|s| *s >= -CHECK_TOL),
        beta_range: d.beta.iter().all(|b| (0.0..=1.0).contains(b)),
        unitary: slack.unitarity_err_fro <= CHECK_TOL,
        signal_terms_nonneg: users
            .iter()
            .all(|x| !x.neg_common_signal && !x.neg_private_signal),
    };
    let feasible = checks.qos
        && checks.common_rate
        && checks.common_rates_nonneg
        && checks.power
        && checks.eh
        && checks.beta_range
        && checks.unitary
        && checks.signal_terms_nonneg;
    Ok(Evaluation {
        sum_rate_bps_hz: sum_rate,
        sum_rate_mbps: bdris_channel::units::bps_hz_to_mbps(sum_rate, p.bandwidth_hz),
        users,
        slack,
        checks,
        feasible,
        split_margin_bps_hz: margin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unitarity_error_known_answers() {
        // A unitary 3 × 3 (a permutation with phases): zero to rounding.
        let mut u = CMat::zeros(3, 3);
        u[(0, 1)] = C64::from_polar(1.0, 0.3);
        u[(1, 2)] = C64::from_polar(1.0, -1.1);
        u[(2, 0)] = C64::new(0.0, 1.0);
        assert!(unitarity_error(&u) < 1e-15);
        // 2I (n = 4): ΘΘᴴ − I = 3I, Frobenius norm 3·√4 = 6. Rectangular inputs work too.
        let d = CMat::identity(4, 4) * C64::new(2.0, 0.0);
        assert!((unitarity_error(&d) - 6.0).abs() < 1e-14);
        let mut r = CMat::zeros(2, 3);
        r[(0, 0)] = C64::new(1.0, 0.0);
        r[(1, 1)] = C64::new(0.0, 1.0);
        assert!(unitarity_error(&r) < 1e-15);
        // A diagonal Θ takes the O(L²) path, one off-diagonal entry the product: both give
        // ‖ΘΘᴴ − I‖_F (moduli 1, 2, 0.5: √(0 + 9 + 0.75²); the entry ε = 1e-7 puts
        // ε·|θ₃| into two entries of ΘΘᴴ and ε² into one: the norm moves by O(ε²)).
        let mut t = CMat::zeros(3, 3);
        t[(0, 0)] = C64::from_polar(1.0, 0.7);
        t[(1, 1)] = C64::from_polar(2.0, -2.0);
        t[(2, 2)] = C64::from_polar(0.5, 3.0);
        let exact = (9.0f64 + 0.5625).sqrt();
        assert!((unitarity_error(&t) - exact).abs() < 1e-14);
        t[(0, 2)] = C64::new(1e-7, 0.0);
        assert!((unitarity_error(&t) - exact).abs() < 1e-9);
        // A dense square Θ (the lower triangle of ΘΘᴴ, off-diagonal entries twice) against
        // the whole product: the same norm to rounding.
        let a = CMat::from_fn(7, 7, |i, j| {
            C64::new((i * 3 + j) as f64 * 0.1, (i as f64 - j as f64) * 0.05)
        });
        let full = (&a * a.adjoint() - CMat::identity(7, 7)).norm();
        assert!((unitarity_error(&a) - full).abs() <= 1e-12 * full);
        // A tall Θ (3 × 2, orthonormal columns, zero off its leading diagonal): ΘΘᴴ =
        // diag(1, 1, 0), error 1; it is not square, so not the diagonal path.
        let mut tall = CMat::zeros(3, 2);
        tall[(0, 0)] = C64::from_polar(1.0, 0.4);
        tall[(1, 1)] = C64::from_polar(1.0, -0.9);
        assert!((unitarity_error(&tall) - 1.0).abs() < 1e-15);
    }

    /// Which Θ take the O(L²) path: exactly the square ones with every off-diagonal entry
    /// 0 (any diagonal values, zero included).
    #[test]
    fn is_diagonal_known_answers() {
        let mut t = CMat::zeros(4, 4);
        assert!(is_diagonal(&t));
        for l in 0..4 {
            t[(l, l)] = C64::new(l as f64 - 1.5, 0.5);
        }
        assert!(is_diagonal(&t));
        for (i, j) in [(0, 1), (1, 0), (3, 2), (0, 3)] {
            let mut u = t.clone();
            u[(i, j)] = C64::new(0.0, 1e-300);
            assert!(!is_diagonal(&u), "entry ({i}, {j})");
        }
        assert!(is_diagonal(&CMat::identity(1, 1)));
    }
}
