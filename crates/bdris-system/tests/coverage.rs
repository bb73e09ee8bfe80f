//! Public items the solver tests reach only through `solve`: the candidate judges against
//! the evaluator, the common-rate split by hand, Stage 1's relaxation bound and its setup
//! reuse, and the design file round trip.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::ao::initial_design;
use bdris_system::eval::{
    effective_channels, feasible_sum_rate, qos_margin, split_common, worst_case_rates,
};
use bdris_system::stage1::{Stage1Engine, Stage1Goal, Stage1Input, Stage1Settings, stage1};
use bdris_system::{
    AoSettings, C64, CMat, CVec, Design, Effort, Instance, Outcome, Solved, evaluate,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The solve of `inst` with `st`, which the test expects to be feasible.
fn solved(inst: &Instance, st: &AoSettings) -> Box<Solved> {
    match bdris_system::solve(inst, st).unwrap() {
        Outcome::Solved(x) => x,
        Outcome::Infeasible(i) => panic!("{:?}: {i:?}", st.architecture),
    }
}

/// The fast effort's design of `inst` with solver seed `seed` (the default preset is
/// feasible on every seed used here).
fn fast_design(inst: &Instance, seed: u64) -> Design {
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = seed;
    solved(inst, &st).design
}

fn instance(seed: u64) -> Instance {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    s.realize(seed, 0).instance
}

/// Designs per instance: Algorithm 1's start, a solved design, the start with its power
/// moved to the private streams (common rate small, QoS deficits likely), and three from
/// the solved design that test the worst-case useful powers' signs: the common stream, or
/// /// user 1's private stream, turned orthogonal to user 1's channel (that stream's
/// worst-case useful power −δ²‖v‖² < 0 for user 1 under Lemma 1, the other stream's
/// positive), and an SDMA design (no common stream).
fn designs(inst: &Instance, seed: u64) -> Vec<(&'static str, Design)> {
    let start = initial_design(inst, CMat::identity(inst.l(), inst.l()));
    let mut skew = start.clone();
    skew.v0 *= C64::new(0.05, 0.0);
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = seed;
    let mut out = vec![("start", start), ("skewed", skew)];
    let Outcome::Solved(x) = bdris_system::solve(inst, &st).unwrap() else {
        return out;
    };
    // The sign tests start from the solved design, where EH and the QoS split hold.
    let solved = x.design;
    let h = effective_channels(inst, &solved.theta);
    // x − (h₁ᴴx / ‖h₁‖²) h₁ for x = e₁, scaled to ‖v‖: orthogonal to h₁ (K ≥ 2).
    let orthogonal = |v: &CVec| {
        let mut x = CVec::zeros(inst.k());
        x[0] = C64::new(1.0, 0.0);
        let x = &x - &h[0] * (h[0].dotc(&x) / C64::new(h[0].norm_squared(), 0.0));
        let scale = C64::new(v.norm() / x.norm(), 0.0);
        x * scale
    };
    let mut common_orth = solved.clone();
    common_orth.v0 = orthogonal(&solved.v0);
    let mut private_orth = solved.clone();
    private_orth.v[0] = orthogonal(&solved.v[0]);
    out.extend([
        ("common ⊥ h₁", common_orth),
        ("private ⊥ h₁", private_orth),
        ("solved", solved),
    ]);
    // SDMA (Stage 1 without a common stream): v₀ = 0 exactly, a useful power of exactly
    // 0, which is not negative.
    st.stage1.no_common = true;
    if let Outcome::Solved(x) = bdris_system::solve(inst, &st).unwrap() {
        assert!(x.design.v0.iter().all(|z| *z == C64::new(0.0, 0.0)));
        out.push(("no common", x.design));
    }
    out
}

#[test]
fn candidate_judges_agree_with_the_evaluator() {
    let (mut skew_infeasible, mut sign_refused, mut zero_common_admitted) = (0, 0, 0);
    for seed in 1..=8u64 {
        let inst = instance(seed);
        let cx = &bdris_system::Context::new(&inst).unwrap();
        for (what, d) in designs(&inst, seed) {
            let ev = evaluate(&inst, &d).unwrap();
            let h = effective_channels(&inst, &d.theta);
            let streams = d.stream_refs();
            let eh_ok = ev.checks.eh;
            // Same arithmetic as `evaluate`: equal bits, not only close.
            match worst_case_rates(cx, &h, &streams, &d.beta, false) {
                Some((ro, rp)) => {
                    assert!(
                        eh_ok,
                        "seed {seed} {what}: rates returned although EH fails"
                    );
                    for (u, x) in ev.users.iter().enumerate() {
                        assert_eq!(ro[u], x.r_common, "seed {seed} {what} user {u}");
                        assert_eq!(rp[u], x.r_private, "seed {seed} {what} user {u}");
                    }
                }
                None => assert!(!eh_ok, "seed {seed} {what}: None although EH holds"),
            }
            let margin = qos_margin(cx, &h, &streams, &d.beta);
            assert_eq!(margin, eh_ok.then_some(ev.split_margin_bps_hz), "{what}");
            let rate = feasible_sum_rate(cx, &h, &streams, &d.beta);
            let admissible =
                eh_ok && ev.split_margin_bps_hz >= 0.0 && ev.checks.signal_terms_nonneg;
            assert_eq!(
                rate,
                admissible.then_some(ev.sum_rate_bps_hz),
                "seed {seed} {what}"
            );
            if what == "skewed" && rate.is_none() {
                skew_infeasible += 1;
            }
            if what.contains('⊥') {
                // One stream's worst-case useful power is negative for user 1 (and only
                // that one stream's, by the `s` terms), which alone refuses the design.
                let user = &ev.users[0];
                let (common, private) = (user.neg_common_signal, user.neg_private_signal);
                assert!(
                    (common, private) == (what.starts_with("common"), what.starts_with("private")),
                    "seed {seed} {what}: negative (common, private) = {:?}",
                    (common, private)
                );
                assert_eq!(rate, None, "seed {seed} {what}");
                if eh_ok && ev.split_margin_bps_hz >= 0.0 {
                    sign_refused += 1;
                }
            }
            if what == "no common" && rate.is_some() {
                zero_common_admitted += 1;
            }
            if what == "solved" {
                assert!(
                    rate.is_some(),
                    "seed {seed}: a solved design must be admissible"
                );
            }
        }
    }
    // The skewed designs exercise the `None` branch on some seeds (else this test checks
    // only one side of the judges).
    assert!(skew_infeasible > 0, "no skewed design missed its QoS split");
    // The sign test decides on its own somewhere (EH and the QoS split hold), for each
    // of the two streams, and a zero common stream is admitted.
    assert!(
        sign_refused >= 2,
        "{sign_refused} designs refused by the sign alone"
    );
    assert!(
        zero_common_admitted > 0,
        "no design without a common stream admitted"
    );
}

#[test]
fn common_split_by_hand() {
    // Deficits 0.5, 0, 0; margin min(3, 2, 4) − 0.5 = 1.5, shared equally (0.5 each).
    let (shares, margin) = split_common(&[3.0, 2.0, 4.0], &[0.5, 1.5, 2.0], 1.0);
    assert_eq!(margin, 1.5);
    assert_eq!(shares, vec![1.0, 0.5, 0.5]);
    // Deficits 0.75 + 0.5 exceed the smallest common rate 1: negative margin, the shares
    // are the deficits alone (nothing to share out).
    let (shares, margin) = split_common(&[1.0, 2.0], &[0.25, 0.5], 1.0);
    assert_eq!(margin, 1.0 - 1.25);
    assert_eq!(shares, vec![0.75, 0.5]);
}

/// Input rate, relaxed objective, rank ratios, output rate, SDP solves, and each output
/// stream's share of the power.
type Stage1Run = (f64, f64, Vec<f64>, Option<f64>, usize, Vec<f64>);

fn stage1_at_start(inst: &Instance, settings: &Stage1Settings, seed: u64) -> Stage1Run {
    // A feasible input with room to improve: Algorithm 1 after one AO iteration (the
    // identity start's equal-power precoders miss the QoS split on some seeds).
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = seed;
    st.max_outer = 1;
    let Outcome::Solved(x) = bdris_system::solve(inst, &st).unwrap() else {
        panic!("seed {seed} solves");
    };
    let d = x.design;
    let cx = &bdris_system::Context::new(inst).unwrap();
    let h = effective_channels(inst, &d.theta);
    let streams = d.streams();
    let input = Stage1Input {
        cx,
        h: &h,
        streams: &streams,
        beta: &d.beta,
        goal: Stage1Goal::SumRate,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let out = stage1(&input, settings, &mut rng).unwrap();
    let before = feasible_sum_rate(cx, &h, &d.stream_refs(), &d.beta).unwrap();
    let refs: Vec<&CVec> = out.streams.iter().collect();
    let after = feasible_sum_rate(cx, &h, &refs, &d.beta);
    let total: f64 = out.streams.iter().map(|v| v.norm_squared()).sum();
    let powers = out
        .streams
        .iter()
        .map(|v| v.norm_squared() / total)
        .collect();
    (
        before,
        out.relaxed_objective,
        out.rank_ratios,
        after,
        out.sdp_solves,
        powers,
    )
}

#[test]
fn stage1_relaxation_brackets_the_extracted_rate() {
    let mut settings = Stage1Settings::default();
    settings.engine = Stage1Engine::Sdr;
    let mut tight = 0;
    for seed in 1..=6u64 {
        let inst = instance(seed);
        let (before, relaxed, ranks, after, _, powers) = stage1_at_start(&inst, &settings, seed);
        let after = after.expect("Stage 1 keeps a feasible design feasible");
        // The first convexification is exact at the (feasible) input, and SCA never
        // decreases its objective: the relaxation's value is at least the input's rate
        // (to the SDP's 1e-6 gap).
        assert!(
            relaxed >= before - 1e-5,
            "seed {seed}: relaxed {relaxed} < input {before}"
        );
        // Stage 1 never returns worse precoders than it was given.
        assert!(after >= before, "seed {seed}: {after} < {before}");
        // Where the relaxation is rank one, the extracted precoders are the relaxed point
        // (rescaled to full power, which only raises every SINR), and the concave
        // surrogate lies below the true rate: the extracted rate is at least the relaxed
        // objective, to the SDP's gap.
        // A stream the relaxation gives (almost) no power has a meaningless eigenvalue
        // ratio (seen ≈ 0.9 at 1e-7 of P_max): only the powered streams must be rank one.
        let powered_rank_one = ranks
            .iter()
            .zip(&powers)
            .all(|(r, pw)| *r < 1e-4 || *pw < 1e-3);
        if powered_rank_one {
            tight += 1;
            assert!(
                after >= relaxed - 1e-5,
                "seed {seed}: extracted {after} < relaxed {relaxed}"
            );
        }
    }
    assert!(
        tight > 0,
        "no seed had a rank-one relaxation: the second bound went unchecked"
    );
}

#[test]
fn stage1_setup_reuse_matches_a_fresh_setup() {
    let mut reuse = Stage1Settings::default();
    reuse.engine = Stage1Engine::Sdr;
    let mut fresh = reuse.clone();
    fresh.reuse_setup = false;
    for seed in 1..=4u64 {
        let inst = instance(seed);
        let a = stage1_at_start(&inst, &reuse, seed);
        let b = stage1_at_start(&inst, &fresh, seed);
        // Same problems from different factorizations (a warm-started setup vs a new
        // one): each SDP is solved to Clarabel's 1e-6 gap on its scaled objective, and the
        // SCA's expansion points inherit the difference (seen: 1.6e-5 relative after
        // three SDPs on seed 1). 1e-4 relative allows that and catches a reused setup
        // that keeps stale coefficients (the answers then differ in the second digit).
        let rel = (a.1 - b.1).abs() / a.1.abs().max(1.0);
        assert!(rel <= 1e-4, "seed {seed}: relaxed {} vs {}", a.1, b.1);
        let (ra, rb) = (a.3.unwrap(), b.3.unwrap());
        assert!(
            (ra - rb).abs() <= 1e-4 * ra.max(1.0),
            "seed {seed}: {ra} vs {rb}"
        );
        // The SDP counts may differ by one where an SCA step's gain sits at its 1e-4
        // stopping threshold (seen on seed 2), so they are not compared.
    }
}

#[test]
fn design_file_round_trip_is_bit_exact() {
    let inst = instance(3);
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = 3;
    let Outcome::Solved(x) = bdris_system::solve(&inst, &st).unwrap() else {
        panic!("seed 3 solves");
    };
    let text = x.design.to_json_value(None, Some(1.0)).to_string();
    let back = Design::from_json_str(&text, &inst, "design").unwrap();
    assert_eq!(back, x.design);
    // A design for another instance size is refused, naming the field.
    let mut other = ScenarioConfig::preset(Preset::Default);
    other.ris_elements = 16;
    let small = other.validate().unwrap().realize(3, 0).instance;
    let err = Design::from_json_str(&text, &small, "design")
        .unwrap_err()
        .to_string();
    assert!(err.contains("theta"), "{err}");
}

/// The evaluator's power and EH slacks by known answers on a solved design of seed 1:
/// Stage 2 makes every user's EH constraint bind, so the EH slack is 0 to rounding
/// (relative to Ψ, 1e-9) and the relative slack is that over Ψ; the same design scaled
/// to twice the power budget has power slack −P_max (relative 1e-12) and fails the power
/// check alone among the design-level checks; with no EH target (ϑ = 0, so Ψ = 0) the
/// relative EH slack is the absolute one.
#[test]
fn evaluation_slacks_by_known_answers() {
    let inst = instance(1);
    let d = fast_design(&inst, 1);
    let p_max = inst.params().p_max_w;
    let ev = evaluate(&inst, &d).unwrap();
    assert!(ev.feasible && ev.checks.power);
    for (u, user) in ev.users.iter().enumerate() {
        let psi = user.psi_w;
        assert!(psi > 0.0);
        assert!(
            ev.slack.eh_w[u].abs() <= 1e-9 * psi,
            "user {u}: EH slack {} for Ψ = {psi}",
            ev.slack.eh_w[u]
        );
        assert_eq!(ev.slack.eh_rel[u], ev.slack.eh_w[u] / psi, "user {u}");
    }
    // Twice the power budget.
    let mut big = d.clone();
    let scale = C64::new((2.0 * p_max / d.power()).sqrt(), 0.0);
    big.v0 *= scale;
    big.v.iter_mut().for_each(|v| *v *= scale);
    let ev = evaluate(&inst, &big).unwrap();
    assert!(
        (ev.slack.power_w + p_max).abs() <= 1e-12 * p_max,
        "power slack {} at 2 P_max = {}",
        ev.slack.power_w,
        2.0 * p_max
    );
    // The power check alone fails, and with it the design.
    let c = &ev.checks;
    assert!(!c.power && !ev.feasible);
    assert!(
        c.qos
            && c.common_rate
            && c.common_rates_nonneg
            && c.eh
            && c.beta_range
            && c.unitary
            && c.signal_terms_nonneg,
        "{c:?}"
    );
    // The power tolerance is relative to P_max (1e-6): at P_max = 4 W a design 5e-7 over
    // the budget passes, one 2e-6 over does not.
    let mut params = *inst.params();
    params.p_max_w = 4.0;
    let four = inst.with_params(params).unwrap();
    for (over, passes) in [(5e-7, true), (2e-6, false)] {
        let mut x = d.clone();
        let scale = C64::new((4.0 * (1.0 + over) / d.power()).sqrt(), 0.0);
        x.v0 *= scale;
        x.v.iter_mut().for_each(|v| *v *= scale);
        let ev = evaluate(&four, &x).unwrap();
        assert_eq!(ev.checks.power, passes, "{over} over 4 W");
    }
    // No EH target: Ψ = 0 and the relative slack is the absolute one.
    let mut params = *inst.params();
    params.eh.threshold_w = 0.0;
    let free = inst.with_params(params).unwrap();
    let ev = evaluate(&free, &d).unwrap();
    for (u, user) in ev.users.iter().enumerate() {
        assert_eq!(user.psi_w, 0.0);
        assert!(user.eh_rf_w > 0.0);
        assert_eq!(ev.slack.eh_w[u], user.eh_rf_w, "user {u}");
        assert_eq!(ev.slack.eh_rel[u], user.eh_rf_w, "user {u}");
    }
    assert!(ev.checks.eh);
}

/// The QoS check at its boundary: with R_min raised until the common rate just covers
/// every deficit (split margin 0 to 1e-9), each user with a deficit gets exactly R_min
/// and the design is feasible (QoS slack within the check tolerance); with R_min a little
/// higher (margin −1e-5) the deficit users still get R_min (the shares are the deficits)
/// and the QoS check holds, but the common rate cannot carry the shares.
#[test]
fn qos_check_at_its_boundary() {
    let inst = instance(2);
    let d = fast_design(&inst, 2);
    let ev = evaluate(&inst, &d).unwrap();
    let ro: Vec<f64> = ev.users.iter().map(|u| u.r_common).collect();
    let rp: Vec<f64> = ev.users.iter().map(|u| u.r_private).collect();
    let margin = |r: f64| split_common(&ro, &rp, r).1;
    // The largest R_min with a non-negative margin (the margin decreases in R_min).
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if margin(mid) >= 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    assert!((0.0..=1e-9).contains(&margin(lo)), "margin {}", margin(lo));
    let with_r_min = |r: f64| {
        let mut p = *inst.params();
        p.r_min_bps_hz = r;
        evaluate(&inst.with_params(p).unwrap(), &d).unwrap()
    };
    let ev = with_r_min(lo);
    let deficits = rp.iter().filter(|&&x| x < lo).count();
    assert!(deficits > 0, "no user below R_min = {lo}");
    for u in ev.users.iter().filter(|u| u.r_private < lo) {
        assert!((u.rate - lo).abs() <= 1e-9, "rate {} at R_min {lo}", u.rate);
    }
    assert!(ev.checks.qos && ev.checks.common_rate && ev.feasible);
    // A margin of −1e-5: R_min for the deficit users still, the common rate short.
    let mut r = lo;
    while margin(r) > -1e-5 {
        r += 1e-6;
    }
    let ev = with_r_min(r);
    for u in ev.users.iter().filter(|u| u.r_private < r) {
        assert!((u.rate - r).abs() <= 1e-12, "rate {} at R_min {r}", u.rate);
    }
    assert!(ev.checks.qos && !ev.checks.common_rate && !ev.feasible);
}

/// The continuation's SNR bound by hand: P_max (1 − ϱ)(‖f_m‖ + σ₁(G)‖h_{r,m}‖)² / σ_d², the
/// largest over the users. L = K = 2 with G = diag(3, 1)·c (σ₁ = 3c), user 1 with ‖f‖ = 2c,
/// ‖h_r‖ = 1 (5c); user 2 with ‖f‖ = c, ‖h_r‖ = 0.5 (2.5c); P_max = 4 W, ϱ = 0.01.
#[test]
fn snr_bound_by_hand() {
    let c = 1e-5;
    let mut p = *instance(1).params();
    p.p_max_w = 4.0;
    p.csi_error_ratio = 0.01;
    let mut g = CMat::zeros(2, 2);
    g[(0, 0)] = C64::new(3.0 * c, 0.0);
    g[(1, 1)] = C64::new(0.0, c);
    let v = |a: f64, b: f64| CVec::from_vec(vec![C64::new(a, 0.0), C64::new(0.0, b)]);
    let inst = Instance::new(
        g,
        vec![v(1.0, 0.0), v(0.3, 0.4)],
        vec![v(0.0, 2.0 * c), v(0.6 * c, 0.8 * c)],
        p,
    )
    .unwrap();
    let expected = 4.0 * 0.99 * (5.0 * c).powi(2) / p.noise_dec_w;
    let got = bdris_system::ao::snr_bound(&inst);
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} against {expected}"
    );
}

