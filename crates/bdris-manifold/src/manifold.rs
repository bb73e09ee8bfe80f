//! The manifold abstraction: a small set of operations, as in Manopt.

use crate::CMat;
use crate::error::ManifoldError;
use crate::linalg::inner;
use rand::Rng;

/// Which retraction a manifold uses to map a tangent step back onto the manifold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Retraction {
    /// The polar factor of X + ξ (the nearest point in Frobenius norm): what the paper's
    /// eq. 68 means. Second order; costs an SVD.
    #[default]
    Polar,
    /// The Q factor of X + ξ with the sign fix (diag R > 0). First order; costs a QR,
    /// several times cheaper than an SVD.
    Qr,
}

/// A Riemannian submanifold of ℂ^{n×p} with the metric ⟨A, B⟩ = Re tr(Aᴴ B).
///
/// Implementations write into caller-provided buffers where they can. The manifolds of
/// this crate hold no interior scratch, so they are `Send + Sync`.
pub trait Manifold {
    /// Shape `(n, p)` of a point.
    fn shape(&self) -> (usize, usize);

    /// Real dimension of the manifold.
    fn dim(&self) -> usize;

    /// Riemannian metric: ⟨A, B⟩ = Re tr(Aᴴ B) (real, never complex).
    fn inner(&self, _x: &CMat, a: &CMat, b: &CMat) -> f64 {
        inner(a, b)
    }

    /// Norm of a tangent vector.
    fn norm(&self, x: &CMat, a: &CMat) -> f64 {
        self.inner(x, a, a).sqrt()
    }

    /// Orthogonal projection of an ambient `z` onto the tangent space at `x`, into `out`,
    /// in the manifold's representation of tangent vectors: the ambient matrix ξ itself
    /// for every manifold here except [`UnitaryLie`](crate::UnitaryLie), which keeps the
    /// Lie-algebra coordinates Ω of ξ = XΩ.
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat);

    /// How far `xi` is from being a tangent vector at `x` in this manifold's
    /// representation (0 for one): by default ‖ξ − P_x(ξ)‖_F.
    fn tangency_error(&self, x: &CMat, xi: &CMat) -> f64 {
        (xi - self.project(x, xi)).norm()
    }

    /// The ambient matrix of the tangent vector `xi` at `x` (an n × p matrix whose
    /// first-order step x + tξ the retraction follows): `xi` itself by default.
    fn ambient_tangent(&self, _x: &CMat, xi: &CMat) -> CMat {
        xi.clone()
    }

    /// Projection, allocating the result.
    fn project(&self, x: &CMat, z: &CMat) -> CMat {
        let mut out = z.clone();
        self.project_into(x, z, &mut out);
        out
    }

    /// Riemannian gradient from the Euclidean gradient (the projection, for these
    /// embedded submanifolds with the induced metric).
    fn egrad_to_rgrad_into(&self, x: &CMat, egrad: &CMat, out: &mut CMat) {
        self.project_into(x, egrad, out);
    }

    /// The Riemannian gradient from a Euclidean gradient given by its factors, G = A·Bᴴ
    /// (A and B n × r; [`ProductForm::cost_and_gradient_factor`](crate::ProductForm)), into
    /// `out`. The default forms G and projects it; U(n) and the circle override it with
    /// O(n² r) and O(n r) formulas.
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        let g = a * b.adjoint();
        self.egrad_to_rgrad_into(x, &g, out);
    }

    /// This manifold's tangent vectors of the low-rank form skew(C·Bᴴ), where it keeps
    /// them ([`FactoredTangents`]; U(n) in Lie coordinates, [`UnitaryLie`](crate::UnitaryLie)):
    /// conjugate gradient then carries a problem's gradient and its direction by their
    /// n × r factors. Default `None`: tangent vectors are always formed.
    fn factored_tangents(&self) -> Option<&dyn FactoredTangents> {
        None
    }

    /// ⟨ξ, T(old)⟩ at `x_new` for ξ tangent at `x_new` and `old` tangent at the previous
    /// point: what the Polak–Ribière rule needs. The default transports and takes the
    /// inner product. Where the transport is the orthogonal projection in the metric
    /// (every manifold of this crate) this is ⟨ξ, old⟩, with no transport: the manifolds
    /// here override it so.
    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        let mut t = old.clone();
        self.transport_into(x_new, old, &mut t);
        self.inner(x_new, xi, &t)
    }

    /// R_x(t ξ): a point on the manifold.
    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat;

    /// The retraction curve t ↦ R_x(t ξ) for one point and direction, prepared once for
    /// the several steps a line search tries. The default calls [`Manifold::retract`] at
    /// every t; a manifold overrides it where work can be shared across steps (U(n) with
    /// the polar retraction: one eigendecomposition per curve instead of one per step).
    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        Box::new(PlainCurve {
            manifold: self,
            x,
            xi,
        })
    }

    /// Vector transport of `xi` (tangent at the old point) to the tangent space at
    /// `x_new`, by projection, into `out`.
    fn transport_into(&self, x_new: &CMat, xi: &CMat, out: &mut CMat) {
        self.project_into(x_new, xi, out);
    }

    /// The point of the manifold nearest to an ambient `a` in Frobenius norm (the polar
    /// factor for unitary and Stiefel matrices, the phases of the diagonal for the circle,
    /// block by block for block-diagonal unitaries): how a designed matrix of a larger
    /// set becomes a start on a smaller one.
    fn nearest_point(&self, a: &CMat) -> CMat;

    /// A random point (Haar-distributed where that makes sense).
    fn random_point(&self, rng: &mut dyn Rng) -> CMat;

    /// A random unit-norm tangent vector at `x`.
    fn random_tangent(&self, x: &CMat, rng: &mut dyn Rng) -> CMat {
        let (n, p) = self.shape();
        let z = crate::linalg::gaussian_matrix(rng, n, p);
        let mut t = self.project(x, &z);
        let nrm = self.norm(x, &t);
        if nrm > 0.0 {
            t /= num_complex::Complex::new(nrm, 0.0);
            // A draw almost normal to the tangent space leaves a normal residual at the
            // rounding level of the draw, which the normalization magnifies: project the
            // unit vector once more.
            t = self.project(x, &t);
            let nrm = self.norm(x, &t);
            if nrm > 0.0 {
                t /= num_complex::Complex::new(nrm, 0.0);
            }
        }
        t
    }

    /// How far `x` is off the manifold (0 on it), e.g. ‖XᴴX − I‖_F; it includes the size
    /// of any entry that must be zero (off-diagonal parts for the circle and block
    /// manifolds). Not a distance between two points (Manopt's name for this measure).
    fn offmanifold(&self, x: &CMat) -> f64;

    /// Checks shape and that `offmanifold(x) ≤ tol`.
    fn check_point(&self, x: &CMat, tol: f64) -> Result<(), ManifoldError> {
        check_shape(self.shape(), x, "point")?;
        let deviation = self.offmanifold(x);
        if deviation <= tol {
            Ok(())
        } else {
            Err(ManifoldError::NotOnManifold {
                what: "point",
                deviation,
                tolerance: tol,
            })
        }
    }
}

