//! U(n) with tangent vectors in Lie-algebra coordinates: ξ = XΩ kept as Ω (Manopt's
//! `unitaryfactory` convention).

use crate::error::ManifoldError;
use crate::linalg::{UnitaryPolarCurve, factored_skew, fmut, fref, polar};
use crate::manifold::{FactoredInner, FactoredTangents, Manifold, PlainCurve, RetractionCurve};
use crate::unitary::Unitary;
use crate::{C64, CMat};
use faer::linalg::matmul::matmul;
use rand::Rng;

/// U(n) = {X ∈ ℂ^{n×n} : XᴴX = I}, the same points, metric and polar retraction as
/// [`Unitary`], with a tangent vector ξ = XΩ at X kept as its skew-Hermitian
/// coordinates Ω = Xᴴξ. Vector transport is then the identity on Ω (ξ = XΩ moves to
/// YΩ at Y: left translation, an isometry), so conjugate gradient needs no n × n product
/// to transport, the retraction curve gets Ω without one, and a gradient given by
/// factors (`ProductForm::cost_and_gradient_factor`) costs O(n² r): per CG iteration two
/// n × n products and one Hermitian eigendecomposition, against five products for
/// [`Unitary`] (ambient tangents, transport by projection). Such a gradient is of rank
/// ≤ 2r in these coordinates and a CG direction grows by r per iteration: while its
/// rank is at most n/2 the retraction curve uses the thin eigendecomposition of its
/// nonzero part, and an iteration costs O(n² r) in all. The iterates of CG differ from
/// [`Unitary`]'s beyond rounding (another transport), the optimum does not.
///
/// Every operation takes and returns tangent vectors as Ω: [`Manifold::project_into`]
/// maps an ambient Z to skew(XᴴZ), the coordinates of its projection;
/// [`Manifold::ambient_tangent`] gives back XΩ.
///
/// ```
/// use bdris_manifold::{Manifold, UnitaryLie};
/// use rand::SeedableRng;
///
/// let m = UnitaryLie::new(4);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let x = m.random_point(&mut rng);
/// let omega = m.random_tangent(&x, &mut rng);
/// assert!((&omega + omega.adjoint()).norm() < 1e-14); // skew-Hermitian coordinates
/// let y = m.retract(&x, &omega, 0.3);
/// assert!(m.offmanifold(&y) < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnitaryLie {
    points: Unitary,
}

impl UnitaryLie {
    /// U(n) with Lie-algebra tangents and the polar retraction.
    ///
    /// # Panics
    /// If n = 0; see [`UnitaryLie::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n).expect("UnitaryLie::new: need n ≥ 1")
    }

    /// U(n) with Lie-algebra tangents; an error if n = 0.
    pub fn try_new(n: usize) -> Result<Self, ManifoldError> {
        Unitary::try_new(n, crate::Retraction::Polar).map(|points| UnitaryLie { points })
    }
}

impl Manifold for UnitaryLie {
    fn shape(&self) -> (usize, usize) {
        self.points.shape()
    }

    fn dim(&self) -> usize {
        self.points.dim()
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        // Ω = skew(XᴴZ) = ½(XᴴZ − ZᴴX).
        matmul(
            fmut(out),
            faer::Accum::Replace,
            fref(x).adjoint(),
            fref(z),
            C64::new(1.0, 0.0),
            faer::Par::Seq,
        );
        skew_in_place(out);
    }

    fn tangency_error(&self, _x: &CMat, xi: &CMat) -> f64 {
        // Coordinates must be skew-Hermitian: ‖herm(Ω)‖.
        ((xi + xi.adjoint()) * C64::new(0.5, 0.0)).norm()
    }

    fn ambient_tangent(&self, x: &CMat, xi: &CMat) -> CMat {
        x * xi
    }

    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        // skew(Xᴴ A Bᴴ) = ½((XᴴA)Bᴴ − B(XᴴA)ᴴ): O(n² r).
        factored_skew(x, a, b, out);
    }

    fn factored_tangents(&self) -> Option<&dyn FactoredTangents> {
        Some(self)
    }

    fn inner_transported(&self, _x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the identity on Ω.
        crate::linalg::inner(xi, old)
    }

    fn transport_into(&self, _x_new: &CMat, xi: &CMat, out: &mut CMat) {
        out.copy_from(xi);
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        match UnitaryPolarCurve::from_algebra(x, xi) {
            Some(c) => c.at(t),
            None => polar(x + x * xi * C64::new(t, 0.0)),
        }
    }

    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        if let Some(c) = UnitaryPolarCurve::from_algebra(x, xi) {
            return Box::new(c);
        }
        Box::new(PlainCurve {
            manifold: self,
            x,
            xi,
        })
    }

    fn nearest_point(&self, a: &CMat) -> CMat {
        self.points.nearest_point(a)
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        self.points.random_point(rng)
    }

    fn offmanifold(&self, x: &CMat) -> f64 {
        self.points.offmanifold(x)
    }
}

