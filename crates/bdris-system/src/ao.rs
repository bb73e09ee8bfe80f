//! Algorithm 1: alternating optimization of the precoders (Stage 1), the power-splitting
//! ratios (Stage 2) and the scattering matrix (Stage 3), after the feasibility phase, from
//! one or several starting points.
//!
//! Every stage accepts a new block only if the exact evaluation says the design is
//! feasible and not worse ([`accept_if_not_worse`]), so the sum-rate never decreases
//! across outer iterations.

use crate::architecture::Architecture;
use crate::design::Design;
use crate::error::SystemError;
use crate::eval::{Evaluation, accept_if_not_worse, evaluate};
use crate::feasibility::{PhaseOneSettings, necessary_conditions, phase_one};
use crate::outcome::{Outcome, Solved, StartKind, StartResult, row};
use crate::stage1::{Stage1Engine, Stage1Goal, Stage1Input, Stage1Settings, stage1};
use crate::stage2::optimal_beta;
use crate::stage3::{self, BetaMode, Stage3Settings};
use crate::starts::MAPPED_EXACT;
/// Re-exported from [`crate::starts`], where the starts live.
pub use crate::starts::initial_design;
use crate::{C64, CMat, CVec, Context, Instance};
use bdris_manifold::Manifold;
use rand::SeedableRng;
use rayon::prelude::*;
use std::time::Instant;

/// How hard the solver looks for a good local optimum: a preset of [`AoSettings`]'s
/// strategy fields (docs/quality.md has the numbers behind each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Effort {
    /// The single start Θ = I with the implicit β form: the fastest, and the lowest
    /// mean sum-rate.
    Fast,
    /// The fixed-β Stage-3 form (2–2.5 % higher mean sum-rate than the implicit one) from
    /// Θ = I and, for a fully- or group-connected surface, also from the single-connected
    /// design of the same instance, so that the design is never below Benchmark-1's; at
    /// low SNR (a design below that serves one user privately) also from the
    /// strongest-user design; the starts screened by two AO iterations
    /// ([`AoSettings::screen_iterations`]).
    #[default]
    Default,
    /// As `Default` plus three seeded random starts, every start run to the end (about 5×
    /// the default's time; docs/quality.md).
    Thorough,
}

crate::names::named_enum!(Effort, "effort", {
    Fast => "fast",
    Default => "default",
    Thorough => "thorough",
});

/// The most starts `AoSettings::from_options` accepts: each start holds a design and runs
/// Algorithm 1, so a count far beyond what a study can wait for is a typo, and a count
/// near `usize::MAX` would overflow the start list.
pub const MAX_STARTS: usize = 10_000;

/// Settings of the AO solver.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct AoSettings {
    /// Surface architecture.
    pub architecture: Architecture,
    /// Maximum outer iterations. Default 20.
    pub max_outer: usize,
    /// Stop when the sum-rate improves by less than this, relatively. Default 1e-4.
    pub rel_tol: f64,
    /// Stage 1.
    pub stage1: Stage1Settings,
    /// Stage 3 (β form, CG iterations and tolerance).
    pub stage3: Stage3Settings,
    /// Phase-one SCA rounds before declaring the QoS targets unreachable. Default 5.
    pub phase_one_rounds: usize,
    /// Seed of the Gaussian randomization and of the extra starting points.
    pub seed: u64,
    /// Starting points: the first has Θ = I, the others a seeded random Θ on the
    /// architecture's manifold; the best result is kept. The starts run in parallel
    /// (rayon) with the same result for any thread count. Default 1 (thorough: 4).
    pub starts: usize,
    /// For a fully- or group-connected surface, also start from the single-connected
    /// design (solved first with these settings, so it is Benchmark-1's design to the
    /// bit): single-connected ⊂ group-connected ⊂ fully connected, so the result is never
    /// below Benchmark-1's. For a reciprocal group-connected or graph-connected surface
    /// (group-reciprocal, tree, forest, band, stem), also from the reciprocal
    /// fully-connected design copied onto its graph
    /// ([`crate::starts::mapped_start`]; the reciprocal design is solved first, from the
    /// same design below); where the graph carries it exactly that copy is the only
    /// start. Default true (fast: false).
    pub nest: bool,
    /// What a scheme switches ([`crate::schemes::solve_scheme`]): not a user's setting.
    pub(crate) plan: Plan,
    /// The first start's design instead of Θ = I's [`initial_design`]; with `starts` > 1
    /// the others are random as without it. A solve refuses it (naming `initial.theta`)
    /// unless its Θ lies on the architecture's manifold to 1e-8 (1 + L).
    pub initial: Option<Design>,
    /// One more start: a design of a tighter instance on the same channel (a smaller
    /// P_max, a larger R_min or ϱ), feasible here too, so the result is at least its
    /// value there (figure sweeps, docs/figures.md). Used when its Θ lies on the
    /// architecture's manifold and its power within P_max; ignored otherwise.
    pub warm_start: Option<Design>,
    /// With `nest`: the design of a smaller architecture on this instance to start from
    /// instead of solving Benchmark-1 (its Θ must lie on this architecture's manifold:
    /// single-connected for any surface, group-connected with groups of G' for groups of
    /// G when G' divides G or for the fully-connected surface). The result is then never
    /// below it: a figure run passes the best design of the architectures it solved
    /// below this one, so proposed ≥ group:G ≥ Benchmark-1 per realization. `None`
    /// solves Benchmark-1. Ignored (with Benchmark-1 solved) when off the manifold.
    pub nest_design: Option<Design>,
    /// Screen the starts: with several starts, run each for this many AO iterations,
    /// then continue only the best to the end (the others' screened designs stay
    /// candidates, so the result is still at least every start's value after
    /// screening, and never below the nested design). `None` runs every start to the
    /// end. Default `Some(2)` (fast and thorough: `None`): about the mean sum-rate of
    /// running every start in full, in less time (measured: docs/quality.md).
    pub screen_iterations: Option<usize>,
    /// When every start ends without a feasible design and infeasibility is not proven,
    /// try up to this many other starts in turn (the channel-aligned Θ, then seeded random
    /// Θ) before reporting the instance infeasible. Default 5 (0: report at once).
    pub rescue_starts: usize,
    /// Where the design below (the nested single-connected or given design) serves at
    /// most one user with a private rate, also start from
    /// [`crate::starts::strongest_user_start`], screened with the others; otherwise (no
    /// design below, as in the single-connected solve itself, or one serving several
    /// users), run Algorithm 1 from it after the starts when their result serves one
    /// user, and keep the better. Not where Stage 3 does not run. Default true
    /// (fast: false). Where designs serve several users (high SNR) it is never run; what
    /// it gains at low SNR is measured in docs/quality.md.
    pub strongest_user: bool,
    /// At a very high SNR (a single-user SNR bound above [`CONTINUATION_SNR`]), first
    /// solve the same channel at a P_max [`CONTINUATION_STEP_DB`] lower (itself so, down
    /// to the bound) and start also from that design: it is feasible here (the same
    /// precoders give the same rates and harvest the same power), so the result is never
    /// below it, and it leads Algorithm 1 out of the interference-limited local optima
    /// that trap its other starts there. A sweep over P_max does the same through
    /// `warm_start`, so a solve that has one skips this. Default true (fast: false).
    pub continuation: bool,
}

