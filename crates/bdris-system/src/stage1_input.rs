//! What both Stage-1 engines share (`crate::stage1_socp`, `crate::stage1_sdr`): the goal,
//! the engine choice and settings, the input, the outcome, the data in solver units and
//! the candidate judge. Public through [`crate::stage1`], which dispatches to the engines;
//! the engines import this module, never `stage1`, so no file imports one that imports it.

use crate::eval::{feasible_sum_rate, qos_margin, worst_case_rates};
use crate::{C64, CMat, CVec, Context};
use bdris_channel::ErrorModel;
use bdris_convex::{Affine, Model, ScaSettings, SolverSettings};

/// What Stage 1 maximizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage1Goal {
    /// The worst-case sum-rate (P4).
    SumRate,
    /// Phase one: the smallest QoS margin τ (every user gets r^c_m + φ_m ≥ R_min + τ),
    /// to find a feasible start.
    QosMargin,
}

/// How Stage 1 optimizes the precoders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Stage1Engine {
    /// SCA on the rank-one precoders themselves, one second-order-cone program per step
    /// (`crate::stage1_socp`); a call whose expansion point has a zero stream goes to the
    /// SDR engine, which can switch it on. The default.
    #[default]
    Socp,
    /// The paper's method: SCA on the semidefinite relaxation, then rank-one extraction
    /// and Gaussian randomization (the reference).
    Sdr,
}

crate::names::named_enum!(Stage1Engine, "stage1", {
    Socp => "socp",
    Sdr => "sdr",
});

/// Settings of Stage 1.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Stage1Settings {
    /// The engine. Default [`Stage1Engine::Socp`].
    pub engine: Stage1Engine,
    /// SCA steps per call and tolerance of the SDR engine. Default 20 steps, 1e-4.
    pub sca: ScaSettings,
    /// SCA steps per call and tolerance of the SOCP engine. Default 5 steps, 1e-4: a
    /// call stops early and Stage 3 moves Θ before the precoders are fitted to the old one,
    /// which ends at better local optima at 30 dBm and up in less time and as good ones at
    /// 20 dBm (docs/quality.md, "The SCA cap"). The AO's stopping test still ends a solve
    /// only when a whole iteration gains nothing.
    pub socp_sca: ScaSettings,
    /// Clarabel settings of the SDR engine. Default: Clarabel's, with gap and feasibility
    /// tolerances 1e-6, no chordal decomposition and no iterative refinement.
    pub solver: SolverSettings,
    /// SOCP engine: propose each step on the tangent-plane model of the rates (a
    /// first-order model but no lower bound, so larger steps), judge it by the exact
    /// evaluator, and solve the minorant step (feasible and no worse by construction)
    /// only when the proposal is infeasible or no better. Default true; the minorant step
    /// alone is the plain SCA (its measured cost: docs/benchmarks.md).
    pub optimistic_steps: bool,
    /// Clarabel settings of the SOCP engine. Default: as `solver` but with iterative
    /// refinement, without which Clarabel's steps on these cones stall near the optimum
    /// (`InsufficientProgress`) on many SCA steps, and gap and feasibility tolerances
    /// 1e-5 (every step is judged by the exact evaluator; the QoS and EH rows keep their
    /// own margin above the solver's tolerance).
    pub socp_solver: SolverSettings,
    /// Gaussian-randomization candidates per extraction. Default 50.
    pub randomizations: usize,
    /// No common stream (SDMA): V₀ = 0 and r^c = 0, every user's QoS from its private
    /// rate alone. Default false.
    pub no_common: bool,
    /// Keep one Clarabel setup across the SCA iterations of a call (they share their
    /// structure; `bdris_convex::Resolver`). Default true; false sets up every SDP afresh
    /// (same answers to the solver tolerance, slower: docs/benchmarks.md).
    pub reuse_setup: bool,
}

