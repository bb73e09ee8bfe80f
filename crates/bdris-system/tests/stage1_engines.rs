//! The two Stage-1 engines on a known answer, Stage 1's input checks, and the closed-form
//! vector worst cases the SOCP engine builds on against sampled errors.

use bdris_channel::{ErrorModel, Preset, ScenarioConfig, SystemParams};
use bdris_system::eval::{feasible_sum_rate, vector_or_covariance_terms};
use bdris_system::stage1::{Stage1Engine, Stage1Goal, Stage1Input, Stage1Settings, stage1};
use bdris_system::{C64, CMat, CVec, Context, Instance};
use rand::{Rng, SeedableRng};

/// A uniform draw in [0, 1).
fn uniform(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}
use rand_chacha::ChaCha8Rng;

/// The default preset's parameters, for the hand-made instances below.
fn preset_params() -> SystemParams {
    *ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance
        .params()
}

/// K = 2 antennas and no surface (L = 1, G = 0, h_r = 0): each user's channel is its
/// direct link `h[m]`.
fn no_surface(h: &[CVec], p: SystemParams) -> Instance {
    Instance::new(
        CMat::zeros(1, 2),
        vec![CVec::zeros(1); h.len()],
        h.to_vec(),
        p,
    )
    .unwrap()
}

/// One Stage-1 call (sum-rate goal) on the SDR engine with its defaults changed by
/// `tune`, randomization seed 1.
fn sdr_call(
    cx: &Context,
    h: &[CVec],
    streams: &[CVec],
    beta: &[f64],
    tune: impl FnOnce(&mut Stage1Settings),
) -> bdris_system::stage1::Stage1Outcome {
    let mut s1 = Stage1Settings::default();
    s1.engine = Stage1Engine::Sdr;
    tune(&mut s1);
    let input = Stage1Input {
        cx,
        h,
        streams,
        beta,
        goal: Stage1Goal::SumRate,
    };
    stage1(&input, &s1, &mut ChaCha8Rng::seed_from_u64(1)).unwrap()
}

/// A two-antenna channel at the preset's scale.
fn two_antenna_channel() -> CVec {
    CVec::from_vec(vec![C64::new(3e-5, 1e-5), C64::new(-1e-5, 2e-5)])
}

