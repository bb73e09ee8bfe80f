//! Algorithm 1 on fixed seeds of the `default` preset: feasibility re-checked by the
//! evaluator, monotone traces, known answers, clean infeasibility, bad inputs.

use bdris_channel::{Instance, Preset, ScenarioConfig};
use bdris_system::stage1::Stage1Engine;
use bdris_system::stage3::BetaMode;
use bdris_system::{AoSettings, Architecture, Constraint, Outcome, Solved, solve};
use bdris_system::{Design, evaluate};

fn default_instance(seed: u64) -> Instance {
    ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(seed, 0)
        .instance
}

fn solved(inst: &Instance, s: &AoSettings) -> Box<Solved> {
    match solve(inst, s).unwrap() {
        Outcome::Solved(x) => x,
        Outcome::Infeasible(i) => panic!("unexpectedly infeasible: {}", i.message),
    }
}

#[test]
fn solutions_are_feasible_and_the_trace_is_monotone() {
    for seed in 1..=4 {
        let inst = default_instance(seed);
        for (arch, mode) in [
            (Architecture::FullyConnected, BetaMode::Implicit),
            (Architecture::FullyConnected, BetaMode::Fixed),
            (Architecture::SingleConnected, BetaMode::Implicit),
            (Architecture::GroupConnected(5), BetaMode::Implicit),
        ] {
            let mut st = AoSettings::default();
            st.architecture = arch;
            st.stage3.beta_mode = mode;
            let s = solved(&inst, &st);
            // Re-evaluated from the design alone.
            let ev = evaluate(&inst, &s.design).unwrap();
            assert!(ev.feasible, "seed {seed} {arch:?}: {:?}", ev.checks);
            assert!(ev.slack.unitarity_err_fro <= 1e-9);
            assert!(ev.slack.power_w >= -1e-9 * inst.params().p_max_w);
            assert_eq!(ev.sum_rate_bps_hz, s.evaluation.sum_rate_bps_hz);
            for w in s.trace.windows(2) {
                assert!(
                    w[1].sum_rate_bps_hz >= w[0].sum_rate_bps_hz,
                    "seed {seed}: trace decreased"
                );
            }
            assert!(s.trace.len() >= 2 && s.sdp_solves + s.socp_solves > 0);
            // The architecture is respected: off-block entries are zero.
            if let Architecture::GroupConnected(g) = arch {
                for i in 0..inst.l() {
                    for j in 0..inst.l() {
                        if i / g != j / g {
                            assert_eq!(s.design.theta[(i, j)].norm(), 0.0);
                        }
                    }
                }
            }
        }
    }
}

/// K = 1, M = 1, ϱ = 0, EH off: the sum-rate is log2(1 + P (|f| + ‖g‖ ‖h_r‖)² / (σ² + σ_d²)).
#[test]
fn single_user_known_answer() {
    for seed in [1u64, 2, 3] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.bs_antennas = 1;
        cfg.users = 1;
        cfg.csi_error_ratio = 0.0;
        cfg.eh.enabled = false;
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let p = inst.params();
        let g = inst.g().column(0).into_owned();
        let gain = (inst.f()[0].norm() + g.norm() * inst.h_r()[0].norm()).powi(2);
        let expected = (1.0 + p.p_max_w * gain / (p.noise_w + p.noise_dec_w)).log2();
        let s = solved(&inst, &AoSettings::default());
        let got = s.evaluation.sum_rate_bps_hz;
        // The AO reaches the closed form to ~1e-12 relative (it passes at 1e-11 here);
        // 1e-10 leaves room for another platform's round-off. (It was 1e-4, which a
        // solver stuck 0.01 % below the optimum would have passed.)
        assert!(
            (got - expected).abs() <= 1e-10 * expected,
            "seed {seed}: {got} vs {expected}"
        );
    }
}

