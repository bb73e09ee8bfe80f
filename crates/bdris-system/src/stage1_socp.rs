//! Stage 1 on rank-one precoders: SCA whose every step is a second-order-cone program
//! over the vectors v₀, v₁, …, v_M themselves (no relaxation, so no extraction and no
//! randomization).
//!
//! Every reverse-convex term is replaced by a minorant that is tight at the expansion
//! point x̄ (the current precoders in solver units), so each step's optimum is feasible
//! for the true problem and no worse than x̄ (docs/model.md, "Stage 1, the SOCP engine"):
//! - |hᴴx|² ≥ 2 Re(āᴴ hᴴx) − |ā|² with ā = hᴴx̄ (covariance model), and
//!   |hᴴx| ≥ Re(ūᴴ hᴴx) with ū = ā/|ā| (vector model);
//! - a rate log2(1 + β s / (β I + σ̄²)) ≥ log2(1 + y²/t) with y² ≤ β s and
//!   t ≥ β I + σ̄², and ln(1 + y²/t) ≥ ln(1 + ȳ²/t̄) − ȳ²/t̄ + 2ȳy/t̄ − c(y² + t) with
//!   c = ȳ²/(t̄(t̄ + ȳ²)), a concave minorant with the function's value and gradient at
//!   (ȳ, t̄) (the bound of SCA rate designs in the literature; its tangent plane is no
//!   minorant, since ln(1 + y²/t) is not convex where y² > t/3);
//! - the worst-case incoming power of the EH constraint by the same minorants (for the
//!   vector model (z₊)² ≥ 2z̄₊z − z̄₊² for z = |hᴴx| − δ‖x‖).
//!
//! Each step is first proposed on a first-order model that is no minorant (the tangent
//! plane of ln(1 + y²/t), which takes longer steps at high SINR) and judged by the exact
//! evaluator; only when the proposal is infeasible or no better is the minorant step
//! solved, so every accepted step is feasible and better, and progress never depends on
//! a proposal (`Stage1Settings::optimistic_steps`).
//!
//! The constraint y ≥ 0 with y² ≤ β s also keeps every worst-case useful power
//! non-negative, which the evaluator requires. A stream that is zero at x̄ has a zero
//! minorant and stays zero; [`needs_relaxation`] tells the dispatcher to give such a call
//! to the SDR engine, which can switch a stream on.

use crate::error::SystemError;
use crate::eval::NO_COMMON_QOS_MARGIN;
use crate::stage1_input::{
    Scaled, Stage1Goal, Stage1Input, Stage1Outcome, Stage1Settings, judge, scale,
};
use crate::{C64, CVec};
use bdris_convex::{Affine, CVar, ConvexError, Model, Resolver, Scalar};
use std::f64::consts::LN_2;

/// Relative margin by which each step's QoS and EH rows are tightened, so that a solution
/// within Clarabel's feasibility tolerance still passes the exact evaluator, which
/// accepts no QoS shortfall at all.
const ROW_MARGIN: f64 = 1e-5;

/// A cone's scale hint ([`Model::constrain_sum_squares_le_near`]) from its value at the
/// expansion point, kept in [1e-4, 1e8]: a stream with almost no power has values near
/// zero, whose square root would put coefficients of 1e6 and more in the cone's rows.
fn hint(at: f64) -> f64 {
    if at.is_finite() {
        at.clamp(1e-4, 1e8)
    } else {
        1.0
    }
}

/// The expansion point's per-user values: ā_i = h̃ᴴx̄_i for every stream and ‖x̄_i‖.
struct Point<'a> {
    x: &'a [CVec],
    a: Vec<Vec<C64>>,
    norms: Vec<f64>,
}

impl<'a> Point<'a> {
    fn new(sc: &Scaled, x: &'a [CVec]) -> Self {
        Point {
            x,
            a: sc
                .hs
                .iter()
                .map(|h| x.iter().map(|xi| h.dotc(xi)).collect())
                .collect(),
            norms: x.iter().map(|xi| xi.norm()).collect(),
        }
    }

    /// (s̄, q̄): the worst-case useful and interfering powers of stream i at user u.
    fn terms(&self, sc: &Scaled, u: usize, i: usize) -> (f64, f64) {
        let (a, n, d) = (self.a[u][i].norm(), self.norms[i], sc.delta[u]);
        if sc.vector {
            let low = (a - d * n).max(0.0);
            (low * low, (a + d * n) * (a + d * n))
        } else {
            (a * a - d * d * n * n, a * a + d * d * n * n)
        }
    }

    /// The unit phase ū of ā (1 where ā = 0).
    fn phase(&self, u: usize, i: usize) -> C64 {
        let a = self.a[u][i];
        if a.norm() > 0.0 {
            a / a.norm()
        } else {
            C64::new(1.0, 0.0)
        }
    }
}

/// True when some stream the step would optimize is zero at the expansion point (the
/// common one unless `no_common`): its minorant is zero, so SCA on vectors cannot switch
/// it on, and the SDR engine should take the call.
pub(crate) fn needs_relaxation(streams: &[CVec], no_common: bool) -> bool {
    streams
        .iter()
        .enumerate()
        .any(|(i, v)| !(i == 0 && no_common) && v.norm() == 0.0)
}

/// The variables of one step: the precoders x_i, n_i ≥ ‖x_i‖ (every norm of a precoder
/// enters through them, which keeps each cone small) and q[u][i] ≥ the worst-case
/// interference of private stream i at user u (through ρ[u][i] ≥ |h̃_uᴴx_i| for the vector
/// model); w[u][i] = h̃_uᴴx_i as (Re, Im) expressions.
struct Vars {
    x: Vec<CVar>,
    w: Vec<Vec<(Affine, Affine)>>,
    norm: Vec<Scalar>,
    q: Vec<Vec<Option<Scalar>>>,
}

/// Re(c̄ w) for w = (Re, Im): c.re·w_re + c.im·w_im.
fn re_conj(c: C64, (wr, wi): &(Affine, Affine)) -> Affine {
    wr.clone() * c.re + wi.clone() * c.im
}