/// The settings a solution file records (`AoSettings::to_json`) say what the settings
/// are: an effort's strategy fields and the options changed by hand.
#[test]
fn settings_json_records_the_settings() {
    let mut st = AoSettings::with_effort(Effort::Thorough);
    st.seed = 7;
    st.stage1.engine = Stage1Engine::Sdr;
    st.stage1.randomizations = 9;
    let j = st.to_json();
    assert_eq!(j["seed"], 7);
    assert_eq!(j["starts"], 4);
    assert_eq!(j["nest"], true);
    assert_eq!(j["stage1"]["randomizations"], 9);
    assert_eq!(j["stage1"]["engine"], serde_json::json!(Stage1Engine::Sdr));
    assert_eq!(j["stage3"]["beta_mode"], "fixed");
    assert_eq!(j["initial_given"], false);
    assert_eq!(j["strongest_user"], true);
    assert_eq!(j["continuation"], true);
    let fast = AoSettings::with_effort(Effort::Fast).to_json();
    assert_eq!(fast["nest"], false);
    assert_eq!(fast["continuation"], false);
    assert_eq!(fast["strongest_user"], false);
    assert_eq!(fast["stage3"]["beta_mode"], "implicit");
}

/// `AoSettings::from_options` (what `bdris solve` and Python build): the number of starts
/// from 1 to `MAX_STARTS`, anything else an error naming `starts`.
#[test]
fn settings_from_options_bound_the_starts() {
    use bdris_system::ao::MAX_STARTS;
    let with = |n| AoSettings::from_options(Effort::Default, None, None, 20, Some(n), 3);
    for n in [1, 2, MAX_STARTS] {
        assert_eq!(with(n).unwrap().starts, n);
    }
    for n in [0, MAX_STARTS + 1] {
        let e = with(n).unwrap_err().to_string();
        assert!(e.contains("starts"), "{n}: {e}");
    }
    assert_eq!(with(2).unwrap().seed, 3);
}

