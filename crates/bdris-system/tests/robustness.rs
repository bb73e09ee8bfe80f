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

/// Outage under vector errors recounted independently of `robustness.rs`: the test draws
/// its own errors uniformly in each ball ‖Δh_m‖ ≤ δ_m (Gaussian direction, radius
/// U^(1/2K)), computes the true received powers (h_m + Δh_m)ᴴ v_i itself and applies the
/// outage definitions of docs/model.md. The non-robust design (made for ϱ = 0) is checked
/// at a small and a large ϱ: `verify` must agree with the recount within the binomial
/// error of two independent estimates, and outage must grow with ϱ.
#[test]
fn vector_outage_recounted_independently_grows_with_the_error() {
    use bdris_system::robustness::{ErrorModel, verify};
    use bdris_system::schemes::Scheme;
    let n = 2000;
    let mut recounts = Vec::new();
    for rho in [0.005, 0.1] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.csi_error_ratio = rho;
        let inst = cfg.validate().unwrap().realize(3, 0).instance;
        let nominal = Scheme::NonRobust.design_instance(&inst).unwrap();
        let Outcome::Solved(s) = solve(&nominal, &AoSettings::default()).unwrap() else {
            panic!("seed 3 is feasible at ϱ = 0")
        };
        let d = &s.design;
        let ev0 = evaluate(&nominal, d).unwrap();
        let shares: Vec<f64> = ev0.users.iter().map(|u| u.common_rate).collect();
        let total: f64 = shares.iter().sum();
        let p = *inst.params();
        let psi = bdris_system::eh::psi(&p.eh).unwrap();
        let h = effective_channels(&inst, &d.theta);
        let streams = d.streams();
        let k = inst.k();
        let mut r = StreamRng::new(77, 1);
        let (mut qos_out, mut eh_out) = (0usize, 0usize);
        for _ in 0..n {
            let (mut qos_ok, mut eh_ok, mut decodes) = (true, true, true);
            let mut users = Vec::new();
            for (u, hu) in h.iter().enumerate() {
                let delta = (rho * hu.norm_squared()).sqrt();
                let dir = CVec::from_fn(k, |_, _| r.complex_normal());
                let radius = delta * r.uniform().powf(1.0 / (2.0 * k as f64));
                let ht = hu + dir.clone() * C64::from(radius / dir.norm());
                let pw: Vec<f64> = streams.iter().map(|v| ht.dotc(v).norm_sqr()).collect();
                let b = d.beta[u];
                let nb = b * p.noise_w + p.noise_dec_w;
                let interf: f64 = pw[1..].iter().sum();
                let rate = |s: f64, i: f64| (1.0 + b * s / (b * i + nb)).log2();
                let ro = rate(pw[0], interf);
                let rp = rate(pw[u + 1], interf - pw[u + 1]);
                decodes &= ro >= total - 1e-6;
                users.push(rp);
                eh_ok &= (1.0 - b) * (pw.iter().sum::<f64>() + p.noise_w) >= psi * (1.0 - 1e-6);
            }
            for (rp, c) in users.iter().zip(&shares) {
                qos_ok &= decodes && c + rp >= p.r_min_bps_hz - 1e-6;
            }
            qos_out += usize::from(!qos_ok);
            eh_out += usize::from(!eh_ok);
        }
        let (q, e) = (qos_out as f64 / n as f64, eh_out as f64 / n as f64);
        let rep = verify(&inst, &nominal, d, ErrorModel::Vector, n, 5).unwrap();
        // Two independent estimates of one probability: 5 standard errors of their
        // difference, plus two draws of slack.
        let tol = |x: f64| 5.0 * (2.0 * x * (1.0 - x) / n as f64).sqrt() + 2.0 / n as f64;
        assert!(
            (rep.qos_outage - q).abs() <= tol(q),
            "ϱ {rho}: QoS verify {} vs recount {q}",
            rep.qos_outage
        );
        assert!(
            (rep.eh_outage - e).abs() <= tol(e),
            "ϱ {rho}: EH verify {} vs recount {e}",
            rep.eh_outage
        );
        recounts.push((q, e));
    }
    let ((q0, e0), (q1, e1)) = (recounts[0], recounts[1]);
    assert!(q1 + e1 > q0 + e0, "outage must grow with ϱ: {recounts:?}");
    assert!(
        e1 > 0.0,
        "a design made for perfect CSI misses EH under 10 % errors"
    );
}

