//! Single-user BD-RIS gain on U(n): prints the convergence of CG for a chosen n.
//! `cargo run --release -p bdris-manifold --example single_user -- 64`

use bdris_manifold::{C64, CMat, ConjugateGradient, FnProblem, Manifold, Unitary, complex_normal};
use nalgebra::DVector;
use rand::SeedableRng;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(32);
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
    let m = Unitary::new(n);
    let x0 = m.random_point(&mut r);
    let beta = match std::env::args().nth(2).as_deref() {
        Some("fr") => bdris_manifold::BetaRule::FletcherReeves,
        Some("hs") => bdris_manifold::BetaRule::HestenesStiefel,
        _ => bdris_manifold::BetaRule::PolakRibierePlus,
    };
    let mut cg = ConjugateGradient::with_beta(beta);
    cg.settings.grad_tol = 1e-6 * bound;
    let rep = cg.solve(&m, &mut p, x0).unwrap();
    println!(
        "n = {n}: cost {:.9e} (bound {:.9e}), {} iterations, {} cost / {} gradient evaluations, {} restarts, {:?}, {:?}",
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
}
