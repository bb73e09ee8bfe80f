//! Group-connected BD-RIS on block-diagonal unitaries of mixed sizes: max Re tr(Θᴴ A)
//! over Θ = diag(Θ₁, …, Θ_G), Θ_g ∈ U(n_g), whose optimum is Σ_g ‖A_gg‖_* (the nuclear
//! norms of A's diagonal blocks, each reached at the polar factor of A_gg).
//! `cargo run --release -p bdris-manifold --example block_procrustes`

use bdris_manifold::{
    BlockDiagonalUnitary, CMat, ConjugateGradient, FnProblem, Settings, gaussian_matrix,
};
use rand::SeedableRng;

/// Solves an instance with blocks of `sizes`; returns the relative gap to the optimum.
pub fn run(sizes: &[usize]) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
    let n: usize = sizes.iter().sum();
    let a = gaussian_matrix(&mut rng, n, n);
    // f(Θ) = −Re tr(Θᴴ A); Euclidean gradient −A (the projection keeps the blocks).
    let mut problem = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
        if let Some(g) = grad {
            g.copy_from(&(-&a));
        }
        -(x.adjoint() * &a).trace().re
    });
    let manifold = BlockDiagonalUnitary::new(sizes.to_vec());
    let cg = ConjugateGradient::default().settings(Settings::default().grad_tol(1e-10));
    let report = cg
        .solve_from_random(&manifold, &mut problem, &mut rng)
        .expect("a valid problem");
    let mut optimum = 0.0;
    let mut o = 0;
    for &s in sizes {
        optimum += a.view((o, o), (s, s)).into_owned().singular_values().sum();
        o += s;
    }
    let gap = (optimum + report.cost) / optimum;
    println!(
        "blocks {sizes:?}: Re tr {:.12e}, Σ nuclear norms {optimum:.12e}, gap {gap:.1e}, {} iterations ({})",
        -report.cost, report.iterations, report.stop_reason
    );
    gap
}

pub fn main() {
    let gap = run(&[3, 1, 4, 2]);
    // Re tr(Θ_gᴴ A_gg) on U(n_g) has no spurious local maxima for generic A_gg: the
    // gap is round-off.
    assert!(gap.abs() < 1e-9, "gap {gap:e}");
}