#[test]
fn paper_preset_is_reported_infeasible_with_numbers() {
    let inst = ScenarioConfig::preset(Preset::Paper)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    match solve(&inst, &AoSettings::default()).unwrap() {
        Outcome::Infeasible(i) => {
            assert_eq!(i.constraint, Constraint::Eh);
            assert!(i.proven);
            assert!(i.required > 2e-3 && i.reachable < 1e-6, "{i:?}");
            assert!(
                i.message.contains("dBm") && i.message.contains("user"),
                "{}",
                i.message
            );
        }
        Outcome::Solved(_) => panic!("the paper's EH target cannot be met"),
    }
}

#[test]
fn qos_beyond_the_single_user_bound_is_proven_infeasible() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.r_min_mbps = 1000.0;
    let inst = cfg.validate().unwrap().realize(1, 0).instance;
    match solve(&inst, &AoSettings::default()).unwrap() {
        Outcome::Infeasible(i) => {
            assert_eq!(i.constraint, Constraint::Qos);
            assert!(i.proven && i.reachable < i.required, "{i:?}");
        }
        Outcome::Solved(_) => panic!("1000 bit/s/Hz per user"),
    }
}

#[test]
fn unreachable_qos_is_infeasible_not_a_crash() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.r_min_mbps = 50.0;
    let inst = cfg.validate().unwrap().realize(1, 0).instance;
    match solve(&inst, &AoSettings::default()).unwrap() {
        Outcome::Infeasible(i) => {
            assert_eq!(i.constraint, Constraint::Qos);
            assert!(i.message.starts_with("QoS"), "{}", i.message);
        }
        Outcome::Solved(s) => panic!("50 bit/s/Hz per user met? {}", s.evaluation.sum_rate_bps_hz),
    }
}

/// Mean over 20 seeds: more power and more elements give more sum-rate.
#[test]
fn sum_rate_grows_with_power_and_elements() {
    let mean = |f: &dyn Fn(&mut ScenarioConfig)| {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        f(&mut cfg);
        let s = cfg.validate().unwrap();
        let mut st = AoSettings::default();
        st.max_outer = 5;
        (1..=20)
            .map(
                |seed| match solve(&s.realize(seed, 0).instance, &st).unwrap() {
                    Outcome::Solved(x) => x.evaluation.sum_rate_bps_hz,
                    Outcome::Infeasible(_) => 0.0,
                },
            )
            .sum::<f64>()
            / 20.0
    };
    let p20 = mean(&|c| c.p_max_dbm = 20.0);
    let p30 = mean(&|c| c.p_max_dbm = 30.0);
    let l10 = mean(&|c| c.ris_elements = 10);
    assert!(p30 > p20, "P: {p20} → {p30}");
    assert!(p30 > l10, "L: {l10} (L = 10) vs {p30} (L = 30)");
}

#[test]
fn reaches_the_cross_check_solutions_within_five_percent() {
    // The cross-check vectors of the workspace's tests/data (a missing file fails).
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    for n in [201, 202, 203] {
        let inst = Instance::load(dir.join(format!("instance-{n}.json"))).unwrap();
        let theirs = Design::load(dir.join(format!("solution-{n}.json")), &inst).unwrap();
        let reference = evaluate(&inst, &theirs).unwrap().sum_rate_bps_hz;
        let ours = solved(&inst, &AoSettings::default())
            .evaluation
            .sum_rate_bps_hz;
        // The reference is a good local solution, not an optimum: ours is above it on two
        // of the three instances and 4.4 % below on 201 (docs/model.md).
        assert!(
            ours >= 0.95 * reference,
            "instance {n}: {ours} vs reference {reference}"
        );
    }
}