/// One user, K = 2, no surface (G = 0, so h = f), EH off, β = 1: the sum-rate of the
/// common and the private stream is at most log2(1 + P s(ĥ)/σ̄²) with s(ĥ) the worst-case
/// useful power of a unit precoder along h, (‖h‖² − δ²) (covariance) or (‖h‖ − δ)²
/// (vector), reached with all the power on one stream along h. Both engines, from a
/// start that splits the power between two other directions, reach it.
#[test]
fn one_user_reaches_the_matched_filter_bound_on_both_engines() {
    let h = two_antenna_channel();
    for model in [ErrorModel::Covariance, ErrorModel::Vector] {
        let mut p = preset_params();
        p.csi_error_ratio = 0.04;
        p.eh.threshold_w = 0.0;
        p.error_model = model;
        let inst = no_surface(std::slice::from_ref(&h), p);
        let g2 = h.norm_squared();
        let d2 = p.csi_error_ratio * g2;
        let s = match model {
            ErrorModel::Covariance => g2 - d2,
            ErrorModel::Vector => (g2.sqrt() - d2.sqrt()).powi(2),
        };
        let noise_bar = p.noise_w + p.noise_dec_w;
        let bound = (p.p_max_w * s / noise_bar).ln_1p() / std::f64::consts::LN_2;
        // Along the two axes, 2 % of the power on the common stream: near the corner
        // the bound is reached at, but with the directions far from h. (Between the
        // streams the sum-rate is nearly flat, F(p₁) varying by O(δ²/‖h‖²): SCA crosses
        // that plateau slowly, which says nothing about the directions.)
        let zero = C64::new(0.0, 0.0);
        let streams = vec![
            CVec::from_vec(vec![C64::new((0.02 * p.p_max_w).sqrt(), 0.0), zero]),
            CVec::from_vec(vec![zero, C64::new((0.98 * p.p_max_w).sqrt(), 0.0)]),
        ];
        // Stage 1 on `engine` for `goal`, SCA run to convergence.
        let run = |inst: &Instance, engine, goal| {
            let mut st = Stage1Settings::default();
            st.engine = engine;
            st.sca.max_iters = 60;
            st.sca.rel_tol = 1e-9;
            st.socp_sca = st.sca.clone();
            let cx = &Context::with_psi(inst, 0.0).unwrap();
            let input = Stage1Input {
                cx,
                h: std::slice::from_ref(&h),
                streams: &streams,
                beta: &[1.0],
                goal,
            };
            stage1(&input, &st, &mut ChaCha8Rng::seed_from_u64(1)).unwrap()
        };
        for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
            let out = run(&inst, engine, Stage1Goal::SumRate);
            let cx = &Context::with_psi(&inst, 0.0).unwrap();
            let refs: Vec<&CVec> = out.streams.iter().collect();
            let rate = feasible_sum_rate(cx, std::slice::from_ref(&h), &refs, &[1.0]).unwrap();
            // Within 1e-4 relative (seen: 6e-6 and below): SCA's stopping rule, the
            // solvers' 1e-6 gaps and the last of the power left on the common stream.
            assert!(
                rate <= bound * (1.0 + 1e-12) && rate >= bound * (1.0 - 1e-4),
                "{model} {engine}: {rate} vs the bound {bound}"
            );
            assert_eq!(out.socp_solves > 0, engine == Stage1Engine::Socp);
            assert_eq!(out.sdp_solves > 0, engine == Stage1Engine::Sdr);
        }
        // Phase one's goal on the SDR engine, the largest QoS margin τ = rate − R_min
        // (capped at 1 bit/s/Hz): with R_min half a bit below the bound, τ = 0.5 at the
        // same optimum (1e-4 of the bound, as above).
        p.r_min_bps_hz = bound - 0.5;
        let inst = inst.with_params(p).unwrap();
        let out = run(&inst, Stage1Engine::Sdr, Stage1Goal::QosMargin);
        assert!(
            (out.relaxed_objective - 0.5).abs() <= 1e-4 * bound,
            "{model}: τ = {} (want 0.5)",
            out.relaxed_objective
        );
    }
}

/// The SDR engine's convexified problem is tight at its expansion point: every Taylor
/// bound of log2 is linearized at the current precoders, so the current (rank-one,
/// feasible) point is feasible for it with its exact worst-case sum-rate as objective,
/// and the first solve's optimum is at least that sum-rate, up to the solver's accuracy
/// on the scaled problem (the tolerance `GAP`; measured spread and the margin to a bound
/// linearized elsewhere: docs/testing.md). A bound linearized elsewhere (the expansion
/// point's interference taken from the wrong term, or the precoders put in solver units
/// wrongly, which only a P_max other than 1 W shows) is still a valid bound but not
/// tight there, and its optimum falls below the current rate.
#[test]
fn the_sdr_surrogate_is_tight_at_its_expansion_point() {
    // Seeds 1–6 at the preset's P_max = 1 W, and 7–8 at 4 W, where the solver unit
    // (√P_max) is not 1.
    let cases = (1..=6).map(|s| (s, 1.0)).chain([(7, 4.0), (8, 4.0)]);
    let improved = sdr_steps_are_tight(ErrorModel::Covariance, Stage1Engine::Sdr, cases);
    // Both branches ran (4 of the 8 steps improve).
    assert!(
        improved > 0 && improved < 8,
        "{improved} of 8 steps improved"
    );
}

/// The same under the vector error model, where the expansion point's interference is
/// the S-procedure's bound q of the previous solution (in the first step: the rank-one
/// precoders' worst interference), linearized at w₀ = σ̄² + β Σ q₀. From the SOCP engine's
/// designs (the default), whose relaxation Clarabel solves accurately; from the SDR
/// engine's own converged designs the first optimum is looser than the tolerance
/// (docs/testing.md, an open observation).
#[test]
fn the_vector_model_sdr_surrogate_is_tight_at_its_expansion_point() {
    let cases = [(1, 1.0), (2, 1.0), (3, 4.0)];
    sdr_steps_are_tight(ErrorModel::Vector, Stage1Engine::Socp, cases);
}