/// Lie coordinates of a gradient through x·B: grad = skew(Xᴴ A Bᴴ) = skew(C Bᴴ) with
/// C = XᴴA, and the transport is the identity on Ω, so a CG direction is skew(D Bᴴ) for
/// an n × r D. The metric is Euclidean on Ω.
impl FactoredTangents for UnitaryLie {
    fn gradient_factor_into(&self, x: &CMat, a: &CMat, c: &mut CMat) {
        crate::linalg::adjoint_times(x, a, c);
    }

    fn inner_of_factors(&self, _x: &CMat, p: &CMat, q: &CMat, b: &CMat) -> FactoredInner {
        crate::linalg::skew_factor_inner(p, q, b)
    }

    fn form_from_factor(&self, _x: &CMat, p: &CMat, b: &CMat, out: &mut CMat) {
        crate::linalg::skew_of_factors(p, b, out);
    }

    fn curve_from_factor<'a>(
        &'a self,
        x: &'a CMat,
        d: &CMat,
        b: &CMat,
    ) -> Option<Box<dyn RetractionCurve + 'a>> {
        UnitaryPolarCurve::from_factor(x, d, b)
            .map(|c| Box::new(c) as Box<dyn RetractionCurve + 'a>)
    }
}

/// S ← ½(S − Sᴴ).
pub(crate) fn skew_in_place(s: &mut CMat) {
    let n = s.nrows();
    for j in 0..n {
        s[(j, j)].re = 0.0;
        for i in 0..j {
            let v = (s[(i, j)] - s[(j, i)].conj()) * 0.5;
            s[(i, j)] = v;
            s[(j, i)] = -v.conj();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaussian_matrix;
    use rand::SeedableRng;

    fn c(re: f64) -> C64 {
        C64::new(re, 0.0)
    }

    /// Coordinates are tangent when skew-Hermitian; the error is ‖herm(Ω)‖_F exactly (the
    /// identity: √n; a skew-Hermitian matrix: 0).
    #[test]
    fn the_tangency_error_is_the_hermitian_part() {
        let n = 4;
        let m = UnitaryLie::new(n);
        let x = CMat::identity(n, n);
        let e = m.tangency_error(&x, &CMat::identity(n, n));
        assert!((e - (n as f64).sqrt()).abs() <= 1e-15, "{e}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let g = gaussian_matrix(&mut rng, n, n);
        let skew = (&g - g.adjoint()) * c(0.5);
        assert_eq!(m.tangency_error(&x, &skew), 0.0);
    }

    /// Coordinates that are not skew-Hermitian (so no curve is built from them) are
    /// retracted as polar(X + tXΩ), the same map as for tangent ones.
    #[test]
    fn a_non_tangent_direction_is_retracted_as_the_polar_factor() {
        let n = 5;
        let m = UnitaryLie::new(n);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let x = m.random_point(&mut rng);
        let omega = gaussian_matrix(&mut rng, n, n);
        let t = 0.3;
        let y = m.retract(&x, &omega, t);
        let expected = polar(&x + &x * &omega * c(t));
        let d = (&y - &expected).norm();
        assert!(d <= 1e-13, "{d}");
        assert!(m.offmanifold(&y) <= 1e-13);
    }

    /// The nearest point and the distance from the manifold are U(n)'s: a unitary is its
    /// own nearest point, 2X is at distance ‖(2X)ᴴ(2X) − I‖ = 3√n from it.
    #[test]
    fn nearest_point_and_offmanifold_are_those_of_the_group() {
        let n = 3;
        let m = UnitaryLie::new(n);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let x = m.random_point(&mut rng);
        assert!((m.nearest_point(&x) - &x).norm() <= 1e-13);
        assert!((m.nearest_point(&(&x * c(2.0))) - &x).norm() <= 1e-13);
        let a = gaussian_matrix(&mut rng, n, n);
        assert_eq!(m.nearest_point(&a), Unitary::new(n).nearest_point(&a));
        assert!(m.offmanifold(&x) <= 1e-13);
        let off = m.offmanifold(&(&x * c(2.0)));
        assert_eq!(off, Unitary::new(n).offmanifold(&(&x * c(2.0))));
        assert!((off - 3.0 * (n as f64).sqrt()).abs() <= 1e-12, "{off}");
    }
}