/// Where EH binds hard (instance 204 of tests/data: the paper's harvester and ϑ = −28 dBm,
/// so Ψ = 2.2e-3 W, at 47 dBm): the default solve is feasible, every user harvests
/// exactly Ψ (1e-9 relative: Stage 2 lowers β until EH binds), and the sum-rate is the
/// file's design's (bdris's own, 30.88 bit/s/Hz) within 5 %; the vector-error design is
/// feasible too. In solver units Ψ is 1e8 there, and the EH phase one failed in Clarabel
/// under vector errors until its rows were taken relative to Ψ.
#[test]
fn solves_the_instance_where_eh_binds() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    let inst = Instance::load(dir.join("instance-204.json")).unwrap();
    let file = Design::load(dir.join("solution-204.json"), &inst).unwrap();
    let reference = evaluate(&inst, &file).unwrap().sum_rate_bps_hz;
    let s = solved(&inst, &AoSettings::default());
    assert!(s.evaluation.feasible);
    for (m, u) in s.evaluation.users.iter().enumerate() {
        assert!(
            (u.eh_rf_w - u.psi_w).abs() <= 1e-9 * u.psi_w && u.beta < 1.0,
            "user {m}: harvests {} W for Ψ = {} W (β = {})",
            u.eh_rf_w,
            u.psi_w,
            u.beta
        );
    }
    let ours = s.evaluation.sum_rate_bps_hz;
    assert!(ours >= 0.95 * reference, "{ours} vs {reference}");
    // Under vector errors too (the EH phase one's S-procedure rows relative to Ψ as well:
    // on the raw ones Clarabel made no progress).
    let mut p = *inst.params();
    p.set("design.error_model", "vector").unwrap();
    let vector = solved(&inst.with_params(p).unwrap(), &AoSettings::default());
    assert!(vector.evaluation.feasible);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let inst = default_instance(1);
    let mut st = AoSettings::default();
    st.architecture = Architecture::GroupConnected(7);
    assert!(solve(&inst, &st).is_err());
    let d =
        bdris_system::ao::initial_design(&inst, nalgebra::DMatrix::identity(inst.l(), inst.l()));
    let mut bad = d.clone();
    bad.v.pop();
    assert!(
        evaluate(&inst, &bad)
            .unwrap_err()
            .to_string()
            .starts_with("v:")
    );
    let mut bad = d.clone();
    bad.beta[0] = f64::NAN;
    assert!(
        evaluate(&inst, &bad)
            .unwrap_err()
            .to_string()
            .contains("beta[0]")
    );
    let mut p = *inst.params();
    p.p_max_w = 0.0;
    assert!(inst.with_params(p).is_err());
    let mut p = *inst.params();
    p.eh.threshold_w = p.eh.c_max_w;
    assert!(
        inst.with_params(p)
            .unwrap_err()
            .to_string()
            .contains("threshold")
    );
}

/// An EH target that the initial precoders miss but a beamformed start meets: the
/// EH phase one must find it; a target beyond the necessary condition is proven
/// infeasible.
#[test]
fn eh_phase_one_finds_a_start() {
    // ϑ = −150 dBm: on some seeds the initial precoders miss a user's EH target even
    // with β → 0 (Stage 2 has no β), so only the EH phase one can give a start.
    let (mut rescued, mut solved_one) = (0, false);
    for seed in 1..=6 {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.eh.threshold_dbm = -150.0;
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let d0 = bdris_system::ao::initial_design(
            &inst,
            nalgebra::DMatrix::identity(inst.l(), inst.l()),
        );
        let h = bdris_system::eval::effective_channels(&inst, &d0.theta);
        let cx = &bdris_system::Context::new(&inst).unwrap();
        let needs_phase_one =
            bdris_system::stage2::optimal_beta(cx, &h, &d0.stream_refs()).is_err();
        match solve(&inst, &AoSettings::default()).unwrap() {
            Outcome::Solved(s) => {
                assert!(evaluate(&inst, &s.design).unwrap().feasible);
                solved_one = true;
                rescued += usize::from(needs_phase_one);
            }
            Outcome::Infeasible(i) => {
                assert_eq!(i.constraint, Constraint::Eh, "{}", i.message);
            }
        }
    }
    assert!(solved_one, "no seed solved at ϑ = −150 dBm");
    assert!(
        rescued >= 1,
        "no seed needed and passed the EH phase one: the test exercises nothing"
    );
}

