//! Lemma 1 and the worst-case rates against sampled errors.

use bdris_channel::csi::sample_hermitian_bounded;
use bdris_channel::rng::StreamRng;
use bdris_channel::{C64, CMat, CVec, Preset, ScenarioConfig};
use bdris_system::eval::{effective_channels, evaluate};
use bdris_system::robustness::rates_with_covariance_error;
use bdris_system::{AoSettings, Outcome, solve};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// For rank-one PSD Y and Hermitian Z with ‖Z‖₂ ≤ δ²: tr(YZ) ≤ δ² tr(Y), with
    /// equality at Z = δ² I.
    #[test]
    fn lemma_1(n in 1usize..6, delta2 in 0.0f64..2.0, seed in 0u64..10_000) {
        let mut r = StreamRng::new(seed, 0);
        let y = CVec::from_fn(n, |_, _| r.complex_normal());
        let yy = &y * y.adjoint();
        let z = sample_hermitian_bounded(&mut r, n, delta2);
        let lhs = (&yy * &z).trace().re;
        let bound = delta2 * yy.trace().re;
        prop_assert!(lhs <= bound * (1.0 + 1e-12) + 1e-15);
        let at_id = (&yy * (CMat::identity(n, n) * C64::new(delta2, 0.0))).trace().re;
        prop_assert!((at_id - bound).abs() <= 1e-12 * (1.0 + bound));
    }
}

/// A robust design's worst-case rates and EH are never above the true ones under any
/// sampled covariance error ‖ΔH_m‖₂ ≤ δ_m², nor at the extreme points ±δ_m² I.
#[test]
fn worst_case_is_below_every_sampled_covariance_error() {
    let inst = ScenarioConfig::preset(Preset::Default)
        .validate()
        .unwrap()
        .realize(2, 0)
        .instance;
    let Outcome::Solved(s) = solve(&inst, &AoSettings::default()).unwrap() else {
        panic!("default preset seed 2 is feasible");
    };
    let ev = evaluate(&inst, &s.design).unwrap();
    let h = effective_channels(&inst, &s.design.theta);
    let k = inst.k();
    let rho = inst.params().csi_error_ratio;
    let mut r = StreamRng::new(9, 0);
    for draw in 0..300 {
        let dh: Vec<CMat> = h
            .iter()
            .map(|hu| {
                let d2 = rho * hu.norm_squared();
                match draw {
                    0 => CMat::identity(k, k) * C64::new(d2, 0.0),
                    1 => CMat::identity(k, k) * C64::new(-d2, 0.0),
                    _ => sample_hermitian_bounded(&mut r, k, d2),
                }
            })
            .collect();
        let tr = rates_with_covariance_error(&inst, &s.design, &dh).unwrap();
        for (u, (t, w)) in tr.iter().zip(&ev.users).enumerate() {
            // Relative 1e-12: the two computations differ only by roundoff.
            assert!(
                t.r_common >= w.r_common * (1.0 - 1e-12),
                "draw {draw} user {u}: common"
            );
            assert!(
                t.r_private >= w.r_private * (1.0 - 1e-12),
                "draw {draw} user {u}: private"
            );
            assert!(
                t.rf_in_w >= w.rf_in_w * (1.0 - 1e-12),
                "draw {draw} user {u}: EH"
            );
        }
    }
}
