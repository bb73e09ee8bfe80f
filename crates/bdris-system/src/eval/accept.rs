//! The acceptance rule of every AO stage: a candidate replaces the design only if it is
//! feasible without the tolerance and not worse.

use super::evaluation::{Evaluation, evaluate_with};
use crate::Instance;
use crate::design::Design;
use crate::error::SystemError;

/// Relative safety margin on R_min when a design has no common stream (SDMA): the QoS
/// targets are then met by private rates alone and nothing covers a shortfall, so a rate
/// exactly at R_min in our arithmetic can be 1e-12 below it in another implementation's.
pub const NO_COMMON_QOS_MARGIN: f64 = 1e-9;

/// With no common stream (v₀ = 0), every private rate must exceed R_min by
/// [`NO_COMMON_QOS_MARGIN`] relative; with one, the split margin covers the deficits.
pub fn private_qos_margin_ok(inst: &Instance, d: &Design, r_private: &[f64]) -> bool {
    if d.v0.iter().any(|z| z.norm() != 0.0) {
        return true;
    }
    let r_min = inst.params().r_min_bps_hz;
    r_private
        .iter()
        .all(|&r| r >= r_min * (1.0 + NO_COMMON_QOS_MARGIN))
}

/// How far from its manifold a new Θ may be when it is accepted: tighter than
/// [`CHECK_TOL`](crate::eval::CHECK_TOL), so that retraction round-off never accumulates
/// across AO iterations up to the evaluator's limit. A candidate may also be as close as
/// the current design.
pub const ACCEPT_UNITARITY_TOL: f64 = 1e-9;

/// The acceptance step of every AO stage: evaluates `cand` and, if it is feasible with a
/// non-negative split margin (so the common-rate and QoS slacks are ≥ 0 exactly, not
/// only within [`CHECK_TOL`](crate::eval::CHECK_TOL)), not worse than `ev`'s sum-rate and
/// no farther from the manifold than max([`ACCEPT_UNITARITY_TOL`], the current design's
/// distance), makes it the current design `d` with evaluation `ev`. Returns whether it
/// did, so the sum-rate never decreases along Algorithm 1.
pub fn accept_if_not_worse(
    inst: &Instance,
    d: &mut Design,
    ev: &mut Evaluation,
    cand: Design,
) -> Result<bool, SystemError> {
    // Stages 1 and 2 keep Θ: its unitarity error is the current design's, bit for bit.
    let known = (cand.theta == d.theta).then_some(ev.slack.unitarity_err_fro);
    let e = evaluate_with(inst, &cand, known)?;
    let theta_tol = ACCEPT_UNITARITY_TOL.max(ev.slack.unitarity_err_fro);
    let r_private: Vec<f64> = e.users.iter().map(|u| u.r_private).collect();
    if e.feasible
        && e.split_margin_bps_hz >= 0.0
        && private_qos_margin_ok(inst, &cand, &r_private)
        && e.sum_rate_bps_hz >= ev.sum_rate_bps_hz
        && e.slack.unitarity_err_fro <= theta_tol
    {
        *d = cand;
        *ev = e;
        Ok(true)
    } else {
        Ok(false)
    }
}
