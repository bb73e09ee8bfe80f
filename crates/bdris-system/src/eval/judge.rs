//! The cheap scores Stage-1 and Stage-2 candidates are judged by: worst-case rates with
//! the EH test, the sum-rate of a candidate that meets every rate constraint, the
//! phase-one QoS margin.

use super::evaluation::CHECK_TOL;
use super::terms::{split_common, user_terms, wc_rate};
use crate::{CVec, Context};

/// Worst-case (R^o, R^p) of every user for precoders `streams` with ratios `beta`, or
/// `None` if some user's EH constraint fails or (with `positive_signals`) a worst-case
/// useful power is negative. The cheap core of the candidate judges.
pub fn worst_case_rates(
    cx: &Context,
    h: &[CVec],
    streams: &[&CVec],
    beta: &[f64],
    positive_signals: bool,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    let mut ro = Vec::with_capacity(h.len());
    let mut rp = Vec::with_capacity(h.len());
    for (u, hu) in h.iter().enumerate() {
        let t = user_terms(hu, streams, p.csi_error_ratio, p.worst_case_model());
        if positive_signals && (t.s[0] < 0.0 || t.s[u + 1] < 0.0) {
            return None;
        }
        let b = beta[u];
        let eh_rf = (1.0 - b) * (t.s.iter().sum::<f64>() + p.noise_w);
        if eh_rf < psi * (1.0 - CHECK_TOL) {
            return None;
        }
        let nb = b * p.noise_w + p.noise_dec_w;
        let q_all: f64 = t.q[1..].iter().sum();
        ro.push(wc_rate(b, t.s[0], q_all, nb));
        rp.push(wc_rate(b, t.s[u + 1], q_all - t.q[u + 1], nb));
    }
    Some((ro, rp))
}

/// Sum-rate of precoders `streams` with ratios `beta` on channels `h` if every constraint
/// but the power budget and unitarity holds (QoS split, EH, non-negative useful powers),
/// else `None`.
pub fn feasible_sum_rate(cx: &Context, h: &[CVec], streams: &[&CVec], beta: &[f64]) -> Option<f64> {
    let (ro, rp) = worst_case_rates(cx, h, streams, beta, true)?;
    let inst = cx.inst();
    let (_, margin) = split_common(&ro, &rp, inst.params().r_min_bps_hz);
    // No tolerance here: a candidate whose common rate falls short of the QoS deficits by
    // any amount would be returned with a (tiny) negative common-rate or QoS slack, which
    // a stricter evaluator rejects.
    (margin >= 0.0)
        .then(|| ro.iter().copied().fold(f64::INFINITY, f64::min) + rp.iter().sum::<f64>())
}

/// The split margin (≥ 0: every QoS target can be met) if EH holds: the phase-one score.
pub fn qos_margin(cx: &Context, h: &[CVec], streams: &[&CVec], beta: &[f64]) -> Option<f64> {
    let (ro, rp) = worst_case_rates(cx, h, streams, beta, false)?;
    let inst = cx.inst();
    Some(split_common(&ro, &rp, inst.params().r_min_bps_hz).1)
}
