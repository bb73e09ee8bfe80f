//! What a solver needs from a problem: a cost and its Euclidean gradient.

use crate::CMat;

/// A smooth cost on matrices, to be minimized.
///
/// The gradient is the **Euclidean** gradient in the crate's convention
/// (`Df(X)[Ξ] = Re tr(Gᴴ Ξ)`, G = 2 ∂f/∂X̄); the solver projects it. Methods take
/// `&mut self` so an implementation may cache intermediate products between the cost and
/// the gradient at the same point.
pub trait Problem {
    /// f(x).
    fn cost(&mut self, x: &CMat) -> f64;

    /// f(x), writing the Euclidean gradient into `egrad` (same shape as `x`).
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64;
}

/// A problem from one closure `|x, grad: Option<&mut CMat>| -> cost` that fills the
/// gradient when asked.
pub struct FnProblem<F> {
    f: F,
}

impl<F: FnMut(&CMat, Option<&mut CMat>) -> f64> FnProblem<F> {
    /// Wraps the closure.
    pub fn new(f: F) -> Self {
        FnProblem { f }
    }
}

impl<F: FnMut(&CMat, Option<&mut CMat>) -> f64> Problem for FnProblem<F> {
    fn cost(&mut self, x: &CMat) -> f64 {
        (self.f)(x, None)
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        (self.f)(x, Some(egrad))
    }
}
