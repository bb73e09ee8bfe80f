//! Single-user BD-RIS gain on U(n): max |f + gᴴ Θ h|², whose optimum over unitary Θ is
//! (|f| + ‖g‖ ‖h‖)². Prints the convergence of CG for a chosen n and β rule.
//! `cargo run --release -p bdris-manifold --example single_user -- 64 [pr|fr|hs]`

use bdris_manifold::{
    BetaRule, C64, CMat, ConjugateGradient, FnProblem, Settings, Unitary, complex_normal,
};
use nalgebra::DVector;
use rand::SeedableRng;

/// Solves the n-element instance with the β rule; returns the relative gap to the bound.
pub fn run(n: usize, beta: BetaRule) -> f64 {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let f = complex_normal(&mut r);
    let g = DVector::from_fn(n, |_, _| complex_normal(&mut r));
    let h = DVector::from_fn(n, |_, _| complex_normal(&mut r));
    let bound = (f.norm() + g.norm() * h.norm()).powi(2);
    let mut p = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
        let s = f + g.dotc(&(x * &h));
        if let Some(grad) = grad {
            grad.gerc(C64::new(-2.0, 0.0) * s, &g, &h, C64::new(0.0, 0.0));
        }
        -s.norm_sqr()
    });
    let cg =
        ConjugateGradient::with_beta(beta).settings(Settings::default().grad_tol(1e-6 * bound));
    let rep = cg
        .solve_from_random(&Unitary::new(n), &mut p, &mut r)
        .expect("a valid problem");
    println!(
        "n = {n}: cost {:.9e} (bound {:.9e}), {} iterations, {} cost / {} gradient evaluations, {} restarts, {}, {:?}",
        -rep.cost,
        bound,
        rep.iterations,
        rep.cost_evaluations,
        rep.gradient_evaluations,
        rep.restarts,
        rep.stop_reason,
        rep.elapsed
    );
    for (k, (c, gn)) in rep
        .cost_history
        .iter()
        .zip(&rep.grad_norm_history)
        .enumerate()
        .step_by((rep.iterations / 15).max(1))
    {
        println!("  {k:4}  {:.6e}  {:.3e}", -c / bound, gn / bound);
    }
    (bound + rep.cost) / bound
}

pub fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(32);
    let beta = match std::env::args().nth(2).as_deref() {
        Some("fr") => BetaRule::FletcherReeves,
        Some("hs") => BetaRule::HestenesStiefel,
        _ => BetaRule::PolakRibierePlus,
    };
    let gap = run(n, beta);
    // A gradient of 1e-6 relative to the bound leaves a cost gap of order its square.
    assert!(gap.abs() < 1e-6, "gap {gap:e}");
}