/// The unproven path: every user alone could reach R_min = 3 bit/s/Hz (the necessary
/// condition passes), but the search finds no design meeting all four at once: the
/// outcome is a QoS infeasibility marked not proven, with its numbers.
#[test]
fn qos_targets_missed_by_the_search_are_not_claimed_proven() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.r_min_mbps = 3.0;
    let inst = cfg.validate().unwrap().realize(1, 0).instance;
    let cx = &bdris_system::Context::new(&inst).unwrap();
    assert!(bdris_system::feasibility::necessary_conditions(cx).is_ok());
    let st = AoSettings::with_effort(bdris_system::Effort::Fast);
    match solve(&inst, &st).unwrap() {
        Outcome::Infeasible(i) => {
            assert_eq!(i.constraint, Constraint::Qos, "{}", i.message);
            assert!(!i.proven, "a search failure is not a proof: {}", i.message);
            assert!(
                i.required == inst.params().r_min_bps_hz && i.reachable < i.required,
                "{i:?}"
            );
        }
        Outcome::Solved(s) => panic!(
            "3 bit/s/Hz for all four met? {}",
            s.evaluation.sum_rate_bps_hz
        ),
    }
}

/// Several starts run in parallel; the design is the same to the bit with one thread or
/// two, and, every start run to the end, no worse than the single start Θ = I (which is
/// one of them, with the same randomization). Screened starts promise less: at least
/// every start's value after the screening.
#[test]
fn parallel_starts_are_deterministic_and_no_worse() {
    let inst = default_instance(5);
    let mut st = AoSettings::default();
    st.starts = 3;
    st.max_outer = 4;
    st.screen_iterations = None;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| solved(&inst, &st))
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.design, two.design);
    assert_eq!(
        one.evaluation.sum_rate_bps_hz.to_bits(),
        two.evaluation.sum_rate_bps_hz.to_bits()
    );
    let mut single = st.clone();
    single.starts = 1;
    let base = solved(&inst, &single);
    assert!(one.evaluation.sum_rate_bps_hz >= base.evaluation.sum_rate_bps_hz);
}

/// Verdicts at extreme scales are computed in floating point that holds (issue #13,
/// class 3): e^{cd} overflowing (c = 7.1e14, d = 1e-12) gave Ψ = ∞ and a "proven"
/// EH infeasibility, and at 135 dBm β* = 1 − Ψ/S rounded to 1 left the harvester nothing
/// and was reported as a QoS shortfall of a negative amount. Both instances are feasible.
#[test]
fn extreme_scales_give_no_false_infeasibility() {
    for sets in [
        vec![("eh.c", "7.1e14"), ("eh.d_w", "1e-12")],
        vec![("p_max_dbm", "135")],
    ] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        for (k, v) in &sets {
            cfg.set(k, v).unwrap();
        }
        let inst = cfg.validate().unwrap().realize(1, 0).instance;
        let mut st = AoSettings::with_effort(bdris_system::Effort::Fast);
        st.max_outer = 3;
        match solve(&inst, &st).unwrap() {
            Outcome::Solved(s) => assert!(s.evaluation.feasible, "{sets:?}"),
            Outcome::Infeasible(i) => panic!("{sets:?}: {}", i.message),
        }
    }
}

