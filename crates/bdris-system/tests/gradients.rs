//! Finite-difference checks of the Stage-3 gradient (both β forms, every architecture),
//! including δ_m²'s dependence on Θ and a QoS deficit that activates the split term.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_manifold::{BlockDiagonalUnitary, ComplexCircle, Manifold, Unitary, check_gradient};
use bdris_system::stage3::{BetaMode, ThetaCost};
use bdris_system::{C64, CVec, eh};
use rand::SeedableRng;

#[test]
fn stage3_gradient_passes_finite_differences() {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = 0.05;
    // A QoS target above some users' private rates, so deficits enter the cost.
    cfg.r_min_mbps = 1.0;
    let s = cfg.validate().unwrap();
    let inst = s.realize(3, 0).instance;
    let psi = eh::psi(&inst.params().eh).unwrap();
    let k = inst.k();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // Precoders: the common stream along the sum of direct channels, privates along f_m.
    let mut streams = vec![inst.f().iter().fold(CVec::zeros(k), |acc, f| acc + f)];
    streams.extend(inst.f().iter().cloned());
    let tot: f64 = streams.iter().map(|v| v.norm_squared()).sum();
    for v in &mut streams {
        *v *= C64::new((inst.params().p_max_w / tot).sqrt(), 0.0);
    }
    let beta = vec![0.5; inst.m()];
    // The QoS target must exceed some private rate so the deficit terms are exercised.
    let d = bdris_system::Design {
        v0: streams[0].clone(),
        v: streams[1..].to_vec(),
        beta: beta.clone(),
        theta: nalgebra::DMatrix::identity(inst.l(), inst.l()),
    };
    let ev = bdris_system::evaluate(&inst, &d).unwrap();
    assert!(
        ev.users
            .iter()
            .any(|u| u.r_private < inst.params().r_min_bps_hz)
    );
    let l = inst.l();
    let manifolds: Vec<Box<dyn Manifold>> = vec![
        Box::new(Unitary::new(l)),
        Box::new(ComplexCircle::new(l)),
        Box::new(BlockDiagonalUnitary::uniform(l, 5).unwrap()),
    ];
    for mode in [BetaMode::Implicit, BetaMode::Fixed] {
        for m in &manifolds {
            let mut cost = ThetaCost::new(&inst, &streams, &beta, psi, mode);
            // A large barrier weight and a wide soft-min make every term visible.
            cost.mu = 0.1;
            cost.tau = 0.5;
            // A large slack offset keeps the barrier finite at a random (possibly
            // infeasible) Θ without changing its derivatives.
            cost.eps = 100.0;
            let x = m.random_point(&mut rng);
            let chk = check_gradient(m.as_ref(), &mut cost, &x, &mut rng);
            assert!(
                chk.passed,
                "{mode:?}: slope {} (tangency {})",
                chk.slope, chk.tangency_error
            );
        }
    }
}

/// A private stream orthogonal to its user's channel has worst-case useful power
/// −δ²‖v‖² < 0: the evaluator calls the design infeasible, and the Stage-3 cost is +∞
/// there, so the line search never steps into such a Θ.
#[test]
fn stage3_cost_is_infinite_where_a_useful_power_is_negative() {
    let s = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let inst = s.realize(4, 0).instance;
    let psi = eh::psi(&inst.params().eh).unwrap();
    let theta = nalgebra::DMatrix::identity(inst.l(), inst.l());
    let h = bdris_system::eval::effective_channels(&inst, &theta);
    let k = inst.k();
    let scale = C64::new((inst.params().p_max_w / (inst.m() + 1) as f64).sqrt(), 0.0);
    let unit = |v: CVec| v.normalize() * scale;
    // v₁ ⟂ h₁: a Gram–Schmidt step on a fixed vector.
    let e = CVec::from_fn(k, |i, _| C64::new(1.0 + i as f64, 0.5));
    let v1 = &e - &h[0] * (h[0].dotc(&e) / h[0].norm_squared());
    assert!(h[0].dotc(&v1).norm() <= 1e-12 * h[0].norm() * v1.norm());
    let mut streams = vec![unit(h.iter().fold(CVec::zeros(k), |a, x| a + x)), unit(v1)];
    streams.extend(h[1..].iter().map(|x| unit(x.clone())));
    let beta = vec![0.5; inst.m()];
    let d = bdris_system::Design {
        v0: streams[0].clone(),
        v: streams[1..].to_vec(),
        beta: beta.clone(),
        theta: theta.clone(),
    };
    let ev = bdris_system::evaluate(&inst, &d).unwrap();
    assert!(ev.users[0].neg_private_signal && !ev.checks.signal_terms_nonneg && !ev.feasible);
    for mode in [BetaMode::Implicit, BetaMode::Fixed] {
        let mut cost = ThetaCost::new(&inst, &streams, &beta, psi, mode);
        cost.eps = 100.0; // every barrier finite: only the signal rule can make J infinite
        assert_eq!(
            bdris_manifold::Problem::cost(&mut cost, &theta),
            f64::INFINITY
        );
    }
}
