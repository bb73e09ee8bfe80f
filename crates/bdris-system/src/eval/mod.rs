//! Evaluation of a design: worst-case rates (Lemma 1, eqs. 18–20), the optimal
//! common-rate split, energy harvesting and every constraint slack.
//!
//! For user m with equivalent channel h_m = f_m + Gᴴ Θ h_{r,m} and δ_m² = ϱ ‖h_m‖²:
//! s_m(v) = |h_mᴴ v|² − δ_m² ‖v‖² (worst-case useful power), q_m(v) = |h_mᴴ v|² + δ_m² ‖v‖²
//! (worst-case interference), σ̄_m² = β_m σ² + σ_d²,
//! R^o_m = log2(1 + β s_m(v₀) / (β Σ_{i≥1} q_m(v_i) + σ̄²)),
//! R^p_m = log2(1 + β s_m(v_m) / (β Σ_{i≠m} q_m(v_i) + σ̄²)) (0 if the useful power is
//! negative), Ê_m = (1 − β_m)(Σ_{i≥0} s_m(v_i) + σ²). The best split of the common rate
//! gives each user its QoS deficit max(0, R_min − R^p_m) and an equal share of the rest.
//!
//! That is the covariance error model (Lemma 1, the default). Under the vector error
//! model (`SystemParams::error_model`, ‖Δh_m‖ ≤ δ_m) the same formulas hold with
//! s_m(v) = (max(0, |h_mᴴ v| − δ_m ‖v‖))² and q_m(v) = (|h_mᴴ v| + δ_m ‖v‖)²
//! ([`user_terms`]); every stage of the solver judges candidates through these functions.
//!
//! Rates under a sampled (true) channel error are in [`crate::robustness`].
//!
//! By subject: `channels` (the equivalent channels through Θ), `terms` (a user's
//! worst-case powers, the rate formula, the common-rate split), `evaluation` (the full
//! evaluation with its slacks and checks), `judge` (the cheap scores candidates are
//! ranked by), `accept` (the acceptance rule every AO stage applies).

mod accept;
mod channels;
mod evaluation;
mod judge;
mod terms;

pub use accept::{
    ACCEPT_UNITARITY_TOL, NO_COMMON_QOS_MARGIN, accept_if_not_worse, private_qos_margin_ok,
};
pub use channels::effective_channels;
pub(crate) use channels::{channels_from_product, channels_through, reflected_channels};
pub use evaluation::{
    CHECK_TOL, Checks, Evaluation, Slacks, UserEvaluation, evaluate, unitarity_error,
};
pub use judge::{feasible_sum_rate, qos_margin, worst_case_rates};
pub use terms::{UserTerms, split_common, user_terms, vector_or_covariance_terms, wc_rate};