/// The step's variables at the expansion point `pt` (the common stream pinned to zero
/// when `no_common`), with the rows that define the norms n_i and the interference
/// bounds q[u][i], and the power row Σ n_i² ≤ 1.
fn step_vars(
    model: &mut Model,
    sc: &Scaled,
    pt: &Point,
    no_common: bool,
) -> Result<Vars, ConvexError> {
    let n_streams = pt.x.len();
    let m_users = n_streams - 1;
    let k = pt.x[0].len();
    let x: Vec<CVar> = (0..n_streams).map(|_| model.complex_vector(k)).collect();
    if no_common {
        for i in 0..k {
            model.constrain_eq(x[0].re(i), 0.0)?;
            model.constrain_eq(x[0].im(i), 0.0)?;
        }
    }
    let w = sc
        .hs
        .iter()
        .map(|h| x.iter().map(|xi| xi.inner(h)).collect())
        .collect();
    let mut norm = Vec::with_capacity(n_streams);
    for xi in &x {
        let n = model.scalar();
        let mut c = Vec::with_capacity(2 * k);
        xi.coordinates(1.0, &mut c);
        model.constrain_soc(n, c)?;
        norm.push(n);
    }
    let norms: Vec<Affine> = norm.iter().map(|&n| n.into()).collect();
    model.constrain_sum_squares_le(norms, 1.0)?;
    let mut vars = Vars {
        x,
        w,
        norm,
        q: Vec::with_capacity(m_users),
    };
    for u in 0..m_users {
        let d = sc.delta[u];
        let mut row = vec![None];
        for i in 1..n_streams {
            let q = model.scalar();
            let q_bar = pt.terms(sc, u, i).1;
            let (wr, wi) = &vars.w[u][i];
            let n = Affine::term(vars.norm[i], d);
            if sc.vector {
                // q ≥ (ρ + δ n)² with ρ ≥ |h̃ᴴx|.
                let rho = model.scalar();
                model.constrain_soc(rho, vec![wr.clone(), wi.clone()])?;
                model.constrain_sum_squares_le_near(vec![n + rho], q, hint(q_bar))?;
            } else {
                // q ≥ |h̃ᴴx|² + δ² n².
                model.constrain_sum_squares_le_near(
                    vec![wr.clone(), wi.clone(), n],
                    q,
                    hint(q_bar),
                )?;
            }
            row.push(Some(q));
        }
        vars.q.push(row);
    }
    Ok(vars)
}

/// Builds and solves the SOCP convexified at `pt`, with the EH rows of the users in
/// `eh_rows`. Returns the new precoders (solver units) and the step's objective.
#[allow(clippy::too_many_arguments)]
fn socp_step(
    sc: &Scaled,
    beta: &[f64],
    r_min: f64,
    pt: &Point,
    goal: Stage1Goal,
    no_common: bool,
    eh_rows: &[bool],
    optimistic: bool,
    resolver: &mut Resolver,
) -> Result<(Vec<CVec>, f64), ConvexError> {
    let n_streams = pt.x.len();
    let m_users = n_streams - 1;
    let mut model = Model::new();
    let vars = step_vars(&mut model, sc, pt, no_common)?;
    let shares: Vec<Scalar> = if no_common {
        Vec::new()
    } else {
        (0..m_users).map(|_| model.nonneg()).collect()
    };
    let total_shares = shares
        .iter()
        .fold(Affine::zero(), |acc, s| acc + Affine::from(*s));
    let tau = model.scalar();
    let qos_floor = if no_common {
        r_min * (1.0 + NO_COMMON_QOS_MARGIN) + ROW_MARGIN * r_min.max(1.0)
    } else {
        r_min + ROW_MARGIN * r_min.max(1.0)
    };
    let privates: Vec<usize> = (1..n_streams).collect();
    let mut objective = total_shares.clone();
    for u in 0..m_users {
        let others: Vec<usize> = (1..n_streams).filter(|&i| i != u + 1).collect();
        let rate_bound = |model: &mut Model, useful: usize, interferers: &[usize]| {
            rate_bound(
                model,
                sc,
                pt,
                &vars,
                beta[u],
                u,
                (useful, interferers),
                optimistic,
            )
        };
        let rp = rate_bound(&mut model, u + 1, &others)?;
        let mut rate = rp.clone();
        if !no_common {
            let ro = rate_bound(&mut model, 0, &privates)?;
            model.constrain_le(total_shares.clone(), ro)?;
            rate = rate + shares[u];
        }
        match goal {
            Stage1Goal::SumRate => model.constrain_ge(rate, qos_floor)?,
            Stage1Goal::QosMargin => model.constrain_ge(rate, Affine::from(tau) + qos_floor)?,
        }
        if eh_rows[u] {
            eh_row(&mut model, sc, pt, &vars, beta[u], u)?;
        }
        objective = objective + rp;
    }
    crate::stage1_input::set_goal(&mut model, goal, tau, objective)?;
    let sol = resolver.solve(&model)?;
    Ok((
        vars.x.iter().map(|xi| sol.cvec(xi)).collect(),
        sol.objective,
    ))
}

