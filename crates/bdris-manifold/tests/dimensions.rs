//! Every manifold's `dim` against its tangent spaces: the real dimension of a manifold is
//! the rank of the orthogonal projection onto its tangent space (a real linear map on
//! the ambient ℂ^{n×p}), computed here from the projections of the ambient basis.

mod common;
use bdris_manifold::*;
use common::*;

/// The real rank of v ↦ P_x(v) at a random point: the projections of the 2np real basis
/// matrices (1 and j at each entry) as real vectors, and their singular values. Every
/// manifold's projection is an orthogonal one (composed with an isometry for the Lie and
/// graph coordinates), so each singular value must be 0 or 1 to rounding (1e-12; measured
/// ≤ 1e-15 off), and the rank is the count of ones.
fn tangent_rank(m: &dyn Manifold, seed: u64) -> usize {
    let x = m.random_point(&mut rng(seed));
    let (n, p) = m.shape();
    let mut cols = Vec::new();
    for k in 0..n * p {
        for unit in [C64::new(1.0, 0.0), C64::new(0.0, 1.0)] {
            let mut e = CMat::zeros(n, p);
            e[k] = unit;
            let t = m.project(&x, &e);
            cols.push(t.iter().flat_map(|z| [z.re, z.im]).collect::<Vec<f64>>());
        }
    }
    let rows = cols[0].len();
    let a = nalgebra::DMatrix::<f64>::from_fn(rows, cols.len(), |i, j| cols[j][i]);
    let sv = a.singular_values();
    assert!(
        sv.iter()
            .all(|&s| s.abs() <= 1e-12 || (s - 1.0).abs() <= 1e-12),
        "not an orthogonal projection: {sv:?}"
    );
    sv.iter().filter(|&&s| s > 0.5).count()
}

#[test]
fn dim_is_the_rank_of_the_tangent_projection() {
    let manifolds: Vec<(Box<dyn Manifold>, &str)> = vec![
        (Box::new(Unitary::new(4)), "U(4)"),
        (Box::new(UnitaryLie::new(4)), "U(4), Lie"),
        (Box::new(Stiefel::new(5, 2)), "St(5, 2)"),
        (Box::new(Stiefel::new(3, 3)), "St(3, 3)"),
        (Box::new(ComplexCircle::new(4)), "circle, diagonal"),
        (Box::new(ComplexCircle::column(4)), "circle, column"),
        (
            Box::new(BlockDiagonalUnitary::uniform(6, 3)),
            "blocks 3 + 3",
        ),
        (
            Box::new(BlockDiagonalUnitary::new(vec![1, 3, 2])),
            "blocks 1 + 3 + 2",
        ),
        (Box::new(SymmetricUnitary::new(4)), "symmetric"),
        (
            Box::new(SymmetricUnitaryLie::new(4)),
            "symmetric, Lie coordinates",
        ),
        (
            Box::new(SymmetricUnitary::block_diagonal(6, 2).unwrap()),
            "symmetric blocks of 2",
        ),
        (
            Box::new(GraphConnected::new(Graph::path(5).unwrap())),
            "path graph",
        ),
    ];
    let expected = [16, 16, 16, 9, 4, 4, 18, 14, 10, 10, 9, 9];
    for ((m, name), want) in manifolds.iter().zip(expected) {
        assert_eq!(m.dim(), want, "{name}: dim");
        for seed in 0..3 {
            assert_eq!(
                tangent_rank(m.as_ref(), seed),
                want,
                "{name}: rank, seed {seed}"
            );
        }
    }
}