/// The single-user SNR bound above which a solve continues from a lower P_max
/// ([`AoSettings::continuation`]): 60 dB, far above where studies of this system live
/// (the default preset's strongest user has about 30–40 dB at 30 dBm) and well below
/// where the starts of a single solve begin to miss the good optima (above about 100 dB:
/// docs/reliability.md).
pub const CONTINUATION_SNR: f64 = 1e6;

/// The step in P_max of a continuation, dB.
pub const CONTINUATION_STEP_DB: f64 = 20.0;

/// The largest single-user SNR bound of the instance: P_max (1 − ϱ)(‖f_m‖ + σ₁(G)‖h_{r,m}‖)²
/// / σ_d² over the users (the signal bound of the necessary QoS condition, all power to
/// one user through the best Θ, against the decoder's noise).
pub fn snr_bound(inst: &Instance) -> f64 {
    let p = inst.params();
    let s1 = inst.g().singular_values().max();
    inst.f()
        .iter()
        .zip(inst.h_r())
        .map(|(f, hr)| {
            p.p_max_w * (1.0 - p.csi_error_ratio) * (f.norm() + s1 * hr.norm()).powi(2)
                / p.noise_dec_w
        })
        .fold(0.0, f64::max)
}

impl Default for AoSettings {
    fn default() -> Self {
        AoSettings::with_effort(Effort::Default)
    }
}

impl AoSettings {
    /// Every setting as JSON, for a solution file to say what made it (the given
    /// designs — `initial`, `warm_start`, `nest_design` — as whether they were given).
    pub fn to_json(&self) -> serde_json::Value {
        let s1 = &self.stage1;
        let clarabel = |sv: &bdris_convex::SolverSettings| {
            serde_json::json!({
                "max_iter": sv.max_iter,
                "tol_gap_abs": sv.tol_gap_abs,
                "tol_gap_rel": sv.tol_gap_rel,
                "tol_feas": sv.tol_feas,
                "time_limit_s": sv.time_limit.map(|t| t.as_secs_f64()),
                "accept_almost_solved": sv.accept_almost_solved,
                "chordal_decomposition": sv.chordal_decomposition,
                "iterative_refinement": sv.iterative_refinement,
            })
        };
        serde_json::json!({
            "architecture": self.architecture,
            "max_outer": self.max_outer,
            "rel_tol": self.rel_tol,
            "stage1": {
                "engine": s1.engine,
                "sca": {"max_iters": s1.sca.max_iters, "rel_tol": s1.sca.rel_tol},
                "socp_sca": {"max_iters": s1.socp_sca.max_iters, "rel_tol": s1.socp_sca.rel_tol},
                "solver": clarabel(&s1.solver),
                "optimistic_steps": s1.optimistic_steps,
                "socp_solver": clarabel(&s1.socp_solver),
                "randomizations": s1.randomizations,
                "no_common": s1.no_common,
                "reuse_setup": s1.reuse_setup,
            },
            "stage3": {
                "beta_mode": self.stage3.beta_mode.name(),
                "max_iters": self.stage3.max_iters,
                "rel_tol": self.stage3.rel_tol,
                "skip_after_rejection": self.stage3.skip_after_rejection,
                "subspace": self.stage3.subspace,
            },
            "phase_one_rounds": self.phase_one_rounds,
            "seed": self.seed,
            "starts": self.starts,
            "nest": self.nest,
            "run_stage1": self.plan.run_stage1,
            "run_stage3": self.plan.run_stage3,
            "fixed_beta": self.plan.fixed_beta,
            "initial_given": self.initial.is_some(),
            "warm_start_given": self.warm_start.is_some(),
            "nest_design_given": self.nest_design.is_some(),
            "screen_iterations": self.screen_iterations,
            "rescue_starts": self.rescue_starts,
            "strongest_user": self.strongest_user,
            "continuation": self.continuation,
        })
    }

    /// The settings of `bdris solve` (and the Python `solve`) with these options: the
    /// effort's, then the Stage-1 engine, the β form, the AO cap, the number of starts and
    /// the seed. Errors name the option (`max-outer`, `starts`).
    pub fn from_options(
        effort: Effort,
        stage1: Option<Stage1Engine>,
        beta_mode: Option<BetaMode>,
        max_outer: usize,
        starts: Option<usize>,
        seed: u64,
    ) -> Result<Self, SystemError> {
        let mut st = AoSettings::with_effort(effort);
        if let Some(engine) = stage1 {
            st.stage1.engine = engine;
        }
        if let Some(mode) = beta_mode {
            st.stage3.beta_mode = mode;
        }
        if max_outer == 0 {
            return Err(SystemError::invalid("max-outer", "must be ≥ 1"));
        }
        st.max_outer = max_outer;
        if let Some(n) = starts {
            if n == 0 || n > MAX_STARTS {
                return Err(SystemError::invalid(
                    "starts",
                    format!("must be from 1 to {MAX_STARTS} (got {n})"),
                ));
            }
            st.starts = n;
        }
        st.seed = seed;
        Ok(st)
    }

