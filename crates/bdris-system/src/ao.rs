//! Algorithm 1: alternating optimization of the precoders (Stage 1), the power-splitting
//! ratios (Stage 2) and the scattering matrix (Stage 3), with a feasibility phase first.
//!
//! Every stage accepts a new block only if the exact evaluation says the design is
//! feasible and not worse, so the sum-rate never decreases across outer iterations.

use crate::design::Design;
use crate::eh;
use crate::error::SystemError;
use crate::eval::{Evaluation, effective_channels, evaluate, user_terms};
use crate::stage1::{Stage1Goal, Stage1Settings, stage1};
use crate::stage2::{EhShortfall, optimal_beta};
use crate::stage3::{BetaMode, ThetaCost};
use crate::{C64, CMat, CVec, Instance};
use bdris_manifold::{
    BetaRule, BlockDiagonalUnitary, ComplexCircle, ConjugateGradient, Manifold, Settings, Unitary,
};
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;
use std::time::{Duration, Instant};

/// The surface's architecture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
pub enum Architecture {
    /// Fully-connected BD-RIS: Θ ∈ U(L) (the paper's proposal).
    #[default]
    FullyConnected,
    /// Single-connected (conventional) RIS: Θ diagonal with unit-modulus entries.
    SingleConnected,
    /// Group-connected BD-RIS: block-diagonal with unitary g×g blocks (g divides L).
    GroupConnected(usize),
}

/// Settings of the AO solver.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct AoSettings {
    /// Surface architecture.
    pub architecture: Architecture,
    /// How β enters Stage 3.
    pub beta_mode: BetaMode,
    /// Maximum outer iterations. Default 20.
    pub max_outer: usize,
    /// Stop when the sum-rate improves by less than this, relatively. Default 1e-4.
    pub rel_tol: f64,
    /// Stage 1.
    pub stage1: Stage1Settings,
    /// Maximum CG iterations of Stage 3 per outer iteration. Default 100.
    pub stage3_max_iters: usize,
    /// Stage 3 stops when J changes by less than this, relatively. Default 1e-6: over
    /// seeds 1–20 of the default preset, 1e-6 gave a higher mean sum-rate than 1e-10, 1e-8
    /// (more AO alternation instead of polishing Θ against fixed precoders) in half the
    /// time; 1e-5 and 1e-4 were lower (docs/model.md).
    pub stage3_rel_tol: f64,
    /// Phase-one SCA rounds before declaring the QoS targets unreachable. Default 5.
    pub phase_one_rounds: usize,
    /// Seed of the Gaussian randomization and of the extra starting points.
    pub seed: u64,
    /// Starting points: the first has Θ = I, the others a seeded random Θ on the
    /// architecture's manifold; the best result is kept. The starts run in parallel
    /// (rayon) with the same result for any thread count. Default 1.
    pub starts: usize,
    /// Run Stage 1 (false: the precoders of `initial` stay; Benchmark-3).
    pub run_stage1: bool,
    /// Run Stage 3 (false: Θ stays; the no-RIS baseline).
    pub run_stage3: bool,
    /// β held at these values and Stage 2 skipped (Benchmarks 2 and 3).
    pub fixed_beta: Option<Vec<f64>>,
    /// The starting design instead of [`initial_design`] (its Θ must lie on the
    /// architecture's manifold).
    pub initial: Option<Design>,
}

impl Default for AoSettings {
    fn default() -> Self {
        AoSettings {
            architecture: Architecture::FullyConnected,
            beta_mode: BetaMode::Implicit,
            max_outer: 20,
            rel_tol: 1e-4,
            stage1: Stage1Settings::default(),
            stage3_max_iters: 100,
            stage3_rel_tol: 1e-6,
            phase_one_rounds: 5,
            seed: 1,
            starts: 1,
            run_stage1: true,
            run_stage3: true,
            fixed_beta: None,
            initial: None,
        }
    }
}

