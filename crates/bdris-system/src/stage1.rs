//! Stage 1 (P4): the precoders, on one of two engines ([`Stage1Engine`]): SCA on the
//! rank-one precoders by SOCP (`crate::stage1_socp`, the default), or the paper's SCA on
//! the semidefinite relaxation (eqs. 24–33), then rank-one extraction and Gaussian
//! randomization (this module).
//!
//! Data are scaled before solving (model.md, numerical notes): precoder matrices in units
//! of P_max, channels in units of √(P_max / σ_d²), so every power term is relative to σ_d²
//! and O(1). The subtracted log terms of eqs. 26 and 29 are linearized as log2 of the
//! *whole* interference-plus-noise sum (the paper's eqs. 27/30 write per-stream
//! denominators, which is not the gradient of that log).

use crate::error::SystemError;
use crate::eval::{feasible_sum_rate, qos_margin, worst_case_rates};
use crate::{C64, CMat, CVec, Instance};
use bdris_channel::ErrorModel;
use bdris_convex::{
    Affine, ConvexError, Herm, Log2Taylor, Model, Resolver, ScaSettings, Scalar, SolverSettings,
    gaussian_randomization, principal_rank_one, rank_one_worst_cases, sca_loop_from,
    worst_case_quadratic_ge, worst_case_quadratic_le,
};
use rand::Rng;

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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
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

impl std::str::FromStr for Stage1Engine {
    type Err = SystemError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "socp" => Ok(Stage1Engine::Socp),
            "sdr" => Ok(Stage1Engine::Sdr),
            other => Err(SystemError::invalid(
                "stage1",
                format!("unknown engine `{other}` (expected socp or sdr)"),
            )),
        }
    }
}

impl std::fmt::Display for Stage1Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stage1Engine::Socp => "socp",
            Stage1Engine::Sdr => "sdr",
        })
    }
}

/// Settings of Stage 1.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Stage1Settings {
    /// The engine. Default [`Stage1Engine::Socp`].
    pub engine: Stage1Engine,
    /// SCA steps per call and tolerance (both engines).
    pub sca: ScaSettings,
    /// Clarabel settings of the SDR engine. Default: Clarabel's, with gap and feasibility
    /// tolerances 1e-6, no chordal decomposition and no iterative refinement.
    pub solver: SolverSettings,
    /// SOCP engine: propose each step on the tangent-plane model of the rates (a
    /// first-order model but no lower bound, so larger steps), judge it by the exact
    /// evaluator, and solve the minorant step (feasible and no worse by construction)
    /// only when the proposal is infeasible or no better. Default true: over seeds 1–60
    /// of the default preset at 20–40 dBm the same or higher mean sum-rates in 25–35 %
    /// fewer SOCPs than minorant steps alone (docs/benchmarks.md).
    pub optimistic_steps: bool,
    /// Clarabel settings of the SOCP engine. Default: as `solver` but with iterative
    /// refinement, without which Clarabel's steps on these cones stall near the optimum
    /// (`InsufficientProgress`) on many SCA steps.
    pub socp_solver: SolverSettings,
    /// Gaussian-randomization candidates per extraction. Default 50.
    pub randomizations: usize,
    /// No common stream (SDMA): V₀ = 0 and r^c = 0, every user's QoS from its private
    /// rate alone. Default false.
    pub no_common: bool,
    /// Keep one Clarabel setup across the SCA iterations of a call (they share their
    /// structure; `bdris_convex::Resolver`). Default true; false sets up every SDP afresh
    /// (same answers to the solver tolerance, ~6 % slower, docs/benchmarks.md).
    pub reuse_setup: bool,
}

