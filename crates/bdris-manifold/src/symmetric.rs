//! Symmetric unitary matrices {Θ ∈ U(n) : Θ = Θᵀ}: the scattering matrices of lossless
//! reciprocal networks (a reciprocal fully-connected BD-RIS).

use crate::error::ManifoldError;
use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::linalg::{UnitaryPolarCurve, gaussian_matrix, orthonormality_error, polar, qf};
use crate::manifold::{Manifold, PlainCurve, RetractionCurve};
use crate::{C64, CMat};
use faer::Accum::{Add, Replace};
use faer::linalg::matmul::matmul;
use rand::Rng;

/// The symmetric unitary matrices of size n, a submanifold of U(n) of real dimension
/// n(n + 1)/2 (U(n)/O(n): every point is U Uᵀ for a unitary U, Takagi's factorization).
///
/// Tangent space at Θ: {ξ : ξ = ξᵀ, Θᴴξ skew-Hermitian}, the intersection of the
/// symmetric matrices with U(n)'s tangent space. The two orthogonal projections commute
/// there (for symmetric Θ, P_U maps symmetric matrices to symmetric ones), so the
/// projection of Z is P_U(sym Z) = ½(S − Θ Sᴴ Θ) with S = ½(Z + Zᵀ). Retraction: the polar
/// factor of Θ + tξ, which is symmetric when Θ + tξ is (for A = W Σ Wᵀ it is W Wᵀ), made
/// exactly symmetric; vector transport by projection. The nearest point to any A is the
/// polar factor of sym(A) (the antisymmetric part of A is orthogonal to every symmetric Θ).
///
/// ```
/// use bdris_manifold::{Manifold, SymmetricUnitary};
/// use rand::SeedableRng;
///
/// let m = SymmetricUnitary::new(5);
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let x = m.random_point(&mut rng);
/// assert!((&x - x.transpose()).norm() == 0.0 && m.offmanifold(&x) < 1e-13);
/// let xi = m.random_tangent(&x, &mut rng);
/// let y = m.retract(&x, &xi, 0.7);
/// assert!((&y - y.transpose()).norm() == 0.0 && m.offmanifold(&y) < 1e-13);
/// ```
///
/// [`SymmetricUnitary::block_diagonal`] is the same set block by block: the reciprocal
/// group-connected BD-RIS, diag(Θ₁, …, Θ_{n/g}) with each g × g block symmetric unitary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SymmetricUnitary {
    n: usize,
    /// The block size (n: one block).
    g: usize,
}

impl SymmetricUnitary {
    /// The symmetric unitary matrices of size n.
    ///
    /// # Panics
    /// If n = 0; see [`SymmetricUnitary::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n).expect("SymmetricUnitary::new: need n ≥ 1")
    }

    /// The symmetric unitary matrices of size n; an error if n = 0.
    pub fn try_new(n: usize) -> Result<Self, ManifoldError> {
        if n == 0 {
            return Err(ManifoldError::Invalid {
                field: "n",
                reason: "symmetric unitary matrices need n ≥ 1".into(),
            });
        }
        Ok(SymmetricUnitary { n, g: n })
    }

    /// Block-diagonal with symmetric unitary blocks of size g (g divides n): a reciprocal
    /// group-connected surface. g = n is [`SymmetricUnitary::try_new`], g = 1 the
    /// unit-modulus diagonals.
    pub fn block_diagonal(n: usize, g: usize) -> Result<Self, ManifoldError> {
        if g == 0 || n == 0 || n % g != 0 {
            return Err(ManifoldError::Invalid {
                field: "group size",
                reason: format!("{g} does not divide {n}"),
            });
        }
        Ok(SymmetricUnitary { n, g })
    }

    /// The block size (n for one block).
    pub fn group_size(&self) -> usize {
        self.g
    }

    /// The offsets of the blocks.
    fn offsets(&self) -> impl Iterator<Item = usize> {
        (0..self.n).step_by(self.g)
    }

    /// Per block, the polar factor of sym(A_b), exactly symmetric: the nearest point, and
    /// (for A = Θ + tξ, symmetric) the retraction; zero outside the blocks.
    fn blockwise_polar(&self, a: &CMat) -> CMat {
        let g = self.g;
        let mut y = CMat::zeros(self.n, self.n);
        for o in self.offsets() {
            let mut b = a.view((o, o), (g, g)).into_owned();
            symmetrize(&mut b);
            let mut p = polar(b);
            symmetrize(&mut p);
            y.view_mut((o, o), (g, g)).copy_from(&p);
        }
        y
    }

    /// Zeros every entry outside the blocks (nothing to do for one block).
    fn keep_blocks(&self, a: &mut CMat) {
        if self.g == self.n {
            return;
        }
        let g = self.g;
        for j in 0..self.n {
            for i in 0..self.n {
                if i / g != j / g {
                    a[(i, j)] = C64::new(0.0, 0.0);
                }
            }
        }
    }

    /// ‖the entries outside the blocks‖_F.
    fn off_blocks(&self, a: &CMat) -> f64 {
        let g = self.g;
        let mut s = 0.0;
        for j in 0..self.n {
            for i in 0..self.n {
                if i / g != j / g {
                    s += a[(i, j)].norm_sqr();
                }
            }
        }
        s.sqrt()
    }
}

