//! Nesting of the architectures: single-connected ⊂ group-connected ⊂ fully connected, so
//! at the default effort every instance must give proposed ≥ group:5 ≥ b1 when each
//! starts from the design of the architecture below it (`AoSettings::nest_design`, what a
//! figure run passes), and proposed ≥ b1 when it solves Benchmark-1 itself — by
//! construction, not on average. 50 seeds spanning P_max = 20–40 dBm.

use bdris_channel::{Instance, Preset, ScenarioConfig};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::{AoSettings, Design, Outcome, StartKind};

/// Relative tolerance of the comparisons: a nested start is the smaller architecture's
/// design to the bit and every AO stage accepts only a design that is not worse, so the
/// only slack needed is none; 1e-9 guards the sum of floating-point rates.
const TOL: f64 = 1e-9;

fn instance(seed: u64) -> (Instance, f64) {
    let p = 20.0 + 5.0 * (seed % 5) as f64;
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.set("p_max_dbm", &format!("{p}")).unwrap();
    (cfg.validate().unwrap().realize(seed, 0).instance, p)
}

fn solved(inst: &Instance, scheme: Scheme, st: &AoSettings, seed: u64) -> (f64, StartKind, Design) {
    match solve_scheme(inst, scheme, st).unwrap().outcome {
        Outcome::Solved(s) => {
            assert!(
                s.evaluation.feasible,
                "seed {seed} {scheme:?}: infeasible design"
            );
            (s.evaluation.sum_rate_bps_hz, s.start, s.design)
        }
        Outcome::Infeasible(why) => panic!("seed {seed} {scheme:?}: {}", why.message),
    }
}

#[test]
fn proposed_over_group_over_single_connected_on_every_instance() {
    for seed in 1..=50u64 {
        let (inst, p) = instance(seed);
        let mut st = AoSettings::default();
        st.seed = seed;
        let (b1, b1_start, b1_design) = solved(&inst, Scheme::B1, &st, seed);
        assert!(
            !matches!(
                b1_start,
                StartKind::SingleConnected | StartKind::SmallerArchitecture
            ),
            "b1 has nothing smaller to start from (won from {b1_start})"
        );
        st.nest_design = Some(b1_design);
        let (g5, _, g5_design) = solved(&inst, Scheme::Group(5), &st, seed);
        assert!(
            g5 >= b1 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: group:5 {g5} < b1 {b1} although it starts from b1's design"
        );
        st.nest_design = Some(g5_design);
        let (full, full_start, _) = solved(&inst, Scheme::Proposed, &st, seed);
        assert!(
            full >= g5 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: proposed {full} < group:5 {g5} although it starts \
             from group:5's design (won from {full_start})"
        );
    }
}

#[test]
fn proposed_solves_its_own_benchmark_one_and_stays_above_it() {
    for seed in 1..=10u64 {
        let (inst, p) = instance(seed);
        let mut st = AoSettings::default();
        st.seed = seed;
        let (b1, ..) = solved(&inst, Scheme::B1, &st, seed);
        let (full, full_start, _) = solved(&inst, Scheme::Proposed, &st, seed);
        assert!(
            full >= b1 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: proposed {full} < b1 {b1} (won from {full_start})"
        );
    }
}

#[test]
fn a_nest_design_off_the_manifold_is_ignored() {
    // A full-connected design offered to a group-connected solve is not a point of its
    // manifold: the solve must fall back to solving Benchmark-1, not start from it.
    let (inst, _) = instance(3);
    let mut st = AoSettings::default();
    st.seed = 3;
    let (_, _, full_design) = solved(&inst, Scheme::Proposed, &st, 3);
    st.nest_design = Some(full_design);
    let mut fresh = st.clone();
    fresh.nest_design = None;
    let (with, _, _) = solved(&inst, Scheme::Group(5), &st, 3);
    let (without, _, _) = solved(&inst, Scheme::Group(5), &fresh, 3);
    assert_eq!(with.to_bits(), without.to_bits());
}

/// The strongest-user start can only keep or improve a design: run after the starts (the
/// thorough effort on a single-connected surface, which has no design below to tell the
/// regime), its result replaces theirs only when higher, so the design is at least both
/// the one without it and Algorithm 1 from that start alone (the same run, to the bit).
/// Seeds 1–8 at 20 dBm, where most designs serve one user and the start runs.
#[test]
fn the_strongest_user_start_only_keeps_or_improves() {
    use bdris_system::starts::strongest_user_start;
    use bdris_system::{Architecture, Effort};
    let mut ran = 0;
    for seed in 1..=8u64 {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", "20").unwrap();
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut st = AoSettings::with_effort(Effort::Thorough);
        st.seed = seed;
        st.architecture = Architecture::SingleConnected;
        let Outcome::Solved(with) = bdris_system::solve(&inst, &st).unwrap() else {
            continue;
        };
        let mut off = st.clone();
        off.strongest_user = false;
        let mut alone = off.clone();
        alone.starts = 1;
        alone.initial = Some(strongest_user_start(&inst, Architecture::SingleConnected).unwrap());
        let rate = |s: &AoSettings| match bdris_system::solve(&inst, s).unwrap() {
            Outcome::Solved(x) => x.evaluation.sum_rate_bps_hz,
            Outcome::Infeasible(_) => f64::NEG_INFINITY,
        };
        let (w, b, a) = (with.evaluation.sum_rate_bps_hz, rate(&off), rate(&alone));
        assert!(
            w >= b * (1.0 - TOL),
            "seed {seed}: {w} < {b} without the start"
        );
        if with
            .starts
            .iter()
            .any(|r| r.kind == StartKind::StrongestUser)
        {
            ran += 1;
            assert!(w >= a, "seed {seed}: {w} < {a} from the start alone");
        }
    }
    assert!(ran >= 4, "the start ran on {ran} of 8 seeds only");
}