impl Default for Stage1Settings {
    fn default() -> Self {
        let mut sca = ScaSettings::default();
        sca.max_iters = 20;
        sca.rel_tol = 1e-4;
        // SCA steps need no 1e-8 gaps: every extracted candidate is judged by the exact
        // evaluator. Over seeds 1–20 of the default preset 1e-6 gave the same mean
        // sum-rate as 1e-8 (9.489 vs 9.488 bit/s/Hz) in 13 % less time.
        let mut solver = SolverSettings::default();
        solver.tol_gap_abs = 1e-6;
        solver.tol_gap_rel = 1e-6;
        solver.tol_feas = 1e-6;
        // The PSD blocks (real embeddings of dense K×K Hermitian matrices) have nothing to
        // decompose; skipping the analysis saves time on every setup.
        solver.chordal_decomposition = false;
        // An SCA step's solution is a candidate the exact evaluator judges: Clarabel's
        // iterative refinement (to 1e-13 residuals) buys digits nothing uses. Over seeds
        // 1–60 of the default preset at the default effort it cost 15–18 % of the median
        // solve time for the same mean sum-rate (docs/benchmarks.md).
        solver.iterative_refinement = false;
        let mut socp_solver = solver.clone();
        socp_solver.iterative_refinement = true;
        Stage1Settings {
            engine: Stage1Engine::default(),
            sca,
            solver,
            optimistic_steps: true,
            socp_solver,
            randomizations: 50,
            no_common: false,
            reuse_setup: true,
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
    /// engine).
    pub rank_ratios: Vec<f64>,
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

pub(crate) fn scale(inst: &Instance, h: &[CVec], beta: &[f64], psi: f64) -> Scaled {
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

/// Vector error model: the worst-case interference (|h̃ᴴṽ| + δ̃‖ṽ‖)² of every private
/// stream at every user for rank-one (scaled) precoders: the first SCA expansion point.
fn rank_one_interference(sc: &Scaled, streams: &[CVec], unit: C64) -> Vec<Vec<f64>> {
    sc.hs
        .iter()
        .zip(&sc.delta)
        .map(|(hs, &d)| {
            streams
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    if i == 0 {
                        0.0
                    } else {
                        rank_one_worst_cases(&(v * unit), hs, d).1
                    }
                })
                .collect()
        })
        .collect()
}

/// The S-procedure variables of one user under the vector error model: s[i] ≤ the
/// worst-case useful power of stream i (every stream), q[i] ≥ the worst-case
/// interference of private stream i (i ≥ 1), and q's values at the expansion point.
struct VectorTerms<'a> {
    s: Vec<Scalar>,
    q: Vec<Option<Scalar>>,
    q0: &'a [f64],
}

impl<'a> VectorTerms<'a> {
    fn new(
        model: &mut Model,
        sc: &Scaled,
        v: &[Herm],
        u: usize,
        q0: &'a [f64],
    ) -> Result<Self, ConvexError> {
        let (hs, d) = (&sc.hs[u], sc.delta[u]);
        let mut s = Vec::with_capacity(v.len());
        let mut q = Vec::with_capacity(v.len());
        for (i, vi) in v.iter().enumerate() {
            let si = model.scalar();
            worst_case_quadratic_ge(model, vi, hs, d, si)?;
            s.push(si);
            q.push(if i == 0 {
                None
            } else {
                let qi = model.scalar();
                worst_case_quadratic_le(model, vi, hs, d, qi)?;
                Some(qi)
            });
        }
        Ok(VectorTerms { s, q, q0 })
    }
}

/// Re tr(A X) at a point.
fn tr(a: &CMat, x: &CMat) -> f64 {
    (a * x).trace().re
}

/// Builds and solves the convexified problem at the expansion point `prev` (scaled).
fn solve_convexified(
    sc: &Scaled,
    beta: &[f64],
    r_min: f64,
    prev: &Convexified,
    goal: Stage1Goal,
    no_common: bool,
    resolver: &mut Resolver,
) -> Result<Convexified, ConvexError> {
    let (vr, q_prev) = (&prev.v, &prev.q);
    let n_streams = vr.len();
    let m_users = n_streams - 1;
    let k = vr[0].nrows();
    let mut model = Model::new();
    let v: Vec<Herm> = (0..n_streams).map(|_| model.hermitian_psd(k)).collect();
    let vector: Vec<VectorTerms> = if sc.vector {
        (0..m_users)
            .map(|u| VectorTerms::new(&mut model, sc, &v, u, &q_prev[u]))
            .collect::<Result<_, _>>()?
    } else {
        Vec::new()
    };
    let shares: Vec<_> = (0..m_users).map(|_| model.nonneg()).collect();
    let tau = model.scalar();
    let mut power = Affine::zero();
    for vi in &v {
        power += &vi.trace_identity();
    }
    model.constrain_le(power, 1.0)?;
    let mut total_shares = Affine::zero();
    for s in &shares {
        total_shares = total_shares + *s;
    }
    let mut objective = Affine::zero();
    for u in 0..m_users {
        let b = beta[u];
        // Private rate lower bound φ_u (eqs. 26–27, whole-sum linearization).
        let interferers: Vec<usize> = (1..n_streams).filter(|&i| i != u + 1).collect();
        let vt = vector.get(u);
        let phi = rate_bound(&mut model, sc, &v, vr, vt, u, b, u + 1, &interferers)?;
        if no_common {
            model.constrain_eq(shares[u], 0.0)?;
        } else {
            // Common rate (eqs. 29–30): every private stream interferes.
            let privates: Vec<usize> = (1..n_streams).collect();
            let ro = rate_bound(&mut model, sc, &v, vr, vt, u, b, 0, &privates)?;
            model.constrain_le(total_shares.clone(), ro)?;
        }
        // QoS (shifted by τ in phase one).
        let qos = Affine::from(shares[u]) + phi.clone();
        match goal {
            Stage1Goal::SumRate => model.constrain_ge(qos, r_min)?,
            Stage1Goal::QosMargin => model.constrain_ge(qos, Affine::from(tau) + r_min)?,
        }
        // EH (eq. 31), worst case.
        let mut rf = Affine::constant(sc.noise);
        match vt {
            // Per-term worst cases, as the evaluator's Σ_i s_m(v_i).
            Some(vt) => vt.s.iter().for_each(|si| rf += &Affine::from(*si)),
            None => {
                for vi in &v {
                    vi.add_trace_to(&mut rf, &sc.minus[u], 1.0);
                }
            }
        }
        model.constrain_ge(rf * (1.0 - b), sc.psi)?;
        objective = objective + Affine::from(shares[u]) + phi;
    }
    if no_common {
        model.constrain_eq(v[0].trace_identity(), 0.0)?;
    }
    match goal {
        Stage1Goal::SumRate => {
            model.constrain_eq(tau, 0.0)?;
            model.maximize(objective)?;
        }
        Stage1Goal::QosMargin => {
            // Bounded so the problem has an optimum; a margin of 1 bit/s/Hz is plenty.
            model.constrain_le(tau, 1.0)?;
            model.maximize(tau)?;
        }
    }
    let sol = resolver.solve(&model)?;
    let q_values = vector
        .iter()
        .map(|vt| {
            vt.q.iter()
                .map(|q| q.map_or(0.0, |q| sol.value(q)))
                .collect()
        })
        .collect();
    Ok(Convexified {
        v: v.iter().map(|h| sol.herm(h)).collect(),
        q: q_values,
        objective: sol.objective,
    })
}

/// The solution of one convexified problem: the stream matrices, (vector error model)
/// the worst-case interference values q[u][i] for the next expansion point, and the
/// objective.
#[derive(Clone)]
struct Convexified {
    v: Vec<CMat>,
    q: Vec<Vec<f64>>,
    objective: f64,
}

/// The concave lower bound of user u's rate of stream `useful` against `interferers`:
/// t − Taylor[log2(w)] with t ≤ log2(β s(V_useful) + w) through the exponential cone and
/// w = β Σ_{i ∈ interferers} q(V_i) + σ̄², linearized at `vr`.
#[allow(clippy::too_many_arguments)]
fn rate_bound(
    model: &mut Model,
    sc: &Scaled,
    v: &[Herm],
    vr: &[CMat],
    vector: Option<&VectorTerms>,
    u: usize,
    b: f64,
    useful: usize,
    interferers: &[usize],
) -> Result<Affine, ConvexError> {
    let mut w = Affine::constant(sc.noise_bar[u]);
    let mut w0 = sc.noise_bar[u];
    let total = match vector {
        None => {
            for &i in interferers {
                v[i].add_trace_to(&mut w, &sc.plus[u], b);
                w0 += b * tr(&sc.plus[u], &vr[i]);
            }
            let mut total = w.clone();
            v[useful].add_trace_to(&mut total, &sc.minus[u], b);
            total
        }
        Some(vt) => {
            // The S-procedure bounds stand in for the traces; the expansion point's
            // interference is the previous solution's q (tight there: the objective
            // pushes every q down onto its worst case).
            for &i in interferers {
                let qi = vt.q[i].expect("private streams have an interference bound");
                w += &Affine::term(qi, b);
                w0 += b * vt.q0[i];
            }
            w.clone() + Affine::term(vt.s[useful], b)
        }
    };
    let t = model.scalar();
    model.constrain_log2(t, total)?;
    Ok(Affine::from(t) - Log2Taylor::at(w0)?.bound(&w))
}

/// What Stage 1 works on: the instance, the equivalent channels of the current Θ, the
/// current precoders, the fixed β, the EH threshold and the goal.
#[derive(Clone, Copy, Debug)]
pub struct Stage1Input<'a> {
    /// The instance.
    pub inst: &'a Instance,
    /// Equivalent channels h_m = f_m + Gᴴ Θ h_{r,m} of the current Θ.
    pub h: &'a [CVec],
    /// Current precoders [v₀, v₁, …, v_M]: the SCA's expansion point and the candidate to
    /// beat.
    pub streams: &'a [CVec],
    /// Power-splitting ratios, held fixed.
    pub beta: &'a [f64],
    /// EH threshold Ψ, W.
    pub psi: f64,
    /// What to maximize.
    pub goal: Stage1Goal,
}