/// The continuation from 20 dB lower runs only for the full Algorithm 1 with β free and
/// no warm start: at 115 dBm (seed 1, far above the SNR threshold) the default solve has
/// a lower-power start, the same solve given a warm start has none, and neither has
/// Benchmark 2 (β fixed).
#[test]
fn the_continuation_runs_only_where_it_applies() {
    use bdris_system::StartKind;
    use bdris_system::schemes::{Scheme, solve_scheme};
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.set("p_max_dbm", "115").unwrap();
    let inst = cfg.validate().unwrap().realize(1, 0).instance;
    assert!(bdris_system::ao::snr_bound(&inst) > bdris_system::ao::CONTINUATION_SNR);
    let kinds = |o: Outcome| match o {
        Outcome::Solved(s) => s.starts.iter().map(|r| r.kind).collect::<Vec<_>>(),
        Outcome::Infeasible(i) => panic!("{i:?}"),
    };
    let st = AoSettings::default();
    let plain = kinds(bdris_system::solve(&inst, &st).unwrap());
    assert!(plain.contains(&StartKind::Continuation), "{plain:?}");
    let mut warm = st.clone();
    warm.warm_start = Some(fast_design(&inst, 1));
    let given = kinds(bdris_system::solve(&inst, &warm).unwrap());
    assert!(
        given.contains(&StartKind::Warm) && !given.contains(&StartKind::Continuation),
        "{given:?}"
    );
    let b2 = kinds(solve_scheme(&inst, Scheme::B2, &st).unwrap().outcome);
    assert!(!b2.contains(&StartKind::Continuation), "{b2:?}");
}

