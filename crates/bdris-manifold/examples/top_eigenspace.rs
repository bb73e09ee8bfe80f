//! The dominant p-dimensional eigenspace of a Hermitian H on the Stiefel manifold
//! St(n, p): max tr(Xᴴ H X) over Xᴴ X = I_p, whose optimum is the sum of the p largest
//! eigenvalues (Ky Fan). Run with the QR retraction, the cheap one.
//! `cargo run --release -p bdris-manifold --example top_eigenspace -- 20 3`

use bdris_manifold::{
    C64, CMat, ConjugateGradient, FnProblem, Retraction, Settings, Stiefel, gaussian_matrix,
};
use rand::SeedableRng;

/// Solves an n × n, rank-p instance; returns the relative gap to the optimum.
pub fn run(n: usize, p: usize) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let z = gaussian_matrix(&mut rng, n, n);
    let h = (&z + z.adjoint()) * C64::new(0.5, 0.0);
    // f(X) = −tr(Xᴴ H X); Euclidean gradient −2 H X.
    let mut problem = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
        let hx = &h * x;
        if let Some(g) = grad {
            g.copy_from(&(&hx * C64::new(-2.0, 0.0)));
        }
        -(x.adjoint() * hx).trace().re
    });
    let manifold = Stiefel::try_new(n, p, Retraction::Qr).expect("1 ≤ p ≤ n");
    let cg = ConjugateGradient::default().settings(Settings::default().grad_tol(1e-9));
    let report = cg
        .solve_from_random(&manifold, &mut problem, &mut rng)
        .expect("a valid problem");
    let mut eig: Vec<f64> = h.symmetric_eigenvalues().iter().copied().collect();
    eig.sort_by(|a, b| b.total_cmp(a));
    let optimum: f64 = eig[..p].iter().sum();
    let gap = (-report.cost - optimum) / optimum.abs().max(1.0);
    println!(
        "St({n}, {p}) top eigenspace: tr {:.12e}, Σ top-{p} eigenvalues {optimum:.12e}, gap {gap:.1e}, {} iterations ({})",
        -report.cost, report.iterations, report.stop_reason
    );
    gap
}

pub fn main() {
    let arg = |i: usize, d: usize| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let gap = run(arg(1, 20), arg(2, 3));
    // Every local maximum of the Rayleigh trace is global (a generic spectral gap):
    // the gap is round-off once the gradient is below 1e-9.
    assert!(gap.abs() < 1e-9, "gap {gap:e}");
}