/// Every start of a solve is reported with where it ended: at the default effort the
/// Θ = I start and the nested single-connected one, exactly one continued past the
/// screening, the design's sum-rate the best of them; at the thorough effort five
/// starts (Θ = I, three random, the nested one), all run to the end.
#[test]
fn the_starts_are_reported_with_their_sum_rates() {
    use bdris_system::{AoSettings, Effort, Outcome, StartKind, solve};
    let inst = bdris_channel::ScenarioConfig::preset(bdris_channel::Preset::Default)
        .validate()
        .unwrap()
        .realize(2, 0)
        .instance;
    for (effort, n, all_continued) in [(Effort::Default, 2, false), (Effort::Thorough, 5, true)] {
        let mut st = AoSettings::with_effort(effort);
        st.seed = 2;
        let Outcome::Solved(s) = solve(&inst, &st).unwrap() else {
            panic!("seed 2 is feasible")
        };
        assert_eq!(s.starts.len(), n, "{effort:?}: {:?}", s.starts);
        assert_eq!(s.starts[0].kind, bdris_system::StartKind::Identity);
        assert!(
            s.starts
                .iter()
                .any(|r| r.kind == StartKind::SingleConnected)
        );
        let continued = s.starts.iter().filter(|r| r.continued).count();
        assert_eq!(continued, if all_continued { n } else { 1 }, "{effort:?}");
        let best = s
            .starts
            .iter()
            .filter_map(|r| r.sum_rate_bps_hz)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(best, s.evaluation.sum_rate_bps_hz, "{effort:?}");
        let lowest = s
            .starts
            .iter()
            .filter_map(|r| r.sum_rate_bps_hz)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(s.start_spread(), best - lowest);
        let stats = s.stats();
        assert_eq!(stats.starts_run, n);
        assert_eq!(stats.starts[0].kind, bdris_system::StartKind::Identity);
    }
}

/// A start whose phase one finds no feasible precoders for its Θ does not make the
/// instance infeasible: on seeds 31 and 51 of the default preset at 20 dBm the
/// single-connected solve finds none from Θ = I, and other Θ (the channel-aligned one,
/// then seeded random ones: `AoSettings::rescue_starts`) are feasible. Without the
/// rescue the outcome is an unproven infeasibility.
#[test]
fn a_start_without_a_feasible_point_is_rescued_by_other_theta() {
    for seed in [31, 51] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", "20").unwrap();
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut st = AoSettings::default();
        st.seed = seed;
        st.architecture = Architecture::SingleConnected;
        st.rescue_starts = 0;
        match solve(&inst, &st).unwrap() {
            Outcome::Infeasible(why) => assert!(!why.proven, "seed {seed}: {}", why.message),
            Outcome::Solved(s) => panic!(
                "seed {seed}: Θ = I is feasible now ({}); the test needs another instance",
                s.evaluation.sum_rate_bps_hz
            ),
        }
        st.rescue_starts = 5;
        let s = solved(&inst, &st);
        assert!(s.evaluation.feasible, "seed {seed}");
        assert_eq!(s.starts[0].kind, bdris_system::StartKind::Identity);
        assert_eq!(s.starts[0].sum_rate_bps_hz, None, "seed {seed}");
        assert!(
            matches!(
                s.start,
                bdris_system::StartKind::Aligned | bdris_system::StartKind::Rescue(_)
            ),
            "seed {seed}: from {}",
            s.start
        );
        assert!(
            s.starts
                .iter()
                .any(|r| r.kind == s.start
                    && r.sum_rate_bps_hz == Some(s.evaluation.sum_rate_bps_hz))
        );
        // The solve counts are the rescue's (the infeasible starts report none; nothing
        // runs after without the strongest-user start), with either Stage-1 engine where
        // its rescue finds a feasible design.
        st.strongest_user = false;
        let engines: &[Stage1Engine] = match seed {
            31 => &[Stage1Engine::Socp, Stage1Engine::Sdr],
            _ => &[Stage1Engine::Socp],
        };
        for &engine in engines {
            st.stage1.engine = engine;
            let s = solved(&inst, &st);
            assert!(s.sdp_solves + s.socp_solves > 0, "seed {seed}, {engine:?}");
            assert_eq!(
                (s.sdp_solves_all_starts, s.socp_solves_all_starts),
                (s.sdp_solves, s.socp_solves),
                "seed {seed}, {engine:?}: from {}",
                s.start
            );
        }
    }
}