/// The kinds of the starts a solve ran.
fn start_kinds(inst: &Instance, st: &AoSettings) -> Vec<bdris_system::StartKind> {
    match bdris_system::solve(inst, st).unwrap() {
        Outcome::Solved(s) => s.starts.iter().map(|r| r.kind).collect(),
        Outcome::Infeasible(i) => panic!("{i:?}"),
    }
}

/// A given starting design (`AoSettings::initial`) is the first start in place of Θ = I,
/// with one start or more (the others random, as without it).
#[test]
fn a_given_design_is_the_first_start() {
    use bdris_system::StartKind;
    let inst = instance(3);
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.initial = Some(fast_design(&inst, 3));
    assert_eq!(start_kinds(&inst, &st), vec![StartKind::Given]);
    st.starts = 2;
    assert_eq!(
        start_kinds(&inst, &st),
        vec![StartKind::Given, StartKind::Random(1)]
    );
}

/// Distinct solver seeds draw distinct random starts: the random start's end point differs
/// for seeds 0, 1, 2, 3, 4 and 8 (a seed map that ORs or ANDs a constant into the seed
/// would give some of them the same stream).
#[test]
fn distinct_seeds_draw_distinct_random_starts() {
    use bdris_system::StartKind;
    let inst = instance(1);
    let mut ends = Vec::new();
    for seed in [0, 1, 2, 3, 4, 8] {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.seed = seed;
        st.starts = 2;
        st.max_outer = 1;
        let Outcome::Solved(s) = bdris_system::solve(&inst, &st).unwrap() else {
            panic!("seed {seed}: infeasible");
        };
        // Every seed's random start ran and ended feasible (a missing value would make
        // the comparison below vacuous).
        let random = s.starts.iter().find(|r| r.kind == StartKind::Random(1));
        ends.push(
            random
                .and_then(|r| r.sum_rate_bps_hz)
                .expect("a feasible random start"),
        );
    }
    for i in 0..ends.len() {
        for j in 0..i {
            assert!(ends[i] != ends[j], "seeds {j} and {i}: {ends:?}");
        }
    }
}