    /// The settings of an effort level: everything at its default, the strategy fields
    /// (β form, starts, nesting) as [`Effort`] says.
    pub fn with_effort(effort: Effort) -> Self {
        let stage3 = Stage3Settings {
            beta_mode: match effort {
                Effort::Fast => BetaMode::Implicit,
                Effort::Default | Effort::Thorough => BetaMode::Fixed,
            },
            ..Stage3Settings::default()
        };
        AoSettings {
            architecture: Architecture::FullyConnected,
            max_outer: 20,
            rel_tol: 1e-4,
            stage1: Stage1Settings::default(),
            stage3,
            phase_one_rounds: 5,
            seed: 1,
            starts: if effort == Effort::Thorough { 4 } else { 1 },
            nest: effort != Effort::Fast,
            plan: Plan::default(),
            initial: None,
            warm_start: None,
            nest_design: None,
            screen_iterations: (effort == Effort::Default).then_some(2),
            rescue_starts: 5,
            strongest_user: effort != Effort::Fast,
            continuation: effort != Effort::Fast,
        }
    }
}

/// What a scheme switches in Algorithm 1 (Benchmarks 2 and 3, no-RIS): which stages run
/// and a fixed β. Crate-private: a user picks a scheme, not these.
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    /// Run Stage 1 (false: the precoders of `initial` stay; Benchmark-3).
    pub run_stage1: bool,
    /// Run Stage 3 (false: Θ stays; the no-RIS baseline).
    pub run_stage3: bool,
    /// β held at these values and Stage 2 skipped (Benchmarks 2 and 3).
    pub fixed_beta: Option<Vec<f64>>,
}

impl Default for Plan {
    /// Algorithm 1 as the paper has it: every stage, β free.
    fn default() -> Self {
        Plan {
            run_stage1: true,
            run_stage3: true,
            fixed_beta: None,
        }
    }
}

/// A start: its kind and the design Algorithm 1 begins from (before phase one).
struct Start {
    kind: StartKind,
    design: Design,
    /// The design is the outcome of Stages 1–2 on its own Θ (the shared first half of a
    /// nested solve): the first iteration begins at Stage 3.
    stage1_done: bool,
}

impl Start {
    /// A start whose first iteration runs every stage.
    fn new(kind: StartKind, design: Design) -> Self {
        Start {
            kind,
            design,
            stage1_done: false,
        }
    }
}

/// Solves (P1) by Algorithm 1 from every start the settings ask for and keeps the best:
/// Θ = I (or `settings.initial`), `settings.starts − 1` seeded random Θ, and, with
/// `settings.nest`, the single-connected design. An infeasible instance is an
/// `Ok(Outcome::Infeasible)`.
///
/// # Examples
/// ```
/// use bdris_channel::{Preset, ScenarioConfig};
/// use bdris_system::{AoSettings, Outcome, solve};
///
/// let scenario = ScenarioConfig::preset(Preset::Default).validate().unwrap();
/// let inst = scenario.realize(1, 0).instance;
/// match solve(&inst, &AoSettings::default()).unwrap() {
///     Outcome::Solved(s) => assert!(s.evaluation.feasible && s.evaluation.sum_rate_bps_hz > 0.0),
///     Outcome::Infeasible(why) => panic!("{}", why.message),
/// }
/// ```
pub fn solve(inst: &Instance, settings: &AoSettings) -> Result<Outcome, SystemError> {
    solve_sharing(inst, settings, false).map(|(out, _)| out)
}

/// The instance a solve continues from ([`AoSettings::continuation`]): the same channel
/// at a P_max [`CONTINUATION_STEP_DB`] lower, where the settings ask for it (full
/// Algorithm 1 with β free, no warm start given) and the SNR bound exceeds
/// [`CONTINUATION_SNR`].
fn continuation_instance(
    inst: &Instance,
    settings: &AoSettings,
) -> Result<Option<Instance>, SystemError> {
    if !settings.continuation
        || settings.warm_start.is_some()
        || !settings.plan.run_stage1
        || settings.plan.fixed_beta.is_some()
        || snr_bound(inst) <= CONTINUATION_SNR
    {
        return Ok(None);
    }
    let mut p = *inst.params();
    p.p_max_w *= 10f64.powf(-CONTINUATION_STEP_DB / 10.0);
    Ok(Some(inst.with_params(p)?))
}

/// [`solve`], and with `share_first_half` the design of the Θ = I start after its first
/// Stages 1 and 2 (before Stage 3 moves Θ off the identity): a larger architecture's own
/// Θ = I start would compute exactly that again (same instance, design, settings and
/// randomization seed), so it starts from there instead.
fn solve_sharing(
    inst: &Instance,
    settings: &AoSettings,
    share_first_half: bool,
) -> Result<(Outcome, Option<Design>), SystemError> {
    solve_given_half(inst, settings, share_first_half, None)
}

