//! Returned designs satisfy every constraint with non-negative slack, not only within the
//! evaluator's 1e-6 tolerance, so an independent evaluator with a tighter (relative)
//! tolerance accepts them too (issue: a Benchmark-2 design short by 3e-6 relative).

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::{AoSettings, Effort, Outcome};

/// Round-off of a difference of O(1) rates (R_min − R^p + R^p): a few ulps.
const ROUNDOFF: f64 = 1e-12;

#[test]
fn returned_designs_have_non_negative_slacks() {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    for seed in 1..=6u64 {
        let inst = s.realize(seed, 0).instance;
        for scheme in [
            Scheme::Proposed,
            Scheme::B1,
            Scheme::B2,
            Scheme::B3,
            Scheme::B4,
            Scheme::NoRis,
            Scheme::Sdma,
        ] {
            let mut st = AoSettings::with_effort(Effort::Fast);
            st.seed = seed;
            let Outcome::Solved(x) = solve_scheme(&inst, scheme, &st).unwrap().outcome else {
                continue;
            };
            let ev = &x.evaluation;
            let what = format!("seed {seed} {}", scheme.name());
            if scheme == Scheme::Sdma {
                // Exactly no common stream (a 1e-11 remainder of the relaxation carried a
                // common rate an evaluator with a relative tolerance rejected).
                assert!(
                    x.design.v0.iter().all(|z| z.norm() == 0.0),
                    "{what}: v0 = {}",
                    x.design.v0
                );
            }
            assert!(ev.feasible, "{what}");
            assert!(
                ev.split_margin_bps_hz >= 0.0,
                "{what}: margin {:e}",
                ev.split_margin_bps_hz
            );
            let p = inst.params();
            for (u, q) in ev.slack.qos.iter().enumerate() {
                assert!(
                    *q >= -ROUNDOFF * p.r_min_bps_hz.max(1.0),
                    "{what}: QoS of user {u} short by {q:e}"
                );
            }
            for (u, c) in ev.slack.common_rate.iter().enumerate() {
                assert!(
                    *c >= -ROUNDOFF,
                    "{what}: common rate of user {u} short by {c:e}"
                );
            }
            for (u, e) in ev.slack.eh_rel.iter().enumerate() {
                assert!(
                    *e >= -ROUNDOFF,
                    "{what}: EH of user {u} short by {e:e} relative"
                );
            }
            assert!(ev.slack.power_w >= -ROUNDOFF * p.p_max_w, "{what}: power");
        }
    }
}