/// A warm start is used when its Θ is on the architecture's manifold to 1e-8 (1 + L) and
/// its power within P_max (1 + 1e-12), and ignored otherwise: on U(L) with L = 30 (tolerance
/// 3.1e-7), Θ scaled by 1 + ε has ‖ΘᴴΘ − I‖_F ≈ 2ε√L, used at 0.5 and 0.98 times the
/// tolerance and not at 1.02 or 2 times it (1e-8 L would refuse 0.98); the precoders
/// scaled to a power 0.5e-12 over P_max used, 2e-12 over not.
#[test]
fn a_warm_start_is_checked_before_it_is_used() {
    use bdris_system::StartKind;
    let inst = instance(1);
    let l = inst.l() as f64;
    let tol = 1e-8 * (1.0 + l);
    let d = fast_design(&inst, 1);
    let used = |w: Design| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.warm_start = Some(w);
        start_kinds(&inst, &st).contains(&StartKind::Warm)
    };
    assert!(used(d.clone()));
    for (off, expected) in [(0.5, true), (0.98, true), (1.02, false), (2.0, false)] {
        let mut w = d.clone();
        w.theta *= C64::new(1.0 + off * tol / (2.0 * l.sqrt()), 0.0);
        assert_eq!(used(w), expected, "Θ off U(L) by {off} × the tolerance");
    }
    let p_max = inst.params().p_max_w;
    for (over, expected) in [(0.5e-12, true), (2e-12, false)] {
        let mut w = d.clone();
        let scale = C64::new((p_max * (1.0 + over) / d.power()).sqrt(), 0.0);
        w.v0 *= scale;
        w.v.iter_mut().for_each(|v| *v *= scale);
        assert_eq!(used(w), expected, "power {over} over P_max");
    }
}

/// A design of a smaller architecture (`AoSettings::nest_design`) starts a nested solve
/// when its sizes and numbers check and its Θ is on the architecture's manifold to
/// 1e-8 (1 + L), and is ignored otherwise (the solve then solves Benchmark-1 itself): a
/// group-connected design offered to the fully-connected solve (L = 30, tolerance
/// 3.1e-7) is used as it is and with Θ scaled off U(L) by 0.5 or 0.98 times the tolerance,
/// not by 1.02 or 2 times it, nor with a ratio that is not a number. A single-connected
/// design given is reported as one (its Θ is diagonal).
#[test]
fn a_nest_design_is_checked_before_it_is_used() {
    use bdris_system::{Architecture, StartKind};
    let inst = instance(1);
    let l = inst.l() as f64;
    let tol = 1e-8 * (1.0 + l);
    let mut group = AoSettings::with_effort(Effort::Fast);
    group.architecture = Architecture::GroupConnected(5);
    let d = solved(&inst, &group).design;
    let used = |w: Design| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.nest = true;
        st.nest_design = Some(w);
        let kinds = start_kinds(&inst, &st);
        let given = kinds.contains(&StartKind::SmallerArchitecture);
        // Exactly one of the two: the design given, or Benchmark-1 solved in its place.
        assert_ne!(
            given,
            kinds.contains(&StartKind::SingleConnected),
            "{kinds:?}"
        );
        given
    };
    assert!(used(d.clone()));
    for (off, expected) in [(0.5, true), (0.98, true), (1.02, false), (2.0, false)] {
        let mut w = d.clone();
        w.theta *= C64::new(1.0 + off * tol / (2.0 * l.sqrt()), 0.0);
        assert_eq!(used(w), expected, "Θ off U(L) by {off} × the tolerance");
    }
    let mut w = d;
    w.beta[0] = f64::NAN;
    assert!(!used(w), "a ratio that is not a number");
    group.architecture = Architecture::SingleConnected;
    assert!(
        !used(solved(&inst, &group).design),
        "a diagonal Θ is a single-connected design"
    );
}