/// [`solve_sharing`], with the Θ = I start's first half (`first_half`, from a solve that
/// shared it) given: the reciprocal solve of a graph surface starts where the
/// stand-alone reciprocal solve does.
fn solve_given_half(
    inst: &Instance,
    settings: &AoSettings,
    share_first_half: bool,
    first_half: Option<Design>,
) -> Result<(Outcome, Option<Design>), SystemError> {
    let canonical = settings.architecture.canonical(inst.l());
    if canonical != settings.architecture {
        let mut s = settings.clone();
        s.architecture = canonical;
        return solve_given_half(inst, &s, share_first_half, first_half);
    }
    let start = Instant::now();
    let l = inst.l();
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(settings.seed ^ 0x5354_4152_5453);
    let manifold = settings.architecture.manifold(l)?;
    if let Some(d0) = &settings.initial {
        check_initial(inst, d0, manifold.as_ref(), settings.architecture)?;
    }
    // The starting points are drawn in order from one stream, the starts then run in
    // parallel (each seeds its own randomization from `settings.seed`), and the best is
    // chosen in start order: the same result whatever the thread count.
    let mut starts: Vec<Start> = (0..settings.starts.max(1))
        .map(|k| match (&settings.initial, k) {
            (Some(d0), 0) => Start::new(StartKind::Given, d0.clone()),
            (_, 0) => Start::new(
                StartKind::Identity,
                initial_design(inst, CMat::identity(l, l)),
            ),
            _ => Start::new(
                StartKind::Random(k),
                initial_design(inst, manifold.random_point(&mut rng)),
            ),
        })
        .collect();
    // A continuation from a lower P_max (its design is feasible here: the same precoders
    // and ratios give the same rates and harvested power).
    let continuation_design = match continuation_instance(inst, settings)? {
        Some(lower) => match solve_sharing(&lower, settings, false)?.0 {
            Outcome::Solved(s) => Some(s.design),
            Outcome::Infeasible(_) => None,
        },
        None => None,
    };
    if let Some(d) = continuation_design {
        starts.push(Start::new(StartKind::Continuation, d));
    }
    if let Some(w) = &settings.warm_start {
        let on_manifold = w.check(inst).is_ok()
            && manifold.check_point(&w.theta, given_design_tol(l)).is_ok()
            && w.power() <= inst.params().p_max_w * (1.0 + 1e-12);
        if on_manifold {
            starts.push(Start::new(StartKind::Warm, w.clone()));
        }
    }
    let nested = settings.nest
        && settings.plan.run_stage3
        && settings.architecture != Architecture::SingleConnected;
    let (mut sdp_before, mut socp_before) = (0, 0);
    let mut one_user = false;
    let mut below: Option<Design> = None;
    if let (Some(h), Some(first)) = (first_half, starts.first_mut()) {
        if first.kind == StartKind::Identity {
            first.design = h;
            first.stage1_done = true;
        }
    }
    // The Θ = I start's first half from the nested single-connected solve, for the
    // reciprocal solve of a graph surface.
    let mut shared_half: Option<Design> = None;
    if nested {
        let given = settings.nest_design.as_ref().filter(|d| {
            d.check(inst).is_ok() && manifold.check_point(&d.theta, given_design_tol(l)).is_ok()
        });
        if let Some(d) = given {
            let diagonal =
                (0..l).all(|j| (0..l).all(|i| i == j || d.theta[(i, j)] == C64::new(0.0, 0.0)));
            let kind = if diagonal {
                StartKind::SingleConnected
            } else {
                StartKind::SmallerArchitecture
            };
            one_user = evaluate(inst, d).is_ok_and(|ev| ev.feasible && serves_one_user(&ev));
            below = Some(d.clone());
            starts.push(Start::new(kind, d.clone()));
        } else {
            // The same settings on the circle: Benchmark-1's solve, bit for bit. Its Θ = I
            // start's first Stages 1–2 are this solve's too: shared.
            let mut single = settings.clone();
            single.architecture = Architecture::SingleConnected;
            // A given first start belongs to this architecture, not to the circle.
            single.initial = None;
            let (b1, half) = solve_sharing(inst, &single, true)?;
            if let (Some(half), Some(first)) = (half, starts.first_mut()) {
                if first.kind == StartKind::Identity {
                    shared_half = Some(half.clone());
                    first.design = half;
                    first.stage1_done = true;
                }
            }
            if let Outcome::Solved(b1) = b1 {
                sdp_before = b1.sdp_solves_all_starts;
                socp_before = b1.socp_solves_all_starts;
                one_user = serves_one_user(&b1.evaluation);
                below = Some(b1.design.clone());
                starts.push(Start::new(StartKind::SingleConnected, b1.design));
            }
        }
        if let Some(m) = mapped_reciprocal(inst, settings, below, shared_half)? {
            sdp_before += m.sdp_solves;
            socp_before += m.socp_solves;
            // An exact copy has the reciprocal design's rates, which are at least every
            // other start's guarantee (the reciprocal solve had the same warm start,
            // continuation and design below): the graph's own starts are not run, nor
            // Algorithm 1 from the copy, which would start where the reciprocal solve
            // stopped (the same channels, so the same Stage 1; and the graph's Θ reaches
            // no direction of Gᴴ Θ H_r the reciprocal surface does not). A copy the
            // exact evaluation does not find feasible (a constraint tight to within the
            // residual) is iterated as a start.
            if m.residual <= MAPPED_EXACT {
                if let Some(ev) = crate::starts::copy_evaluation(inst, &m.start.design)? {
                    let rate = ev.sum_rate_bps_hz;
                    let solved = Solved {
                        design: m.start.design,
                        evaluation: ev,
                        trace: m.trace,
                        sdp_solves: m.winner_solves.0,
                        sdp_solves_all_starts: sdp_before,
                        socp_solves: m.winner_solves.1,
                        socp_solves_all_starts: socp_before,
                        start: StartKind::MappedReciprocal,
                        starts: vec![StartResult {
                            kind: StartKind::MappedReciprocal,
                            sum_rate_bps_hz: Some(rate),
                            continued: true,
                        }],
                        elapsed: start.elapsed(),
                    };
                    return Ok((Outcome::Solved(Box::new(solved)), None));
                }
                starts.clear();
            }
            starts.push(m.start);
        }
    }
    // The design below serves one user: this solve's starts include the strongest-user
    // one, screened with the others.
    let strongest_screened = settings.strongest_user && one_user;
    if strongest_screened {
        starts.push(strongest_start(inst, settings)?);
    }
    let mut half = None;
    let mut kinds: Vec<StartKind> = starts.iter().map(|s| s.kind).collect();
    // Unless the design below served one user, the strongest-user start waits for the
    // other starts' result: screened beside them if they are screened, run after them
    // otherwise.
    let mut late = settings.strongest_user && settings.plan.run_stage3 && !strongest_screened;
    let (outcomes, continued): (Vec<Outcome>, Vec<bool>) = match settings.screen_iterations {
        Some(k) if (starts.len() > 1 || late) && k < settings.max_outer => {
            let Screened {
                outs,
                kinds: screened_kinds,
                lead,
                half: h,
            } = screened(inst, settings, starts, late, k, share_first_half)?;
            late = false;
            half = h;
            kinds = screened_kinds;
            let continued = (0..outs.len()).map(|i| Some(i) == lead).collect();
            (outs, continued)
        }
        _ => {
            let runs: Vec<(Outcome, Option<Design>)> = starts
                .into_par_iter()
                .map(|s| {
                    let keep = share_first_half && s.kind == StartKind::Identity;
                    solve_from(inst, settings, s, keep)
                })
                .collect::<Result<_, _>>()?;
            let outs: Vec<Outcome> = runs
                .into_iter()
                .map(|(o, h)| {
                    half = half.take().or(h);
                    o
                })
                .collect();
            let continued = vec![true; outs.len()];
            (outs, continued)
        }
    };
    let mut best: Option<Outcome> = None;
    let (mut sdp_total, mut socp_total) = (sdp_before, socp_before);
    let mut summary = Vec::with_capacity(outcomes.len());
    for (i, out) in outcomes.into_iter().enumerate() {
        match &out {
            Outcome::Solved(s) => {
                sdp_total += s.sdp_solves;
                socp_total += s.socp_solves;
                summary.push(StartResult {
                    kind: s.start,
                    sum_rate_bps_hz: Some(s.evaluation.sum_rate_bps_hz),
                    continued: continued[i],
                });
            }
            Outcome::Infeasible(_) => summary.push(StartResult {
                kind: kinds[i],
                sum_rate_bps_hz: None,
                continued: continued[i],
            }),
        }
        best = Some(match best {
            None => out,
            Some(b) => better(b, out),
        });
    }
    let mut out = best.expect("at least one start");
    if let Outcome::Infeasible(why) = &out {
        if !why.proven && settings.plan.run_stage3 && settings.rescue_starts > 0 {
            if let Some(found) = rescue(inst, settings, &mut summary)? {
                sdp_total += found.sdp_solves;
                socp_total += found.socp_solves;
                out = Outcome::Solved(found);
            }
        }
    }
    if let (true, Outcome::Solved(s)) = (late, &out) {
        if serves_one_user(&s.evaluation) {
            let (other, _) = solve_from(inst, settings, strongest_start(inst, settings)?, false)?;
            let rate = match &other {
                Outcome::Solved(o) => {
                    sdp_total += o.sdp_solves;
                    socp_total += o.socp_solves;
                    Some(o.evaluation.sum_rate_bps_hz)
                }
                Outcome::Infeasible(_) => None,
            };
            summary.push(StartResult {
                kind: StartKind::StrongestUser,
                sum_rate_bps_hz: rate,
                continued: true,
            });
            out = better(out, other);
        }
    }
    if let Outcome::Solved(s) = &mut out {
        s.elapsed = start.elapsed();
        s.sdp_solves_all_starts = sdp_total;
        s.socp_solves_all_starts = socp_total;
        s.starts = summary;
    }
    Ok((out, half))
}

