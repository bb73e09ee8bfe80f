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

/// A candidate off the manifold is refused even when its sum-rate is higher: Θ scaled by
/// 1 + 1e-7 (a unitarity error of about 2e-7 √L, above `ACCEPT_UNITARITY_TOL`) gains a
/// little reflected power, so only its distance from U(L) can refuse it, and the design
/// stays as it was.
#[test]
fn a_better_candidate_off_the_manifold_is_refused() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let Outcome::Solved(s) = solve(&inst, &AoSettings::with_effort(Effort::Fast)).unwrap() else {
        panic!("the default preset is feasible");
    };
    let mut cand = s.design.clone();
    cand.theta *= bdris_system::C64::new(1.0 + 1e-7, 0.0);
    let ev_cand = evaluate(&inst, &cand).unwrap();
    let mut ev = s.evaluation.clone();
    assert!(ev_cand.sum_rate_bps_hz >= ev.sum_rate_bps_hz);
    assert!(ev_cand.slack.unitarity_err_fro > bdris_system::eval::ACCEPT_UNITARITY_TOL);
    let mut d = s.design.clone();
    assert!(!accept_if_not_worse(&inst, &mut d, &mut ev, cand).unwrap());
    assert!(d == s.design);
}

/// Without a common stream the private rates alone carry the QoS targets, with a relative
/// margin of `NO_COMMON_QOS_MARGIN` (1e-9): R_min (1 + 2e-9) passes, R_min (1 + 0.5e-9)
/// does not; with a common stream the split margin decides and this check passes.
#[test]
fn without_a_common_stream_private_rates_need_the_margin() {
    use bdris_system::eval::private_qos_margin_ok;
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(1, 0)
        .instance;
    let r_min = inst.params().r_min_bps_hz;
    assert!(r_min > 0.0);
    let mut d = initial_design(&inst, CMat::identity(inst.l(), inst.l()));
    let low = vec![r_min * (1.0 + 0.5e-9); inst.m()];
    let high = vec![r_min * (1.0 + 2e-9); inst.m()];
    assert!(
        private_qos_margin_ok(&inst, &d, &low),
        "a common stream decides nothing here"
    );
    d.v0.fill(bdris_system::C64::new(0.0, 0.0));
    assert!(!private_qos_margin_ok(&inst, &d, &low));
    assert!(private_qos_margin_ok(&inst, &d, &high));
}
