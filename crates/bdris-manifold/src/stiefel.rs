//! The complex Stiefel manifold St(n, p) = {X ∈ ℂ^{n×p} : Xᴴ X = I_p}.

use crate::error::ManifoldError;
use crate::linalg::{
    UnitaryPolarCurve, factored_projection, gaussian_matrix, orthonormality_error, polar, qf,
    stiefel_project,
};
use crate::manifold::{Manifold, PlainCurve, Retraction, RetractionCurve};
use crate::{C64, CMat};
use rand::Rng;

/// St(n, p), p ≤ n. Tangent space at X: {ξ : Xᴴ ξ skew-Hermitian}; projection
/// Z − X herm(Xᴴ Z).
///
/// It holds no scratch state, so it is `Send + Sync` and one value can serve solves on
/// several threads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stiefel {
    n: usize,
    p: usize,
    retraction: Retraction,
}

impl Stiefel {
    /// St(n, p) with the polar retraction.
    ///
    /// # Panics
    /// If p > n or p = 0; see [`Stiefel::try_new`].
    pub fn new(n: usize, p: usize) -> Self {
        Self::try_new(n, p, Retraction::Polar).expect("Stiefel::new: need 1 ≤ p ≤ n")
    }

    /// St(n, p) with a chosen retraction; an error unless 1 ≤ p ≤ n.
    pub fn try_new(n: usize, p: usize, retraction: Retraction) -> Result<Self, ManifoldError> {
        if p >= 1 && p <= n {
            Ok(Stiefel { n, p, retraction })
        } else {
            Err(ManifoldError::Invalid {
                field: "p",
                reason: format!("St(n, p) needs 1 ≤ p ≤ n, got n = {n}, p = {p}"),
            })
        }
    }

    /// The retraction in use.
    pub fn retraction(&self) -> Retraction {
        self.retraction
    }
}

impl Manifold for Stiefel {
    fn shape(&self) -> (usize, usize) {
        (self.n, self.p)
    }

    fn dim(&self) -> usize {
        2 * self.n * self.p - self.p * self.p
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        // p × p: small next to the n × p products, and allocating keeps the type Sync.
        let mut s = CMat::zeros(self.p, self.p);
        stiefel_project(x, z, out, &mut s);
    }

    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        factored_projection(x, a, b, out);
    }

    fn inner_transported(&self, _x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the orthogonal projection and ξ is tangent: ⟨ξ, P(old)⟩ = ⟨ξ, old⟩.
        crate::linalg::inner(xi, old)
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let y = x + xi * C64::new(t, 0.0);
        match self.retraction {
            Retraction::Polar => polar(y),
            Retraction::Qr => qf(y),
        }
    }

    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        if self.n == self.p && self.retraction == Retraction::Polar {
            if let Some(c) = UnitaryPolarCurve::new(x, xi) {
                return Box::new(c);
            }
        }
        Box::new(PlainCurve {
            manifold: self,
            x,
            xi,
        })
    }

    fn nearest_point(&self, a: &CMat) -> CMat {
        polar(a.clone())
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        qf(gaussian_matrix(rng, self.n, self.p))
    }

    fn offmanifold(&self, x: &CMat) -> f64 {
        orthonormality_error(x)
    }
}

impl RetractionCurve for UnitaryPolarCurve<'_> {
    fn at(&self, t: f64) -> CMat {
        UnitaryPolarCurve::at(self, t)
    }
    fn prepare_product(&mut self, b: &CMat) -> bool {
        UnitaryPolarCurve::prepare_product(self, b)
    }
    fn product_at(&self, t: f64) -> Option<CMat> {
        UnitaryPolarCurve::product_at(self, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A retraction curve is the retraction it was built for: on the square Stiefel
    /// manifold (U(n)) with the QR retraction too, where U(n)'s polar curve would be
    /// another map.
    #[test]
    fn the_curve_follows_the_chosen_retraction() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (n, p) in [(4, 4), (5, 2)] {
            for retraction in [Retraction::Polar, Retraction::Qr] {
                let m = Stiefel::try_new(n, p, retraction).unwrap();
                let x = m.random_point(&mut rng);
                let xi = m.random_tangent(&x, &mut rng);
                let curve = m.curve(&x, &xi);
                for t in [0.0, 0.4, 2.0] {
                    let d = (curve.at(t) - m.retract(&x, &xi, t)).norm();
                    assert!(d <= 1e-12, "n = {n}, p = {p}, {retraction:?}, t = {t}: {d}");
                }
            }
        }
    }
}