/// The score of candidate precoders `c` (watts scale): the exact worst-case sum-rate
/// (`SumRate`) or QoS split margin (`QosMargin`), `None` if a constraint fails. With no
/// common stream the private rates must clear R_min by [`crate::eval::NO_COMMON_QOS_MARGIN`].
pub(crate) fn judge(
    inst: &Instance,
    h: &[CVec],
    beta: &[f64],
    psi: f64,
    goal: Stage1Goal,
    no_common: bool,
    c: &[CVec],
) -> Option<f64> {
    let p = inst.params();
    let refs: Vec<&CVec> = c.iter().collect();
    match goal {
        Stage1Goal::SumRate => {
            let score = feasible_sum_rate(inst, h, &refs, beta, psi)?;
            if no_common {
                // No common stream covers a shortfall: keep the private rates a hair
                // above R_min (crate::eval::NO_COMMON_QOS_MARGIN).
                let (_, rp) = worst_case_rates(inst, h, &refs, beta, psi, true)?;
                let floor = p.r_min_bps_hz * (1.0 + crate::eval::NO_COMMON_QOS_MARGIN);
                if rp.iter().any(|&r| r < floor) {
                    return None;
                }
            }
            Some(score)
        }
        Stage1Goal::QosMargin => qos_margin(inst, h, &refs, beta, psi),
    }
}

