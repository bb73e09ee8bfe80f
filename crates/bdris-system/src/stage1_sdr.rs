//! Stage 1 on the SDR engine, the paper's method (eqs. 24–33): SCA on the semidefinite
//! relaxation, then rank-one extraction and Gaussian randomization.
//!
//! The subtracted log terms of eqs. 26 and 29 are linearized as log2 of the *whole*
//! interference-plus-noise sum (the paper's eqs. 27/30 write per-stream denominators,
//! which is not the gradient of that log).

use crate::error::SystemError;
use crate::eval::{feasible_sum_rate, qos_margin};
use crate::stage1_input::{
    Scaled, Stage1Goal, Stage1Input, Stage1Outcome, Stage1Settings, judge, scale,
};
use crate::{C64, CMat, CVec};
use bdris_convex::{
    Affine, ConvexError, Herm, Log2Taylor, Model, Resolver, Scalar, gaussian_randomization,
    principal_rank_one, rank_one_worst_cases, sca_loop_from, worst_case_quadratic_ge,
    worst_case_quadratic_le,
};
use rand::Rng;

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
    crate::stage1_input::set_goal(&mut model, goal, tau, objective)?;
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

/// A candidate from the relaxation's directions: each stream rescaled to its SDR power
/// `sdr_power[i]` (a zero stream stays zero), then all together to the power |full|²;
/// with `no_common` the common stream is zeroed first (SDMA: the relaxation's V₀ is zero
/// only to the solver's tolerance, and a tiny common stream left in would carry a common
/// rate of ~1e-11 whose split an evaluator with a relative tolerance rejects).
fn to_sdr_powers(c: &mut [CVec], sdr_power: &[f64], full: C64, no_common: bool) {
    if no_common {
        c[0].fill(C64::new(0.0, 0.0));
    }
    for (ci, pw) in c.iter_mut().zip(sdr_power) {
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
}

/// Stage 1 on the SDR engine: the paper's method.
pub(crate) fn stage1_sdr(
    input: &Stage1Input,
    settings: &Stage1Settings,
    rng: &mut dyn Rng,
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
        Stage1Goal::SumRate => feasible_sum_rate(cx, h, &current_refs, beta),
        Stage1Goal::QosMargin => qos_margin(cx, h, &current_refs, beta),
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
        // The convexification is feasible whenever the expansion point is; failure
        // means the current precoders are infeasible (phase one handles that) or a
        // numerical problem: keep the current precoders.
        Err(e) => return Ok(Stage1Outcome::stalled_at(streams, solves, 0, e.to_string())),
    };
    let ranks: Vec<_> = relaxed
        .iter()
        .map(|x| principal_rank_one(x, 1e-6))
        .collect::<Result<_, _>>()?;
    let rank_ratios = ranks.iter().map(|r| r.ratio).collect();
    let full = C64::new(p.p_max_w.sqrt(), 0.0);
    let sdr_power: Vec<f64> = relaxed.iter().map(|x| x.trace().re.max(0.0)).collect();
    let rescale = |c: &mut [CVec]| to_sdr_powers(c, &sdr_power, full, settings.no_common);
    let judge = |c: &[CVec]| judge(cx, h, beta, goal, settings.no_common, c);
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
        stalled: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::{ErrorModel, Preset, ScenarioConfig};

    /// The first expansion point under the vector error model: for every user u and
    /// private stream i, the worst-case interference (|h̃ᴴṽᵢ| + δ̃‖ṽᵢ‖)² of the stream in
    /// solver units (ṽ = v/√P_max); the common stream's entry is 0 (it interferes with no
    /// private rate). Tolerance 1e-12 relative: the same few roundings.
    #[test]
    fn the_first_expansion_point_is_the_private_streams_worst_interference() {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.design.error_model = ErrorModel::Vector;
        let inst = cfg.validate().unwrap().realize(1, 0).instance;
        // P_max = 4 W: at the preset's 1 W the solver unit is 1 and hides its use.
        let mut p = *inst.params();
        p.p_max_w = 4.0;
        let inst = inst.with_params(p).unwrap();
        let (k, m) = (inst.k(), inst.m());
        let theta = CMat::identity(inst.l(), inst.l());
        let h = crate::eval::effective_channels(&inst, &theta);
        let cx = crate::Context::new(&inst).unwrap();
        let sc = scale(&cx, &h, &vec![0.5; m]);
        let streams: Vec<CVec> = (0..=m)
            .map(|i| {
                CVec::from_fn(k, |r, _| {
                    C64::new(1e-2 * (1 + r + i) as f64, -3e-3 * (r as f64 - i as f64))
                })
            })
            .collect();
        let unit = C64::new((1.0 / inst.params().p_max_w).sqrt(), 0.0);
        let q = rank_one_interference(&sc, &streams, unit);
        assert_eq!(q.len(), m);
        for (u, qu) in q.iter().enumerate() {
            assert_eq!(qu.len(), m + 1);
            assert_eq!(qu[0], 0.0);
            for (i, (qi, v)) in qu.iter().zip(&streams).enumerate().skip(1) {
                let v = v * unit;
                let want = (sc.hs[u].dotc(&v).norm() + sc.delta[u] * v.norm()).powi(2);
                assert!(want > 0.0 && (qi - want).abs() <= 1e-12 * want, "{u} {i}");
            }
        }
    }

    /// A candidate gets the SDR powers' proportions and the total |full|², whatever its
    /// streams' norms; a zero stream stays zero, an all-zero candidate too (no NaN); with
    /// `no_common` the common stream is zero. Tolerance 1e-14: a few roundings.
    #[test]
    fn a_candidate_takes_the_sdr_powers_and_the_full_power() {
        let v = |a: f64, b: f64| CVec::from_vec(vec![C64::new(a, b), C64::new(b, -a)]);
        let full = C64::new(2.0, 0.0);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b.abs().max(1.0);
        let mut c = vec![v(3.0, 1.0), v(0.0, 0.0), v(0.5, -0.25)];
        let dir2 = c[2].clone() / C64::new(c[2].norm(), 0.0);
        to_sdr_powers(&mut c, &[0.5, 0.3, 0.125], full, false);
        let pw: Vec<f64> = c.iter().map(|x| x.norm_squared()).collect();
        // Powers 0.5 : 0 : 0.125, scaled to a total of 4.
        assert!(
            close(pw[0], 3.2) && pw[1] == 0.0 && close(pw[2], 0.8),
            "{pw:?}"
        );
        // Directions kept.
        assert!(close((c[2].dotc(&dir2)).norm(), 0.8f64.sqrt()));
        let mut c = vec![v(3.0, 1.0), v(1.0, 2.0)];
        to_sdr_powers(&mut c, &[0.5, 0.25], full, true);
        assert!(c[0].norm() == 0.0 && close(c[1].norm_squared(), 4.0));
        let mut zero = vec![v(0.0, 0.0), v(0.0, 0.0)];
        to_sdr_powers(&mut zero, &[0.5, 0.5], full, false);
        assert!(zero.iter().all(|x| x.norm() == 0.0));
    }
}