/// ½(A + Aᵀ) in place, for square A (exactly symmetric afterwards).
pub(crate) fn symmetrize(a: &mut CMat) {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..j {
            let v = (a[(i, j)] + a[(j, i)]) * 0.5;
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
}

/// ‖A − Aᵀ‖_F.
fn asymmetry(a: &CMat) -> f64 {
    let n = a.nrows();
    let mut s = 0.0;
    for j in 0..n {
        for i in 0..j {
            s += 2.0 * (a[(i, j)] - a[(j, i)]).norm_sqr();
        }
    }
    s.sqrt()
}

impl Manifold for SymmetricUnitary {
    fn shape(&self) -> (usize, usize) {
        (self.n, self.n)
    }

    fn dim(&self) -> usize {
        (self.n / self.g) * self.g * (self.g + 1) / 2
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        if self.g < self.n {
            // Block by block: g × g products.
            let g = self.g;
            out.fill(C64::new(0.0, 0.0));
            for o in self.offsets() {
                let mut sb = z.view((o, o), (g, g)).into_owned();
                symmetrize(&mut sb);
                let xb = x.view((o, o), (g, g));
                let xs = xb * sb.adjoint();
                let mut ob = (&sb - xs * xb) * C64::new(0.5, 0.0);
                symmetrize(&mut ob);
                out.view_mut((o, o), (g, g)).copy_from(&ob);
            }
            return;
        }
        // S = sym(Z); out = ½(S − X Sᴴ X): two n × n products.
        let mut s = z.clone();
        symmetrize(&mut s);
        self.keep_blocks(&mut s);
        let mut xs = CMat::zeros(self.n, self.n);
        let half = C64::new(0.5, 0.0);
        matmul(
            fmut(&mut xs),
            Replace,
            fref(x),
            fref(&s).adjoint(),
            one(),
            SEQ,
        );
        out.copy_from(&s);
        out.scale_mut(0.5);
        matmul(fmut(out), Add, fref(&xs), fref(x), -half, SEQ);
        // Exactly symmetric (the product is symmetric only to rounding), and block
        // diagonal (a product of block-diagonal matrices).
        symmetrize(out);
        self.keep_blocks(out);
    }

    /// For G = A·Bᴴ: sym(G) = ½(A Bᴴ + B̄ Aᵀ) and Θ sym(G)ᴴ Θ = ½(P Qᵀ + Q Pᵀ) with
    /// P = Θ B, Q = Θ Ā (Θᵀ = Θ), so the projection is ¼(T + Tᵀ) for T = A Bᴴ − P Qᵀ:
    /// three n × n × r products instead of two n × n × n ones.
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        if self.g < self.n {
            // Only the diagonal blocks of A·Bᴴ enter the projection.
            let g = self.g;
            let mut z = CMat::zeros(self.n, self.n);
            for o in self.offsets() {
                z.view_mut((o, o), (g, g))
                    .copy_from(&(a.rows(o, g) * b.rows(o, g).adjoint()));
            }
            self.project_into(x, &z, out);
            return;
        }
        let (n, r) = (self.n, a.ncols());
        let times = |m: &CMat| {
            let mut pm = CMat::zeros(n, r);
            matmul(fmut(&mut pm), Replace, fref(x), fref(m), one(), SEQ);
            pm
        };
        let p = times(b);
        let q = times(&a.map(|z| z.conj()));
        matmul(fmut(out), Replace, fref(a), fref(b).adjoint(), one(), SEQ);
        matmul(fmut(out), Add, fref(&p), fref(&q).transpose(), -one(), SEQ);
        for j in 0..n {
            for i in 0..j {
                let v = (out[(i, j)] + out[(j, i)]) * 0.25;
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
            out[(j, j)] *= 0.5;
        }
        self.keep_blocks(out);
    }

    fn inner_transported(&self, _x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the orthogonal projection and ξ is tangent at the new point:
        // ⟨ξ, P(old)⟩ = ⟨P(ξ), old⟩ = ⟨ξ, old⟩.
        crate::linalg::inner(xi, old)
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        if self.g < self.n {
            return self.blockwise_polar(&(x + xi * C64::new(t, 0.0)));
        }
        let mut y = polar(x + xi * C64::new(t, 0.0));
        symmetrize(&mut y);
        self.keep_blocks(&mut y);
        y
    }

    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        if self.g < self.n {
            // A step is n/g polar factors of g × g blocks: cheaper than one n × n
            // eigendecomposition shared by the trials.
            return Box::new(PlainCurve {
                manifold: self,
                x,
                xi,
            });
        }
        // ξ is tangent to U(n) too: U(n)'s polar curve is this manifold's retraction.
        match UnitaryPolarCurve::new(x, xi) {
            Some(inner) => Box::new(SymmetricCurve {
                inner,
                manifold: self,
            }),
            None => Box::new(PlainCurve {
                manifold: self,
                x,
                xi,
            }),
        }
    }

    fn nearest_point(&self, a: &CMat) -> CMat {
        // The entries outside the blocks and the antisymmetric part are orthogonal to
        // every point: the nearest is the polar factor of what is left.
        if self.g < self.n {
            return self.blockwise_polar(a);
        }
        let mut s = a.clone();
        symmetrize(&mut s);
        self.keep_blocks(&mut s);
        let mut y = polar(s);
        symmetrize(&mut y);
        self.keep_blocks(&mut y);
        y
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        // U Uᵀ for a Haar U: the circular orthogonal ensemble (block by block).
        let mut u = CMat::zeros(self.n, self.n);
        for b in (0..self.n).step_by(self.g) {
            let q = qf(gaussian_matrix(rng, self.g, self.g));
            u.view_mut((b, b), (self.g, self.g)).copy_from(&q);
        }
        let mut y = &u * u.transpose();
        symmetrize(&mut y);
        self.keep_blocks(&mut y);
        y
    }

    fn offmanifold(&self, x: &CMat) -> f64 {
        if x.nrows() != x.ncols() {
            return f64::INFINITY;
        }
        orthonormality_error(x)
            .hypot(asymmetry(x))
            .hypot(self.off_blocks(x))
    }
}

