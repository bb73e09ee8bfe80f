//! Unitary Procrustes on U(n): the Θ that best maps B onto A, min ‖A − Θ B‖_F², whose
//! optimum is the polar factor of A Bᴴ with cost ‖A‖² + ‖B‖² − 2‖A Bᴴ‖_* (nuclear norm).
//! The BD-RIS analogue: the unitary scattering matrix that best aligns two channel sets.
//! `cargo run --release -p bdris-manifold --example procrustes -- 16`

use bdris_manifold::{C64, CMat, ConjugateGradient, FnProblem, Settings, Unitary, gaussian_matrix};
use rand::SeedableRng;

/// Solves an n × n instance from a random start; returns the relative gap to the optimum.
pub fn run(n: usize) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let a = gaussian_matrix(&mut rng, n, 2 * n);
    let b = gaussian_matrix(&mut rng, n, 2 * n);
    // f(Θ) = ‖A − Θ B‖²; Euclidean gradient 2 (Θ B − A) Bᴴ.
    let mut problem = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
        let r = x * &b - &a;
        if let Some(g) = grad {
            g.copy_from(&(&r * b.adjoint() * C64::new(2.0, 0.0)));
        }
        r.norm_squared()
    });
    let cg = ConjugateGradient::default().settings(Settings::default().grad_tol(1e-9));
    let report = cg
        .solve_from_random(&Unitary::new(n), &mut problem, &mut rng)
        .expect("a valid problem");
    let nuclear: f64 = (&a * b.adjoint()).singular_values().sum();
    let optimum = a.norm_squared() + b.norm_squared() - 2.0 * nuclear;
    let gap = (report.cost - optimum) / optimum.abs().max(1.0);
    println!(
        "U({n}) Procrustes: cost {:.12e}, optimum {optimum:.12e}, gap {gap:.1e}, {} iterations ({})",
        report.cost, report.iterations, report.stop_reason
    );
    gap
}

pub fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(16);
    let gap = run(n);
    // The problem is geodesically benign (the only local minimum is global, for generic
    // data): CG to a 1e-9 gradient must reach it to round-off.
    assert!(gap.abs() < 1e-9, "gap {gap:e}");
}