/// Scaling, not physics (issue #30, class 1): with EH off the problem depends on P_max
/// and the noise powers only through their ratios, so shifting all three by the same
/// number of dB must give the same design. Stage 1 works in units of κ = P_max/σ_d² and
/// every tolerance is relative, so only rounding differs between the runs, and the
/// sum-rates differ by how far each run is from the local optimum when it stops: within
/// the AO's stopping tolerance (1e-4 relative; 2e-4 allowed) at the default settings, and
/// within 1e-5 when Algorithm 1 is run to convergence (SCA and AO tolerances 1e-10,
/// Clarabel at 1e-9), where the residue (~2e-6) is SCA's slow approach to a flat optimum,
/// the same for a shift up or down. 0, +40, +80 and −40 dB.
#[test]
fn shifting_power_and_noise_together_leaves_the_design_unchanged() {
    for (converged, tol) in [(false, 2e-4), (true, 1e-5)] {
        let mut rates = Vec::new();
        for shift in [0.0, 40.0, 80.0, -40.0] {
            let mut cfg = ScenarioConfig::preset(Preset::Default);
            for (k, v) in [
                ("eh.enabled", "false".to_string()),
                ("p_max_dbm", format!("{}", 30.0 + shift)),
                ("noise_dbm", format!("{}", -80.0 + shift)),
                ("noise_dec_dbm", format!("{}", -80.0 + shift)),
            ] {
                cfg.set(k, &v).unwrap();
            }
            let inst = cfg.validate().unwrap().realize(1, 0).instance;
            let mut st = AoSettings::default();
            if converged {
                st.rel_tol = 1e-10;
                st.max_outer = 200;
                st.stage1.socp_sca.rel_tol = 1e-10;
                st.stage3.rel_tol = 1e-10;
                let sv = &mut st.stage1.socp_solver;
                (sv.tol_gap_abs, sv.tol_gap_rel, sv.tol_feas) = (1e-9, 1e-9, 1e-9);
            }
            rates.push((shift, solved(&inst, &st).evaluation.sum_rate_bps_hz));
        }
        let r0 = rates[0].1;
        for &(shift, r) in &rates {
            assert!(
                (r - r0).abs() <= tol * r0,
                "converged {converged}, {shift:+} dB: {r} against {r0} at 0 dB: {rates:?}"
            );
        }
    }
}

/// At a very high SNR a single solve continues from the same channel 20 dB lower
/// (`AoSettings::continuation`), so it is never below that solve, and it no longer ends in
/// the interference-limited optima its other starts fall into (115 dBm, seed 1: 14.3
/// bit/s/Hz without it, where the best design known has 39.2). Seeds 1–3 at 115 dBm.
#[test]
fn a_high_snr_solve_is_at_least_the_solve_twenty_db_below() {
    let at = |seed: u64, p: f64, continuation: bool| {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", &format!("{p}")).unwrap();
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut st = AoSettings::default();
        st.seed = seed;
        st.continuation = continuation;
        let s = solved(&inst, &st);
        (
            s.evaluation.sum_rate_bps_hz,
            s.start,
            bdris_system::ao::snr_bound(&inst),
        )
    };
    for seed in 1..=3 {
        let (high, start, snr) = at(seed, 115.0, true);
        let (below, _, _) = at(seed, 95.0, true);
        assert!(snr > bdris_system::ao::CONTINUATION_SNR);
        assert!(
            high >= below * (1.0 - 1e-9),
            "seed {seed}: {high} at 115 dBm < {below} at 95 dBm ({start})"
        );
        assert!(high > 35.0, "seed {seed}: {high} ({start})");
    }
    // Without it, seed 1 at 115 dBm ends far lower: the failure the continuation fixes.
    let (without, _, _) = at(1, 115.0, false);
    assert!(without < 20.0, "{without}");
    // At the default preset's 30 dBm the bound is far below the threshold: no change.
    let (_, _, snr) = at(1, 30.0, true);
    assert!(snr < 1e-2 * bdris_system::ao::CONTINUATION_SNR, "{snr}");
}