/// One row of the convergence trace.
#[derive(Clone, Debug, Serialize)]
pub struct TraceRow {
    /// Outer iteration (0 = the feasible start).
    pub iteration: usize,
    /// Worst-case sum-rate after the iteration, bit/s/Hz.
    pub sum_rate_bps_hz: f64,
    /// Stage times, s.
    pub stage1_s: f64,
    /// Stage 2 time, s.
    pub stage2_s: f64,
    /// Stage 3 time, s.
    pub stage3_s: f64,
    /// SDP solves in Stage 1.
    pub sdp_solves: usize,
    /// Stage 1 changed the precoders.
    pub stage1_improved: bool,
    /// Stage 3 changed Θ.
    pub stage3_accepted: bool,
    /// CG iterations in Stage 3.
    pub stage3_iterations: usize,
    /// Smallest QoS slack, bit/s/Hz.
    pub min_qos_slack: f64,
    /// Smallest relative EH slack.
    pub min_eh_slack_rel: f64,
}

/// A solved instance.
#[derive(Clone, Debug)]
pub struct Solved {
    /// The design.
    pub design: Design,
    /// Its evaluation.
    pub evaluation: Evaluation,
    /// Convergence trace.
    pub trace: Vec<TraceRow>,
    /// Total SDP solves.
    pub sdp_solves: usize,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// Why an instance has no feasible design (or none was found).
#[derive(Clone, Debug, Serialize)]
pub struct Infeasibility {
    /// `"eh"` or `"qos"`.
    pub constraint: &'static str,
    /// The user (0-based) that fails.
    pub user: usize,
    /// What is required (W for EH, bit/s/Hz for QoS).
    pub required: f64,
    /// The best that could be reached.
    pub reachable: f64,
    /// True if the failure is proven (a necessary condition fails); false if only the
    /// solver's search did not find a feasible point.
    pub proven: bool,
    /// A sentence with the numbers.
    pub message: String,
}

/// The outcome of a solve: a design, or the reason there is none.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Feasible design found.
    Solved(Box<Solved>),
    /// No feasible design.
    Infeasible(Infeasibility),
}

fn streams_of(d: &Design) -> Vec<CVec> {
    std::iter::once(d.v0.clone())
        .chain(d.v.iter().cloned())
        .collect()
}

fn set_streams(d: &mut Design, s: Vec<CVec>) {
    let mut it = s.into_iter();
    d.v0 = it.next().expect("at least the common stream");
    d.v = it.collect();
}

fn eh_infeasible(e: &EhShortfall, proven: bool) -> Infeasibility {
    let dbm = bdris_channel::units::w_to_dbm;
    Infeasibility {
        constraint: "eh",
        user: e.user,
        required: e.required_w,
        reachable: e.available_w,
        proven,
        message: format!(
            "energy harvesting: user {} needs {:.3e} W ({:.1} dBm) of RF input, but {} {:.3e} W ({:.1} dBm)",
            e.user + 1,
            e.required_w,
            dbm(e.required_w),
            if proven {
                "receives at most"
            } else {
                "the feasibility search reached only"
            },
            e.available_w,
            dbm(e.available_w)
        ),
    }
}

/// The necessary EH condition of model.md: P_max (1 − ϱ)(‖f_m‖ + σ₁(G) ‖h_{r,m}‖)² + σ² ≥ Ψ_m
/// must hold for every user whatever Θ and the precoders are.
pub fn eh_necessary(inst: &Instance, psi: f64) -> Result<(), Infeasibility> {
    let p = inst.params();
    let s1 = inst.g().singular_values().max();
    for (u, (f, hr)) in inst.f().iter().zip(inst.h_r()).enumerate() {
        let best =
            p.p_max_w * (1.0 - p.csi_error_ratio) * (f.norm() + s1 * hr.norm()).powi(2) + p.noise_w;
        if best < psi {
            return Err(eh_infeasible(
                &EhShortfall {
                    user: u,
                    required_w: psi,
                    available_w: best,
                },
                true,
            ));
        }
    }
    Ok(())
}