/// Runs Stage 1 from the current precoders `input.streams` with fixed β and channels
/// `input.h`, on the engine `settings.engine` asks for. Candidates are judged by the
/// true worst-case sum-rate and constraints; the best feasible one replaces the current
/// precoders only if it is better (or, in phase one, if the current ones are infeasible).
///
/// The SOCP engine hands a call to the SDR engine when the current precoders have a zero
/// stream (its vector minorant cannot switch it on) or when its first step fails.
pub fn stage1(
    input: &Stage1Input,
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
) -> Result<Stage1Outcome, SystemError> {
    check_input(input)?;
    if settings.engine == Stage1Engine::Socp
        && !crate::stage1_socp::needs_relaxation(input.streams, settings.no_common)
    {
        if let Ok(out) = stage1_vectors(input, settings) {
            return Ok(out);
        }
    }
    stage1_sdr(input, settings, rng)
}

/// The sizes and values of a Stage-1 input: M channels and M + 1 precoders of K finite
/// entries, M ratios in [0, 1], a finite Ψ ≥ 0. Errors name the field.
fn check_input(input: &Stage1Input) -> Result<(), SystemError> {
    let (k, m) = (input.inst.k(), input.inst.m());
    let finite = |v: &CVec| v.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    let vectors = |field: &str, vs: &[CVec], n: usize| -> Result<(), SystemError> {
        if vs.len() != n {
            return Err(SystemError::invalid(
                field,
                format!("expected {n} vectors, got {}", vs.len()),
            ));
        }
        for (i, v) in vs.iter().enumerate() {
            if v.len() != k {
                return Err(SystemError::invalid(
                    format!("{field}[{i}]"),
                    format!("expected {k} entries, got {}", v.len()),
                ));
            }
            if !finite(v) {
                return Err(SystemError::invalid(
                    format!("{field}[{i}]"),
                    "an entry is not finite",
                ));
            }
        }
        Ok(())
    };
    vectors("h", input.h, m)?;
    vectors("streams", input.streams, m + 1)?;
    if input.beta.len() != m {
        return Err(SystemError::invalid(
            "beta",
            format!("expected {m} ratios, got {}", input.beta.len()),
        ));
    }
    if let Some((u, b)) = input
        .beta
        .iter()
        .enumerate()
        .find(|(_, b)| !(0.0..=1.0).contains(*b))
    {
        return Err(SystemError::invalid(
            format!("beta[{u}]"),
            format!("must lie in [0, 1], got {b}"),
        ));
    }
    if !(input.psi.is_finite() && input.psi >= 0.0) {
        return Err(SystemError::invalid(
            "psi",
            format!("must be finite and ≥ 0, got {}", input.psi),
        ));
    }
    Ok(())
}