impl Default for Stage1Settings {
    fn default() -> Self {
        let mut sca = ScaSettings::default();
        sca.max_iters = 20;
        sca.rel_tol = 1e-4;
        // SCA steps need no 1e-8 gaps: every extracted candidate is judged by the exact
        // evaluator, and 1e-6 gives the same mean sum-rate in less time
        // (docs/benchmarks.md).
        let mut solver = SolverSettings::default();
        solver.tol_gap_abs = 1e-6;
        solver.tol_gap_rel = 1e-6;
        solver.tol_feas = 1e-6;
        // The PSD blocks (real embeddings of dense K×K Hermitian matrices) have nothing to
        // decompose; skipping the analysis saves time on every setup.
        solver.chordal_decomposition = false;
        // An SCA step's solution is a candidate the exact evaluator judges: Clarabel's
        // iterative refinement (to 1e-13 residuals) buys digits nothing uses, at a share
        // of the solve time (docs/benchmarks.md).
        solver.iterative_refinement = false;
        let mut socp_solver = solver.clone();
        socp_solver.iterative_refinement = true;
        socp_solver.tol_gap_abs = 1e-5;
        socp_solver.tol_gap_rel = 1e-5;
        socp_solver.tol_feas = 1e-5;
        let mut socp_sca = sca.clone();
        socp_sca.max_iters = 5;
        Stage1Settings {
            engine: Stage1Engine::default(),
            sca,
            socp_sca,
            solver,
            optimistic_steps: true,
            socp_solver,
            randomizations: 50,
            no_common: false,
            reuse_setup: true,
        }
    }
}

/// The objective of an SCA step for `goal`, on either engine: the sum-rate bound with the
/// QoS margin τ held at 0, or τ itself (the QoS rows ask rate ≥ R_min + τ).
pub(crate) fn set_goal(
    model: &mut Model,
    goal: Stage1Goal,
    tau: bdris_convex::Scalar,
    objective: Affine,
) -> Result<(), bdris_convex::ConvexError> {
    match goal {
        Stage1Goal::SumRate => {
            model.constrain_eq(tau, 0.0)?;
            model.maximize(objective)
        }
        Stage1Goal::QosMargin => {
            // Bounded so the problem has an optimum; a margin of 1 bit/s/Hz is plenty.
            model.constrain_le(tau, 1.0)?;
            model.maximize(tau)
        }
    }
}

/// The result of Stage 1.
#[derive(Clone, Debug)]
pub struct Stage1Outcome {
    /// New precoders [v₀, v₁, …, v_M] (the input ones if nothing better was found).
    pub streams: Vec<CVec>,
    /// True if the precoders changed.
    pub improved: bool,
    /// SDP solves done (the SDR engine).
    pub sdp_solves: usize,
    /// SOCP solves done (the SOCP engine).
    pub socp_solves: usize,
    /// Objective of the last convexified problem (bit/s/Hz, or the QoS margin in phase
    /// one): the SDR engine's last relaxation, the SOCP engine's last accepted step.
    pub relaxed_objective: f64,
    /// λ₂/λ₁ of each relaxed stream matrix at the end (0 = rank one; always 0 on the SOCP
    /// engine; empty when `stalled`).
    pub rank_ratios: Vec<f64>,
    /// Why no step was taken, when the first convexified problem from the current
    /// precoders could not be solved (an infeasible expansion point, which phase one
    /// handles, or numerical trouble): the precoders are then the input ones. A normal
    /// outcome, not an error.
    pub stalled: Option<String>,
}

impl Stage1Outcome {
    /// The outcome of a call whose first convexified problem failed with `why`.
    pub(crate) fn stalled_at(
        streams: &[CVec],
        sdp_solves: usize,
        socp_solves: usize,
        why: String,
    ) -> Self {
        Stage1Outcome {
            streams: streams.to_vec(),
            improved: false,
            sdp_solves,
            socp_solves,
            relaxed_objective: f64::NAN,
            rank_ratios: Vec::new(),
            stalled: Some(why),
        }
    }
}

