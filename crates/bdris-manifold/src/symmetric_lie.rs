//! The symmetric unitary matrices with tangent vectors in Lie-algebra coordinates: ξ = ΘΩ
//! kept as Ω, as [`UnitaryLie`](crate::UnitaryLie) keeps U(n)'s.

use crate::error::ManifoldError;
use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::linalg::{UnitaryPolarCurve, polar, skew_of_factors};
use crate::manifold::{Manifold, PlainCurve, RetractionCurve};
use crate::symmetric::{SymmetricCurve, SymmetricUnitary, symmetrize};
use crate::unitary_lie::skew_in_place;
use crate::{C64, CMat};
use faer::Accum::Replace;
use faer::linalg::matmul::matmul;
use rand::Rng;

/// The symmetric unitary matrices of size n (the points, metric and nearest point of
/// [`SymmetricUnitary`]), with a tangent vector ξ = ΘΩ at Θ kept as its skew-Hermitian
/// coordinates Ω = Θᴴξ. ξ is symmetric exactly when Ω = τ(Ω) := Θ̄ ΩᵀΘ (τ is an
/// involution and an isometry, so ½(Ω + τ(Ω)) is the orthogonal projection onto the
/// tangent coordinates).
///
/// What the coordinates buy: the retraction is U(n)'s polar curve Θ·f(tΩ), f(x) =
/// (1 + x)(1 − x²)^(−½), which stays symmetric (Ωᵀ = ΘΩΘ⁻¹ for a tangent Ω, so
/// (Θ f(Ω))ᵀ = f(Ωᵀ)Θ = Θ f(Ω)); and a direction Ω is still tangent at the point it leads
/// to (f has real coefficients and f(−x) = f(x)⁻¹, so with F = f(tΩ), conj(F) = ΘF⁻¹Θ⁻¹
/// and τ at ΘF gives F⁻¹ΩF = Ω). So conjugate gradient's transport is the identity on Ω,
/// exact for its direction; an old gradient carried so is paired only with tangent
/// vectors, where the identity and the projection give the same inner product. A gradient
/// through Θ·B (n × r) costs O(n² r): with G = A·Bᴴ it is skew(½[ΘᴴA, −Ā]·[B, conj(ΘB)]ᴴ).
/// Against [`SymmetricUnitary`] (ambient tangents): no n × n product for the transport, the
/// curve's Ω without one, and while Ω has low rank a thin eigendecomposition; the iterates
/// differ beyond rounding (another transport), the optimum does not.
///
/// ```
/// use bdris_manifold::{Manifold, SymmetricUnitaryLie};
/// use rand::SeedableRng;
///
/// let m = SymmetricUnitaryLie::new(5);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let x = m.random_point(&mut rng);
/// let omega = m.random_tangent(&x, &mut rng);
/// assert!((&omega + omega.adjoint()).norm() < 1e-14); // skew-Hermitian coordinates
/// let y = m.retract(&x, &omega, 0.7);
/// assert!((&y - y.transpose()).norm() == 0.0 && m.offmanifold(&y) < 1e-13);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SymmetricUnitaryLie {
    points: SymmetricUnitary,
}

impl SymmetricUnitaryLie {
    /// The symmetric unitary matrices of size n, Lie-algebra tangents.
    ///
    /// # Panics
    /// If n = 0; see [`SymmetricUnitaryLie::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n).expect("SymmetricUnitaryLie::new: need n ≥ 1")
    }

    /// The symmetric unitary matrices of size n, Lie-algebra tangents; an error if n = 0.
    pub fn try_new(n: usize) -> Result<Self, ManifoldError> {
        SymmetricUnitary::try_new(n).map(|points| SymmetricUnitaryLie { points })
    }

    fn n(&self) -> usize {
        self.points.shape().0
    }
}

/// `w` ← ½(Ω + Θ̄ ΩᵀΘ) in place, made exactly skew-Hermitian.
fn onto_tangent(x: &CMat, w: &mut CMat) {
    let n = x.nrows();
    let one = C64::new(1.0, 0.0);
    let xc = x.map(|z| z.conj());
    let mut t = CMat::zeros(n, n);
    matmul(
        fmut(&mut t),
        Replace,
        fref(&xc),
        fref(w).transpose(),
        one,
        SEQ,
    );
    let mut tau = CMat::zeros(n, n);
    matmul(fmut(&mut tau), Replace, fref(&t), fref(x), one, SEQ);
    *w += tau;
    *w *= C64::new(0.5, 0.0);
    skew_in_place(w);
}