/// Tangent vectors kept by their n × r factor C: ξ = skew(C·Bᴴ) = ½(C·Bᴴ − B·Cᴴ) for the
/// fixed right factor B of a problem whose cost depends on x only through x·B
/// ([`ProductForm::right_factor`](crate::ProductForm::right_factor)), with the identity as
/// vector transport on the factors. The four operations belong together: a manifold
/// that keeps this form implements all of them ([`Manifold::factored_tangents`]), and
/// the solver carries a tangent vector as its factor alone while inner products from
/// factors are accurate, forming it ([`FactoredTangents::form_from_factor`]) where they are not.
pub trait FactoredTangents {
    /// The factor C of the Riemannian gradient, grad = skew(C·Bᴴ), from the factor A of
    /// the Euclidean gradient G = A·Bᴴ, into `c` (n × r).
    fn gradient_factor_into(&self, x: &CMat, a: &CMat, c: &mut CMat);

    /// ⟨skew(P·Bᴴ), skew(Q·Bᴴ)⟩ from r × r Gram matrices in O(n r²) instead of forming
    /// the vectors, with a bound on its rounding error (the formula cancels where ξ is
    /// small against P and B, near a critical point).
    fn inner_of_factors(&self, x: &CMat, p: &CMat, q: &CMat, b: &CMat) -> FactoredInner;

    /// The tangent vector skew(P·Bᴴ) of the factor P, in the manifold's representation,
    /// into `out`.
    fn form_from_factor(&self, x: &CMat, p: &CMat, b: &CMat, out: &mut CMat);

    /// The retraction curve along skew(D·Bᴴ) built from the factors, where they make it
    /// cheaper than [`Manifold::curve`] of the formed vector; `None`: the solver forms
    /// the vector and uses that.
    fn curve_from_factor<'a>(
        &'a self,
        x: &'a CMat,
        d: &CMat,
        b: &CMat,
    ) -> Option<Box<dyn RetractionCurve + 'a>>;
}

/// An inner product computed from factors ([`FactoredTangents::inner_of_factors`]): its value and a
/// bound on the value's rounding error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FactoredInner {
    /// ⟨ξ_P, ξ_Q⟩.
    pub value: f64,
    /// |computed − exact| ≤ this (a worst-case bound, n ε ‖P‖‖Q‖‖B‖² in size).
    pub error_bound: f64,
}

/// A retraction curve t ↦ R_x(t ξ) ([`Manifold::curve`]).
pub trait RetractionCurve {
    /// The point at step t.
    fn at(&self, t: f64) -> CMat;

    /// Prepares [`RetractionCurve::product_at`] for a fixed right factor `b` (n × r);
    /// `false` when this curve has no cheaper way to R_x(tξ)·b than forming the point
    /// (the default).
    fn prepare_product(&mut self, _b: &CMat) -> bool {
        false
    }

    /// R_x(tξ)·b for the `b` of the last successful [`RetractionCurve::prepare_product`]
    /// (`None` without one).
    fn product_at(&self, _t: f64) -> Option<CMat> {
        None
    }
}

/// The curve by [`Manifold::retract`] at every step (the default, and the fallback of
/// the overrides).
pub(crate) struct PlainCurve<'a, M: ?Sized> {
    pub(crate) manifold: &'a M,
    pub(crate) x: &'a CMat,
    pub(crate) xi: &'a CMat,
}

impl<M: Manifold + ?Sized> RetractionCurve for PlainCurve<'_, M> {
    fn at(&self, t: f64) -> CMat {
        self.manifold.retract(self.x, self.xi, t)
    }
}

pub(crate) fn check_shape(
    shape: (usize, usize),
    x: &CMat,
    what: &'static str,
) -> Result<(), ManifoldError> {
    if x.shape() == shape {
        Ok(())
    } else {
        Err(ManifoldError::Shape {
            what,
            expected_rows: shape.0,
            expected_cols: shape.1,
            rows: x.nrows(),
            cols: x.ncols(),
        })
    }
}
