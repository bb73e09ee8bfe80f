//! The unitary group U(n) = {Θ ∈ ℂ^{n×n} : Θ Θᴴ = I}: the fully-connected BD-RIS.

use crate::CMat;
use crate::error::ManifoldError;
use crate::manifold::{Manifold, Retraction};
use crate::stiefel::Stiefel;
use rand::Rng;

/// U(n). Tangent space at Θ: {Θ Ω : Ω skew-Hermitian}; projection
/// Z − Θ herm(Θᴴ Z) (paper eq. 65). It is St(n, n), with the same operations. Tangent
/// vectors are the ambient n × n matrices ΘΩ; [`UnitaryLie`](crate::UnitaryLie) is the
/// same group with tangents kept as Ω, which saves conjugate gradient three n × n
/// products per iteration (the choice for large n).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unitary {
    inner: Stiefel,
}

impl Unitary {
    /// U(n) with the polar retraction.
    ///
    /// # Panics
    /// If n = 0; see [`Unitary::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n, Retraction::Polar).expect("Unitary::new: need n ≥ 1")
    }

    /// U(n) with a chosen retraction; an error if n = 0.
    pub fn try_new(n: usize, retraction: Retraction) -> Result<Self, ManifoldError> {
        if n == 0 {
            return Err(ManifoldError::Invalid {
                field: "n",
                reason: "U(n) needs n ≥ 1".into(),
            });
        }
        Stiefel::try_new(n, n, retraction).map(|inner| Unitary { inner })
    }

    /// The retraction in use.
    pub fn retraction(&self) -> Retraction {
        self.inner.retraction()
    }
}

impl Manifold for Unitary {
    fn shape(&self) -> (usize, usize) {
        self.inner.shape()
    }
    fn dim(&self) -> usize {
        let n = self.inner.shape().0;
        n * n
    }
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        self.inner.project_into(x, z, out)
    }
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        self.inner.factored_rgrad_into(x, a, b, out)
    }
    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        self.inner.inner_transported(x_new, xi, old)
    }
    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        self.inner.retract(x, xi, t)
    }
    fn curve<'a>(
        &'a self,
        x: &'a CMat,
        xi: &'a CMat,
    ) -> Box<dyn crate::manifold::RetractionCurve + 'a> {
        self.inner.curve(x, xi)
    }
    fn nearest_point(&self, a: &CMat) -> CMat {
        self.inner.nearest_point(a)
    }
    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        self.inner.random_point(rng)
    }
    fn offmanifold(&self, x: &CMat) -> f64 {
        self.inner.offmanifold(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (Its dimension is checked with every manifold's, tests/dimensions.rs.)
    #[test]
    fn the_group_keeps_its_retraction() {
        for r in [Retraction::Polar, Retraction::Qr] {
            assert_eq!(Unitary::try_new(4, r).unwrap().retraction(), r);
        }
    }
}