/// The reciprocal surfaces (Θ = Θᵀ) nest the same way: single-connected ⊂
/// group-reciprocal:5 ⊂ reciprocal ⊂ fully connected, each from the design below, on
/// every instance; its designs are symmetric to
/// the bit, unitary to rounding and feasible. 12 seeds over 20–40 dBm.
#[test]
fn reciprocal_sits_between_single_and_fully_connected() {
    for seed in 1..=12u64 {
        let (inst, p) = instance(seed);
        let mut st = AoSettings::default();
        st.seed = seed;
        let (b1, _, b1_design) = solved(&inst, Scheme::B1, &st, seed);
        st.nest_design = Some(b1_design);
        let (grec, _, grec_design) = solved(&inst, Scheme::GroupReciprocal(5), &st, seed);
        assert!(
            grec >= b1 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: group-reciprocal:5 {grec} < b1 {b1}"
        );
        assert_eq!(
            grec_design.theta,
            grec_design.theta.transpose(),
            "seed {seed}"
        );
        st.nest_design = Some(grec_design);
        let (rec, _, rec_design) = solved(&inst, Scheme::Reciprocal, &st, seed);
        assert!(
            rec >= grec * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: reciprocal {rec} < group-reciprocal:5 {grec} although it starts from its design"
        );
        assert_eq!(
            rec_design.theta,
            rec_design.theta.transpose(),
            "seed {seed}"
        );
        assert!(bdris_system::eval::unitarity_error(&rec_design.theta) <= 1e-12);
        st.nest_design = Some(rec_design);
        let (full, _, _) = solved(&inst, Scheme::Proposed, &st, seed);
        assert!(
            full >= rec * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: proposed {full} < reciprocal {rec} although it starts from its design"
        );
    }
}

/// The graph families nest by their graphs: single-connected ⊂ forest:5 ⊂ tree ⊂ band:2
/// ⊂ reciprocal, each from the design below, never losing; Θ stays symmetric to the bit
/// (the Cayley map of a symmetric susceptance matrix, made so). 4 seeds over 20–35 dBm.
#[test]
fn graph_families_nest_by_their_graphs() {
    for seed in 1..=4u64 {
        let (inst, p) = instance(seed);
        let mut st = AoSettings::default();
        st.seed = seed;
        let (mut below, _, mut design) = solved(&inst, Scheme::B1, &st, seed);
        for scheme in [
            Scheme::Forest(5),
            Scheme::Tree,
            Scheme::Band(2),
            Scheme::Reciprocal,
        ] {
            st.nest_design = Some(design);
            let (rate, _, d) = solved(&inst, scheme, &st, seed);
            assert!(
                rate >= below * (1.0 - TOL),
                "seed {seed}, P = {p} dBm: {scheme:?} {rate} < {below} although it starts from the design below"
            );
            assert_eq!(d.theta, d.theta.transpose(), "seed {seed} {scheme:?}");
            (below, design) = (rate, d);
        }
    }
}

/// Where the graph can carry the reciprocal design's action on the channels the users see
/// (2LD − 2D² + D admittances, D = min(K, M) = 3: the band of half-width 5 and 5 stems),
/// the graph's design starts from its exact copy and has at least the reciprocal design's
/// rate (the reciprocal solve inside is the reciprocal scheme's own, from the same
/// Benchmark-1 design). A narrower band cannot: its solve also starts from the copy,
/// which there is only a start. 4 seeds over 20–35 dBm.
#[test]
fn a_graph_that_carries_the_reciprocal_design_reaches_its_rate() {
    for seed in 1..=4u64 {
        let (inst, p) = instance(seed);
        let mut st = AoSettings::default();
        st.seed = seed;
        let (rec, _, _) = solved(&inst, Scheme::Reciprocal, &st, seed);
        for scheme in [Scheme::Band(5), Scheme::Stem(5)] {
            let (rate, kind, d) = solved(&inst, scheme, &st, seed);
            assert!(
                rate >= rec * (1.0 - TOL),
                "seed {seed}, P = {p} dBm: {scheme:?} {rate} < reciprocal {rec}"
            );
            assert_eq!(kind, StartKind::MappedReciprocal, "seed {seed} {scheme:?}");
            assert_eq!(d.theta, d.theta.transpose(), "seed {seed} {scheme:?}");
        }
        let Outcome::Solved(narrow) = solve_scheme(&inst, Scheme::Band(4), &st).unwrap().outcome
        else {
            panic!("seed {seed}: band:4 infeasible");
        };
        let kinds: Vec<StartKind> = narrow.starts.iter().map(|r| r.kind).collect();
        assert!(
            kinds.contains(&StartKind::MappedReciprocal),
            "seed {seed}: {kinds:?}"
        );
        assert!(
            kinds.contains(&StartKind::SingleConnected),
            "seed {seed}: {kinds:?}"
        );
    }
}