impl Manifold for SymmetricUnitaryLie {
    fn shape(&self) -> (usize, usize) {
        self.points.shape()
    }

    fn dim(&self) -> usize {
        self.points.dim()
    }

    /// Ω = ½(W + τ(W)) for W = skew(ΘᴴZ): the coordinates of the projection of Z.
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        matmul(
            fmut(out),
            Replace,
            fref(x).adjoint(),
            fref(z),
            C64::new(1.0, 0.0),
            SEQ,
        );
        skew_in_place(out);
        onto_tangent(x, out);
    }

    /// ‖Ω − P(Ω)‖ for the projection in coordinates, ½(skew Ω + τ(skew Ω)): the
    /// Hermitian part and the τ-antisymmetric part of Ω.
    fn tangency_error(&self, x: &CMat, xi: &CMat) -> f64 {
        let mut p = xi.clone();
        skew_in_place(&mut p);
        onto_tangent(x, &mut p);
        (xi - p).norm()
    }

    fn ambient_tangent(&self, x: &CMat, xi: &CMat) -> CMat {
        x * xi
    }

    /// skew(C₂ B₂ᴴ) with C₂ = ½[ΘᴴA, −Ā], B₂ = [B, conj(ΘB)]: τ(skew(C Bᴴ)) =
    /// −skew(conj(ΘC)·conj(ΘB)ᴴ) and ΘC = A for C = ΘᴴA.
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        let (n, r) = (self.n(), a.ncols());
        let one = C64::new(1.0, 0.0);
        let mut c = CMat::zeros(n, 2 * r);
        let mut bb = CMat::zeros(n, 2 * r);
        matmul(
            fmut(&mut c).subcols_mut(0, r),
            Replace,
            fref(x).adjoint(),
            fref(a),
            C64::new(0.5, 0.0),
            SEQ,
        );
        matmul(
            fmut(&mut bb).subcols_mut(r, r),
            Replace,
            fref(x),
            fref(b),
            one,
            SEQ,
        );
        for j in 0..r {
            for i in 0..n {
                c[(i, r + j)] = -a[(i, j)].conj() * 0.5;
                bb[(i, j)] = b[(i, j)];
                bb[(i, r + j)] = bb[(i, r + j)].conj();
            }
        }
        skew_of_factors(&c, &bb, out);
        skew_in_place(out);
    }

    fn inner_transported(&self, _x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the identity on Ω.
        crate::linalg::inner(xi, old)
    }

    fn transport_into(&self, _x_new: &CMat, xi: &CMat, out: &mut CMat) {
        out.copy_from(xi);
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let mut y = match UnitaryPolarCurve::from_algebra(x, xi) {
            Some(c) => c.at(t),
            None => polar(x + x * xi * C64::new(t, 0.0)),
        };
        symmetrize(&mut y);
        y
    }

    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        match UnitaryPolarCurve::from_algebra(x, xi) {
            // The curve of `SymmetricUnitary` (one block): U(n)'s polar curve, made
            // exactly symmetric.
            Some(inner) => Box::new(SymmetricCurve {
                inner,
                manifold: &self.points,
            }),
            None => Box::new(PlainCurve {
                manifold: self,
                x,
                xi,
            }),
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaussian_matrix;
    use rand::SeedableRng;

    /// τ-symmetry of Lie coordinates Ω at Θ: ‖Ω − Θ̄ΩᵀΘ‖.
    fn asymmetry(x: &CMat, w: &CMat) -> f64 {
        (w - x.map(|z| z.conj()) * w.transpose() * x).norm()
    }

    /// The projection's coordinates are those of [`SymmetricUnitary`]'s projection
    /// (Θᴴ P_sym(Z)), skew-Hermitian and τ-symmetric; the gradient from factors equals
    /// the projection of the formed A·Bᴴ (1e-13 relative: a few n × r products).
    #[test]
    fn the_coordinates_are_those_of_the_ambient_projection() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for n in [1, 2, 5, 12] {
            let m = SymmetricUnitaryLie::new(n);
            let ambient = SymmetricUnitary::new(n);
            let x = m.random_point(&mut rng);
            let z = gaussian_matrix(&mut rng, n, n);
            let w = m.project(&x, &z);
            let want = x.adjoint() * ambient.project(&x, &z);
            assert!(
                (&w - &want).norm() <= 1e-13 * (1.0 + want.norm()),
                "n = {n}"
            );
            assert!((&w + w.adjoint()).norm() == 0.0);
            assert!(asymmetry(&x, &w) <= 1e-13 * (1.0 + w.norm()));
            assert!((m.ambient_tangent(&x, &w) - ambient.project(&x, &z)).norm() <= 1e-12);
            let (a, b) = (
                gaussian_matrix(&mut rng, n, 3),
                gaussian_matrix(&mut rng, n, 3),
            );
            let mut fast = CMat::zeros(n, n);
            m.factored_rgrad_into(&x, &a, &b, &mut fast);
            let formed = m.project(&x, &(&a * b.adjoint()));
            assert!(
                (&fast - &formed).norm() <= 1e-13 * (1.0 + formed.norm()),
                "n = {n}"
            );
        }
    }

    /// The tangency error is the size of what the projection removes: 0 for projected
    /// coordinates, ‖H‖ for a Hermitian H and ‖A‖ for a skew-Hermitian A with τ(A) = −A
    /// (both project to 0). Coordinates that are not tangent are retracted as the
    /// symmetrized polar factor of Θ(I + tΩ). The nearest point and the distance from the
    /// manifold are [`SymmetricUnitary`]'s (2Θ is 3√n off and Θ its nearest point).
    #[test]
    fn tangency_non_tangent_steps_and_the_points_are_the_symmetric_unitaries() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let n = 6;
        let m = SymmetricUnitaryLie::new(n);
        let ambient = SymmetricUnitary::new(n);
        let x = m.random_point(&mut rng);
        let w = m.project(&x, &gaussian_matrix(&mut rng, n, n));
        assert!(m.tangency_error(&x, &w) <= 1e-13 * w.norm());
        let g = gaussian_matrix(&mut rng, n, n);
        let h = (&g + g.adjoint()) * C64::new(0.5, 0.0);
        assert!((m.tangency_error(&x, &h) - h.norm()).abs() <= 1e-12 * h.norm());
        let mut s = (&g - g.adjoint()) * C64::new(0.5, 0.0);
        let tau = x.map(|z| z.conj()) * s.transpose() * &x;
        s = (&s - tau) * C64::new(0.5, 0.0);
        assert!((m.tangency_error(&x, &s) - s.norm()).abs() <= 1e-12 * s.norm());
        let t = 0.4;
        let mut want = polar(&x + &x * &g * C64::new(t, 0.0));
        symmetrize(&mut want);
        assert!((m.retract(&x, &g, t) - want).norm() <= 1e-12);
        assert!((m.nearest_point(&x) - &x).norm() <= 1e-13);
        let twice = &x * C64::new(2.0, 0.0);
        assert!((m.nearest_point(&twice) - &x).norm() <= 1e-13);
        assert_eq!(m.nearest_point(&g), ambient.nearest_point(&g));
        assert!(m.offmanifold(&x) <= 1e-13);
        let off = m.offmanifold(&twice);
        assert_eq!(off, ambient.offmanifold(&twice));
        assert!((off - 3.0 * (n as f64).sqrt()).abs() <= 1e-12, "{off}");
    }

    /// The identity transport is exact for the direction: a tangent Ω at Θ is still
    /// tangent (τ-symmetric) at every point Θ·f(tΩ) of its curve, and the points are
    /// symmetric unitary (n = 8, t up to 3: 1e-12).
    #[test]
    fn a_direction_stays_tangent_along_its_curve() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let m = SymmetricUnitaryLie::new(8);
        let x = m.random_point(&mut rng);
        let w = m.random_tangent(&x, &mut rng);
        let curve = m.curve(&x, &w);
        for t in [0.1, 0.7, 3.0] {
            let y = curve.at(t);
            assert_eq!(y, y.transpose());
            assert!(m.offmanifold(&y) <= 1e-12, "t = {t}");
            assert!(asymmetry(&y, &w) <= 1e-12, "t = {t}: {}", asymmetry(&y, &w));
            assert!((m.retract(&x, &w, t) - &y).norm() <= 1e-12);
        }
    }
}