/// How far off its architecture's manifold a given design's Θ (first start, warm start,
/// nest design) may be: 1e-8 (1 + L), far above the ~1e-14 of a design a solve wrote.
fn given_design_tol(l: usize) -> f64 {
    1e-8 * (1.0 + l as f64)
}

/// Refuses a given first start ([`AoSettings::initial`]) whose sizes or numbers do not
/// check or whose Θ is off the architecture's manifold by more than 1e-8 (1 + L), the
/// tolerance of the other given designs: Algorithm 1 from it would return a Θ the
/// architecture cannot realize.
fn check_initial(
    inst: &Instance,
    d0: &Design,
    manifold: &dyn Manifold,
    architecture: Architecture,
) -> Result<(), SystemError> {
    d0.check(inst).map_err(|e| match e {
        SystemError::Invalid { field, reason } => {
            SystemError::invalid(format!("initial.{field}"), reason)
        }
        e => e,
    })?;
    manifold
        .check_point(&d0.theta, given_design_tol(inst.l()))
        .map_err(|e| {
            SystemError::invalid(
                "initial.theta",
                format!("not a scattering matrix of the {architecture:?} architecture ({e})"),
            )
        })
}

/// What [`mapped_reciprocal`] found: the start, how exactly it copies the reciprocal
/// design, and the solves that design took.
struct MappedReciprocal {
    start: Start,
    residual: f64,
    sdp_solves: usize,
    socp_solves: usize,
    /// The reciprocal solve's trace and its winning start's SDP and SOCP solves: an
    /// exact copy's record.
    trace: Vec<crate::outcome::TraceRow>,
    winner_solves: (usize, usize),
}

/// For a reciprocal surface below the reciprocal fully-connected one (group-reciprocal,
/// tree, forest, band, stem): the reciprocal fully-connected
/// design of the same instance, solved with these settings from `below` (the design of
/// the architecture below, so Benchmark-1 is not solved twice) and with the Θ = I
/// start's `first_half` where the nested solve shared it, copied onto the graph
/// ([`crate::starts::mapped_start`]), with the SDP and SOCP solves it took. The reciprocal
/// surface contains the graph's, and where the graph can carry the reciprocal design's
/// action on the channels the copy has its rates: Algorithm 1 from the graph's own
/// starts stalls far below there (the Cayley chart is badly conditioned on sparse
/// graphs). `None` for other surfaces or when the reciprocal solve finds nothing.
fn mapped_reciprocal(
    inst: &Instance,
    settings: &AoSettings,
    below: Option<Design>,
    first_half: Option<Design>,
) -> Result<Option<MappedReciprocal>, SystemError> {
    if !settings.architecture.copies_reciprocal(inst.l()) {
        return Ok(None);
    }
    let mut rec = settings.clone();
    rec.architecture = Architecture::Reciprocal;
    rec.nest_design = below;
    let Outcome::Solved(r) = solve_given_half(inst, &rec, false, first_half)?.0 else {
        return Ok(None);
    };
    Ok(
        crate::starts::mapped_start(inst, settings.architecture, &r.design)?.map(
            |(d, residual)| MappedReciprocal {
                start: Start::new(StartKind::MappedReciprocal, d),
                residual,
                sdp_solves: r.sdp_solves_all_starts,
                socp_solves: r.socp_solves_all_starts,
                trace: r.trace.clone(),
                winner_solves: (r.sdp_solves, r.socp_solves),
            },
        ),
    )
}

/// The strongest-user start ([`crate::starts::strongest_user_start`]), built only when it
/// runs.
fn strongest_start(inst: &Instance, settings: &AoSettings) -> Result<Start, SystemError> {
    Ok(Start::new(
        StartKind::StrongestUser,
        crate::starts::strongest_user_start(inst, settings.architecture)?,
    ))
}

/// True when at most one user has a private rate (the others' QoS through the common
/// stream): the low-SNR regime, where which user is served is the choice that decides
/// the local optimum.
fn serves_one_user(ev: &Evaluation) -> bool {
    let floor = 1e-3 * ev.sum_rate_bps_hz;
    ev.users.iter().filter(|u| u.r_private > floor).count() <= 1
}