/// The necessary QoS condition of model.md: even alone (no interference, all of P_max on
/// its streams, the best Θ for it and the largest β its EH target allows), user m cannot
/// exceed R̄_m = log2(1 + β̄ P (1 − ϱ) ḡ_m / (β̄ σ² + σ_d²)) with ḡ_m = (‖f_m‖ + σ₁(G) ‖h_{r,m}‖)²
/// and β̄ = min(1, 1 − Ψ / (P (1 − ϱ) ḡ_m + σ²)); since r^c_m + R^p_m is at most that
/// single-user rate, R̄_m < R_min proves the instance infeasible.
pub fn qos_necessary(inst: &Instance, psi: f64) -> Result<(), Infeasibility> {
    let p = inst.params();
    let s1 = inst.g().singular_values().max();
    for (u, (f, hr)) in inst.f().iter().zip(inst.h_r()).enumerate() {
        let signal = p.p_max_w * (1.0 - p.csi_error_ratio) * (f.norm() + s1 * hr.norm()).powi(2);
        let beta = (1.0 - psi / (signal + p.noise_w)).min(1.0);
        let best = if beta > 0.0 {
            (1.0 + beta * signal / (beta * p.noise_w + p.noise_dec_w)).log2()
        } else {
            0.0
        };
        if best < p.r_min_bps_hz {
            return Err(Infeasibility {
                constraint: "qos",
                user: u,
                required: p.r_min_bps_hz,
                reachable: best,
                proven: true,
                message: format!(
                    "QoS: user {} needs {:.3} bit/s/Hz but could reach at most {:.3} bit/s/Hz even alone with all the power",
                    u + 1,
                    p.r_min_bps_hz,
                    best
                ),
            });
        }
    }
    Ok(())
}

/// A starting design for a given Θ: the common precoder along the sum of normalized
/// equivalent channels, each private one along its user's channel, half the power on the
/// common stream.
pub fn initial_design(inst: &Instance, theta: CMat) -> Design {
    let h = effective_channels(inst, &theta);
    let p = inst.params().p_max_w;
    let m = inst.m() as f64;
    let unit = |v: CVec| {
        let n = v.norm();
        if n > 0.0 { v / C64::new(n, 0.0) } else { v }
    };
    let v0 = unit(
        h.iter()
            .fold(CVec::zeros(inst.k()), |acc, x| acc + unit(x.clone())),
    ) * C64::new((p / 2.0).sqrt(), 0.0);
    let v = h
        .iter()
        .map(|x| unit(x.clone()) * C64::new((p / (2.0 * m)).sqrt(), 0.0))
        .collect();
    Design {
        v0,
        v,
        beta: vec![1.0; inst.m()],
        theta,
    }
}

fn manifold_of(l: usize, arch: Architecture) -> Result<Box<dyn Manifold>, SystemError> {
    Ok(match arch {
        Architecture::FullyConnected => Box::new(Unitary::new(l)),
        Architecture::SingleConnected => Box::new(ComplexCircle::new(l)),
        Architecture::GroupConnected(g) => Box::new(BlockDiagonalUnitary::uniform(l, g)?),
    })
}

/// Solves (P1) by Algorithm 1 from `settings.starts` starting points and keeps the best.
/// An infeasible instance is an `Ok(Outcome::Infeasible)`.
pub fn solve(inst: &Instance, settings: &AoSettings) -> Result<Outcome, SystemError> {
    let start = Instant::now();
    let l = inst.l();
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(settings.seed ^ 0x5354_4152_5453);
    let manifold = match settings.architecture {
        Architecture::GroupConnected(g) if g == 0 || l % g != 0 => {
            return Err(SystemError::invalid(
                "architecture",
                format!("group size {g} does not divide L = {l}"),
            ));
        }
        arch => manifold_of(l, arch)?,
    };
    // The starting points are drawn in order from one stream, the starts then run in
    // parallel (each seeds its own randomization from `settings.seed`), and the best is
    // chosen in start order: the same result whatever the thread count.
    let thetas: Vec<CMat> = (0..settings.starts.max(1))
        .map(|k| {
            if k == 0 {
                CMat::identity(l, l)
            } else {
                manifold.random_point(&mut rng)
            }
        })
        .collect();
    let outcomes: Vec<Outcome> = thetas
        .into_par_iter()
        .map(|theta| solve_from(inst, settings, theta))
        .collect::<Result<_, _>>()?;
    let mut best: Option<Outcome> = None;
    for out in outcomes {
        best = match (best, out) {
            (None, o) => Some(o),
            (Some(Outcome::Solved(a)), Outcome::Solved(b)) => Some(Outcome::Solved(
                if b.evaluation.sum_rate_bps_hz > a.evaluation.sum_rate_bps_hz {
                    b
                } else {
                    a
                },
            )),
            (Some(Outcome::Infeasible(_)), o @ Outcome::Solved(_)) => Some(o),
            (Some(a), _) => Some(a),
        };
    }
    let mut out = best.expect("at least one start");
    if let Outcome::Solved(s) = &mut out {
        s.elapsed = start.elapsed();
    }
    Ok(out)
}

