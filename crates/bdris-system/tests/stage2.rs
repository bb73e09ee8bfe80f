//! Stage 2's closed form against a Clarabel solve of (P5).
//!
//! With precoders and Θ fixed, each user's rates increase with its own β_m (for s_m > 0),
//! so (P5) is: maximize any positively weighted sum of β subject to the EH constraints
//! (1 − β_m) S_m ≥ Ψ_m and 0 ≤ β_m ≤ 1, an LP whose solution must equal the closed form.
//! A grid search on the sum-rate itself confirms no feasible β does better.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_convex::{Affine, Model, SolverSettings};
use bdris_system::ao::initial_design;
use bdris_system::eval::{effective_channels, user_terms};
use bdris_system::stage2::optimal_beta;
use bdris_system::{CVec, evaluate};

#[test]
fn closed_form_matches_a_convex_solve_and_a_grid() {
    for seed in 1..=5u64 {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        // A threshold that binds hard enough to move β away from 1.
        cfg.eh.threshold_dbm = -156.0;
        let inst = cfg.validate().unwrap().realize(seed, 0).instance;
        let cx = &bdris_system::Context::new(&inst).unwrap();
        let d0 = initial_design(&inst, nalgebra::DMatrix::identity(inst.l(), inst.l()));
        let streams: Vec<&CVec> = std::iter::once(&d0.v0).chain(d0.v.iter()).collect();
        let h = effective_channels(&inst, &d0.theta);
        let beta = optimal_beta(cx, &h, &streams).unwrap();
        // Convex solve, with data in units of Ψ.
        let mut m = Model::new();
        let b: Vec<_> = (0..inst.m()).map(|_| m.nonneg()).collect();
        let mut obj = Affine::zero();
        for (u, hu) in h.iter().enumerate() {
            let t = user_terms(
                hu,
                &streams,
                inst.params().csi_error_ratio,
                inst.params().worst_case_model(),
            );
            let s_in = (t.s.iter().sum::<f64>() + inst.params().noise_w) / cx.psi();
            m.constrain_le(b[u], 1.0).unwrap();
            m.constrain_ge((Affine::constant(1.0) - b[u]) * s_in, 1.0)
                .unwrap();
            obj = obj + Affine::term(b[u], 1.0 + u as f64);
        }
        m.maximize(obj).unwrap();
        let sol = m.solve(&SolverSettings::default()).unwrap();
        for u in 0..inst.m() {
            assert!(
                (sol.value(b[u]) - beta[u]).abs() < 1e-7,
                "seed {seed} user {u}: {} vs {}",
                sol.value(b[u]),
                beta[u]
            );
            assert!(beta[u] < 1.0 && beta[u] > 0.0);
        }
        // Grid: lowering any β_m lowers the sum-rate; raising it breaks EH.
        let mut d = d0.clone();
        d.beta = beta.clone();
        let best = evaluate(&inst, &d).unwrap();
        assert!(best.checks.eh);
        for u in 0..inst.m() {
            for f in [0.9, 0.99, 0.999] {
                let mut e = d.clone();
                e.beta[u] *= f;
                assert!(evaluate(&inst, &e).unwrap().sum_rate_bps_hz <= best.sum_rate_bps_hz);
            }
            let mut e = d.clone();
            e.beta[u] = (e.beta[u] + 1e-4).min(1.0);
            assert!(!evaluate(&inst, &e).unwrap().checks.eh);
        }
    }
}
