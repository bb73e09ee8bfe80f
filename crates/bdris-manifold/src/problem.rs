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

    /// The cost's structure through a product x·B with a fixed n × r matrix B, if it has
    /// one ([`ProductForm`]; an RIS cost depends on Θ only through Θ·[h_r,1 … h_r,M]).
    /// It lets the solvers skip n × n products: on U(n) a line-search trial then costs
    /// O(n² r) instead of O(n³), and the Riemannian gradient is formed from the factors
    /// in O(n² r). Default `None`.
    fn product_form(&mut self) -> Option<&mut dyn ProductForm> {
        None
    }
}

/// A cost of the form f(x) = g(x·B) for a fixed n × r right factor B: the four operations
/// a solver uses in its place, declared together ([`Problem::product_form`]). Every such
/// cost has a Euclidean gradient of the form G = A·Bᴴ: `Df(x)[Ξ] = Dg(xB)[ΞB]` gives
/// G = ∇g(xB)·Bᴴ.
pub trait ProductForm {
    /// B (p × r for points n × p).
    fn right_factor(&self) -> &CMat;

    /// f(x) from the product P = x·B; it must equal [`Problem::cost`] to rounding.
    fn cost_of_product(&mut self, xb: &CMat) -> f64;

    /// f(x) and the n × r factor A of its Euclidean gradient G = A·Bᴴ, written into `a`.
    fn cost_and_gradient_factor(&mut self, x: &CMat, a: &mut CMat) -> f64;

    /// [`ProductForm::cost_and_gradient_factor`] with the product P = x·B already at hand
    /// (the line search evaluated its accepted trial through it), so the cost need not
    /// form it again (an n × n × r product). P equals x·B to rounding. Default: calls
    /// [`ProductForm::cost_and_gradient_factor`], ignoring P.
    fn cost_and_gradient_factor_from_product(&mut self, x: &CMat, _xb: &CMat, a: &mut CMat) -> f64 {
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