/// Algorithm 1 from one starting Θ.
fn solve_from(
    inst: &Instance,
    settings: &AoSettings,
    theta0: CMat,
) -> Result<Outcome, SystemError> {
    let start = Instant::now();
    let p = inst.params();
    let psi = eh::psi_of(&p.eh)?;
    if let Err(why) = eh_necessary(inst, psi).and_then(|()| qos_necessary(inst, psi)) {
        return Ok(Outcome::Infeasible(why));
    }
    let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(settings.seed);
    let mut d = match &settings.initial {
        Some(d0) if settings.starts <= 1 => d0.clone(),
        _ => initial_design(inst, theta0),
    };
    if settings.stage1.no_common {
        let pw = p.p_max_w / inst.m() as f64;
        d.v0 = CVec::zeros(inst.k());
        for v in &mut d.v {
            let n = v.norm();
            if n > 0.0 {
                *v *= C64::new((pw.sqrt()) / n, 0.0);
            }
        }
    }
    let mut sdp_total = 0;
    // Stage 2 on the initial precoders.
    let h = effective_channels(inst, &d.theta);
    let first = match &settings.fixed_beta {
        Some(b) => Ok(b.clone()),
        None => optimal_beta(inst, &h, &streams_of(&d).iter().collect::<Vec<_>>(), psi),
    };
    match first {
        Ok(b) => d.beta = b,
        Err(_) => {
            // EH phase one: put the power where the weakest harvester needs it.
            let (s, _) = crate::stage1::eh_phase_one(inst, &h, psi, &settings.stage1, &mut rng)?;
            sdp_total += 1;
            set_streams(&mut d, s);
            match optimal_beta(inst, &h, &streams_of(&d).iter().collect::<Vec<_>>(), psi) {
                Ok(b) => d.beta = b,
                Err(e) => return Ok(Outcome::Infeasible(eh_infeasible(&e, false))),
            }
        }
    }
    // Phase one: raise the smallest QoS margin until the split is feasible.
    let mut ev = evaluate(inst, &d)?;
    let mut rounds = 0;
    while settings.run_stage1 && ev.split_margin_bps_hz < 0.0 && rounds < settings.phase_one_rounds
    {
        rounds += 1;
        let s = streams_of(&d);
        let out = stage1(
            inst,
            &h,
            &s,
            &d.beta,
            psi,
            Stage1Goal::QosMargin,
            &settings.stage1,
            &mut rng,
        );
        let Ok(out) = out else { break };
        sdp_total += out.sdp_solves;
        if !out.improved {
            break;
        }
        set_streams(&mut d, out.streams);
        if settings.fixed_beta.is_none() {
            let refs = streams_of(&d);
            match optimal_beta(inst, &h, &refs.iter().collect::<Vec<_>>(), psi) {
                Ok(b) => d.beta = b,
                Err(e) => return Ok(Outcome::Infeasible(eh_infeasible(&e, false))),
            }
        }
        ev = evaluate(inst, &d)?;
    }
    if ev.split_margin_bps_hz < 0.0 || !ev.feasible {
        let (user, worst) = ev
            .users
            .iter()
            .enumerate()
            .map(|(u, x)| (u, x.r_private))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let min_common = ev
            .users
            .iter()
            .map(|x| x.r_common)
            .fold(f64::INFINITY, f64::min);
        return Ok(Outcome::Infeasible(Infeasibility {
            constraint: "qos",
            user,
            required: p.r_min_bps_hz,
            reachable: worst + min_common,
            proven: false,
            message: format!(
                "QoS: the targets of {:.3} bit/s/Hz per user could not all be met: the common rate {:.3} falls {:.3} short of the private-rate deficits (user {} reaches {:.3} privately)",
                p.r_min_bps_hz,
                min_common,
                -ev.split_margin_bps_hz,
                user + 1,
                worst
            ),
        }));
    }
    let mut trace = vec![row(0, &ev, [0.0; 3], 0, false, false, 0)];
    for it in 1..=settings.max_outer {
        let before = ev.sum_rate_bps_hz;
        // Stage 1.
        let t0 = Instant::now();
        let h = effective_channels(inst, &d.theta);
        let s = streams_of(&d);
        let (mut improved1, mut sdp) = (false, 0);
        let run1 = if settings.run_stage1 {
            stage1(
                inst,
                &h,
                &s,
                &d.beta,
                psi,
                Stage1Goal::SumRate,
                &settings.stage1,
                &mut rng,
            )
            .ok()
        } else {
            None
        };
        if let Some(out) = run1 {
            sdp = out.sdp_solves;
            if out.improved {
                let mut cand = d.clone();
                set_streams(&mut cand, out.streams);
                let e = evaluate(inst, &cand)?;
                if e.feasible && e.sum_rate_bps_hz >= ev.sum_rate_bps_hz {
                    d = cand;
                    ev = e;
                    improved1 = true;
                }
            }
        }
        sdp_total += sdp;
        let t1 = Instant::now();
        // Stage 2.
        let refs = streams_of(&d);
        let stage2 = if settings.fixed_beta.is_some() {
            None
        } else {
            optimal_beta(inst, &h, &refs.iter().collect::<Vec<_>>(), psi).ok()
        };
        if let Some(b) = stage2 {
            let mut cand = d.clone();
            cand.beta = b;
            let e = evaluate(inst, &cand)?;
            if e.feasible && e.sum_rate_bps_hz >= ev.sum_rate_bps_hz {
                d = cand;
                ev = e;
            }
        }
        let t2 = Instant::now();
        // Stage 3.
        let (accepted3, iters3) = if settings.run_stage3 {
            stage3_step(inst, &mut d, &mut ev, psi, settings)?
        } else {
            (false, 0)
        };
        let t3 = Instant::now();
        trace.push(row(
            it,
            &ev,
            [
                (t1 - t0).as_secs_f64(),
                (t2 - t1).as_secs_f64(),
                (t3 - t2).as_secs_f64(),
            ],
            sdp,
            improved1,
            accepted3,
            iters3,
        ));
        if ev.sum_rate_bps_hz - before <= settings.rel_tol * ev.sum_rate_bps_hz.abs().max(1.0) {
            break;
        }
    }
    Ok(Outcome::Solved(Box::new(Solved {
        design: d,
        evaluation: ev,
        trace,
        sdp_solves: sdp_total,
        elapsed: start.elapsed(),
    })))
}

