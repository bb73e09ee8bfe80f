//! min Re tr(C X) s.t. tr X = 1, X ⪰ 0 equals λ_min(C), attained at the eigenprojector:
//! checks the complex embedding, the variable layout and the √2 scaling.

mod common;
use bdris_convex::*;
use common::*;

#[test]
fn smallest_eigenvalue_and_its_projector() {
    for (seed, n) in [(1u64, 1usize), (2, 2), (3, 3), (4, 5), (5, 8)] {
        let mut r = rng(seed);
        let c = random_hermitian(&mut r, n);
        let (vals, vecs) = eig_ascending(&c);
        let mut m = Model::new();
        let x = m.hermitian_psd(n);
        m.constrain_eq(x.trace_identity(), 1.0).unwrap();
        m.minimize(x.trace(&c)).unwrap();
        let sol = m.solve(&SolverSettings::default()).unwrap();
        assert_eq!(sol.status, Status::Solved);
        // Clarabel's gap tolerances are 1e-8 (relative to O(1) data): 1e-7 relative
        // leaves a factor 10 (it was 1e-6 absolute).
        assert!(
            (sol.objective - vals[0]).abs() < 1e-7 * (1.0 + vals[0].abs()),
            "n = {n}: {} vs {}",
            sol.objective,
            vals[0]
        );
        let xv = sol.herm(&x);
        assert!((&xv - xv.adjoint()).norm() == 0.0, "exactly Hermitian");
        let u = vecs.column(0);
        let proj = u * u.adjoint();
        // The optimum is unique when λ₁ < λ₂; the interior-point iterate approaches it at
        // the square root of the gap, so 1e-3 is a meaningful bound.
        if n > 1 {
            assert!(vals[1] - vals[0] > 1e-2);
        }
        assert!(
            (&xv - &proj).norm() < 1e-3,
            "n = {n}: ‖X − uuᴴ‖ = {}",
            (&xv - &proj).norm()
        );
    }
}

#[test]
fn non_hermitian_coefficients_use_their_hermitian_part() {
    let mut r = rng(9);
    let n = 3;
    let a = CMat::from_fn(n, n, |_, _| cn(&mut r));
    let h = (&a + a.adjoint()) * C64::new(0.5, 0.0);
    let (vals, _) = eig_ascending(&h);
    let mut m = Model::new();
    let x = m.hermitian_psd(n);
    m.constrain_eq(x.trace_identity(), 1.0).unwrap();
    m.minimize(x.trace(&a)).unwrap();
    let sol = m.solve(&SolverSettings::default()).unwrap();
    assert!((sol.objective - vals[0]).abs() < 1e-7 * (1.0 + vals[0].abs()));
}

#[test]
fn trace_expression_matches_direct_evaluation() {
    // Re tr(C X) through the parametrization equals the matrix formula at any solution.
    let mut r = rng(10);
    let n = 4;
    let c = CMat::from_fn(n, n, |_, _| cn(&mut r));
    let d = random_hermitian(&mut r, n);
    let mut m = Model::new();
    let x = m.hermitian_psd(n);
    m.constrain_eq(x.trace_identity(), 2.0).unwrap();
    m.minimize(x.trace(&d)).unwrap();
    let sol = m.solve(&SolverSettings::default()).unwrap();
    let xv = sol.herm(&x);
    let direct = (&c * &xv).trace().re;
    assert!((sol.eval(&x.trace(&c)) - direct).abs() < 1e-12 * (1.0 + direct.abs()));
}

#[test]
fn model_errors_are_reported() {
    let mut m = Model::new();
    let x = m.hermitian_psd(3);
    let e = m.minimize(x.trace(&CMat::identity(2, 2))).unwrap_err();
    assert!(e.to_string().contains("2×2"), "{e}");
    let e = m.constrain_ge(Affine::constant(f64::NAN), 0.0).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    assert!(matches!(
        Model::new().solve(&SolverSettings::default()),
        Err(ConvexError::InvalidModel(_))
    ));
    // A variable of another model.
    let mut other = Model::new();
    let _ = other.scalar();
    let s = other.scalar();
    let mut m = Model::new();
    let _ = m.scalar();
    assert!(m.minimize(s).is_err());
}
