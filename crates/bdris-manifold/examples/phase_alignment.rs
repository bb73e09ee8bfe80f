//! Single-connected RIS on the complex circle: max |f + Σ_l g_l θ_l h_l|² over
//! unit-modulus θ_l, whose optimum (|f| + Σ_l |g_l h_l|)² aligns every reflected path with
//! the direct one. `cargo run --release -p bdris-manifold --example phase_alignment -- 64`

use bdris_manifold::{
    C64, CMat, ComplexCircle, ConjugateGradient, FnProblem, Settings, complex_normal,
};
use rand::SeedableRng;

/// Solves an L-element instance; returns the relative gap to the optimum.
pub fn run(l: usize) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let f = complex_normal(&mut rng);
    // c_l = g_l h_l: the cascaded coefficient of element l.
    let c: Vec<C64> = (0..l)
        .map(|_| complex_normal(&mut rng) * complex_normal(&mut rng))
        .collect();
    // f(Θ) = −|s|², s = f + Σ c_l Θ_ll; Euclidean gradient −2 s conj(c_l) on the diagonal.
    let mut problem = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
        let s = f + (0..l).map(|i| c[i] * x[(i, i)]).sum::<C64>();
        if let Some(g) = grad {
            g.fill(C64::new(0.0, 0.0));
            for i in 0..l {
                g[(i, i)] = -2.0 * s * c[i].conj();
            }
        }
        -s.norm_sqr()
    });
    let optimum = (f.norm() + c.iter().map(|z| z.norm()).sum::<f64>()).powi(2);
    let cg = ConjugateGradient::default().settings(Settings::default().grad_tol(1e-10 * optimum));
    let report = cg
        .solve_from_random(&ComplexCircle::new(l), &mut problem, &mut rng)
        .expect("a valid problem");
    let gap = (optimum + report.cost) / optimum;
    println!(
        "circle({l}) phase alignment: |s|² {:.12e}, optimum {optimum:.12e}, gap {gap:.1e}, {} iterations ({})",
        -report.cost, report.iterations, report.stop_reason
    );
    gap
}

pub fn main() {
    let l = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(64);
    let gap = run(l);
    // Every local maximum of |s|² on the torus is global (s is affine in each phase and
    // the optimum aligns them all); the 1e-10 gradient bound gives ~1e-12 in the cost.
    assert!(gap.abs() < 1e-9, "gap {gap:e}");
}