impl TraceRow {
    /// A one-row trace for a design that was not iterated (Benchmark-4).
    pub fn single(ev: &Evaluation) -> Self {
        row(0, ev, [0.0; 3], 0, false, false, 0)
    }
}

fn row(
    iteration: usize,
    ev: &Evaluation,
    times: [f64; 3],
    sdp_solves: usize,
    stage1_improved: bool,
    stage3_accepted: bool,
    stage3_iterations: usize,
) -> TraceRow {
    TraceRow {
        iteration,
        sum_rate_bps_hz: ev.sum_rate_bps_hz,
        stage1_s: times[0],
        stage2_s: times[1],
        stage3_s: times[2],
        sdp_solves,
        stage1_improved,
        stage3_accepted,
        stage3_iterations,
        min_qos_slack: ev.slack.qos.iter().copied().fold(f64::INFINITY, f64::min),
        min_eh_slack_rel: ev
            .slack
            .eh_rel
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
    }
}

/// Stage 3 on the architecture's manifold; accepts Θ (and, in the implicit form, β*(Θ))
/// only if the exact evaluation is feasible and not worse.
/// Switches off (zero power) every private stream whose worst-case useful power
/// |h_mᴴv_m|² − δ_m²‖v_m‖² is negative for channels `h`, and returns how many. Such a
/// stream gives its user rate 0 and makes the evaluator reject the design (as the
/// reference's does); after a Stage-3 step it is a stream that carried (almost) no rate,
/// so switching it off keeps the step instead of losing it.
pub(crate) fn switch_off_dead_private_streams(
    inst: &Instance,
    h: &[CVec],
    d: &mut Design,
) -> usize {
    let rho = inst.params().csi_error_ratio;
    let mut n = 0;
    for (hu, v) in h.iter().zip(d.v.iter_mut()) {
        // The evaluator's own worst-case useful power s = |hᴴv|² − δ²‖v‖².
        if user_terms(hu, &[&*v], rho).s[0] < 0.0 {
            v.fill(C64::new(0.0, 0.0));
            n += 1;
        }
    }
    n
}