/// Stage 1 on the SOCP engine (`crate::stage1_socp`): SCA on the rank-one precoders
/// from the current ones; every accepted step is feasible and better by the exact
/// evaluator.
fn stage1_vectors(
    input: &Stage1Input,
    settings: &Stage1Settings,
) -> Result<Stage1Outcome, SystemError> {
    let Stage1Input {
        inst,
        h,
        streams,
        beta,
        psi,
        goal,
    } = *input;
    let p = inst.params();
    let sc = scale(inst, h, beta, psi);
    let unit = C64::new((1.0 / p.p_max_w).sqrt(), 0.0);
    let full = C64::new(p.p_max_w.sqrt(), 0.0);
    let x0: Vec<CVec> = streams.iter().map(|v| v * unit).collect();
    let current = judge(inst, h, beta, psi, goal, settings.no_common, streams);
    let to_watts = |x: &[CVec]| -> Vec<CVec> {
        let mut c: Vec<CVec> = x.to_vec();
        if settings.no_common {
            c[0].fill(C64::new(0.0, 0.0));
        }
        let tot: f64 = c.iter().map(|v| v.norm_squared()).sum();
        if tot > 0.0 {
            let k = full / C64::new(tot.sqrt(), 0.0);
            c.iter_mut().for_each(|v| *v *= k);
        }
        c
    };
    let mut resolver = Resolver::new(settings.socp_solver.clone());
    let sca = crate::stage1_socp::VectorSca {
        sc: &sc,
        beta,
        r_min: p.r_min_bps_hz,
        goal,
        no_common: settings.no_common,
        max_iters: settings.sca.max_iters,
        rel_tol: settings.sca.rel_tol,
        optimistic: settings.optimistic_steps,
    };
    let run = sca.run(x0, current, &mut resolver, to_watts, |c| {
        judge(inst, h, beta, psi, goal, settings.no_common, c)
    })?;
    let last = run.steps.last().map_or(f64::NAN, |s| s.0);
    let (new_streams, improved) = match run.best {
        Some((c, _)) => (c, true),
        None => (streams.to_vec(), false),
    };
    Ok(Stage1Outcome {
        streams: new_streams,
        improved,
        sdp_solves: 0,
        socp_solves: run.solves,
        relaxed_objective: last,
        rank_ratios: vec![0.0; streams.len()],
    })
}

