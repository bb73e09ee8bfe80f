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

    /// Optional structure: the cost depends on x only through the product x·B with this
    /// fixed n × r matrix B, as an RIS cost depends on Θ only through Θ·[h_r,1 … h_r,M].
    /// Declared together with [`Problem::cost_of_product`] and
    /// [`Problem::cost_and_gradient_factor`], it lets the solvers skip n × n products:
    /// on U(n) a line-search trial then costs O(n² r) instead of O(n³), and the Riemannian
    /// gradient is formed from the factors in O(n² r). Default: none.
    fn right_factor(&self) -> Option<&CMat> {
        None
    }

    /// f(x) from the product P = x·B (B the [`Problem::right_factor`]); it must equal
    /// `cost(x)` to rounding. Default `None`: the solver calls [`Problem::cost`].
    fn cost_of_product(&mut self, _xb: &CMat) -> Option<f64> {
        None
    }

    /// f(x) and the n × r factor A of its Euclidean gradient G = A·Bᴴ (B the
    /// [`Problem::right_factor`]), written into `a`. Every cost of the form f(x) = g(x·B)
    /// has one: `Df(x)[Ξ] = Dg(xB)[ΞB]` gives G = ∇g(xB)·Bᴴ. Default `None`: the solver
    /// calls [`Problem::cost_and_gradient`].
    fn cost_and_gradient_factor(&mut self, _x: &CMat, _a: &mut CMat) -> Option<f64> {
        None
    }

    /// [`Problem::cost_and_gradient_factor`] with the product P = x·B already at hand
    /// (the line search evaluated its accepted trial through it), so a cost of the form
    /// g(x·B) need not form it again (an n × n × r product). P equals x·B to rounding.
    /// Default: calls [`Problem::cost_and_gradient_factor`], ignoring P.
    fn cost_and_gradient_factor_from_product(
        &mut self,
        x: &CMat,
        _xb: &CMat,
        a: &mut CMat,
    ) -> Option<f64> {
        self.cost_and_gradient_factor(x, a)
    }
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