/// The concave minorant (bit/s/Hz) of user u's worst-case rate of stream `useful`
/// against `interferers`, tight at the expansion point; `optimistic`: the same rows with
/// the tangent plane of ln(1 + y²/t) instead, a first-order model of the rate but no
/// minorant.
#[allow(clippy::too_many_arguments)]
fn rate_bound(
    model: &mut Model,
    sc: &Scaled,
    pt: &Point,
    vars: &Vars,
    b: f64,
    u: usize,
    (useful, interferers): (usize, &[usize]),
    optimistic: bool,
) -> Result<Affine, ConvexError> {
    let (d, nb) = (sc.delta[u], sc.noise_bar[u]);
    let sb = b.sqrt();
    // y ≥ 0 with y² ≤ β s_u(x_useful), through the minorant of |hᴴx|² or |hᴴx|.
    let y = model.nonneg();
    let (s_bar, _) = pt.terms(sc, u, useful);
    let n = Affine::term(vars.norm[useful], d);
    if sc.vector {
        let e = re_conj(pt.phase(u, useful), &vars.w[u][useful]);
        model.constrain_le(y, (e - n) * sb)?;
    } else {
        let a = pt.a[u][useful];
        let lin = re_conj(a * 2.0, &vars.w[u][useful]) - a.norm_sqr();
        let lhs = vec![Affine::from(y), n * sb];
        model.constrain_sum_squares_le_near(lhs, lin * b, hint(b * a.norm_sqr()))?;
    }
    // t = β Σ q_u(x_i) + σ̄² ≥ the worst-case interference plus noise.
    let mut t_bar = nb;
    let mut t = Affine::constant(nb);
    for &i in interferers {
        t_bar += b * pt.terms(sc, u, i).1;
        t = t + Affine::term(vars.q[u][i].expect("private streams have q"), b);
    }
    // ln(1 + y²/t) ≥ ln(1 + ȳ²/t̄) − ȳ²/t̄ + 2ȳy/t̄ − c (y² + t), c = ȳ²/(t̄(t̄ + ȳ²)):
    // concave in (y, t), equal to it with the same gradient at (ȳ, t̄). (Its tangent plane
    // is no minorant: ln(1 + y²/t) is not convex where y² > t/3.)
    let y_bar = (b * s_bar.max(0.0)).sqrt();
    let y2 = y_bar * y_bar;
    if y2 == 0.0 {
        return Ok(Affine::zero());
    }
    let c = y2 / (t_bar * (t_bar + y2));
    if optimistic {
        // The tangent plane at (ȳ, t̄): above the function where y² > t/3, so a step on
        // it is a proposal the exact evaluator judges.
        let gy = 2.0 * y_bar / (t_bar + y2);
        let nats = (Affine::term(y, gy) - t * c) + ((y2 / t_bar).ln_1p() - gy * y_bar + c * t_bar);
        return Ok(nats * (1.0 / LN_2));
    }
    let linear = Affine::term(y, 2.0 * y_bar / t_bar) - t * c + ((y2 / t_bar).ln_1p() - y2 / t_bar);
    // r ≤ linear − c y², as c y² ≤ linear − r.
    let r = model.scalar();
    model.constrain_sum_squares_le_near(
        vec![Affine::term(y, c.sqrt())],
        linear - Affine::from(r),
        hint(c * y2),
    )?;
    Ok(Affine::term(r, 1.0 / LN_2))
}

/// True when user u's EH row can bind in a step from the expansion point: its worst-case
/// harvested RF power there is below [`EH_ROW_SLACK`] times the target. The others are
/// left out of the step (fewer rows); a candidate that then fails EH is solved again
/// with every row.
fn eh_row_needed(sc: &Scaled, pt: &Point, b: f64, u: usize) -> bool {
    if sc.psi <= 0.0 {
        return false;
    }
    let rf: f64 = (0..pt.x.len()).map(|i| pt.terms(sc, u, i).0).sum::<f64>() + sc.noise;
    (1.0 - b) * rf < EH_ROW_SLACK * sc.psi
}

/// See [`eh_row_needed`].
const EH_ROW_SLACK: f64 = 10.0;

/// User u's EH row (1 − β)(Σ_i s_u(x_i) + σ²) ≥ Ψ through the minorants of s_u, tight at
/// the expansion point; nothing when Ψ = 0.
fn eh_row(
    model: &mut Model,
    sc: &Scaled,
    pt: &Point,
    vars: &Vars,
    b: f64,
    u: usize,
) -> Result<(), ConvexError> {
    if sc.psi <= 0.0 {
        return Ok(());
    }
    let d = sc.delta[u];
    // Σ_i s_u(x_i) ≥ target; with β = 1 nothing reaches the harvester.
    let target = sc.psi * (1.0 + ROW_MARGIN) / (1.0 - b) - sc.noise;
    let mut lower = Affine::zero();
    if sc.vector {
        for i in 0..vars.x.len() {
            let z_bar = pt.terms(sc, u, i).0.sqrt();
            if z_bar > 0.0 {
                let e = re_conj(pt.phase(u, i), &vars.w[u][i]) - Affine::term(vars.norm[i], d);
                lower = lower + e * (2.0 * z_bar) - z_bar * z_bar;
            }
        }
        model.constrain_ge(lower, target)?;
    } else {
        let mut quad = Vec::new();
        let mut at = -target;
        for i in 0..vars.x.len() {
            let a = pt.a[u][i];
            at += a.norm_sqr();
            lower = lower + re_conj(a * 2.0, &vars.w[u][i]) - a.norm_sqr();
            quad.push(Affine::term(vars.norm[i], d));
        }
        model.constrain_sum_squares_le_near(quad, lower - target, hint(at))?;
    }
    Ok(())
}

/// What one SCA run on vectors works on: the scaled data, the fixed β, R_min (bit/s/Hz),
/// the goal, SDMA's missing common stream and the stopping rules.
pub(crate) struct VectorSca<'a> {
    pub sc: &'a Scaled,
    pub beta: &'a [f64],
    pub r_min: f64,
    pub goal: Stage1Goal,
    pub no_common: bool,
    pub max_iters: usize,
    pub rel_tol: f64,
    /// Try each step on the tangent-plane model first (`rate_bound`, optimistic) and fall back
    /// to the minorant step when its candidate is infeasible or no better.
    pub optimistic: bool,
}

/// The result of [`VectorSca::run`].
pub(crate) struct VectorRun {
    /// The best accepted precoders (watts scale) and their score.
    pub best: Option<(Vec<CVec>, f64)>,
    /// SOCPs solved.
    pub solves: usize,
    /// Per accepted step: the SOCP's objective, the candidate's exact score, and whether
    /// it was an optimistic step (whose objective is no bound; a minorant step's is a
    /// lower bound of the score).
    pub steps: Vec<(f64, f64, bool)>,
}

