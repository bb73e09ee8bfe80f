//! U(n) with Lie-algebra tangents against U(n) with ambient ones: the same gradient,
//! retraction and optimum in another representation.

mod common;
use bdris_manifold::*;
use common::*;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// X·(Lie gradient) is the ambient Riemannian gradient, the factored Lie gradient is
    /// the projected one, and both retractions give the same point (1e-12 relative).
    #[test]
    fn lie_coordinates_are_the_ambient_operations(n in 1usize..=24, r in 1usize..=4, t in 0.0f64..5.0, seed in 0u64..1000) {
        let (lie, amb) = (UnitaryLie::new(n), Unitary::new(n));
        let mut rng = rng(seed);
        let x = lie.random_point(&mut rng);
        let g = gaussian_matrix(&mut rng, n, n);
        let omega = lie.project(&x, &g);
        let xi = amb.project(&x, &g);
        let tol = 1e-12 * (1.0 + xi.norm());
        prop_assert!(lie.tangency_error(&x, &omega) <= tol);
        prop_assert!((lie.ambient_tangent(&x, &omega) - &xi).norm() <= tol);
        prop_assert!((lie.inner(&x, &omega, &omega) - amb.inner(&x, &xi, &xi)).abs() <= tol * xi.norm());
        let (a, b) = (gaussian_matrix(&mut rng, n, r), gaussian_matrix(&mut rng, n, r));
        let mut fact = CMat::zeros(n, n);
        lie.factored_rgrad_into(&x, &a, &b, &mut fact);
        let plain = lie.project(&x, &(&a * b.adjoint()));
        prop_assert!((&fact - &plain).norm() <= 1e-12 * (1.0 + plain.norm()));
        let y = lie.retract(&x, &omega, t);
        prop_assert!(lie.offmanifold(&y) <= 1e-12 * n as f64);
        prop_assert!((&y - amb.retract(&x, &xi, t)).norm() <= 1e-11 * n as f64);
        // Transport is the identity on Ω: the inner products need nothing else.
        let mut moved = CMat::zeros(n, n);
        lie.transport_into(&y, &omega, &mut moved);
        prop_assert_eq!(&moved, &omega);
    }
}

/// The single-user gradient passes the finite-difference check in Lie coordinates, and a
/// doubled gradient fails it.
#[test]
fn gradient_check_works_in_lie_coordinates() {
    let m = UnitaryLie::new(12);
    let mut rng = rng(3);
    let mut p = SingleUser::random(&mut rng, 12);
    let x = m.random_point(&mut rng);
    let chk = check_gradient(&m, &mut p, &x, &mut rng);
    assert!(chk.passed, "slope {}", chk.slope);
    p.grad_scale = 2.0;
    assert!(!check_gradient(&m, &mut p, &x, &mut rng).passed);
}

/// CG in Lie coordinates reaches the single-user bound (|f| + ‖g‖‖h‖)², a known answer,
/// from several random starts.
#[test]
fn lie_cg_reaches_the_single_user_bound() {
    for seed in 0..5 {
        let n = 8 + 6 * seed as usize;
        let m = UnitaryLie::new(n);
        let mut rng = rng(seed);
        let mut p = SingleUser::random(&mut rng, n);
        let x0 = m.random_point(&mut rng);
        let settings = Settings::default().grad_tol(1e-9).max_iters(2000);
        let report = ConjugateGradient::new(settings, BetaRule::PolakRibierePlus)
            .solve(&m, &mut p, x0)
            .unwrap();
        let bound = p.unitary_bound();
        assert!(
            (-report.cost - bound).abs() <= 1e-8 * bound,
            "n = {n}: {} vs {bound}",
            -report.cost
        );
        assert!(m.offmanifold(&report.x) <= 1e-10);
    }
}
