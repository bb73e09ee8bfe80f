//! Finite-difference check of a hand-written gradient (Manopt's `checkgradient`).

use crate::CMat;
use crate::manifold::Manifold;
use crate::problem::Problem;
use rand::Rng;

/// The outcome of [`check_gradient`].
#[derive(Clone, Debug)]
pub struct GradientCheck {
    /// Step sizes t tried (decreasing).
    pub steps: Vec<f64>,
    /// Taylor remainders |f(R_x(tξ)) − f(x) − t ⟨grad f, ξ⟩| at those steps.
    pub errors: Vec<f64>,
    /// Least-squares slope of log(error) vs log(t) over the most linear window: 2 for a
    /// correct gradient, 1 for a wrong one.
    pub slope: f64,
    /// ‖grad − proj(grad)‖: how far the Riemannian gradient is from the tangent space.
    pub tangency_error: f64,
    /// The verdict: slope ≥ 1.8 (or every remainder at roundoff level, which happens when
    /// the cost is exactly linear along the curve) and a tangent gradient.
    pub passed: bool,
}

/// Checks the Euclidean gradient of `problem` at `x` along a random unit tangent
/// direction drawn from `rng`: the Taylor remainder must shrink like t².
///
/// # Examples
/// ```
/// use bdris_manifold::{C64, CMat, FnProblem, Manifold, Unitary, check_gradient};
/// use rand::SeedableRng;
///
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
/// let m = Unitary::new(4);
/// let a = bdris_manifold::gaussian_matrix(&mut rng, 4, 4);
/// // f(X) = Re tr(Aᴴ X) has Euclidean gradient A; a factor 2 off must fail.
/// let gradient = |scale: f64| {
///     let a = a.clone();
///     FnProblem::new(move |x: &CMat, g: Option<&mut CMat>| {
///         if let Some(g) = g {
///             g.copy_from(&(&a * C64::new(scale, 0.0)));
///         }
///         (a.adjoint() * x).trace().re
///     })
/// };
/// let x = m.random_point(&mut rng);
/// assert!(check_gradient(&m, &mut gradient(1.0), &x, &mut rng).passed);
/// assert!(!check_gradient(&m, &mut gradient(2.0), &x, &mut rng).passed);
/// ```
pub fn check_gradient<M: Manifold + ?Sized, P: Problem + ?Sized>(
    manifold: &M,
    problem: &mut P,
    x: &CMat,
    rng: &mut dyn Rng,
) -> GradientCheck {
    let (n, p) = manifold.shape();
    let mut egrad = CMat::zeros(n, p);
    let f0 = problem.cost_and_gradient(x, &mut egrad);
    let mut grad = CMat::zeros(n, p);
    manifold.egrad_to_rgrad_into(x, &egrad, &mut grad);
    let tangency_error = manifold.tangency_error(x, &grad);
    let xi = manifold.random_tangent(x, rng);
    let df = manifold.inner(x, &grad, &xi);
    let steps: Vec<f64> = (0..41)
        .map(|k| 10f64.powf(-8.0 + 0.2 * k as f64))
        .rev()
        .collect();
    let errors: Vec<f64> = steps
        .iter()
        .map(|&t| (problem.cost(&manifold.retract(x, &xi, t)) - f0 - t * df).abs())
        .collect();
    // Roundoff floor: a few ulps of the cost. Steps that leave the cost's domain (a
    // barrier's +∞ at the largest steps) say nothing about the gradient: skipped.
    let floor = 1e-13 * f0.abs().max(1e-300) + 1e-300;
    let usable: Vec<(f64, f64)> = steps
        .iter()
        .zip(&errors)
        .filter(|&(_, &e)| e.is_finite() && e > 100.0 * floor)
        .map(|(&t, &e)| (t.ln(), e.ln()))
        .collect();
    let window = 8;
    let slope = if usable.len() < window {
        f64::NAN
    } else {
        // The most linear window of 8 consecutive usable points.
        (0..=usable.len() - window)
            .map(|s| fit(&usable[s..s + window]))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(slope, _)| slope)
            .unwrap_or(f64::NAN)
    };
    let at_roundoff = usable.len() < window && errors.iter().all(|&e| e <= 1e-8 * (1.0 + f0.abs()));
    let tangent = tangency_error <= 1e-8 * (1.0 + grad.norm());
    GradientCheck {
        steps,
        errors,
        slope,
        tangency_error,
        passed: tangent && (slope >= 1.8 || at_roundoff),
    }
}

/// Least-squares line through (x, y) points: (slope, residual sum of squares).
fn fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let rss = pts
        .iter()
        .map(|p| (p.1 - my - slope * (p.0 - mx)).powi(2))
        .sum();
    (slope, rss)
}