/// Per-user data in solver units.
pub(crate) struct Scaled {
    /// H̃_m − δ̃_m² I and H̃_m + δ̃_m² I.
    pub(crate) minus: Vec<CMat>,
    pub(crate) plus: Vec<CMat>,
    /// σ̄_m² / σ_d² = β_m σ²/σ_d² + 1.
    pub(crate) noise_bar: Vec<f64>,
    /// σ² / σ_d².
    pub(crate) noise: f64,
    /// Ψ / σ_d².
    pub(crate) psi: f64,
    /// Scaled channels √κ h_m and error radii δ̃_m = √(ϱ) ‖√κ h_m‖ (vector error model).
    pub(crate) hs: Vec<CVec>,
    pub(crate) delta: Vec<f64>,
    /// The vector error model: worst cases by the S-procedure instead of H̃ ∓ δ̃² I.
    pub(crate) vector: bool,
}

pub(crate) fn scale(cx: &Context, h: &[CVec], beta: &[f64]) -> Scaled {
    let (inst, psi) = (cx.inst(), cx.psi());
    let p = inst.params();
    let kappa = p.p_max_w / p.noise_dec_w;
    let k = inst.k();
    let mut minus = Vec::new();
    let mut plus = Vec::new();
    let mut scaled = Vec::new();
    let mut delta = Vec::new();
    for hu in h {
        let hs = hu * C64::new(kappa.sqrt(), 0.0);
        let hh = &hs * hs.adjoint();
        let d2 = p.csi_error_ratio * hs.norm_squared();
        let id = CMat::identity(k, k) * C64::new(d2, 0.0);
        minus.push(&hh - &id);
        plus.push(&hh + &id);
        delta.push(d2.sqrt());
        scaled.push(hs);
    }
    Scaled {
        minus,
        plus,
        noise_bar: beta
            .iter()
            .map(|b| b * p.noise_w / p.noise_dec_w + 1.0)
            .collect(),
        noise: p.noise_w / p.noise_dec_w,
        psi: psi / p.noise_dec_w,
        hs: scaled,
        delta,
        vector: p.worst_case_model() == ErrorModel::Vector,
    }
}

/// What Stage 1 works on: the instance, the equivalent channels of the current Θ, the
/// current precoders, the fixed β, the EH threshold and the goal.
#[derive(Clone, Copy, Debug)]
pub struct Stage1Input<'a> {
    /// The instance with its EH threshold Ψ.
    pub cx: &'a Context<'a>,
    /// Equivalent channels h_m = f_m + Gᴴ Θ h_{r,m} of the current Θ.
    pub h: &'a [CVec],
    /// Current precoders [v₀, v₁, …, v_M]: the SCA's expansion point and the candidate to
    /// beat.
    pub streams: &'a [CVec],
    /// Power-splitting ratios, held fixed.
    pub beta: &'a [f64],
    /// What to maximize.
    pub goal: Stage1Goal,
}

/// The score of candidate precoders `c` (watts scale): the exact worst-case sum-rate
/// (`SumRate`) or QoS split margin (`QosMargin`), `None` if a constraint fails. With no
/// common stream the private rates must clear R_min by [`crate::eval::NO_COMMON_QOS_MARGIN`].
pub(crate) fn judge(
    cx: &Context,
    h: &[CVec],
    beta: &[f64],
    goal: Stage1Goal,
    no_common: bool,
    c: &[CVec],
) -> Option<f64> {
    let inst = cx.inst();
    let p = inst.params();
    let refs: Vec<&CVec> = c.iter().collect();
    match goal {
        Stage1Goal::SumRate => {
            let score = feasible_sum_rate(cx, h, &refs, beta)?;
            if no_common {
                // No common stream covers a shortfall: keep the private rates a hair
                // above R_min (crate::eval::NO_COMMON_QOS_MARGIN).
                let (_, rp) = worst_case_rates(cx, h, &refs, beta, true)?;
                let floor = p.r_min_bps_hz * (1.0 + crate::eval::NO_COMMON_QOS_MARGIN);
                if rp.iter().any(|&r| r < floor) {
                    return None;
                }
            }
            Some(score)
        }
        Stage1Goal::QosMargin => qos_margin(cx, h, &refs, beta),
    }
}