fn one() -> C64 {
    C64::new(1.0, 0.0)
}

/// U(n)'s polar curve along a symmetric tangent, its points made exactly symmetric
/// (products with a right factor are U(n)'s: symmetric to rounding).
pub(crate) struct SymmetricCurve<'a> {
    pub(crate) inner: UnitaryPolarCurve<'a>,
    pub(crate) manifold: &'a SymmetricUnitary,
}

impl RetractionCurve for SymmetricCurve<'_> {
    fn at(&self, t: f64) -> CMat {
        let mut y = self.inner.at(t);
        symmetrize(&mut y);
        self.manifold.keep_blocks(&mut y);
        y
    }

    fn prepare_product(&mut self, b: &CMat) -> bool {
        self.inner.prepare_product(b)
    }

    fn product_at(&self, t: f64) -> Option<CMat> {
        self.inner.product_at(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_projection_is_onto_the_intersection() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in [1, 2, 5, 17] {
            let m = SymmetricUnitary::new(n);
            let x = m.random_point(&mut rng);
            let z = gaussian_matrix(&mut rng, n, n);
            let p = m.project(&x, &z);
            // Symmetric, tangent to U(n) (XᴴP skew-Hermitian), idempotent.
            assert_eq!(asymmetry(&p), 0.0);
            let w = x.adjoint() * &p;
            assert!(
                (&w + w.adjoint()).norm() <= 1e-13 * (1.0 + p.norm()),
                "n = {n}"
            );
            assert!((m.project(&x, &p) - &p).norm() <= 1e-13 * (1.0 + p.norm()));
            // Z − P(Z) is orthogonal to the tangent space: to any projected direction.
            let q = m.project(&x, &gaussian_matrix(&mut rng, n, n));
            let r = crate::linalg::inner(&(&z - &p), &q);
            assert!(r.abs() <= 1e-12 * z.norm() * q.norm(), "n = {n}: {r}");
        }
        // The gradient from factors G = A Bᴴ is the projection of the formed G, for one
        // block and for blocks.
        for m in [
            SymmetricUnitary::new(12),
            SymmetricUnitary::block_diagonal(12, 4).unwrap(),
        ] {
            let x = m.random_point(&mut rng);
            let a = gaussian_matrix(&mut rng, 12, 3);
            let b = gaussian_matrix(&mut rng, 12, 3);
            let mut fast = CMat::zeros(12, 12);
            m.factored_rgrad_into(&x, &a, &b, &mut fast);
            let formed = m.project(&x, &(&a * b.adjoint()));
            assert!((&fast - &formed).norm() <= 1e-13 * formed.norm());
            assert_eq!(asymmetry(&fast), 0.0);
        }
        // The dimension: n(n + 1)/2 independent real directions (n = 3: 6).
        assert_eq!(SymmetricUnitary::new(3).dim(), 6);
    }

    #[test]
    fn nearest_point_of_a_symmetric_unitary_is_itself_and_of_others_is_on_the_manifold() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let m = SymmetricUnitary::new(9);
        let x = m.random_point(&mut rng);
        assert!((m.nearest_point(&x) - &x).norm() <= 1e-13);
        let y = m.nearest_point(&gaussian_matrix(&mut rng, 9, 9));
        assert!(m.offmanifold(&y) <= 1e-13);
        assert!(SymmetricUnitary::try_new(0).is_err());
        assert_eq!(m.offmanifold(&CMat::zeros(9, 4)), f64::INFINITY);
    }

    /// Blocks of g: g must divide n (n, g ≥ 1); the dimension counts each block's
    /// g(g + 1)/2, and a point has nothing outside its blocks.
    #[test]
    fn block_diagonal_sizes_are_checked_and_kept() {
        for (n, g) in [(6, 4), (6, 0), (0, 1), (0, 0), (5, 10)] {
            assert!(
                SymmetricUnitary::block_diagonal(n, g).is_err(),
                "({n}, {g})"
            );
        }
        let m = SymmetricUnitary::block_diagonal(6, 3).unwrap();
        assert_eq!((m.group_size(), m.dim()), (3, 12));
        assert_eq!(SymmetricUnitary::new(6).group_size(), 6);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let x = m.random_point(&mut rng);
        assert_eq!(m.off_blocks(&x), 0.0);
        assert!(m.offmanifold(&x) <= 1e-13);
        // A full symmetric unitary is off the block manifold.
        let full = SymmetricUnitary::new(6).random_point(&mut rng);
        assert!(m.offmanifold(&full) > 0.1);
        // A unitary that is not symmetric is off both: its asymmetry counts.
        let u = crate::Unitary::new(6).random_point(&mut rng);
        let asym = (&u - u.transpose()).norm();
        assert!(asym > 0.1 && SymmetricUnitary::new(6).offmanifold(&u) >= asym * (1.0 - 1e-12));
        let xi = m.random_tangent(&x, &mut rng);
        let y = m.retract(&x, &xi, 0.8);
        assert_eq!(m.off_blocks(&y), 0.0);
        assert!(m.offmanifold(&y) <= 1e-13);
        // Block by block is the dense formulas restricted to the blocks: the projection
        // ½(S − X Sᴴ X) of S = sym(Z) on the blocks, the polar factor of X + tξ.
        let z = gaussian_matrix(&mut rng, 6, 6);
        let mut s = z.clone();
        symmetrize(&mut s);
        m.keep_blocks(&mut s);
        let dense = (&s - &x * s.adjoint() * &x) * C64::new(0.5, 0.0);
        assert!((m.project(&x, &z) - &dense).norm() <= 1e-14 * dense.norm());
        assert!((&y - polar(&x + &xi * C64::new(0.8, 0.0))).norm() <= 1e-13);
        assert!((m.curve(&x, &xi).at(0.8) - &y).norm() == 0.0);
    }
}