/// When no start found a feasible design and infeasibility is not proven: Algorithm 1
/// from other Θ, in order, until one finds a feasible design (the starts' phase one
/// searches the precoders for their own Θ only, and some Θ admit none): the
/// channel-aligned Θ ([`crate::starts::aligned_start`], the largest total channel
/// gain), then [`AoSettings::rescue_starts`] − 1 seeded random Θ. Every attempt is
/// recorded in `summary`.
fn rescue(
    inst: &Instance,
    settings: &AoSettings,
    summary: &mut Vec<StartResult>,
) -> Result<Option<Box<Solved>>, SystemError> {
    let manifold = settings.architecture.manifold(inst.l())?;
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(settings.seed ^ 0x5245_5343_5545);
    for k in 0..settings.rescue_starts {
        let (kind, theta) = if k == 0 {
            (
                StartKind::Aligned,
                crate::starts::aligned_start(inst, settings.architecture)?,
            )
        } else {
            (StartKind::Rescue(k), manifold.random_point(&mut rng))
        };
        let (out, _) = solve_from(
            inst,
            settings,
            Start::new(kind, initial_design(inst, theta)),
            false,
        )?;
        let rate = match &out {
            Outcome::Solved(s) => Some(s.evaluation.sum_rate_bps_hz),
            Outcome::Infeasible(_) => None,
        };
        summary.push(StartResult {
            kind,
            sum_rate_bps_hz: rate,
            continued: true,
        });
        if let Outcome::Solved(s) = out {
            return Ok(Some(s));
        }
    }
    Ok(None)
}

/// The feasible outcome of the highest sum-rate and its index (the first of equal ones).
fn best_solved(outs: &[Outcome]) -> Option<(usize, &Solved)> {
    let mut best: Option<(usize, &Solved)> = None;
    for (i, o) in outs.iter().enumerate() {
        if let Outcome::Solved(x) = o {
            let rate = x.evaluation.sum_rate_bps_hz;
            if best.is_none_or(|(_, b)| rate > b.evaluation.sum_rate_bps_hz) {
                best = Some((i, x));
            }
        }
    }
    best
}

/// What [`screened`] returns: every start's outcome (the lead's continued to the end)
/// and kind, the lead's index (`None` if no start found a feasible design), and the
/// Θ = I start's design after its first Stages 1–2 when asked to share it.
struct Screened {
    outs: Vec<Outcome>,
    kinds: Vec<StartKind>,
    lead: Option<usize>,
    half: Option<Design>,
}

/// Every start for `k` AO iterations (in parallel), and with `late` the strongest-user
/// start for `k` iterations too if the best of them serves one user; then the best of
/// all continued from its design for the remaining iterations, unless it had converged.
/// Returns the continued outcome (its trace and SDP count include the screening part)
/// beside the others' screened ones, for [`better`] to choose from, each one's start kind,
/// the index of the best (the one that ran to the end; `None` if no start found a
/// feasible design), and with `share_first_half` the Θ = I start's design after its
/// first Stages 1–2.
fn screened(
    inst: &Instance,
    settings: &AoSettings,
    starts: Vec<Start>,
    late: bool,
    k: usize,
    share_first_half: bool,
) -> Result<Screened, SystemError> {
    let mut short = settings.clone();
    short.max_outer = k;
    let mut kinds: Vec<StartKind> = starts.iter().map(|s| s.kind).collect();
    let runs: Vec<(Outcome, Option<Design>)> = starts
        .into_par_iter()
        .map(|s| {
            let keep = share_first_half && s.kind == StartKind::Identity;
            solve_from(inst, &short, s, keep)
        })
        .collect::<Result<_, _>>()?;
    let mut half = None;
    let mut outs: Vec<Outcome> = runs
        .into_iter()
        .map(|(o, h)| {
            half = half.take().or(h);
            o
        })
        .collect();
    // The strongest-user start joins the screening when the others' best serves one user.
    if late {
        let one = best_solved(&outs).is_some_and(|(_, x)| serves_one_user(&x.evaluation));
        if one {
            outs.push(solve_from(inst, &short, strongest_start(inst, settings)?, false)?.0);
            kinds.push(StartKind::StrongestUser);
        }
    }
    let Some(i) = best_solved(&outs).map(|(i, _)| i) else {
        return Ok(Screened {
            outs,
            kinds,
            lead: None,
            half,
        });
    };
    let Outcome::Solved(head) = &outs[i] else {
        unreachable!("the lead is solved")
    };
    // Stopped on the tolerance within the screening: nothing left to continue.
    if head.trace.len() <= k {
        return Ok(Screened {
            outs,
            kinds,
            lead: Some(i),
            half,
        });
    }
    let mut rest = settings.clone();
    rest.max_outer = settings.max_outer - k;
    let (tail, _) = solve_from(
        inst,
        &rest,
        Start::new(head.start, head.design.clone()),
        false,
    )?;
    if let Outcome::Solved(mut t) = tail {
        // One trace from the start: the screening's rows, then the continuation's
        // (its row 0 is the screening's last state), renumbered.
        let mut trace = head.trace.clone();
        trace.extend(t.trace.drain(..).skip(1).map(|mut r| {
            r.iteration += k;
            r
        }));
        t.trace = trace;
        t.sdp_solves += head.sdp_solves;
        t.socp_solves += head.socp_solves;
        t.start = head.start;
        outs[i] = Outcome::Solved(t);
    }
    Ok(Screened {
        outs,
        kinds,
        lead: Some(i),
        half,
    })
}

/// The better of two outcomes: a design over none, the higher sum-rate, the first on ties.
fn better(a: Outcome, b: Outcome) -> Outcome {
    match (a, b) {
        (Outcome::Solved(a), Outcome::Solved(b)) => Outcome::Solved(
            if b.evaluation.sum_rate_bps_hz > a.evaluation.sum_rate_bps_hz {
                b
            } else {
                a
            },
        ),
        (Outcome::Infeasible(_), b @ Outcome::Solved(_)) => b,
        (a, _) => a,
    }
}

/// Scales the private precoders to share P_max with no common stream (SDMA).
fn drop_common_stream(inst: &Instance, d: &mut Design) {
    let pw = inst.params().p_max_w / inst.m() as f64;
    d.v0 = CVec::zeros(inst.k());
    for v in &mut d.v {
        let n = v.norm();
        if n > 0.0 {
            *v *= C64::new((pw.sqrt()) / n, 0.0);
        }
    }
}

