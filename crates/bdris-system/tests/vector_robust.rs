//! The design robust to the vector error the paper states (‖Δh_m‖ ≤ δ_m, S-procedure
//! Stage 1 and per-term worst cases): no outage under sampled vector errors, where the
//! paper's covariance-robust design has; and at ϱ = 0 the two are the same design.

use bdris_channel::{ErrorModel, Preset, ScenarioConfig};
use bdris_system::robustness::verify;
use bdris_system::{AoSettings, Effort, Instance, Outcome, Solved, solve};
use rayon::prelude::*;

fn instance(seed: u64, rho: f64, model: ErrorModel) -> Instance {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = rho;
    cfg.design.error_model = model;
    cfg.validate().unwrap().realize(seed, 0).instance
}

fn solved(inst: &Instance, seed: u64) -> Option<Solved> {
    // The fast effort (one start): the S-procedure Stage 1 costs ~10× the covariance
    // one, and robustness does not depend on the start.
    let mut st = AoSettings::with_effort(Effort::Fast);
    st.seed = seed;
    match solve(inst, &st).unwrap() {
        Outcome::Solved(s) => Some(*s),
        Outcome::Infeasible(_) => None,
    }
}

#[test]
fn vector_robust_designs_have_no_outage_under_vector_errors() {
    let rho = 0.05;
    let rows: Vec<(u64, f64, f64, f64, f64)> = (1..=20u64)
        .into_par_iter()
        .map(|seed| {
            let vec_inst = instance(seed, rho, ErrorModel::Vector);
            let cov_inst = instance(seed, rho, ErrorModel::Covariance);
            let v = solved(&vec_inst, seed).expect("the default preset is feasible at ϱ = 0.05");
            let c = solved(&cov_inst, seed).expect("the default preset is feasible at ϱ = 0.05");
            assert!(v.evaluation.feasible, "seed {seed}");
            // Sampled on the covariance instance: the sampler reads only ϱ and the
            // channel; the design's own split is taken from `designed_for`.
            let rv = verify(
                &cov_inst,
                &vec_inst,
                &v.design,
                ErrorModel::Vector,
                1000,
                seed,
            )
            .unwrap();
            let rc = verify(
                &cov_inst,
                &cov_inst,
                &c.design,
                ErrorModel::Vector,
                1000,
                seed,
            )
            .unwrap();
            // The worst case is attained to within the sampler's adversarial draws: no
            // sampled error gives a lower sum-rate than the design's worst case.
            assert!(
                rv.sum_rate_min >= v.evaluation.sum_rate_bps_hz * (1.0 - 1e-9),
                "seed {seed}: sampled {} below the worst case {}",
                rv.sum_rate_min,
                v.evaluation.sum_rate_bps_hz
            );
            (
                seed,
                rv.qos_outage,
                rv.eh_outage,
                rc.qos_outage,
                rc.eh_outage,
            )
        })
        .collect();
    let mut covariance_outage = 0;
    for (seed, vq, ve, cq, ce) in &rows {
        // QoS outage includes failing to decode the common stream (robustness.rs).
        assert_eq!(
            (*vq, *ve),
            (0.0, 0.0),
            "seed {seed}: the vector-robust design is in outage"
        );
        if cq + ce > 0.0 {
            covariance_outage += 1;
        }
    }
    // The paper's design is not robust to the error it states: outage on most seeds
    // (seen on all 20, with 80–90 % of draws in EH outage).
    assert!(
        covariance_outage >= 15,
        "covariance design in outage on {covariance_outage} of 20 seeds"
    );
}

#[test]
fn at_zero_error_both_models_give_the_same_design() {
    for seed in 1..=3u64 {
        let a = solved(&instance(seed, 0.0, ErrorModel::Covariance), seed).unwrap();
        let b = solved(&instance(seed, 0.0, ErrorModel::Vector), seed).unwrap();
        assert_eq!(a.design, b.design, "seed {seed}");
        assert_eq!(a.evaluation.sum_rate_bps_hz, b.evaluation.sum_rate_bps_hz);
    }
}

#[test]
fn the_vector_worst_case_is_below_the_covariance_one_for_the_same_design() {
    // s_vec = (r − e)² ≤ r² − e² = s_cov when r ≥ e, and q_vec = (r + e)² ≥ q_cov: for a
    // design whose useful powers clear their error terms, every worst-case rate under the
    // vector model is at most the covariance one.
    for seed in 1..=4u64 {
        let cov = instance(seed, 0.02, ErrorModel::Covariance);
        let vec = instance(seed, 0.02, ErrorModel::Vector);
        let d = solved(&cov, seed).unwrap().design;
        let ec = bdris_system::evaluate(&cov, &d).unwrap();
        let ev = bdris_system::evaluate(&vec, &d).unwrap();
        for (u, (a, b)) in ec.users.iter().zip(&ev.users).enumerate() {
            assert!(b.r_common <= a.r_common, "seed {seed} user {u}");
            assert!(b.r_private <= a.r_private + 1e-15, "seed {seed} user {u}");
            assert!(
                b.eh_rf_w <= a.eh_rf_w * (1.0 + 1e-15),
                "seed {seed} user {u}"
            );
        }
    }
}