/// With a nest design given, the strongest-user start is screened beside the others
/// exactly when that design is feasible and serves one user (at most one private rate
/// above 1e-3 of the sum-rate): a group-connected design serving several users does not
/// bring it in (the solve's own result serves several too, so it does not run after
/// either), while a group-connected design at 20 dBm serving one user does.
#[test]
fn a_nest_design_serving_one_user_brings_in_the_strongest_user_start() {
    use bdris_system::{Architecture, StartKind};
    let strongest = |inst: &Instance, d: Design| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.nest = true;
        st.strongest_user = true;
        st.nest_design = Some(d);
        start_kinds(inst, &st).contains(&StartKind::StrongestUser)
    };
    // A feasible group:5 design and the number of users it serves.
    let group = |inst: &Instance| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.architecture = Architecture::GroupConnected(5);
        let g = solved(inst, &st);
        let ev = &g.evaluation;
        let floor = 1e-3 * ev.sum_rate_bps_hz;
        let users = ev.users.iter().filter(|u| u.r_private > floor).count();
        (g.design, users)
    };
    let inst = instance(1);
    let (d, users) = group(&inst);
    assert!(users > 1, "{users} users served");
    assert!(!strongest(&inst, d));
    let one = (1..=8u64).find_map(|seed| {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", "20").unwrap();
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let (d, users) = group(&inst);
        (users == 1).then_some((inst, d))
    });
    let (inst, d) = one.expect("a one-user design at 20 dBm");
    assert!(strongest(&inst, d));
}

/// A given first start must belong to the architecture: a fully-connected design given
/// to a single-connected solve is refused naming `initial.theta` (Algorithm 1 from it
/// returned a non-diagonal "single-connected" design), one with a wrong number of ratios
/// naming `initial.beta`. In a nested solve the given start stays this architecture's:
/// Benchmark-1 is solved from Θ = I as without it (the same design to the bit), and the
/// given start is not replaced by Benchmark-1's shared first half (its rate is the
/// one-start solve's from it, to the bit).
#[test]
fn a_given_design_belongs_to_the_architecture() {
    use bdris_system::{Architecture, StartKind};
    let inst = instance(1);
    let full = fast_design(&inst, 1);
    let mut single = AoSettings::with_effort(Effort::Fast);
    single.architecture = Architecture::SingleConnected;
    single.initial = Some(full.clone());
    let e = bdris_system::solve(&inst, &single).unwrap_err().to_string();
    assert!(
        e.starts_with("initial.theta: not a scattering matrix"),
        "{e}"
    );
    let mut short = full.clone();
    short.beta.pop();
    single.initial = Some(short);
    single.architecture = Architecture::FullyConnected;
    let e = bdris_system::solve(&inst, &single).unwrap_err().to_string();
    assert!(e.starts_with("initial.beta: expected"), "{e}");

    let rate_of = |st: &AoSettings, kind: StartKind| {
        let s = solved(&inst, st);
        let start = s.starts.iter().find(|r| r.kind == kind);
        start
            .and_then(|r| r.sum_rate_bps_hz)
            .expect("that start feasible")
    };
    let mut nested = AoSettings::with_effort(Effort::Fast);
    nested.nest = true;
    let b1 = rate_of(&nested, StartKind::SingleConnected);
    nested.initial = Some(full.clone());
    assert_eq!(
        rate_of(&nested, StartKind::SingleConnected).to_bits(),
        b1.to_bits()
    );
    let mut alone = AoSettings::with_effort(Effort::Fast);
    alone.initial = Some(full);
    assert_eq!(
        rate_of(&nested, StartKind::Given).to_bits(),
        rate_of(&alone, StartKind::Given).to_bits()
    );
}

/// A graph solve's solve counts include the solves of the designs it started from: where
/// the band carries the reciprocal design exactly (band:5), the band's design is the
/// reciprocal solve's copied, not iterated again: its counts over all starts are the
/// stand-alone reciprocal solve's (Benchmark-1's, and the reciprocal starts' from
/// Benchmark-1's design and shared first half), exactly, with either Stage-1 engine, and
/// so are its winning start's counts and trace length; its sum-rate is the reciprocal
/// design's to 1e-9 relative (the copy's residual bound).
#[test]
fn a_graph_solve_counts_the_solves_it_started_from() {
    use bdris_system::stage1::Stage1Engine;
    use bdris_system::{Architecture, StartKind};
    let inst = instance(1);
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let nested = |arch: Architecture| {
            let mut st = AoSettings::with_effort(Effort::Fast);
            st.stage1.engine = engine;
            st.nest = true;
            st.architecture = arch;
            solved(&inst, &st)
        };
        let rec = nested(Architecture::Reciprocal);
        let band = nested(Architecture::Band(5));
        let kinds: Vec<StartKind> = band.starts.iter().map(|r| r.kind).collect();
        assert_eq!(kinds, [StartKind::MappedReciprocal], "{engine:?}");
        assert_eq!(band.start, StartKind::MappedReciprocal, "{engine:?}");
        let counts = |s: &Solved| {
            (
                s.sdp_solves_all_starts,
                s.socp_solves_all_starts,
                s.sdp_solves,
                s.socp_solves,
                s.trace.len(),
            )
        };
        assert_eq!(counts(&band), counts(&rec), "{engine:?}");
        let (b, r) = (
            band.evaluation.sum_rate_bps_hz,
            rec.evaluation.sum_rate_bps_hz,
        );
        assert!((b - r).abs() <= 1e-9 * r, "{engine:?}: {b} vs {r}");
        assert!(
            band.design.theta != rec.design.theta,
            "{engine:?}: a band network"
        );
    }
}