fn stage3_step(
    inst: &Instance,
    d: &mut Design,
    ev: &mut Evaluation,
    psi: f64,
    settings: &AoSettings,
) -> Result<(bool, usize), SystemError> {
    let streams = streams_of(d);
    // With β held (Benchmarks 2 and 3) Stage 3 must not substitute β*(Θ).
    let mode = if settings.fixed_beta.is_some() {
        BetaMode::Fixed
    } else {
        settings.beta_mode
    };
    let mut cost = ThetaCost::new(inst, &streams, &d.beta, psi, mode);
    let mut cg_settings = Settings::default();
    cg_settings.max_iters = settings.stage3_max_iters;
    cg_settings.grad_tol = 1e-8;
    cg_settings.rel_cost_tol = settings.stage3_rel_tol;
    cg_settings.record_history = false;
    let cg = ConjugateGradient::new(cg_settings, BetaRule::PolakRibierePlus);
    let l = inst.l();
    let x0 = d.theta.clone();
    let manifold = manifold_of(l, settings.architecture)?;
    let report = cg.solve(manifold.as_ref(), &mut cost, x0);
    let report = match report {
        Ok(r) => r,
        // A start with an infinite barrier (constraints tight beyond the offset) or any
        // numerical failure: keep Θ.
        Err(_) => return Ok((false, 0)),
    };
    let mut cand = d.clone();
    cand.theta = report.x;
    let h = effective_channels(inst, &cand.theta);
    switch_off_dead_private_streams(inst, &h, &mut cand);
    if mode == BetaMode::Implicit {
        let streams = streams_of(&cand);
        match optimal_beta(inst, &h, &streams.iter().collect::<Vec<_>>(), psi) {
            Ok(b) => cand.beta = b,
            Err(_) => return Ok((false, report.iterations)),
        }
    }
    let e = evaluate(inst, &cand)?;
    if e.feasible && e.sum_rate_bps_hz >= ev.sum_rate_bps_hz && e.slack.unitarity_err_fro <= 1e-9 {
        *d = cand;
        *ev = e;
        Ok((true, report.iterations))
    } else {
        Ok((false, report.iterations))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::{Preset, ScenarioConfig};

    /// A private stream orthogonal to its user's channel has worst-case useful power
    /// −δ²‖v‖² < 0: the evaluator rejects the design until the stream is switched off.
    #[test]
    fn dead_private_streams_are_switched_off() {
        let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
        let inst = s.realize(4, 0).instance;
        let mut d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
        let h = effective_channels(&inst, &d.theta);
        let e = CVec::from_fn(inst.k(), |i, _| C64::new(1.0 + i as f64, 0.5));
        let orth = &e - &h[0] * (h[0].dotc(&e) / h[0].norm_squared());
        let scale = C64::new(d.v[0].norm() / orth.norm(), 0.0);
        d.v[0] = orth * scale;
        let before = evaluate(&inst, &d).unwrap();
        assert!(before.users[0].neg_private_signal && !before.checks.signal_terms_nonneg);
        let others: Vec<CVec> = d.v[1..].to_vec();
        assert_eq!(switch_off_dead_private_streams(&inst, &h, &mut d), 1);
        assert_eq!(d.v[0].norm(), 0.0);
        assert_eq!(&d.v[1..], &others[..], "live streams are untouched");
        let after = evaluate(&inst, &d).unwrap();
        assert!(after.checks.signal_terms_nonneg && after.users[0].r_private == 0.0);
    }
}
