//! The complex circle: diagonal matrices with unit-modulus entries (single-connected RIS).

use crate::error::ManifoldError;
use crate::linalg::complex_normal;
use crate::manifold::{Manifold, RetractionCurve};
use crate::{C64, CMat};
use rand::Rng;

/// {diag(e^{jθ₁}, …, e^{jθₙ})}, stored as full n×n matrices with zero off-diagonals.
/// Tangent space at Θ: diagonal ξ with Re(conj(θ_l) ξ_l) = 0; the projection keeps the
/// diagonal of Z and removes its radial part. All operations touch only the diagonal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ComplexCircle {
    n: usize,
}

impl ComplexCircle {
    /// The circle manifold of n entries.
    ///
    /// # Panics
    /// If n = 0; see [`ComplexCircle::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n).expect("ComplexCircle::new: need n ≥ 1")
    }

    /// The circle manifold of n entries; an error if n = 0.
    pub fn try_new(n: usize) -> Result<Self, ManifoldError> {
        if n >= 1 {
            Ok(ComplexCircle { n })
        } else {
            Err(ManifoldError::Invalid {
                field: "n",
                reason: "the complex circle needs n ≥ 1 entries".into(),
            })
        }
    }
}

impl Manifold for ComplexCircle {
    fn shape(&self) -> (usize, usize) {
        (self.n, self.n)
    }

    fn dim(&self) -> usize {
        self.n
    }

    fn inner(&self, _x: &CMat, a: &CMat, b: &CMat) -> f64 {
        (0..self.n).map(|l| (a[(l, l)].conj() * b[(l, l)]).re).sum()
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        out.fill(C64::new(0.0, 0.0));
        for l in 0..self.n {
            let (xl, zl) = (x[(l, l)], z[(l, l)]);
            out[(l, l)] = zl - xl * (xl.conj() * zl).re;
        }
    }

    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        // Only the diagonal of A·Bᴴ enters the projection: O(n r).
        out.fill(C64::new(0.0, 0.0));
        for l in 0..self.n {
            let zl: C64 = (0..a.ncols()).map(|k| a[(l, k)] * b[(l, k)].conj()).sum();
            let xl = x[(l, l)];
            out[(l, l)] = zl - xl * (xl.conj() * zl).re;
        }
    }

    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the orthogonal projection and ξ is tangent: ⟨ξ, P(old)⟩ = ⟨ξ, old⟩.
        self.inner(x_new, xi, old)
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for l in 0..self.n {
            y[(l, l)] = retracted_entry(x[(l, l)], xi[(l, l)], t);
        }
        y
    }

    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        Box::new(CircleCurve {
            manifold: self,
            x,
            xi,
            b: None,
        })
    }

    fn nearest_point(&self, a: &CMat) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for l in 0..self.n {
            let v = a[(l, l)];
            let m = v.norm();
            // A zero entry is equally near every phase: take 1.
            y[(l, l)] = if m > 0.0 { v / m } else { C64::new(1.0, 0.0) };
        }
        y
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for l in 0..self.n {
            let z = complex_normal(rng);
            y[(l, l)] = z / z.norm();
        }
        y
    }

    fn offmanifold(&self, x: &CMat) -> f64 {
        let mut s = 0.0;
        for j in 0..x.ncols() {
            for i in 0..x.nrows() {
                s += if i == j {
                    (x[(i, i)].norm() - 1.0).powi(2)
                } else {
                    x[(i, j)].norm_sqr()
                };
            }
        }
        s.sqrt()
    }
}

/// One entry of the retraction: (x + tξ)/|x + tξ|. A zero entry has no phase: it keeps
/// the old one (probability zero in practice).
fn retracted_entry(x: C64, xi: C64, t: f64) -> C64 {
    let v = x + xi * t;
    let m = v.norm();
    if m > 0.0 { v / m } else { x }
}

/// The retraction curve of [`ComplexCircle`], with R(t)·B = diag(θ(t))·B in O(n r): a
/// line-search trial of a cost through Θ·B never forms the n × n diagonal matrix nor
/// multiplies by it (at n = 256 that was a fifth of a single-connected Stage 3).
struct CircleCurve<'a> {
    manifold: &'a ComplexCircle,
    x: &'a CMat,
    xi: &'a CMat,
    b: Option<CMat>,
}

impl RetractionCurve for CircleCurve<'_> {
    fn at(&self, t: f64) -> CMat {
        self.manifold.retract(self.x, self.xi, t)
    }

    fn prepare_product(&mut self, b: &CMat) -> bool {
        if b.nrows() != self.manifold.n {
            return false;
        }
        self.b = Some(b.clone());
        true
    }

    fn product_at(&self, t: f64) -> Option<CMat> {
        let b = self.b.as_ref()?;
        let theta: Vec<C64> = (0..self.manifold.n)
            .map(|l| retracted_entry(self.x[(l, l)], self.xi[(l, l)], t))
            .collect();
        Some(CMat::from_fn(b.nrows(), b.ncols(), |l, k| {
            theta[l] * b[(l, k)]
        }))
    }
}