/// Without a design below (a single-connected solve), the strongest-user start runs after
/// the starts when their result serves one user and the settings ask for it
/// (`strongest_user`), and never where Stage 3 does not run (the no-RIS benchmark, whose
/// Θ does not act): at 20 dBm, on an instance whose results serve one user.
/// Its solves count with the others', with either Stage-1 engine.
#[test]
fn the_strongest_user_start_runs_after_only_where_asked() {
    use bdris_system::StartKind;
    use bdris_system::schemes::{Scheme, solve_scheme};
    use bdris_system::stage1::Stage1Engine;
    let one_user = |s: &Solved| {
        let ev = &s.evaluation;
        let floor = 1e-3 * ev.sum_rate_bps_hz;
        ev.users.iter().filter(|u| u.r_private > floor).count() == 1
    };
    let settings = |strongest: bool, engine: Stage1Engine| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.strongest_user = strongest;
        st.stage1.engine = engine;
        st
    };
    let run =
        |inst: &Instance, scheme: Scheme, st: &AoSettings| match solve_scheme(inst, scheme, st)
            .unwrap()
            .outcome
        {
            Outcome::Solved(s) => s,
            Outcome::Infeasible(i) => panic!("{scheme:?}: {i:?}"),
        };
    let has = |s: &Solved| s.starts.iter().any(|r| r.kind == StartKind::StrongestUser);
    let b1 = Scheme::B1;
    let plain = settings(false, Stage1Engine::Socp);
    let inst = (1..=8u64)
        .map(|seed| {
            let mut cfg = ScenarioConfig::preset(Preset::Default);
            cfg.set("p_max_dbm", "20").unwrap();
            cfg.validate().unwrap().realize(seed, 0).instance
        })
        .find(|inst| {
            one_user(&run(inst, b1, &plain)) && one_user(&run(inst, Scheme::NoRis, &plain))
        })
        .expect("an instance whose designs serve one user at 20 dBm");
    assert!(!has(&run(
        &inst,
        Scheme::NoRis,
        &settings(true, Stage1Engine::Socp)
    )));
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let without = run(&inst, b1, &settings(false, engine));
        let with = run(&inst, b1, &settings(true, engine));
        assert!(!has(&without), "{engine:?}");
        assert!(has(&with), "{engine:?}");
        // Its solves are counted: those of the solve without it and of Algorithm 1 from
        // the strongest-user start alone (the same run).
        let mut alone = settings(false, engine);
        alone.architecture = bdris_system::Architecture::SingleConnected;
        alone.initial =
            Some(bdris_system::starts::strongest_user_start(&inst, alone.architecture).unwrap());
        let alone = solved(&inst, &alone);
        let counts = |s: &Solved| (s.sdp_solves_all_starts, s.socp_solves_all_starts);
        assert_eq!(
            counts(&with),
            (
                without.sdp_solves_all_starts + alone.sdp_solves_all_starts,
                without.socp_solves_all_starts + alone.socp_solves_all_starts
            ),
            "{engine:?}"
        );
    }
}

/// Screening needs two starts (or the late strongest-user start) and fewer screening
/// iterations than the solve's: with `screen_iterations` at `max_outer` a two-start solve
/// runs every start to the end, as without screening (the same design to the bit, every
/// start continued); with 2 screening iterations only the lead is continued, the best
/// start after 2 iterations, and the one returned; a one-start solve is the same run
/// screened or not.
#[test]
fn screening_as_long_as_the_solve_is_no_screening() {
    let inst = instance(2);
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.starts = 2;
    let run = |st: &AoSettings| solved(&inst, st);
    let plain = run(&st);
    st.screen_iterations = Some(st.max_outer);
    let screened = run(&st);
    assert!(screened.starts.iter().all(|r| r.continued));
    assert_eq!(
        screened.evaluation.sum_rate_bps_hz.to_bits(),
        plain.evaluation.sum_rate_bps_hz.to_bits()
    );
    st.screen_iterations = Some(2);
    let lead = run(&st);
    let continued: Vec<_> = lead.starts.iter().filter(|r| r.continued).collect();
    assert_eq!((lead.starts.len(), continued.len()), (2, 1));
    // The continued start is the one the solve returns.
    assert_eq!(continued[0].kind, lead.start);
    assert_eq!(
        continued[0].sum_rate_bps_hz.map(f64::to_bits),
        Some(lead.evaluation.sum_rate_bps_hz.to_bits())
    );
    // It is the best of the starts after 2 iterations, and the others report their rate
    // there: each start run alone for 2 iterations.
    for seed in 2..=4 {
        let inst = instance(seed);
        st.screen_iterations = Some(2);
        let lead = solved(&inst, &st);
        let mut short = st.clone();
        short.screen_iterations = None;
        short.max_outer = 2;
        let short = solved(&inst, &short);
        let rate = |r: &bdris_system::StartResult| r.sum_rate_bps_hz.expect("feasible");
        let best = short
            .starts
            .iter()
            .max_by(|a, b| rate(a).total_cmp(&rate(b)));
        let best = best.expect("two starts");
        // The lead had not converged in the screening: it ran on past it.
        assert!(
            lead.trace.len() > 3,
            "seed {seed}: {} rows",
            lead.trace.len()
        );
        for (r, k) in lead.starts.iter().zip(&short.starts) {
            assert_eq!(r.kind, k.kind, "seed {seed}");
            assert_eq!(
                r.continued,
                r.kind == best.kind,
                "seed {seed}: {:?}",
                lead.starts
            );
            if !r.continued {
                assert_eq!(rate(r).to_bits(), rate(k).to_bits(), "seed {seed}");
            }
        }
    }
    st.starts = 1;
    let one = run(&st);
    st.screen_iterations = None;
    let one_plain = run(&st);
    // One start screened and then continued is the same run as one unscreened.
    assert_eq!(
        (
            one.evaluation.sum_rate_bps_hz.to_bits(),
            one.trace.len(),
            one.socp_solves_all_starts
        ),
        (
            one_plain.evaluation.sum_rate_bps_hz.to_bits(),
            one_plain.trace.len(),
            one_plain.socp_solves_all_starts
        )
    );
}