impl VectorSca<'_> {
    /// SCA from `x0` (solver units) whose score is `current`. `judge` scores a candidate
    /// (watts scale: the exact worst-case sum-rate or QoS margin, `None` if infeasible);
    /// `to_watts` maps solver units back, rescaled to P_max. Stops when a step is rejected,
    /// improves by less than `rel_tol` or `max_iters` SOCPs have been solved. A solver
    /// error before any step is accepted (the first step's, after its optimistic try if
    /// that failed too) is returned, so that the caller can hand over to the other engine;
    /// a later one ends the run with what it has.
    pub fn run(
        &self,
        x0: Vec<CVec>,
        current: Option<f64>,
        resolver: &mut Resolver,
        to_watts: impl Fn(&[CVec]) -> Vec<CVec>,
        judge: impl Fn(&[CVec]) -> Option<f64>,
    ) -> Result<VectorRun, ConvexError> {
        let sc = self.sc;
        let mut x = x0;
        let mut score = current;
        let mut out = VectorRun {
            best: None,
            solves: 0,
            steps: Vec::new(),
        };
        let mut every_eh_row = false;
        'steps: while out.solves < self.max_iters {
            let pt = Point::new(sc, &x);
            let mut eh_rows: Vec<bool> = (0..self.beta.len())
                .map(|u| every_eh_row || eh_row_needed(sc, &pt, self.beta[u], u))
                .collect();
            let mut optimistic = self.optimistic;
            let (cand, s, obj, was_optimistic) = loop {
                out.solves += 1;
                let step = socp_step(
                    sc,
                    self.beta,
                    self.r_min,
                    &pt,
                    self.goal,
                    self.no_common,
                    &eh_rows,
                    optimistic,
                    resolver,
                );
                let (next, obj) = match step {
                    Ok(r) => r,
                    Err(e) => match after_failure(optimistic, out.steps.len()) {
                        AfterFailure::Minorant => {
                            optimistic = false;
                            continue;
                        }
                        AfterFailure::Fail => return Err(e),
                        AfterFailure::Stop => break 'steps,
                    },
                };
                let cand = to_watts(&next);
                let omitted = rows_left_out(&eh_rows, sc.psi);
                match judge(&cand) {
                    Some(s) if optimistic && score.is_some_and(|c| s <= c) => optimistic = false,
                    Some(s) => break (cand, s, obj, optimistic),
                    None if optimistic => optimistic = false,
                    // Perhaps an EH row that was left out: once more with every row.
                    None if omitted && out.solves < self.max_iters => {
                        every_eh_row = true;
                        eh_rows.iter_mut().for_each(|r| *r = true);
                    }
                    None => break 'steps,
                }
            };
            if score.is_some_and(|c| s <= c) {
                break;
            }
            let gain = score.map_or(f64::INFINITY, |c| s - c);
            score = Some(s);
            // The next expansion point: the candidate in solver units (total power 1).
            let full: f64 = cand.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
            x = cand.iter().map(|v| v / C64::new(full, 0.0)).collect();
            out.steps.push((obj, s, was_optimistic));
            out.best = Some((cand, s));
            if gain <= self.rel_tol * s.abs().max(1.0) {
                break;
            }
        }
        Ok(out)
    }
}

/// What a run does after a step's SOCP failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AfterFailure {
    /// Solve the minorant step instead (the failed one was optimistic).
    Minorant,
    /// Return the error: no step is accepted yet, so the caller can hand over to the
    /// other engine.
    Fail,
    /// End the run with the steps accepted so far.
    Stop,
}

/// See [`AfterFailure`]: after an optimistic step the minorant one; else the error if
/// `accepted` (the steps accepted so far) is 0, or the end of the run.
fn after_failure(optimistic: bool, accepted: usize) -> AfterFailure {
    if optimistic {
        AfterFailure::Minorant
    } else if accepted == 0 {
        AfterFailure::Fail
    } else {
        AfterFailure::Stop
    }
}

/// True when the step left out some EH row (`eh_rows[u]` false) that exists (Ψ̃ > 0):
/// an infeasible candidate is then solved once more with every row.
fn rows_left_out(eh_rows: &[bool], psi: f64) -> bool {
    psi > 0.0 && eh_rows.iter().any(|&r| !r)
}

/// Precoders (watts scale) in the step's units: total power P_max becomes 1.
fn in_solver_units(streams: &[CVec], p_max_w: f64) -> Vec<CVec> {
    let unit = C64::new((1.0 / p_max_w).sqrt(), 0.0);
    streams.iter().map(|v| v * unit).collect()
}

/// A step's precoders (solver units) back in watts, rescaled to total power P_max, the
/// common stream zeroed when `no_common` (a zero solution stays zero).
fn in_watts(x: &[CVec], p_max_w: f64, no_common: bool) -> Vec<CVec> {
    let mut c: Vec<CVec> = x.to_vec();
    if no_common {
        c[0].fill(C64::new(0.0, 0.0));
    }
    let tot: f64 = c.iter().map(|v| v.norm_squared()).sum();
    if tot > 0.0 {
        let k = C64::new(p_max_w.sqrt(), 0.0) / C64::new(tot.sqrt(), 0.0);
        c.iter_mut().for_each(|v| *v *= k);
    }
    c
}

