//! Property tests of the manifold operations and the line search.

mod common;
use bdris_manifold::*;
use common::*;
use proptest::prelude::*;

fn skew_error(x: &CMat, xi: &CMat) -> f64 {
    let a = x.adjoint() * xi;
    (&a + a.adjoint()).norm()
}

/// Block sizes in 1..=5 summing to n, drawn from `seed` (a mix such as [3, 1, 5, 2, …]).
fn mixed_sizes(n: usize, seed: u64) -> Vec<usize> {
    let mut sizes = Vec::new();
    let (mut left, mut z) = (n, seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    while left > 0 {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        let s = (1 + (z % 5) as usize).min(left);
        sizes.push(s);
        left -= s;
    }
    sizes
}

fn manifold_of(kind: u8, n: usize, seed: u64) -> Box<dyn Manifold> {
    match kind {
        0 => Box::new(Unitary::new(n)),
        1 => Box::new(Unitary::try_new(n, Retraction::Qr).unwrap()),
        2 => Box::new(ComplexCircle::new(n)),
        3 => {
            // The largest divisor of n up to 4.
            let g = (1..=4).rev().find(|g| n % g == 0).unwrap();
            Box::new(BlockDiagonalUnitary::uniform(n, g))
        }
        4 => Box::new(BlockDiagonalUnitary::new(mixed_sizes(n, seed))),
        5 => Box::new(SymmetricUnitary::new(n)),
        _ => {
            let g = (1..=4).rev().find(|g| n % g == 0).unwrap();
            Box::new(SymmetricUnitary::block_diagonal(n, g).unwrap())
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// ‖ΘΘᴴ − I‖_F ≤ 1e-12·n after a tangent step of any size up to 10.
    #[test]
    fn retractions_stay_on_the_manifold(kind in 0u8..7, n in 1usize..=64, t in 0.0f64..10.0, seed in 0u64..1000) {
        let m = manifold_of(kind, n, seed);
        let mut r = rng(seed);
        let x = m.random_point(&mut r);
        let xi = m.random_tangent(&x, &mut r);
        let y = m.retract(&x, &xi, t);
        prop_assert!(m.offmanifold(&x) <= 1e-12 * n as f64);
        prop_assert!(m.offmanifold(&y) <= 1e-12 * n as f64, "deviation {}", m.offmanifold(&y));
        let yy = &y * y.adjoint() - CMat::identity(n, n);
        prop_assert!(yy.norm() <= 1e-12 * n as f64);
    }

    /// Projection is idempotent and lands in the tangent space (Θᴴ ξ skew-Hermitian).
    #[test]
    fn projection_is_idempotent_and_tangent(kind in 0u8..7, n in 1usize..=32, seed in 0u64..1000) {
        let m = manifold_of(kind, n, seed);
        let mut r = rng(seed);
        let x = m.random_point(&mut r);
        let z = gaussian_matrix(&mut r, n, n);
        let p1 = m.project(&x, &z);
        let p2 = m.project(&x, &p1);
        prop_assert!((&p2 - &p1).norm() <= 1e-12 * (1.0 + p1.norm()));
        prop_assert!(skew_error(&x, &p1) <= 1e-12 * (1.0 + p1.norm()));
        // Orthogonal projection: the residual is orthogonal to the tangent space.
        let resid = &z - &p1;
        let t = m.random_tangent(&x, &mut r);
        prop_assert!(m.inner(&x, &resid, &t).abs() <= 1e-10 * (1.0 + z.norm()));
    }

    /// Transport by projection gives tangent vectors at the new point.
    #[test]
    fn transport_gives_tangent_vectors(kind in 0u8..7, n in 1usize..=32, t in 0.0f64..3.0, seed in 0u64..1000) {
        let m = manifold_of(kind, n, seed);
        let mut r = rng(seed);
        let x = m.random_point(&mut r);
        let xi = m.random_tangent(&x, &mut r);
        let y = m.retract(&x, &xi, t);
        let mut out = CMat::zeros(n, n);
        m.transport_into(&y, &xi, &mut out);
        prop_assert!(skew_error(&y, &out) <= 1e-12 * (1.0 + out.norm()));
    }

    /// Stiefel retraction keeps orthonormal columns.
    #[test]
    fn stiefel_retraction(n in 1usize..=40, pfrac in 0.0f64..1.0, t in 0.0f64..10.0, qr in any::<bool>(), seed in 0u64..1000) {
        let p = 1 + ((n - 1) as f64 * pfrac) as usize;
        let m = Stiefel::try_new(n, p, if qr { Retraction::Qr } else { Retraction::Polar }).unwrap();
        let mut r = rng(seed);
        let x = m.random_point(&mut r);
        let xi = m.random_tangent(&x, &mut r);
        // Relative to the tangent's size, as in the tests above.
        prop_assert!(
            skew_error(&x, &xi) <= 1e-12 * (1.0 + xi.norm()),
            "skew error {} for ‖ξ‖ = {}", skew_error(&x, &xi), xi.norm()
        );
        let y = m.retract(&x, &xi, t);
        prop_assert!(m.offmanifold(&y) <= 1e-12 * n as f64);
    }

    /// The Armijo search never returns a higher cost, whatever the direction (ascent
    /// directions included) and initial step.
    #[test]
    fn armijo_never_increases_the_cost(kind in 0u8..7, n in 2usize..=16, t0 in 1e-6f64..100.0, flip in any::<bool>(), seed in 0u64..1000) {
        let m = manifold_of(kind, n, seed);
        let mut r = rng(seed);
        let mut p = SingleUser::random(&mut r, n);
        let x = m.random_point(&mut r);
        let mut eg = CMat::zeros(n, n);
        let f0 = p.cost_and_gradient(&x, &mut eg);
        let g = m.project(&x, &eg);
        let d = if flip { m.random_tangent(&x, &mut r) } else { -g.clone() };
        let slope = m.inner(&x, &g, &d);
        let start = SearchStart { x: &x, direction: &d, cost: f0, slope };
        let out = Armijo::default().search(m.as_ref(), &mut p, start, t0);
        prop_assert!(out.cost <= f0);
        prop_assert!((p.cost(&out.x) - out.cost).abs() <= 1e-12 * (1.0 + f0.abs()));
        if slope >= 0.0 { prop_assert_eq!(out.step, 0.0); }
    }
}

/// τ-symmetry of Lie coordinates Ω at a symmetric Θ: ‖Ω − Θ̄ΩᵀΘ‖ (0 for a tangent).
fn tau_error(x: &CMat, w: &CMat) -> f64 {
    (w - x.map(|z| z.conj()) * w.transpose() * x).norm()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The symmetric unitaries in Lie coordinates: a projected Ω is skew-Hermitian,
    /// τ-symmetric and projects to itself; the retraction is symmetric unitary; and the
    /// direction is still tangent at the point its curve reaches (the identity transport
    /// is exact for it), for steps up to 5 (1e-12 relative).
    #[test]
    fn symmetric_lie_coordinates(n in 1usize..=32, t in 0.0f64..5.0, seed in 0u64..1000) {
        let m = SymmetricUnitaryLie::new(n);
        let mut r = rng(seed);
        let x = m.random_point(&mut r);
        let w = m.project(&x, &gaussian_matrix(&mut r, n, n));
        let scale = 1.0 + w.norm();
        prop_assert!((&w + w.adjoint()).norm() == 0.0);
        prop_assert!(tau_error(&x, &w) <= 1e-12 * scale);
        prop_assert!((m.project(&x, &m.ambient_tangent(&x, &w)) - &w).norm() <= 1e-12 * scale);
        let xi = m.random_tangent(&x, &mut r);
        let y = m.retract(&x, &xi, t);
        prop_assert_eq!(&y, &y.transpose());
        prop_assert!(m.offmanifold(&y) <= 1e-12 * n as f64);
        let mut moved = CMat::zeros(n, n);
        m.transport_into(&y, &xi, &mut moved);
        prop_assert!(tau_error(&y, &moved) <= 1e-12 * (1.0 + moved.norm()));
    }
}

/// n = p = 1, seed 559: a Gaussian draw almost normal to the tangent space, whose
/// projection's rounding residual a single projection and normalization magnify to
/// 5e-12; `random_tangent`'s second projection removes it.
#[test]
fn stiefel_one_by_one_from_seed_559() {
    let m = Stiefel::try_new(1, 1, Retraction::Polar).unwrap();
    let mut r = rng(559);
    let x = m.random_point(&mut r);
    let xi = m.random_tangent(&x, &mut r);
    assert!(skew_error(&x, &xi) <= 1e-12 * (1.0 + xi.norm()));
    assert!(m.offmanifold(&m.retract(&x, &xi, 0.0)) <= 1e-12);
}