/// A screened lead continued to the end is the run of its start alone: with 5 AO
/// iterations, 2 of them screening, a Θ = I lead has the one-start solve's design, trace
/// rows (numbered from the start) and solve counts (where Θ = I leads, with either
/// Stage-1 engine).
#[test]
fn a_continued_lead_is_its_start_run_alone() {
    use bdris_system::StartKind;
    use bdris_system::stage1::Stage1Engine;
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.stage1.engine = engine;
        st.max_outer = 5;
        let mut screened = st.clone();
        screened.starts = 2;
        screened.screen_iterations = Some(2);
        let (lead, alone) = (1..=8u64)
            .map(instance)
            .find_map(|inst| {
                let lead = solved(&inst, &screened);
                (lead.start == StartKind::Identity).then(|| (lead, solved(&inst, &st)))
            })
            .expect("a seed where Θ = I leads");
        let key = |s: &Solved| {
            (
                s.evaluation.sum_rate_bps_hz.to_bits(),
                s.trace.iter().map(|r| r.iteration).collect::<Vec<_>>(),
                s.sdp_solves,
                s.socp_solves,
            )
        };
        assert_eq!(key(&lead), key(&alone), "{engine:?}");
        assert!(lead.sdp_solves + lead.socp_solves > 0);
    }
}

/// A nested solve's Θ = I start continues from Benchmark-1's Θ = I start after its first
/// Stages 1–2 (the same computation, shared): where that start wins, the design is the
/// unnested solve's to the bit with fewer SOCPs of its own (fast effort, on an instance
/// where Θ = I wins both).
#[test]
fn a_nested_identity_start_shares_benchmark_1s_first_half() {
    use bdris_system::StartKind;
    let solved = |inst: &Instance, nest: bool| {
        let mut st = AoSettings::with_effort(Effort::Fast);
        st.nest = nest;
        solved(inst, &st)
    };
    let (nested, plain) = (1..=8u64)
        .map(|seed| {
            let inst = instance(seed);
            (solved(&inst, true), solved(&inst, false))
        })
        .find(|(n, p)| n.start == StartKind::Identity && p.start == StartKind::Identity)
        .expect("a seed where the Θ = I start wins");
    assert_eq!(
        nested.evaluation.sum_rate_bps_hz.to_bits(),
        plain.evaluation.sum_rate_bps_hz.to_bits()
    );
    assert!(
        nested.socp_solves < plain.socp_solves,
        "{} SOCPs nested, {} alone",
        nested.socp_solves,
        plain.socp_solves
    );
}

/// A start's solve counts are phase one's and its trace rows': the count beyond the rows
/// is the same for 1, 2 and 3 AO iterations (phase one does not depend on them), while the
/// rows' grow with the iterations (fast effort, either Stage-1 engine).
#[test]
fn a_starts_solve_counts_are_phase_one_and_its_rows() {
    use bdris_system::stage1::Stage1Engine;
    let inst = instance(1);
    for engine in [Stage1Engine::Socp, Stage1Engine::Sdr] {
        let mut beyond = Vec::new();
        let mut rows = Vec::new();
        for max_outer in 1..=3 {
            let mut st = AoSettings::with_effort(Effort::Fast);
            st.stage1.engine = engine;
            st.max_outer = max_outer;
            let s = solved(&inst, &st);
            let sdp: usize = s.trace.iter().map(|r| r.sdp_solves).sum();
            let socp: usize = s.trace.iter().map(|r| r.socp_solves).sum();
            beyond.push((
                s.sdp_solves as i64 - sdp as i64,
                s.socp_solves as i64 - socp as i64,
            ));
            rows.push(sdp + socp);
        }
        assert!(
            beyond
                .iter()
                .all(|&b| b == beyond[0] && b.0 >= 0 && b.1 >= 0),
            "{engine:?}: {beyond:?}"
        );
        assert!(
            rows[0] > 0 && rows[0] < rows[1] && rows[1] < rows[2],
            "{engine:?}: {rows:?}"
        );
    }
}

/// Algorithm 1 stops at the first iteration whose gain is at most `rel_tol` max(|R|, 1)
/// (R the sum-rate after it), or after `max_outer`: on each instance (fast effort) every
/// iteration but the last gained more, and the last gained at most that or was the
/// last allowed; at least one solve stopped on the tolerance.
#[test]
fn algorithm_1_stops_on_its_relative_gain() {
    let mut on_tolerance = 0;
    for seed in 1..=4 {
        let st = AoSettings::with_effort(Effort::Fast);
        let s = solved(&instance(seed), &st);
        let stop = |r: f64| st.rel_tol * r.abs().max(1.0);
        let rows = &s.trace;
        let last = rows.len() - 1;
        for i in 1..rows.len() {
            let (r, gain) = (
                rows[i].sum_rate_bps_hz,
                rows[i].sum_rate_bps_hz - rows[i - 1].sum_rate_bps_hz,
            );
            if i < last {
                assert!(
                    gain > stop(r),
                    "seed {seed}: iteration {i} gained {gain:e}, went on"
                );
            } else if gain <= stop(r) {
                on_tolerance += 1;
            } else {
                assert_eq!(
                    rows[i].iteration, st.max_outer,
                    "seed {seed}: stopped early"
                );
            }
        }
    }
    assert!(on_tolerance > 0);
}

/// A Stage-1 call whose expansion point has a zero stream goes to the SDR engine, which
/// can switch it on (SCA on the vectors keeps a zero stream zero): from Θ = I's start
/// with its common stream zeroed, the first AO iteration solves SDPs and the design
/// ends with a common stream (fast effort).
#[test]
fn a_zero_stream_goes_to_the_sdr_engine_which_switches_it_on() {
    let inst = instance(1);
    let l = inst.l();
    let mut d = initial_design(&inst, CMat::identity(l, l));
    d.v0.fill(C64::new(0.0, 0.0));
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.initial = Some(d);
    let s = solved(&inst, &st);
    assert!(s.trace[1].sdp_solves > 0, "{:?}", s.trace[1]);
    assert!(s.design.v0.norm() > 0.0);
}