/// The evaluator's worst-case terms against true ones (issue #18: `lemma_1` ran no
/// evaluator code). δ_m² = ϱ‖h_m‖² is computed here from h_m = f_m + Gᴴ Θ h_{r,m}. At
/// ΔH_m = −δ_m² I every useful power is at its worst, so the true incoming RF power
/// equals the evaluator's (to 1e-12); no sampled ‖ΔH_m‖₂ ≤ δ_m² gives less power or a
/// lower common or private rate. An evaluator that understated δ fails the second check,
/// one that overstated it the first.
#[test]
fn evaluator_worst_case_is_attained_and_never_beaten() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = 0.05;
    let inst = cfg.validate().unwrap().realize(4, 0).instance;
    let Outcome::Solved(s) =
        solve(&inst, &AoSettings::with_effort(bdris_system::Effort::Fast)).unwrap()
    else {
        panic!("seed 4 is feasible at ϱ = 0.05")
    };
    let d = &s.design;
    let ev = evaluate(&inst, d).unwrap();
    let k = inst.k();
    let delta2: Vec<f64> = inst
        .h_r()
        .iter()
        .zip(inst.f())
        .map(|(hr, f)| {
            let h = f + inst.g().adjoint() * (&d.theta * hr);
            0.05 * h.norm_squared()
        })
        .collect();
    let at = |dh: &[CMat]| rates_with_covariance_error(&inst, d, dh).unwrap();
    let worst: Vec<CMat> = delta2
        .iter()
        .map(|&x| CMat::identity(k, k) * C64::new(-x, 0.0))
        .collect();
    // Equality needs every stream's power at ΔH = −δ²I to be a physical (≥ 0) power:
    // the true-rate model clamps a negative one at 0, the worst case does not.
    let streams = d.stream_refs();
    let mut exact = 0;
    for (u, (t, e)) in at(&worst).iter().zip(&ev.users).enumerate() {
        let h = inst.f()[u].clone() + inst.g().adjoint() * (&d.theta * &inst.h_r()[u]);
        let all_physical = streams
            .iter()
            .all(|v| h.dotc(v).norm_sqr() >= delta2[u] * v.norm_squared());
        assert!(t.rf_in_w >= e.rf_in_w * (1.0 - 1e-12), "user {u}");
        if all_physical {
            exact += 1;
            assert!(
                (t.rf_in_w - e.rf_in_w).abs() <= 1e-12 * e.rf_in_w,
                "user {u}: incoming power at ΔH = −δ²I {} vs worst case {}",
                t.rf_in_w,
                e.rf_in_w
            );
        }
    }
    assert!(exact >= 1, "no user exercises the equality");
    let mut r = StreamRng::new(8, 0);
    for _ in 0..300 {
        let dh: Vec<CMat> = delta2
            .iter()
            .map(|&x| sample_hermitian_bounded(&mut r, k, x))
            .collect();
        for (u, (t, e)) in at(&dh).iter().zip(&ev.users).enumerate() {
            assert!(
                t.rf_in_w >= e.rf_in_w * (1.0 - 1e-12),
                "user {u}: power below the worst case"
            );
            assert!(
                t.r_common >= e.r_common - 1e-12,
                "user {u}: common rate below the worst case"
            );
            assert!(
                t.r_private >= e.r_private - 1e-12,
                "user {u}: private rate below the worst case"
            );
        }
    }
}
