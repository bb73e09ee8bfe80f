//! Benchmarks and baselines on 20 seeds of the default preset, and the robustness claim.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::evaluate;
use bdris_system::robustness::{ErrorModel, verify};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::{AoSettings, Outcome, solve};

const SEEDS: u64 = 20;

fn mean_sum_rate(scheme: Scheme) -> (f64, usize) {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let (mut sum, mut feasible) = (0.0, 0);
    for seed in 1..=SEEDS {
        let inst = s.realize(seed, 0).instance;
        let mut st = AoSettings::default();
        st.seed = seed;
        st.max_outer = 8;
        if let Outcome::Solved(x) = solve_scheme(&inst, scheme, &st).unwrap().outcome {
            if scheme != Scheme::NonRobust && scheme != Scheme::NoRis {
                // Every scheme's solution passes the same evaluator.
                let ev = evaluate(&inst, &x.design).unwrap();
                assert!(ev.feasible, "{scheme:?} seed {seed}: {:?}", ev.checks);
            }
            if x.evaluation.feasible {
                sum += x.evaluation.sum_rate_bps_hz;
                feasible += 1;
            }
        }
    }
    (sum / SEEDS as f64, feasible)
}

#[test]
fn schemes_are_ordered_as_the_paper_claims() {
    let (prop, fp) = mean_sum_rate(Scheme::Proposed);
    let (b1, f1) = mean_sum_rate(Scheme::B1);
    let (b2, f2) = mean_sum_rate(Scheme::B2);
    let (b3, f3) = mean_sum_rate(Scheme::B3);
    let (b4, f4) = mean_sum_rate(Scheme::B4);
    let (no_ris, fn_) = mean_sum_rate(Scheme::NoRis);
    let (group, fg) = mean_sum_rate(Scheme::Group(5));
    let (sdma, fs) = mean_sum_rate(Scheme::Sdma);
    let all = SEEDS as usize;
    // The default preset is feasible: every scheme finds a design on every seed (the
    // random ones by redrawing, docs/schemes.md), so no mean hides a missing design.
    for (name, f) in [
        ("proposed", fp),
        ("b1", f1),
        ("b2", f2),
        ("b3", f3),
        ("b4", f4),
        ("no-ris", fn_),
        ("group:5", fg),
        ("sdma", fs),
    ] {
        assert_eq!(f, all, "{name}: feasible on {f} of {all} seeds");
    }
    assert!(prop >= b1, "proposed {prop} vs B1 {b1}");
    // The benchmarks in the paper's order: each randomizes one more block.
    assert!(
        prop >= b2 && b2 >= b3 && b3 >= b4,
        "proposed {prop}, B2 {b2}, B3 {b3}, B4 {b4}"
    );
    assert!(prop >= no_ris, "proposed {prop} vs no RIS {no_ris}");
    // The paper's point: rate splitting beats SDMA (its feasible set contains SDMA's).
    assert!(prop >= sdma, "RSMA {prop} vs SDMA {sdma}");
    // Group-connected lies between single- and fully-connected (on average, within the
    // AO's local-optimum noise of 1 %; per instance group ≥ b1 by construction,
    // tests/nesting.rs).
    assert!(
        group >= b1 && group <= prop * 1.01,
        "B1 {b1} ≤ group {group} ≤ proposed {prop}"
    );
}

#[test]
fn robust_design_has_no_covariance_outage_and_non_robust_has_some() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = 0.05;
    let s = cfg.validate().unwrap();
    let mut non_robust_outage = false;
    for seed in 1..=SEEDS {
        let inst = s.realize(seed, 0).instance;
        let Outcome::Solved(r) = solve(&inst, &AoSettings::default()).unwrap() else {
            panic!("seed {seed} infeasible at ϱ = 0.05");
        };
        let rep = verify(&inst, &inst, &r.design, ErrorModel::Covariance, 1000, seed).unwrap();
        assert_eq!(
            rep.qos_outage, 0.0,
            "seed {seed}: QoS outage under covariance errors"
        );
        assert_eq!(
            rep.eh_outage, 0.0,
            "seed {seed}: EH outage under covariance errors"
        );
        assert!(rep.sum_rate_min >= rep.worst_case_sum_rate * (1.0 - 1e-9));
        if seed <= 5 {
            let nominal = Scheme::NonRobust.design_instance(&inst).unwrap();
            assert_eq!(nominal.params().csi_error_ratio, 0.0);
            assert_eq!(nominal.g(), inst.g(), "only ϱ differs");
            if let Outcome::Solved(nr) = solve(&nominal, &AoSettings::default()).unwrap() {
                let rep = verify(
                    &inst,
                    &nominal,
                    &nr.design,
                    ErrorModel::Covariance,
                    1000,
                    seed,
                )
                .unwrap();
                non_robust_outage |= rep.qos_outage > 0.0 || rep.eh_outage > 0.0;
            }
        }
    }
    assert!(
        non_robust_outage,
        "the non-robust design never failed at ϱ = 0.05"
    );
}

#[test]
fn vector_error_outage_is_measured_and_reproducible() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let Outcome::Solved(r) = solve(&inst, &AoSettings::default()).unwrap() else {
        panic!()
    };
    let a = verify(&inst, &inst, &r.design, ErrorModel::Vector, 500, 7).unwrap();
    let b = verify(&inst, &inst, &r.design, ErrorModel::Vector, 500, 7).unwrap();
    assert_eq!(a.qos_outage, b.qos_outage);
    assert_eq!(a.sum_rate_mean, b.sum_rate_mean);
    assert!((0.0..=1.0).contains(&a.eh_outage) && a.draws == 500);
}

