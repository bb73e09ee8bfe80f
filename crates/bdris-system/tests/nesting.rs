//! Nesting of the architectures: single-connected ⊂ group-connected ⊂ fully connected, so
//! at the default effort (which starts the larger architectures from the single-connected
//! design too) every instance must give proposed ≥ b1 and group:5 ≥ b1 — by
//! construction, not on average. 50 seeds spanning P_max = 20–40 dBm.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::{AoSettings, Outcome, StartKind};

/// Relative tolerance of the comparisons: the nested solve of b1 is b1's own solve to the
/// bit, so the only slack needed is none; 1e-9 guards the sum of floating-point rates.
const TOL: f64 = 1e-9;

#[test]
fn fully_and_group_connected_are_never_below_single_connected() {
    let mut group_below_full = Vec::new();
    for seed in 1..=50u64 {
        let p = 20.0 + 5.0 * (seed % 5) as f64;
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", &format!("{p}")).unwrap();
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let mut st = AoSettings::default();
        st.seed = seed;
        let rate = |scheme| match solve_scheme(&inst, scheme, &st).unwrap() {
            Outcome::Solved(s) => {
                assert!(
                    s.evaluation.feasible,
                    "seed {seed} {scheme:?}: infeasible design"
                );
                (s.evaluation.sum_rate_bps_hz, s.start)
            }
            Outcome::Infeasible(why) => panic!("seed {seed} {scheme:?}: {}", why.message),
        };
        let (b1, b1_start) = rate(Scheme::B1);
        let (g5, _) = rate(Scheme::Group(5));
        let (full, full_start) = rate(Scheme::Proposed);
        assert_eq!(
            b1_start,
            StartKind::Identity,
            "b1 has nothing smaller to start from"
        );
        assert!(
            g5 >= b1 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: group:5 {g5} < b1 {b1} although it starts from b1's design"
        );
        assert!(
            full >= b1 * (1.0 - TOL),
            "seed {seed}, P = {p} dBm: proposed {full} < b1 {b1} (won from {full_start})"
        );
        if full < g5 * (1.0 - TOL) {
            group_below_full.push((seed, full, g5));
        }
    }
    // proposed does not start from the group-connected design (it would cost another
    // nested solve), so proposed ≥ group:5 is not by construction; on these 50 seeds it
    // fails on the ones listed, which docs/quality.md reports.
    eprintln!("proposed < group:5 on {group_below_full:?}");
    assert!(group_below_full.len() <= 5, "{group_below_full:?}");
}
