//! Reciprocal Procrustes on the symmetric unitary matrices: the reciprocal scattering
//! matrix Θ = Θᵀ that best maps B onto A, min ‖A − Θ B‖_F² over symmetric unitary Θ with
//! B Bᴴ = I. The cost is ‖A‖² + n − 2 Re tr(Cᴴ Θ) with C = A Bᴴ, and Re tr(Cᴴ Θ) =
//! Re tr(sym(C)ᴴ Θ) for symmetric Θ: the optimum is the polar factor of sym(C) (symmetric,
//! for Takagi's sym(C) = W Σ Wᵀ it is W Wᵀ), with cost ‖A‖² + n − 2‖sym(C)‖_*.
//! `cargo run --release -p bdris-manifold --example reciprocal_procrustes -- 16`

use bdris_manifold::{
    C64, CMat, ConjugateGradient, FnProblem, Manifold, Settings, SymmetricUnitary,
    SymmetricUnitaryLie, gaussian_matrix,
};
use rand::SeedableRng;

/// Solves an n × n instance from a random start on both representations of the
/// symmetric unitaries (ambient and Lie-algebra tangents); returns the larger relative
/// gap to the optimum.
pub fn run(n: usize) -> f64 {
    let ambient = run_on(&SymmetricUnitary::new(n), "ambient tangents");
    let lie = run_on(&SymmetricUnitaryLie::new(n), "Lie-algebra tangents");
    if ambient.abs() > lie.abs() {
        ambient
    } else {
        lie
    }
}

/// One solve on `m` (n × n symmetric unitaries), printed with `what`; the relative gap.
fn run_on(m: &dyn Manifold, what: &str) -> f64 {
    let n = m.shape().0;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let a = gaussian_matrix(&mut rng, n, n);
    // B with orthonormal rows (B Bᴴ = I): the rows of a random unitary.
    let b = SymmetricUnitary::new(n).random_point(&mut rng);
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
        .solve_from_random(m, &mut problem, &mut rng)
        .expect("a valid problem");
    let c = &a * b.adjoint();
    let sym = (&c + c.transpose()) * C64::new(0.5, 0.0);
    let nuclear: f64 = sym.singular_values().sum();
    let optimum = a.norm_squared() + n as f64 - 2.0 * nuclear;
    let gap = (report.cost - optimum) / optimum.abs().max(1.0);
    println!(
        "symmetric U({n}) Procrustes, {what}: cost {:.12e}, optimum {optimum:.12e}, gap {gap:.1e}, {} iterations ({}), ‖Θ − Θᵀ‖ = {:e}",
        report.cost,
        report.iterations,
        report.stop_reason,
        (&report.x - report.x.transpose()).norm()
    );
    gap
}

pub fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(16);
    let gap = run(n);
    // As for U(n), for generic data CG to a 1e-9 gradient reaches the optimum.
    assert!(gap.abs() < 1e-9, "gap {gap:e}");
}