/// For each (seed, P_max) of the default preset under `model`: the design `engine`
/// finds (fast effort), then one SDR step from it, whose optimum must be at least the
/// design's worst-case sum-rate up to `GAP` relative; a candidate replaces the precoders
/// only if the evaluator finds it better. Returns how many steps improved.
fn sdr_steps_are_tight(
    model: ErrorModel,
    engine: Stage1Engine,
    cases: impl IntoIterator<Item = (u64, f64)>,
) -> usize {
    const GAP: f64 = 5e-5;
    use bdris_system::{AoSettings, Effort, Outcome, eval::effective_channels, solve};
    let mut improved = 0;
    for (seed, p_max_w) in cases {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.design.error_model = model;
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut p = *inst.params();
        p.p_max_w = p_max_w;
        let inst = inst.with_params(p).unwrap();
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.stage1.engine = engine;
        let Outcome::Solved(s) = solve(&inst, &st).unwrap() else {
            panic!("the default preset is feasible");
        };
        let d = &s.design;
        let h = effective_channels(&inst, &d.theta);
        let cx = &Context::new(&inst).unwrap();
        let streams = d.streams();
        let refs: Vec<&CVec> = streams.iter().collect();
        let current = feasible_sum_rate(cx, &h, &refs, &d.beta).unwrap();
        let out = sdr_call(cx, &h, &streams, &d.beta, |s1| s1.sca.max_iters = 1);
        assert!(out.stalled.is_none(), "seed {seed}: {:?}", out.stalled);
        // One SCA iteration allowed: one SDP solved, and counted.
        assert_eq!((out.sdp_solves, out.socp_solves), (1, 0), "seed {seed}");
        // The candidate replaces the current precoders only if it is better.
        let refs: Vec<&CVec> = out.streams.iter().collect();
        let after = feasible_sum_rate(cx, &h, &refs, &d.beta).unwrap();
        if out.improved {
            assert!(
                after > current,
                "seed {seed}: {after} accepted over {current}"
            );
        } else {
            assert_eq!(out.streams, streams, "seed {seed}");
        }
        improved += usize::from(out.improved);
        assert!(
            out.relaxed_objective >= current * (1.0 - GAP),
            "seed {seed} ({model:?}): the surrogate's optimum {} is below the current rate {current}",
            out.relaxed_objective
        );
    }
    improved
}

/// Malformed Stage-1 input is an error naming the field, on either engine.
#[test]
fn bad_input_names_the_field() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let h: Vec<CVec> = (0..inst.m())
        .map(|_| CVec::from_element(inst.k(), C64::new(1e-5, 0.0)))
        .collect();
    let streams: Vec<CVec> = (0..=inst.m())
        .map(|_| CVec::from_element(inst.k(), C64::new(0.1, 0.0)))
        .collect();
    let beta = vec![0.5; inst.m()];
    let mut nan_h = h.clone();
    nan_h[2][1] = C64::new(f64::NAN, 0.0);
    let short: Vec<CVec> = streams[..2].to_vec();
    let bad_beta = vec![0.5, 1.5, 0.5, 0.5];
    let cx = &Context::with_psi(&inst, 0.0).unwrap();
    // Ψ comes with the instance, checked where the context is made.
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = Context::with_psi(&inst, bad).unwrap_err().to_string();
        assert!(e.contains("psi"), "{e}");
    }
    let cases: Vec<(&str, Stage1Input)> = vec![
        (
            "h[2]",
            Stage1Input {
                cx,
                h: &nan_h,
                streams: &streams,
                beta: &beta,
                goal: Stage1Goal::SumRate,
            },
        ),
        (
            "streams",
            Stage1Input {
                cx,
                h: &h,
                streams: &short,
                beta: &beta,
                goal: Stage1Goal::SumRate,
            },
        ),
        (
            "beta[1]",
            Stage1Input {
                cx,
                h: &h,
                streams: &streams,
                beta: &bad_beta,
                goal: Stage1Goal::SumRate,
            },
        ),
    ];
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let mut st = Stage1Settings::default();
        st.engine = engine;
        for (field, input) in &cases {
            let err = stage1(input, &st, &mut ChaCha8Rng::seed_from_u64(1))
                .unwrap_err()
                .to_string();
            assert!(
                err.starts_with(field),
                "{engine}: `{err}` should name {field}"
            );
        }
    }
    // A zero power budget is refused when the instance is built.
    let mut p = *inst.params();
    p.p_max_w = 0.0;
    let err = inst.with_params(p).unwrap_err().to_string();
    assert!(err.contains("p_max"), "{err}");
}