/// Stage 1 on the SDR engine: the paper's method.
fn stage1_sdr(
    input: &Stage1Input,
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
) -> Result<Stage1Outcome, SystemError> {
    let Stage1Input {
        inst,
        h,
        streams,
        beta,
        psi,
        goal,
    } = *input;
    let p = inst.params();
    let sc = scale(inst, h, beta, psi);
    let unit = C64::new((1.0 / p.p_max_w).sqrt(), 0.0);
    let v0: Vec<CMat> = streams
        .iter()
        .map(|v| (v * unit) * (v * unit).adjoint())
        .collect();
    // Every SCA iteration has the same structure (only the Taylor coefficients change):
    // one Clarabel setup serves them all.
    let mut resolver = Resolver::new(settings.solver.clone());
    let mut solves = 0usize;
    let q0 = if sc.vector {
        rank_one_interference(&sc, streams, unit)
    } else {
        Vec::new()
    };
    let init = Convexified {
        v: v0,
        q: q0,
        objective: f64::NAN,
    };
    let current_refs: Vec<&CVec> = streams.iter().collect();
    let current = match goal {
        Stage1Goal::SumRate => feasible_sum_rate(inst, h, &current_refs, beta, psi),
        Stage1Goal::QosMargin => qos_margin(inst, h, &current_refs, beta, psi),
    };
    // At the (rank-one) expansion point every Taylor bound is tight, so the convexified
    // objective there is the current worst-case sum-rate: knowing it lets the SCA stop
    // after one solve when Stage 1 has nothing left to gain (the common case late in the
    // AO), where it needed a second solve to see that. Phase one's margin has no such
    // identity with a relaxed value (τ is capped), so it keeps the two-solve rule.
    let known = match goal {
        Stage1Goal::SumRate => current,
        Stage1Goal::QosMargin => None,
    };
    let report = sca_loop_from(&settings.sca, init, known, |prev, _| {
        solves += 1;
        if !settings.reuse_setup {
            resolver = Resolver::new(settings.solver.clone());
        }
        let next = solve_convexified(
            &sc,
            beta,
            p.r_min_bps_hz,
            prev,
            goal,
            settings.no_common,
            &mut resolver,
        )?;
        let obj = next.objective;
        Ok::<_, ConvexError>((next, obj))
    });
    let (relaxed, relaxed_obj) = match report {
        Ok(r) => (r.state.v, r.state.objective),
        Err(e) => {
            // The convexification is feasible whenever the expansion point is; failure
            // means the current precoders are infeasible (phase one handles that) or a
            // numerical problem: keep the current precoders.
            return Err(e.into());
        }
    };
    let ranks: Vec<_> = relaxed
        .iter()
        .map(|x| principal_rank_one(x, 1e-6))
        .collect::<Result<_, _>>()?;
    let rank_ratios = ranks.iter().map(|r| r.ratio).collect();
    let full = C64::new(p.p_max_w.sqrt(), 0.0);
    let sdr_power: Vec<f64> = relaxed.iter().map(|x| x.trace().re.max(0.0)).collect();
    // Rescale each stream to its SDR power and the whole candidate to P_max.
    let rescale = |c: &mut [CVec]| {
        if settings.no_common {
            // SDMA: the relaxation's V₀ is zero only to the solver's tolerance; a tiny
            // common stream left in would carry a common rate of ~1e-11 whose split an
            // evaluator with a relative tolerance rejects.
            c[0].fill(C64::new(0.0, 0.0));
        }
        for (ci, pw) in c.iter_mut().zip(&sdr_power) {
            let n = ci.norm();
            if n > 0.0 {
                *ci *= C64::new(pw.sqrt() / n, 0.0);
            }
        }
        let tot: f64 = c.iter().map(|v| v.norm_squared()).sum();
        if tot > 0.0 {
            for ci in c.iter_mut() {
                *ci *= full / C64::new(tot.sqrt(), 0.0);
            }
        }
    };
    let judge = |c: &[CVec]| judge(inst, h, beta, psi, goal, settings.no_common, c);
    let mut principal: Vec<CVec> = ranks.iter().map(|r| r.v.clone()).collect();
    rescale(&mut principal);
    let mut best = judge(&principal).map(|s| (principal, s));
    if let Some((cand, score)) =
        gaussian_randomization(&relaxed, settings.randomizations, rng, rescale, judge)?
    {
        if best.as_ref().is_none_or(|b| score > b.1) {
            best = Some((cand, score));
        }
    }
    let (new_streams, improved) = match (best, current) {
        (Some((cand, s)), Some(c)) if s > c => (cand, true),
        (Some((cand, _)), None) => (cand, true),
        _ => (streams.to_vec(), false),
    };
    Ok(Stage1Outcome {
        streams: new_streams,
        improved,
        sdp_solves: solves,
        socp_solves: 0,
        relaxed_objective: relaxed_obj,
        rank_ratios,
    })
}