/// Stage 1 on the SOCP engine (`crate::stage1_socp`): SCA on the rank-one precoders
/// from the current ones; every accepted step is feasible and better by the exact
/// evaluator.
pub(crate) fn stage1_vectors(
    input: &Stage1Input,
    settings: &Stage1Settings,
) -> Result<Stage1Outcome, SystemError> {
    let Stage1Input {
        cx,
        h,
        streams,
        beta,
        goal,
    } = *input;
    let inst = cx.inst();
    let p = inst.params();
    let sc = scale(cx, h, beta);
    let x0 = in_solver_units(streams, p.p_max_w);
    let current = judge(cx, h, beta, goal, settings.no_common, streams);
    let to_watts = |x: &[CVec]| in_watts(x, p.p_max_w, settings.no_common);
    let mut resolver = Resolver::new(settings.socp_solver.clone());
    let sca = crate::stage1_socp::VectorSca {
        sc: &sc,
        beta,
        r_min: p.r_min_bps_hz,
        goal,
        no_common: settings.no_common,
        max_iters: settings.socp_sca.max_iters,
        rel_tol: settings.socp_sca.rel_tol,
        optimistic: settings.optimistic_steps,
    };
    let run = match sca.run(x0, current, &mut resolver, to_watts, |c| {
        judge(cx, h, beta, goal, settings.no_common, c)
    }) {
        Ok(run) => run,
        Err(e) => return Ok(Stage1Outcome::stalled_at(streams, 0, 1, e.to_string())),
    };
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
        stalled: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ao::{AoSettings, Effort};
    use crate::design::Design;
    use crate::eval::effective_channels;
    use crate::outcome::Outcome;
    use crate::stage1_input::{judge, scale};
    use bdris_channel::{ErrorModel, Preset, ScenarioConfig};

    /// The default preset's instance of seed `seed` at R_min = `r_min` bit/s/Hz and the
    /// fast design of `scheme` on it.
    fn binding_qos(
        seed: u64,
        r_min: f64,
        scheme: crate::schemes::Scheme,
    ) -> (crate::Instance, Design) {
        let cfg = ScenarioConfig::preset(Preset::Default);
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut p = *inst.params();
        p.r_min_bps_hz = r_min;
        let inst = inst.with_params(p).unwrap();
        let st = AoSettings::with_effort(Effort::Fast);
        let out = crate::schemes::solve_scheme(&inst, scheme, &st)
            .unwrap()
            .outcome;
        let Outcome::Solved(x) = out else {
            panic!("seed {seed}: {scheme:?} solves");
        };
        (inst, x.design)
    }

    /// The exact evaluation of one minorant step (every EH row, no proposal) from `d`.
    fn one_step(inst: &crate::Instance, d: &Design, no_common: bool) -> crate::Evaluation {
        step_for(inst, d, no_common, Stage1Goal::SumRate).0
    }

    /// One minorant step for `goal` (every EH row, no proposal) from `d`: the exact
    /// evaluation of its candidate and the step's objective.
    fn step_for(
        inst: &crate::Instance,
        d: &Design,
        no_common: bool,
        goal: Stage1Goal,
    ) -> (crate::Evaluation, f64) {
        let cx = &crate::Context::new(inst).unwrap();
        let h = effective_channels(inst, &d.theta);
        let p = inst.params();
        let sc = scale(cx, &h, &d.beta);
        let x0 = in_solver_units(&d.streams(), p.p_max_w);
        let pt = Point::new(&sc, &x0);
        let rows = vec![true; inst.m()];
        let mut resolver = Resolver::new(Stage1Settings::default().socp_solver);
        let (next, objective) = socp_step(
            &sc,
            &d.beta,
            p.r_min_bps_hz,
            &pt,
            goal,
            no_common,
            &rows,
            false,
            &mut resolver,
        )
        .unwrap();
        let mut cand = d.clone();
        cand.set_streams(in_watts(&next, p.p_max_w, no_common));
        (crate::evaluate(inst, &cand).unwrap(), objective)
    }

    /// The QoS-margin goal maximizes τ with every user's rate at least R_min + τ (plus
    /// the rows' margin): one such step from SDMA designs at R_min = 0.5 bit/s/Hz, where
    /// the weakest private rate binds, returns τ below its cap of 1 and at least the
    /// start's margin (the minorants are tight there, so the start is feasible for the
    /// step; less 1e-4 for the NO_COMMON_QOS_MARGIN and rows' margins and the solver), and
    /// the candidate's weakest exact private rate is at least R_min + τ (the minorants
    /// bound the rates from below).
    #[test]
    fn a_qos_margin_step_clears_r_min_by_its_objective() {
        for seed in 1..=3u64 {
            let (inst, d) = binding_qos(seed, 0.5, crate::schemes::Scheme::Sdma);
            let weakest = |ev: &crate::Evaluation| {
                ev.users
                    .iter()
                    .map(|u| u.r_private)
                    .fold(f64::INFINITY, f64::min)
            };
            let start = weakest(&crate::evaluate(&inst, &d).unwrap());
            let (ev, tau) = step_for(&inst, &d, true, Stage1Goal::QosMargin);
            assert!(tau < 1.0, "seed {seed}: τ = {tau} at its cap");
            assert!(
                tau >= start - 0.5 - 1e-4,
                "seed {seed}: τ = {tau}, start {start}"
            );
            let end = weakest(&ev);
            assert!(end >= 0.5 + tau, "seed {seed}: weakest {end} < 0.5 + {tau}");
        }
    }

    /// Both models of a rate, the concave minorant and the optimistic tangent plane, equal
    /// the exact worst-case rate at the expansion point: with the precoders pinned at the
    /// Θ = I start (every stream well away from zero, where the cones degenerate),
    /// the largest value of each user's private and common rate model is the evaluator's
    /// R^p_m and R^o_m (to 1e-8 bit/s/Hz: the SOCPs are solved to gap and feasibility
    /// tolerances of 1e-9 here, on rates of a few bit/s/Hz), under both error models.
    #[test]
    fn both_rate_models_are_tight_at_the_expansion_point() {
        for model in [ErrorModel::Covariance, ErrorModel::Vector] {
            let (inst, d, sc, x0) = theta_identity_start(model);
            let ev = crate::evaluate(&inst, &d).unwrap();
            let pt = Point::new(&sc, &x0);
            let n = x0.len();
            let privates: Vec<usize> = (1..n).collect();
            for optimistic in [false, true] {
                for u in 0..inst.m() {
                    let others: Vec<usize> = (1..n).filter(|&i| i != u + 1).collect();
                    let wanted = [
                        (u + 1, &others, ev.users[u].r_private),
                        (0, &privates, ev.users[u].r_common),
                    ];
                    for (useful, interferers, exact) in wanted {
                        let (mut m, vars) = pinned(&sc, &pt, &x0);
                        let pair = (useful, &interferers[..]);
                        let r = rate_bound(&mut m, &sc, &pt, &vars, d.beta[u], u, pair, optimistic)
                            .unwrap();
                        m.maximize(r).unwrap();
                        let got = tight_resolver().solve(&m).unwrap().objective;
                        assert!(
                            (got - exact).abs() <= 1e-8,
                            "{model} optimistic {optimistic} user {u} stream {useful}: \
                             {got} vs {exact}"
                        );
                    }
                }
            }
        }
    }

    /// The Θ = I start on seed 1 of the default preset under `model`: the instance, the
    /// design, its scaled data and its precoders in solver units (total power 1; every
    /// stream well away from zero, where the cones degenerate).
    fn theta_identity_start(model: ErrorModel) -> (crate::Instance, Design, Scaled, Vec<CVec>) {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.design.error_model = model;
        let inst = cfg.validate().unwrap().realize(1, 0).instance;
        let l = inst.l();
        let d = crate::starts::initial_design(&inst, crate::CMat::identity(l, l));
        let cx = &crate::Context::new(&inst).unwrap();
        let h = effective_channels(&inst, &d.theta);
        let sc = scale(cx, &h, &d.beta);
        let x0 = in_solver_units(&d.streams(), inst.params().p_max_w);
        (inst, d, sc, x0)
    }

    /// A step's variables at `pt` with the precoders pinned to `x0`.
    fn pinned(sc: &Scaled, pt: &Point, x0: &[CVec]) -> (Model, Vars) {
        let mut m = Model::new();
        let vars = step_vars(&mut m, sc, pt, false).unwrap();
        for (xi, v) in vars.x.iter().zip(x0) {
            for j in 0..v.len() {
                m.constrain_eq(xi.re(j), v[j].re).unwrap();
                m.constrain_eq(xi.im(j), v[j].im).unwrap();
            }
        }
        (m, vars)
    }

    /// The step's solver with gap and feasibility tolerances of 1e-9.
    fn tight_resolver() -> Resolver {
        let mut tight = Stage1Settings::default().socp_solver;
        (tight.tol_gap_abs, tight.tol_gap_rel, tight.tol_feas) = (1e-9, 1e-9, 1e-9);
        Resolver::new(tight)
    }

    /// The EH row's minorant of Σ_i s_m(x_i) is tight at the expansion point: with the
    /// precoders pinned at the Θ = I start, a target 1e-4 below the worst-case useful power
    /// there is met and one 1e-4 above it is not, for every user under both error models
    /// (the SOCPs solved to 1e-9, far inside the 1e-4 either side).
    #[test]
    fn the_eh_row_is_tight_at_the_expansion_point() {
        let b = 0.3;
        for model in [ErrorModel::Covariance, ErrorModel::Vector] {
            let (inst, _, mut sc, x0) = theta_identity_start(model);
            let pt = Point::new(&sc, &x0);
            for u in 0..inst.m() {
                let signal: f64 = (0..x0.len()).map(|i| pt.terms(&sc, u, i).0).sum();
                for (factor, met) in [(1.0 - 1e-4, true), (1.0 + 1e-4, false)] {
                    // target = Ψ̃ (1 + ROW_MARGIN) / (1 − β) − σ̃² = factor · Σ s̄.
                    sc.psi = (signal * factor + sc.noise) * (1.0 - b) / (1.0 + ROW_MARGIN);
                    let (mut m, vars) = pinned(&sc, &pt, &x0);
                    eh_row(&mut m, &sc, &pt, &vars, b, u).unwrap();
                    m.maximize(Affine::zero()).unwrap();
                    let got = tight_resolver().solve(&m);
                    assert_eq!(got.is_ok(), met, "{model} user {u} ×{factor}: {got:?}");
                }
            }
        }
    }

    /// Seed 1 of the default preset.
    const SEED_1: (ErrorModel, u64) = (ErrorModel::Covariance, 1);

    /// What [`scripted_run`] returns: the run, its number of judge calls, the start's
    /// score, and the instance and design it started from.
    struct Scripted {
        run: VectorRun,
        calls: usize,
        start: f64,
        inst: crate::Instance,
        design: Design,
    }

    /// An SCA run from the one-iteration fast design of `seed` (default preset, error
    /// `model`) with the scaled EH threshold Ψ̃ set to `psi` if given (0: no EH rows),
    /// `max_iters` SOCPs, the stopping rule `rel_tol` and optimistic proposals or not; judge
    /// call n (from 0) gets `fake(n, start's score)` when that is `Some` and the exact
    /// evaluator's verdict otherwise.
    fn scripted_run(
        (model, seed): (ErrorModel, u64),
        psi: Option<f64>,
        optimistic: bool,
        (max_iters, rel_tol): (usize, f64),
        fake: impl Fn(usize, f64) -> Option<Option<f64>>,
    ) -> Scripted {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.design.error_model = model;
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.max_outer = 1;
        st.seed = seed;
        let Outcome::Solved(x) = crate::solve(&inst, &st).unwrap() else {
            panic!("{model} seed {seed} solves");
        };
        let d = x.design;
        let cx = &crate::Context::new(&inst).unwrap();
        let h = effective_channels(&inst, &d.theta);
        let mut sc = scale(cx, &h, &d.beta);
        if let Some(psi) = psi {
            sc.psi = psi;
        }
        let p_max = inst.params().p_max_w;
        let streams = d.streams();
        let x0 = in_solver_units(&streams, p_max);
        let exact = |c: &[CVec]| judge(cx, &h, &d.beta, Stage1Goal::SumRate, false, c);
        let start = exact(&streams).expect("the AO's design is feasible");
        let calls = std::cell::Cell::new(0);
        let scripted = |c: &[CVec]| {
            let n = calls.get();
            calls.set(n + 1);
            fake(n, start).unwrap_or_else(|| exact(c))
        };
        let to_watts = |x: &[CVec]| in_watts(x, p_max, false);
        let run = VectorSca {
            sc: &sc,
            beta: &d.beta,
            r_min: inst.params().r_min_bps_hz,
            goal: Stage1Goal::SumRate,
            no_common: false,
            max_iters,
            rel_tol,
            optimistic,
        }
        .run(
            x0,
            Some(start),
            &mut Resolver::new(Stage1Settings::default().socp_solver),
            to_watts,
            scripted,
        )
        .unwrap();
        Scripted {
            run,
            calls: calls.get(),
            start,
            inst: inst.clone(),
            design: d,
        }
    }

    /// An optimistic proposal that is infeasible, or feasible and no better, is followed by
    /// the minorant step from the same point: with a budget of two SOCPs, both are solved
    /// and judged, and a step accepted, if any, is the minorant one.
    #[test]
    fn a_failed_proposal_falls_back_to_the_minorant_step() {
        for verdict in [None, Some(f64::NEG_INFINITY)] {
            let fake = |n: usize, _| (n == 0).then_some(verdict);
            let Scripted { run, calls, .. } = scripted_run(SEED_1, Some(0.0), true, (2, 0.0), fake);
            assert_eq!((run.solves, calls), (2, 2), "{verdict:?}");
            assert!(
                run.steps.iter().all(|s| !s.2),
                "{verdict:?}: a proposal accepted"
            );
        }
    }

    /// An infeasible minorant candidate from a step that left EH rows out (Ψ̃ tiny: every
    /// row 10 times slack) is solved once more with every row, budget permitting; with
    /// every row in (Ψ̃ = 0) or no budget left the run ends there, with no step.
    #[test]
    fn an_infeasible_step_is_retried_with_every_eh_row_only_if_rows_were_left_out() {
        let first_infeasible = |n: usize, _| (n == 0).then_some(None);
        let Scripted { run, calls, .. } =
            scripted_run(SEED_1, Some(1e-12), false, (3, 0.0), first_infeasible);
        assert!(
            run.solves >= 2 && calls == run.solves,
            "{} {calls}",
            run.solves
        );
        for (psi, budget) in [(0.0, 3), (1e-12, 1)] {
            let Scripted { run, calls, .. } =
                scripted_run(SEED_1, Some(psi), false, (budget, 0.0), first_infeasible);
            assert_eq!((run.solves, calls), (1, 1), "Ψ̃ {psi}, budget {budget}");
            assert!(run.steps.is_empty() && run.best.is_none());
        }
    }

    /// A run stops at the first accepted step whose gain is at most rel_tol max(|score|, 1):
    /// with rel_tol = 1e-2 and scores (judged) start + 0.5, then + 0.05 more (below 1e-2 of
    /// a sum-rate above 5 bit/s/Hz), the run ends after the second SOCP of five allowed.
    #[test]
    fn a_run_stops_at_its_first_small_relative_gain() {
        let scores = |n: usize, start: f64| match n {
            0 => Some(Some(start + 0.5)),
            1 => Some(Some(start + 0.55)),
            _ => Some(Some(start + 10.0)),
        };
        let Scripted { run, calls, .. } = scripted_run(SEED_1, Some(0.0), false, (5, 1e-2), scores);
        assert_eq!((run.solves, calls), (2, 2));
        assert!(run.steps[0].1 > 5.0, "a sum-rate above 5: {:?}", run.steps);
    }

    /// After a failed SOCP an optimistic step falls back to the minorant one, a minorant
    /// step's failure is returned before any step is accepted and ends the run after.
    #[test]
    fn a_failed_step_falls_back_then_fails_then_stops() {
        for accepted in [0, 1, 3] {
            assert_eq!(after_failure(true, accepted), AfterFailure::Minorant);
        }
        assert_eq!(after_failure(false, 0), AfterFailure::Fail);
        assert_eq!(after_failure(false, 1), AfterFailure::Stop);
        assert_eq!(after_failure(false, 3), AfterFailure::Stop);
    }

    /// A step left out an EH row when some user's row is off and the rows exist (Ψ̃ > 0).
    #[test]
    fn rows_are_left_out_only_when_some_is_off_and_they_exist() {
        assert!(rows_left_out(&[true, false, true], 1e-3));
        assert!(rows_left_out(&[false], 2.0));
        assert!(!rows_left_out(&[true, true], 1e-3));
        assert!(!rows_left_out(&[true, false], 0.0));
        assert!(!rows_left_out(&[false, false], 0.0));
        assert!(!rows_left_out(&[false], -1.0));
    }

    /// A user's EH row enters a step when its worst-case harvested RF power at the
    /// expansion point, (1 − β)(Σ_i s̄_i + σ̃²), is below 10 Ψ̃, and never when Ψ̃ = 0: the
    /// Θ = I start with the noise set to the signal's worst-case power (so that both count)
    /// and Ψ̃ a factor 1 ± 1e-6 either side of the threshold, and 10 or 0.1 times it.
    #[test]
    fn an_eh_row_enters_below_ten_times_the_target() {
        let (inst, _, mut sc, x0) = theta_identity_start(ErrorModel::Covariance);
        let pt = Point::new(&sc, &x0);
        let b = 0.3;
        for u in 0..inst.m() {
            let signal: f64 = (0..x0.len()).map(|i| pt.terms(&sc, u, i).0).sum();
            assert!(signal > 0.0);
            sc.noise = signal;
            let threshold = (1.0 - b) * 2.0 * signal / EH_ROW_SLACK;
            for (factor, needed) in [
                (1.0 + 1e-6, true),
                (1.0 - 1e-6, false),
                (10.0, true),
                (0.1, false),
            ] {
                sc.psi = threshold * factor;
                assert_eq!(eh_row_needed(&sc, &pt, b, u), needed, "user {u}, ×{factor}");
            }
            sc.psi = 0.0;
            assert!(!eh_row_needed(&sc, &pt, b, u));
        }
    }

    /// Without a common stream (SDMA) a step meets every QoS target by the private rate
    /// alone, with the evaluator's margin (1 + 1e-9) and the rows' (1e-5 max(R_min, 1)):
    /// one minorant step from SDMA designs at R_min = 0.5 bit/s/Hz, where the weakest
    /// user's rate binds, has every exact private rate at least R_min + 0.9e-5 (the rows'
    /// margin, 1e-5 here, less the solver's tolerance), the weakest within 1e-3 of it on
    /// at least one of the instances.
    #[test]
    fn an_sdma_step_meets_every_qos_target_with_its_margin() {
        let mut binding = 0;
        for seed in 1..=3u64 {
            let (inst, d) = binding_qos(seed, 0.5, crate::schemes::Scheme::Sdma);
            let ev = one_step(&inst, &d, true);
            let weakest = ev
                .users
                .iter()
                .map(|u| u.r_private)
                .fold(f64::INFINITY, f64::min);
            assert!(weakest >= 0.5 + 0.9e-5, "seed {seed}: {weakest}");
            binding += usize::from(weakest < 0.5 + 1e-3);
        }
        assert!(binding > 0, "no step where QoS binds");
    }

    /// With a common stream each user's private rate and common share meet R_min plus the
    /// rows' margin, so the common rate exceeds the users' deficits by at least that margin
    /// per user with a deficit: one minorant step from an RSMA design whose split margin
    /// binds (below 1e-3, checked) keeps a split margin of at least 0.9e-5 per user short
    /// of R_min privately.
    #[test]
    fn an_rsma_step_covers_the_deficits_with_its_margin() {
        let (inst, d) = binding_qos(2, 1.0, crate::schemes::Scheme::Proposed);
        let start = crate::evaluate(&inst, &d).unwrap();
        assert!(
            start.split_margin_bps_hz < 1e-3,
            "{}",
            start.split_margin_bps_hz
        );
        let ev = one_step(&inst, &d, false);
        let short = ev.users.iter().filter(|u| u.r_private < 1.0).count();
        assert!(short > 0, "no deficit to cover");
        assert!(
            ev.split_margin_bps_hz >= 0.9e-5 * short as f64,
            "margin {} for {short} users short",
            ev.split_margin_bps_hz
        );
    }

    /// A call needs the relaxation when a stream it optimizes is zero: a zero private
    /// stream always, a zero common stream unless the common stream is off (SDMA).
    #[test]
    fn a_zero_stream_needs_the_relaxation() {
        let on = CVec::from_element(2, C64::new(0.5, -1.0));
        let off = CVec::zeros(2);
        for no_common in [false, true] {
            assert!(!needs_relaxation(&[on.clone(), on.clone()], no_common));
            assert!(needs_relaxation(&[on.clone(), off.clone()], no_common));
            assert!(needs_relaxation(
                &[off.clone(), on.clone(), off.clone()],
                no_common
            ));
        }
        assert!(needs_relaxation(&[off.clone(), on.clone()], false));
        assert!(!needs_relaxation(&[off, on], true));
    }

    /// The unit phase of ā, and 1 for ā = 0 (a stream orthogonal to a user's channel).
    #[test]
    fn the_phase_of_a_zero_value_is_one() {
        let pt = Point {
            x: &[],
            a: vec![vec![C64::new(0.0, 0.0), C64::new(3.0, -4.0)]],
            norms: Vec::new(),
        };
        assert_eq!(pt.phase(0, 0), C64::new(1.0, 0.0));
        assert!((pt.phase(0, 1) - C64::new(0.6, -0.8)).norm() < 1e-15);
    }

    /// A cone's scale hint is its value at the expansion point kept in [1e-4, 1e8], and
    /// 1 for a value that is not finite.
    #[test]
    fn a_scale_hint_is_the_value_kept_in_its_range() {
        for (at, want) in [
            (3.5, 3.5),
            (1e-4, 1e-4),
            (1e8, 1e8),
            (2e-5, 1e-4),
            (0.0, 1e-4),
            (-2.0, 1e-4),
            (5e9, 1e8),
            (f64::NAN, 1.0),
            (f64::INFINITY, 1.0),
        ] {
            assert_eq!(hint(at), want, "hint({at})");
        }
    }

    /// Every accepted SCA step under either error model, with and without optimistic
    /// proposals: a minorant step's SOCP objective is at most the candidate's exact
    /// worst-case sum-rate and at least the previous point's (the minorants are tight
    /// there; up to the solver's 1e-6 and the rows' 1e-6 margin); every step's exact
    /// sum-rate rises and its candidate is feasible.
    #[test]
    fn steps_are_bounded_by_the_truth_tight_at_the_expansion_point_and_monotone() {
        let (mut bounded, mut proposals, mut capped) = (0, 0, 0);
        for (model, optimistic) in [
            (ErrorModel::Covariance, false),
            (ErrorModel::Vector, false),
            (ErrorModel::Covariance, true),
        ] {
            for seed in 1..=5u64 {
                let no_fake = |_: usize, _: f64| None;
                let Scripted {
                    run,
                    start,
                    inst,
                    design: d,
                    ..
                } = scripted_run((model, seed), None, optimistic, (8, 0.0), no_fake);
                // A minorant run solves at most max_iters SOCPs (an optimistic one may add
                // the fallback of its last step).
                if !optimistic {
                    assert!(run.solves <= 8, "{model} seed {seed}: {} SOCPs", run.solves);
                    capped += usize::from(run.solves == 8);
                }
                let mut prev = start;
                for &(obj, s, proposal) in &run.steps {
                    assert!(optimistic || !proposal);
                    if proposal {
                        proposals += 1;
                    } else {
                        assert!(obj <= s + 1e-6, "{model} seed {seed}: bound {obj} > {s}");
                        assert!(obj >= prev - 1e-5, "{model} seed {seed}: {obj} < {prev}");
                        bounded += 1;
                    }
                    assert!(s > prev, "{model} seed {seed}: {s} ≤ {prev}");
                    prev = s;
                }
                let cx = &crate::Context::new(&inst).unwrap();
                let h = effective_channels(&inst, &d.theta);
                let streams = d.streams();
                let refs: Vec<&CVec> = run
                    .best
                    .as_ref()
                    .map_or(streams.iter().collect(), |b| b.0.iter().collect());
                assert!(crate::eval::feasible_sum_rate(cx, &h, &refs, &d.beta).is_some());
            }
        }
        assert!(bounded >= 10, "only {bounded} minorant steps checked");
        assert!(proposals >= 3, "only {proposals} accepted proposals");
        assert!(capped > 0, "no minorant run stopped by its SOCP budget");
    }

    use crate::stage1_input::Stage1Settings;
}