/// The vector model's closed forms for one rank-one precoder: every sampled error in the
/// ball ‖Δ‖ ≤ δ gives |(h + Δ)ᴴv|² within [(|hᴴv| − δ‖v‖)₊², (|hᴴv| + δ‖v‖)²], and the
/// errors ∓δ·(hᴴv)v/(|hᴴv|‖v‖) attain both ends.
#[test]
fn vector_closed_forms_bound_sampled_errors_and_are_attained() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let cn = |r: &mut ChaCha8Rng| C64::new(uniform(r) - 0.5, uniform(r) - 0.5);
    for case in 0..20 {
        let h = CVec::from_fn(3, |_, _| cn(&mut rng));
        let v = CVec::from_fn(3, |_, _| cn(&mut rng));
        let rho = [0.01, 0.05, 0.3, 0.9][case % 4];
        let d2 = rho * h.norm_squared();
        let d = d2.sqrt();
        let (s, q) = vector_or_covariance_terms(
            h.dotc(&v).norm_sqr(),
            v.norm_squared(),
            d2,
            ErrorModel::Vector,
        );
        let power = |e: &CVec| (&h + e).dotc(&v).norm_sqr();
        for _ in 0..500 {
            let dir = CVec::from_fn(3, |_, _| cn(&mut rng));
            let radius = d * uniform(&mut rng).sqrt();
            let e = &dir * C64::new(radius / dir.norm(), 0.0);
            let pw = power(&e);
            assert!(pw >= s * (1.0 - 1e-12) - 1e-15, "case {case}: {pw} < {s}");
            assert!(pw <= q * (1.0 + 1e-12) + 1e-15, "case {case}: {pw} > {q}");
        }
        let a = h.dotc(&v);
        let unit = &v * (a.conj() / C64::new(a.norm() * v.norm(), 0.0));
        // Δᴴv = ±δ‖v‖ a/|a|: the error moves hᴴv along its own phase.
        let up = power(&(&unit * C64::new(d, 0.0)));
        assert!((up - q).abs() <= 1e-12 * q, "case {case}: {up} vs {q}");
        if a.norm() >= d * v.norm() {
            let down = power(&(&unit * C64::new(-d, 0.0)));
            assert!((down - s).abs() <= 1e-12 * q, "case {case}: {down} vs {s}");
        }
    }
}