/// EH phase one: precoders that maximize min_m S_m / Ψ_m (S_m the worst-case incoming
/// power), for a start when even β → 0 cannot meet some user's EH target with the
/// initial precoders. Only the total transmit covariance W = Σ_i V_i matters, so the SDP
/// has one PSD variable: maximize t s.t. tr((H̃_m − δ̃_m² I) W) + σ̃² ≥ t Ψ̃_m, tr W ≤ 1.
/// The power goes to the common stream (principal eigenvector or the best Gaussian draw);
/// private streams start at zero and Stage 1 then shares the power out.
/// Returns the precoders and the ratio min_m S_m / Ψ_m they reach (≥ 1: EH feasible).
pub fn eh_phase_one(
    inst: &Instance,
    h: &[CVec],
    psi: f64,
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
) -> Result<(Vec<CVec>, f64), SystemError> {
    let p = inst.params();
    let sc = scale(inst, h, &vec![1.0; h.len()], psi);
    let k = inst.k();
    let mut model = Model::new();
    let w = model.hermitian_psd(k);
    let t = model.scalar();
    model.constrain_le(w.trace_identity(), 1.0)?;
    for (u, a) in sc.minus.iter().enumerate() {
        let worst = if sc.vector {
            // The exact worst case over the error ball; equal to the evaluator's per-term
            // bound for the rank-one (common-stream only) precoders extracted below.
            let su = model.scalar();
            worst_case_quadratic_ge(&mut model, &w, &sc.hs[u], sc.delta[u], su)?;
            Affine::from(su)
        } else {
            w.trace(a)
        };
        model.constrain_ge(worst + sc.noise, Affine::term(t, sc.psi))?;
    }
    model.maximize(t)?;
    let sol = model.solve(&settings.solver)?;
    let wm = sol.herm(&w);
    let full = C64::new(p.p_max_w.sqrt(), 0.0);
    let ratio = |v: &CVec| -> f64 {
        h.iter()
            .map(|hu| {
                let d2 = p.csi_error_ratio * hu.norm_squared();
                let (worst, _) = crate::eval::vector_or_covariance_terms(
                    hu.dotc(v).norm_sqr(),
                    v.norm_squared(),
                    d2,
                    p.worst_case_model(),
                );
                (worst + p.noise_w) / psi
            })
            .fold(f64::INFINITY, f64::min)
    };
    let to_full = |v: &mut CVec| {
        let n = v.norm();
        if n > 0.0 {
            *v *= full / C64::new(n, 0.0);
        }
    };
    let mut best = principal_rank_one(&wm, 1e-6)?.v;
    to_full(&mut best);
    let mut best_ratio = ratio(&best);
    if let Some((c, r)) = gaussian_randomization(
        std::slice::from_ref(&wm),
        settings.randomizations,
        rng,
        |c| to_full(&mut c[0]),
        |c| Some(ratio(&c[0])),
    )? {
        if r > best_ratio {
            best = c[0].clone();
            best_ratio = r;
        }
    }
    let mut streams = vec![best];
    streams.extend((0..inst.m()).map(|_| CVec::zeros(k)));
    Ok((streams, best_ratio))
}