/// Algorithm 1 from one start; with `keep_first_half` also the design after the first
/// outer iteration's Stages 1 and 2.
fn solve_from(
    inst: &Instance,
    settings: &AoSettings,
    s0: Start,
    keep_first_half: bool,
) -> Result<(Outcome, Option<Design>), SystemError> {
    let start = Instant::now();
    let cx = &Context::new(inst)?;
    if let Err(why) = necessary_conditions(cx) {
        return Ok((Outcome::Infeasible(why), None));
    }
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(settings.seed);
    let mut d = s0.design;
    if settings.stage1.no_common {
        drop_common_stream(inst, &mut d);
    }
    let h = cx.channels(&d.theta);
    let phase = phase_one(
        cx,
        &h,
        &mut d,
        &PhaseOneSettings {
            fixed_beta: settings.plan.fixed_beta.as_deref(),
            run_stage1: settings.plan.run_stage1,
            rounds: settings.phase_one_rounds,
            stage1: &settings.stage1,
        },
        &mut rng,
    )?;
    let mut sdp_total = phase.sdp_solves;
    let mut socp_total = phase.socp_solves;
    let mut ev = match phase.start {
        Ok(ev) => ev,
        Err(why) => return Ok((Outcome::Infeasible(why), None)),
    };
    // With β held (Benchmarks 2 and 3) Stage 3 must not substitute β*(Θ).
    let beta_mode = if settings.plan.fixed_beta.is_some() {
        BetaMode::Fixed
    } else {
        settings.stage3.beta_mode
    };
    let mut trace = vec![row(0, &ev, [0.0; 3], (0, 0), false, Default::default())];
    let mut half = None;
    let mut skip_stage3 = false;
    for it in 1..=settings.max_outer {
        let before = ev.sum_rate_bps_hz;
        // Stage 1.
        let t0 = Instant::now();
        let h = cx.channels(&d.theta);
        let (mut improved1, mut sdp, mut socp) = (false, 0, 0);
        // A start after the shared first half has had this Stage 1 (same Θ, design and
        // seed): running it again would only continue that SCA where it stopped.
        if settings.plan.run_stage1 && !(it == 1 && s0.stage1_done) {
            let streams = d.streams();
            let input = Stage1Input {
                cx,
                h: &h,
                streams: &streams,
                beta: &d.beta,
                goal: Stage1Goal::SumRate,
            };
            let out = stage1(&input, &settings.stage1, &mut rng)?;
            sdp = out.sdp_solves;
            socp = out.socp_solves;
            if out.improved {
                let mut cand = d.clone();
                cand.set_streams(out.streams);
                improved1 = accept_if_not_worse(inst, &mut d, &mut ev, cand)?;
            }
        }
        sdp_total += sdp;
        socp_total += socp;
        let t1 = Instant::now();
        // Stage 2.
        if settings.plan.fixed_beta.is_none() {
            match optimal_beta(cx, &h, &d.stream_refs()) {
                Ok(b) => {
                    let mut cand = d.clone();
                    cand.beta = b;
                    accept_if_not_worse(inst, &mut d, &mut ev, cand)?;
                }
                // Some user's EH target is out of reach with these precoders even at
                // β → 0; the current β, which meets it (the design is feasible), stays.
                Err(_shortfall) => {}
            }
        }
        if keep_first_half && it == 1 {
            half = Some(d.clone());
        }
        let t2 = Instant::now();
        // Stage 3.
        let s3 = if settings.plan.run_stage3 && !skip_stage3 {
            stage3::step(
                cx,
                &mut d,
                &mut ev,
                settings.architecture,
                beta_mode,
                &settings.stage3,
            )?
        } else {
            stage3::Stage3Outcome::default()
        };
        // A Stage 3 the exact evaluation rejected is, after the small change Stage 1
        // makes near convergence, rejected again from the same Θ: skip the next one.
        skip_stage3 = settings.stage3.skip_after_rejection
            && settings.plan.run_stage3
            && !skip_stage3
            && !s3.accepted;
        let t3 = Instant::now();
        trace.push(row(
            it,
            &ev,
            [
                (t1 - t0).as_secs_f64(),
                (t2 - t1).as_secs_f64(),
                (t3 - t2).as_secs_f64(),
            ],
            (sdp, socp),
            improved1,
            s3,
        ));
        if ev.sum_rate_bps_hz - before <= settings.rel_tol * ev.sum_rate_bps_hz.abs().max(1.0) {
            break;
        }
    }
    let out = Outcome::Solved(Box::new(Solved {
        design: d,
        evaluation: ev,
        trace,
        sdp_solves: sdp_total,
        sdp_solves_all_starts: sdp_total,
        socp_solves: socp_total,
        socp_solves_all_starts: socp_total,
        elapsed: start.elapsed(),
        start: s0.kind,
        starts: Vec::new(),
    }));
    Ok((out, half))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outcome::TraceRow;
    use bdris_channel::{Preset, ScenarioConfig};

    /// The default preset's instance of seed `seed`.
    fn preset(seed: u64) -> Instance {
        let scenario = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        scenario.realize(seed, 0).instance
    }

    /// The premise of sharing Benchmark-1's first half-iteration: from Θ = I, the first
    /// Stages 1–2 of a fully-connected solve are those of the single-connected one, to the
    /// bit, so the larger solve may start after them.
    #[test]
    fn the_first_half_iteration_is_the_same_on_every_architecture() {
        for seed in [1, 4] {
            let inst = preset(seed);
            let mut st = AoSettings::with_effort(Effort::Default);
            st.seed = seed;
            st.max_outer = 1;
            let l = inst.l();
            let start = || {
                Start::new(
                    StartKind::Identity,
                    initial_design(&inst, CMat::identity(l, l)),
                )
            };
            let mut halves = Vec::new();
            for arch in [Architecture::SingleConnected, Architecture::FullyConnected] {
                st.architecture = arch;
                let (out, half) = solve_from(&inst, &st, start(), true).unwrap();
                assert!(matches!(out, Outcome::Solved(_)));
                halves.push(half.expect("kept"));
            }
            assert_eq!(halves[0].theta, CMat::identity(l, l));
            assert_eq!(halves[0], halves[1], "seed {seed}");
        }
    }

    /// A start after the shared first half begins at Stage 3: no SDP in its first
    /// iteration, the precoders and β of the half unchanged by it, only Θ moved; the
    /// second iteration runs Stage 1 again.
    #[test]
    fn a_start_after_the_shared_half_skips_its_first_stage_1() {
        let inst = preset(2);
        let l = inst.l();
        let mut st = AoSettings::with_effort(Effort::Default);
        st.max_outer = 1;
        st.architecture = Architecture::SingleConnected;
        let start = Start::new(
            StartKind::Identity,
            initial_design(&inst, CMat::identity(l, l)),
        );
        let (_, half) = solve_from(&inst, &st, start, true).unwrap();
        let half = half.expect("kept");
        st.architecture = Architecture::FullyConnected;
        st.rel_tol = 0.0;
        let after = |max_outer| {
            let mut st = st.clone();
            st.max_outer = max_outer;
            let start = Start {
                kind: StartKind::Identity,
                design: half.clone(),
                stage1_done: true,
            };
            match solve_from(&inst, &st, start, false).unwrap().0 {
                Outcome::Solved(s) => s,
                Outcome::Infeasible(_) => panic!("the half is feasible"),
            }
        };
        let s = after(2);
        let solves = |r: &TraceRow| r.sdp_solves + r.socp_solves;
        assert_eq!(solves(&s.trace[1]), 0, "no Stage 1 in iteration 1");
        assert!(solves(&s.trace[2]) >= 1, "Stage 1 in iteration 2");
        let one = after(1);
        assert_eq!((&one.design.v0, &one.design.v), (&half.v0, &half.v));
        assert_eq!(one.design.beta, half.beta);
        assert_ne!(one.design.theta, half.theta, "Stage 3 moved Θ");
    }

    /// After a rejected Stage 3 the next iteration runs none (and the one after runs it
    /// again); with the setting off every iteration runs Stage 3. Seeds 1–6 of the fast
    /// effort reject a Stage 3 before their last iteration (checked: the test counts it).
    #[test]
    fn a_rejected_stage_3_is_skipped_once() {
        let mut seen = 0;
        for seed in 1..=6 {
            let inst = preset(seed);
            let l = inst.l();
            let mut st = AoSettings::with_effort(Effort::Fast);
            st.seed = seed;
            // Run on past the usual stop, so that a skipped iteration has a successor.
            st.rel_tol = 0.0;
            st.max_outer = 12;
            let trace = |skip: bool| {
                let mut st = st.clone();
                st.stage3.skip_after_rejection = skip;
                let start = Start::new(
                    StartKind::Identity,
                    initial_design(&inst, CMat::identity(l, l)),
                );
                match solve_from(&inst, &st, start, false).unwrap().0 {
                    Outcome::Solved(s) => s.trace,
                    Outcome::Infeasible(_) => panic!("seed {seed} is feasible"),
                }
            };
            let on = trace(true);
            for w in on[1..].windows(3) {
                let rejected = w[0].stage3_iterations > 0 && !w[0].stage3_accepted;
                if rejected {
                    seen += 1;
                    assert_eq!(w[1].stage3_iterations, 0, "seed {seed}: skipped once");
                    assert!(w[2].stage3_iterations > 0, "seed {seed}: then run again");
                }
            }
            let off = trace(false);
            assert!(
                off[1..].iter().all(|r| r.stage3_iterations > 0),
                "seed {seed}: every iteration runs Stage 3"
            );
        }
        assert!(seen > 0, "no rejection to check");
    }

    /// The first half a solve shares is its Θ = I start's, whichever other starts run and
    /// whether they are screened: one start, two unscreened, two screened for 2
    /// iterations (single-connected, fast effort).
    #[test]
    fn the_shared_first_half_is_the_identity_starts() {
        let inst = preset(2);
        let l = inst.l();
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.architecture = Architecture::SingleConnected;
        let identity = Start::new(
            StartKind::Identity,
            initial_design(&inst, CMat::identity(l, l)),
        );
        let want = solve_from(&inst, &st, identity, true)
            .unwrap()
            .1
            .expect("kept");
        for (starts, screen) in [(1, None), (2, None), (2, Some(2))] {
            st.starts = starts;
            st.screen_iterations = screen;
            let half = solve_sharing(&inst, &st, true).unwrap().1.expect("shared");
            assert_eq!(
                (
                    half.v0.clone(),
                    half.v.clone(),
                    half.beta.clone(),
                    half.theta.clone()
                ),
                (
                    want.v0.clone(),
                    want.v.clone(),
                    want.beta.clone(),
                    want.theta.clone()
                ),
                "{starts} starts, screening {screen:?}"
            );
        }
    }

    /// SDMA's start drops the common stream and gives each private stream P_max / M, in
    /// its direction; a zero stream stays zero (P_max = 4 W, M = 4: 1 W each).
    #[test]
    fn dropping_the_common_stream_shares_the_power_among_the_private_ones() {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", &format!("{}", 10.0 * 4000f64.log10()))
            .unwrap();
        let inst = cfg.validate().unwrap().realize(1, 0).instance;
        let (k, m) = (inst.k(), inst.m());
        assert_eq!(m, 4);
        let l = inst.l();
        let mut d = initial_design(&inst, CMat::identity(l, l));
        for (i, v) in d.v.iter_mut().enumerate() {
            *v = CVec::from_fn(k, |j, _| C64::new((i + j) as f64, 1.0 - j as f64));
        }
        d.v[2].fill(C64::new(0.0, 0.0));
        let before = d.v.clone();
        drop_common_stream(&inst, &mut d);
        assert_eq!(d.v0, CVec::zeros(k));
        for (i, (v, b)) in d.v.iter().zip(&before).enumerate() {
            if i == 2 {
                assert_eq!(v, &CVec::zeros(k));
                continue;
            }
            assert!(
                (v.norm_squared() - 1.0).abs() < 1e-12,
                "stream {i}: {}",
                v.norm_squared()
            );
            // The same direction: v = c b with c > 0.
            let c = b.dotc(v) / b.norm_squared();
            assert!((v - b * c).norm() < 1e-12 && c.re > 0.0 && c.im.abs() < 1e-12);
        }
    }

    /// A design serves one user when at most one private rate exceeds 1e-3 of the
    /// sum-rate: on a solved design's evaluation with the private rates set by hand
    /// (sum-rate 8: floor 8e-3), a second user at 4e-3 or exactly at the floor does not
    /// count, at 9e-3 it does.
    #[test]
    fn serving_one_user_is_one_private_rate_above_a_thousandth_of_the_sum() {
        let inst = preset(1);
        let l = inst.l();
        let mut ev = evaluate(&inst, &initial_design(&inst, CMat::identity(l, l))).unwrap();
        ev.sum_rate_bps_hz = 8.0;
        for (second, one) in [(4e-3, true), (8e-3, true), (9e-3, false)] {
            for (i, u) in ev.users.iter_mut().enumerate() {
                u.r_private = [5.0, second][..].get(i).copied().unwrap_or(0.0);
            }
            assert_eq!(serves_one_user(&ev), one, "second private rate {second}");
        }
        ev.users.iter_mut().for_each(|u| u.r_private = 0.0);
        assert!(serves_one_user(&ev), "no private rate");
    }
}