/// A SOCP step that fails (here its solver is allowed one interior-point iteration) hands
/// the call over to the SDR engine, which does the step: the outcome is not stalled and
/// counts the SDR engine's solves.
#[test]
fn a_failed_socp_step_hands_over_to_the_sdr_engine() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let d0 =
        bdris_system::ao::initial_design(&inst, nalgebra::DMatrix::identity(inst.l(), inst.l()));
    let h = bdris_system::eval::effective_channels(&inst, &d0.theta);
    let cx = &Context::new(&inst).unwrap();
    let streams = d0.streams();
    let beta = vec![0.5; inst.m()];
    let input = Stage1Input {
        cx,
        h: &h,
        streams: &streams,
        beta: &beta,
        goal: Stage1Goal::SumRate,
    };
    let mut st = Stage1Settings::default();
    st.engine = Stage1Engine::Socp;
    st.sca.max_iters = 2;
    let out = stage1(&input, &st, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(out.stalled.is_none() && out.socp_solves > 0 && out.sdp_solves == 0);
    st.socp_solver.max_iter = 1;
    let out = stage1(&input, &st, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(out.stalled.is_none(), "{:?}", out.stalled);
    assert!(out.sdp_solves > 0, "the SDR engine did not run");
}

/// The EH phase one on users whose channels are multiples c_m h₀ of one vector (K = 2,
/// no surface): the best transmit covariance is the beam along h₀ at full power, so the
/// common stream is √P h₀/‖h₀‖ (up to a phase), the private streams are zero, and the
/// ratio returned is min_m (S_m + σ²)/Ψ with S_m = P c_m²‖h₀‖²(1 − ε) (covariance) or
/// P c_m²‖h₀‖²(1 − √ε)² (vector), ε the CSI error ratio. Tolerance 1e-6 relative: the
/// beam's direction comes from an SDP solved to 1e-8, and its error enters the powers
/// squared.
#[test]
fn the_eh_phase_one_beams_along_collinear_users() {
    let h0 = two_antenna_channel();
    let cs = [1.0, 0.5, 2.0];
    let h: Vec<CVec> = cs.iter().map(|&c| &h0 * C64::new(0.0, c)).collect();
    for model in [ErrorModel::Covariance, ErrorModel::Vector] {
        let mut p = preset_params();
        p.csi_error_ratio = 0.04;
        p.error_model = model;
        let inst = no_surface(&h, p);
        let psi = 1e-9;
        let cx = &Context::with_psi(&inst, psi).unwrap();
        let st = Stage1Settings::default();
        let (streams, ratio) =
            bdris_system::stage1::eh_phase_one(cx, &h, &st, &mut ChaCha8Rng::seed_from_u64(1))
                .unwrap();
        assert_eq!(streams.len(), cs.len() + 1);
        assert!(streams[1..].iter().all(|v| v.len() == 2 && v.norm() == 0.0));
        let v = &streams[0];
        let pw = p.p_max_w;
        assert!(
            (v.norm_squared() - pw).abs() <= 1e-12 * pw,
            "{model}: power"
        );
        let along = h0.dotc(v).norm() / (h0.norm() * pw.sqrt());
        assert!(along >= 1.0 - 1e-6, "{model}: |cos| = {along}");
        let g2 = h0.norm_squared();
        let loss = match model {
            ErrorModel::Covariance => 1.0 - p.csi_error_ratio,
            ErrorModel::Vector => (1.0 - p.csi_error_ratio.sqrt()).powi(2),
        };
        let want = cs
            .iter()
            .map(|c| (pw * c * c * g2 * loss + p.noise_w) / psi)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (ratio - want).abs() <= 1e-6 * want,
            "{model}: ratio {ratio}, closed form {want}"
        );
    }
}