#[test]
fn scheme_names_round_trip() {
    for s in [
        "proposed",
        "b1",
        "b2",
        "b3",
        "b4",
        "no-ris",
        "sdma",
        "non-robust",
        "group:5",
        "reciprocal",
        "group-reciprocal:4",
        "tree",
        "forest:3",
        "band:5",
        "stem:2",
    ] {
        assert_eq!(s.parse::<Scheme>().unwrap().name(), s);
    }
    assert!("group:x".parse::<Scheme>().is_err());
    // A size that does not parse is an error naming what it is.
    for (s, what) in [
        ("group-reciprocal:x", "group size `x`"),
        ("forest:-1", "group size `-1`"),
        ("band:", "band width ``"),
        ("stem:2.5", "stem count `2.5`"),
    ] {
        let e = s.parse::<Scheme>().unwrap_err().to_string();
        assert!(e.contains(what), "{s}: {e}");
    }
    assert!(
        "b5".parse::<Scheme>()
            .unwrap_err()
            .to_string()
            .contains("unknown")
    );
}

/// Each scheme's architecture (what Algorithm 1 designs), its surface (what its Θ is) and
/// its circuit complexity: the surface schemes on their own architecture; the benchmarks
/// and baselines that keep the paper's Θ on the fully-connected surface, with no
/// architecture of their own; no surface without a RIS (0 impedances).
#[test]
fn schemes_map_to_their_architectures_and_surfaces() {
    use bdris_system::Architecture as A;
    let l = 8;
    for (scheme, arch, impedances) in [
        (Scheme::Proposed, A::FullyConnected, l * l),
        (Scheme::B1, A::SingleConnected, l),
        (Scheme::Group(4), A::GroupConnected(4), l * 4),
        (Scheme::Reciprocal, A::Reciprocal, l * (l + 1) / 2),
        (Scheme::GroupReciprocal(4), A::GroupReciprocal(4), 2 * 10),
        (Scheme::Tree, A::Tree, 2 * l - 1),
        (Scheme::Forest(4), A::Forest(4), 2 * 7),
        (Scheme::Band(2), A::Band(2), l + (l - 1) + (l - 2)),
        (Scheme::Stem(1), A::Stem(1), l + (l - 1)),
    ] {
        assert_eq!(scheme.architecture(), Some(arch), "{scheme}");
        assert_eq!(scheme.surface(), Some(arch), "{scheme}");
        assert_eq!(scheme.tunable_impedances(l), impedances, "{scheme}");
    }
    for scheme in [
        Scheme::B2,
        Scheme::B3,
        Scheme::B4,
        Scheme::Sdma,
        Scheme::NonRobust,
    ] {
        assert_eq!(scheme.architecture(), None, "{scheme}");
        assert_eq!(scheme.surface(), Some(A::FullyConnected), "{scheme}");
        assert_eq!(scheme.tunable_impedances(l), l * l, "{scheme}");
    }
    assert_eq!(Scheme::NoRis.architecture(), None);
    assert_eq!(Scheme::NoRis.surface(), None);
    assert_eq!(Scheme::NoRis.tunable_impedances(l), 0);
}

/// The instance a scheme's design is evaluated on: the input itself, except without a
/// RIS, where the surface's channels h_r are zero (the same G, direct links and
/// parameters).
#[test]
fn no_ris_is_evaluated_without_the_surface() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let same = Scheme::Proposed.evaluation_instance(&inst).unwrap();
    assert_eq!(same.h_r(), inst.h_r());
    let direct = Scheme::NoRis.evaluation_instance(&inst).unwrap();
    assert!(inst.h_r().iter().all(|h| h.norm() > 0.0));
    assert!(direct.h_r().iter().all(|h| h.norm() == 0.0));
    assert_eq!((direct.g(), direct.f()), (inst.g(), inst.f()));
    assert_eq!(direct.params(), inst.params());
}

/// The random schemes draw from the solver's seed, one stream per seed: Benchmark-4 (every
/// part random) gives three different designs for seeds 0, 1 and 2 (a seed map that is
/// not one to one, such as an `|` or `&` with a constant instead of `^`, merges some of
/// them), and the same design again for the same seed.
#[test]
fn random_schemes_draw_a_stream_per_seed() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let theta = |seed: u64| {
        let mut st = AoSettings::default();
        st.seed = seed;
        match solve_scheme(&inst, Scheme::B4, &st).unwrap().outcome {
            Outcome::Solved(s) => s.design.theta,
            Outcome::Infeasible(i) => panic!("seed {seed}: {}", i.message),
        }
    };
    let (a, b, c) = (theta(0), theta(1), theta(2));
    assert!(a != b && b != c && a != c);
    assert_eq!(theta(1), b);
}

/// Benchmark-3 optimizes Θ only, from a random β and random precoders redrawn until the
/// draw is feasible with Θ = I: the draw is its start (not a rescue start, whose
/// precoders would not be random), and its design keeps the draw's β and precoders, which
/// are feasible with Θ = I.
#[test]
fn benchmark_3_keeps_a_feasible_random_draw() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(2, 0)
        .instance;
    let Outcome::Solved(s) = solve_scheme(&inst, Scheme::B3, &AoSettings::default())
        .unwrap()
        .outcome
    else {
        panic!("Benchmark-3 infeasible on the default preset");
    };
    assert_eq!(s.start, bdris_system::StartKind::Given);
    let mut start = s.design.clone();
    start.theta = nalgebra::DMatrix::identity(inst.l(), inst.l());
    assert!(evaluate(&inst, &start).unwrap().feasible);
    assert!(s.evaluation.sum_rate_bps_hz >= evaluate(&inst, &start).unwrap().sum_rate_bps_hz);
}
