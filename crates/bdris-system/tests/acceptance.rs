//! The acceptance rule of every AO stage (`eval::accept_if_not_worse`): a candidate
//! replaces the current design only if it passes every check and is not worse; a refused
//! candidate leaves the design and its evaluation as they were, bit for bit.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::eval::accept_if_not_worse;
use bdris_system::starts::initial_design;
use bdris_system::{AoSettings, CMat, Effort, Outcome, evaluate, solve};

/// A candidate that passes every check but is below the current sum-rate by 1e-9 (relative)
/// is refused, and nothing changes; the same candidate against the current sum-rate it
/// truly has is accepted. The current evaluation is the candidate's own with its sum-rate
/// raised, so the sum-rate is the only condition that differs.
#[test]
fn a_candidate_worse_by_1e_9_relative_is_refused_and_nothing_changes() {
    for seed in [1, 3] {
        let inst = ScenarioConfig::preset(Preset::Default)
            .validate()
            .unwrap()
            .realize(seed, 0)
            .instance;
        let Outcome::Solved(s) = solve(&inst, &AoSettings::with_effort(Effort::Fast)).unwrap()
        else {
            panic!("the default preset is feasible");
        };
        let cand = s.design.clone();
        let ev_cand = evaluate(&inst, &cand).unwrap();
        assert!(ev_cand.feasible);
        let current = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
        for (raise, accepted) in [(1e-9, false), (1e-7, false), (0.0, true)] {
            let mut ev = ev_cand.clone();
            ev.sum_rate_bps_hz *= 1.0 + raise;
            let want_rate = ev.sum_rate_bps_hz;
            let mut d = current.clone();
            let took = accept_if_not_worse(&inst, &mut d, &mut ev, cand.clone()).unwrap();
            assert_eq!(took, accepted, "seed {seed}, raised by {raise:e}");
            if accepted {
                assert!(d == cand);
                assert_eq!(
                    ev.sum_rate_bps_hz.to_bits(),
                    ev_cand.sum_rate_bps_hz.to_bits()
                );
            } else {
                assert!(d == current, "a refused candidate leaves the design");
                assert_eq!(ev.sum_rate_bps_hz.to_bits(), want_rate.to_bits());
            }
        }
    }
}