/// The EH phase one on two users with orthogonal channels a₁e₁, a₂e₂ (covariance errors,
/// K = 2, no surface): the SDP's optimum is W = diag(w₁, w₂) with a₁²(w₁ − ε) =
/// a₂²(w₂ − ε), w₁ + w₂ = 1, so t* = (P a₁²(w₁ − ε) + σ²)/Ψ bounds every beam's ratio.
/// Its principal eigenvector e₂ leaves user 1 nothing; the Gaussian draws find a beam that
/// serves both, and the best of them is returned: above the principal beam's ratio, below
/// t*, and equal to what the returned stream gives.
#[test]
fn the_eh_phase_one_keeps_the_best_gaussian_draw() {
    let (a1, a2) = (3e-5, 2e-5);
    let zero = C64::new(0.0, 0.0);
    let h = vec![
        CVec::from_vec(vec![C64::new(a1, 0.0), zero]),
        CVec::from_vec(vec![zero, C64::new(a2, 0.0)]),
    ];
    let mut p = preset_params();
    p.csi_error_ratio = 0.04;
    p.error_model = ErrorModel::Covariance;
    let inst = no_surface(&h, p);
    let psi = 1e-9;
    let cx = &Context::with_psi(&inst, psi).unwrap();
    let (streams, ratio) = bdris_system::stage1::eh_phase_one(
        cx,
        &h,
        &Stage1Settings::default(),
        &mut ChaCha8Rng::seed_from_u64(3),
    )
    .unwrap();
    let (pw, eps) = (p.p_max_w, p.csi_error_ratio);
    let ratio_of = |v: &CVec| {
        h.iter()
            .map(|hu| {
                let (worst, _) = vector_or_covariance_terms(
                    hu.dotc(v).norm_sqr(),
                    v.norm_squared(),
                    eps * hu.norm_squared(),
                    ErrorModel::Covariance,
                );
                (worst + p.noise_w) / psi
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (s1, s2) = (a1 * a1, a2 * a2);
    let w1 = (s2 + eps * (s1 - s2)) / (s1 + s2);
    let t_star = (pw * s1 * (w1 - eps) + p.noise_w) / psi;
    let principal = ratio_of(&CVec::from_vec(vec![zero, C64::new(pw.sqrt(), 0.0)]));
    assert!((ratio - ratio_of(&streams[0])).abs() <= 1e-12 * ratio.abs());
    assert!(
        ratio > principal,
        "{ratio} vs the principal beam's {principal}"
    );
    assert!(
        ratio <= t_star * (1.0 + 1e-6),
        "{ratio} above the bound {t_star}"
    );
    assert!(
        ratio >= 0.5 * t_star,
        "{ratio} far below the bound {t_star}"
    );
}

/// Precoders that miss the EH target (every stream orthogonal to the one user's channel,
/// so nothing is harvested beyond noise) are no design; the SDR engine's candidate, which
/// beams along h, meets it and replaces them (one user, K = 2, no surface, Ψ a quarter of
/// the worst-case power a full beam along h delivers).
#[test]
fn the_sdr_engine_replaces_precoders_that_miss_the_eh_target() {
    let h = two_antenna_channel();
    let mut p = preset_params();
    p.csi_error_ratio = 0.04;
    let inst = no_surface(std::slice::from_ref(&h), p);
    let psi = 0.25 * p.p_max_w * h.norm_squared() * (1.0 - p.csi_error_ratio);
    let cx = &Context::with_psi(&inst, psi).unwrap();
    // h⊥ = (−h̄₂, h̄₁): hᴴh⊥ = 0.
    let perp = CVec::from_vec(vec![-h[1].conj(), h[0].conj()]);
    let s = C64::new((0.5 * p.p_max_w).sqrt() / perp.norm(), 0.0);
    let streams = vec![&perp * s, &perp * s];
    let beta = [0.5];
    let refs: Vec<&CVec> = streams.iter().collect();
    let hs = std::slice::from_ref(&h);
    assert!(feasible_sum_rate(cx, hs, &refs, &beta).is_none());
    let mut st = Stage1Settings::default();
    st.engine = Stage1Engine::Sdr;
    let input = Stage1Input {
        cx,
        h: hs,
        streams: &streams,
        beta: &beta,
        goal: Stage1Goal::SumRate,
    };
    let out = stage1(&input, &st, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(out.stalled.is_none(), "{:?}", out.stalled);
    assert!(out.improved);
    let refs: Vec<&CVec> = out.streams.iter().collect();
    assert!(feasible_sum_rate(cx, hs, &refs, &beta).is_some());
}

/// Gaussian randomization on the SDR engine: the principal candidate is always among
/// the candidates and the best one is kept, so 50 draws never end below none (exactly),
/// and where the relaxation is far from rank one (from the initial design with β = 0.4
/// or 0.7, largest rank ratio 0.1–0.8) a draw beats the principal beam on some of the
/// steps (7 of these 16, by 1e-6 to 3e-5 bit/s/Hz: small, but a draw taken only on an
/// exact tie would never win).
#[test]
fn the_sdr_engine_keeps_a_gaussian_draw_that_beats_the_principal_beam() {
    use bdris_system::{eval::effective_channels, starts::initial_design};
    let mut wins = 0;
    for seed in 1..=8 {
        let inst = ScenarioConfig::preset(Preset::Default)
            .validate()
            .unwrap()
            .realize(seed, 0)
            .instance;
        let cx = &Context::new(&inst).unwrap();
        for beta in [0.4, 0.7] {
            let mut d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
            d.beta = vec![beta; inst.m()];
            let h = effective_channels(&inst, &d.theta);
            let streams = d.streams();
            let rate = |draws: usize| {
                let out = sdr_call(cx, &h, &streams, &d.beta, |s1| s1.randomizations = draws);
                let refs: Vec<&CVec> = out.streams.iter().collect();
                feasible_sum_rate(cx, &h, &refs, &d.beta).unwrap()
            };
            let (principal, drawn) = (rate(0), rate(50));
            assert!(
                drawn >= principal,
                "seed {seed}, β = {beta}: {drawn} with draws, {principal} without"
            );
            wins += usize::from(drawn > principal);
        }
    }
    assert!(wins >= 3, "a draw won on {wins} of 16 steps");
}
