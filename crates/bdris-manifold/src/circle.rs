//! The complex circle: unit-modulus entries (single-connected RIS), as diagonal matrices
//! or as columns.

use crate::error::ManifoldError;
use crate::linalg::complex_normal;
use crate::manifold::{Manifold, RetractionCurve};
use crate::{C64, CMat};
use rand::Rng;

/// {diag(e^{jθ₁}, …, e^{jθₙ})}: n unit-modulus entries. Stored by default as full n × n
/// matrices with zero off-diagonals (a single-connected RIS's Θ, usable wherever a Θ is);
/// [`ComplexCircle::column`] stores them as n × 1 columns instead (Manopt's
/// `complexcirclefactory` form), where every operation is O(n) and a cost is written in
/// θ directly. Tangent space at θ: ξ with Re(conj(θ_l) ξ_l) = 0; the projection keeps the
/// entries of Z (the diagonal, in the matrix form) and removes their radial part.
///
/// ```
/// use bdris_manifold::{C64, CMat, ComplexCircle, Manifold};
///
/// let (diagonal, column) = (ComplexCircle::new(3), ComplexCircle::column(3));
/// assert_eq!((diagonal.shape(), column.shape()), ((3, 3), (3, 1)));
/// let theta = CMat::from_fn(3, 1, |l, _| C64::from_polar(1.0, l as f64));
/// assert!(column.check_point(&theta, 1e-15).is_ok());
/// assert!(diagonal.check_point(&CMat::from_diagonal(&theta.column(0)), 1e-15).is_ok());
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ComplexCircle {
    n: usize,
    column: bool,
}

impl ComplexCircle {
    /// The circle manifold of n entries, as n × n diagonal matrices.
    ///
    /// # Panics
    /// If n = 0; see [`ComplexCircle::try_new`].
    pub fn new(n: usize) -> Self {
        Self::try_new(n).expect("ComplexCircle::new: need n ≥ 1")
    }

    /// The circle manifold of n entries, as n × n diagonal matrices; an error if n = 0.
    pub fn try_new(n: usize) -> Result<Self, ManifoldError> {
        if n >= 1 {
            Ok(ComplexCircle { n, column: false })
        } else {
            Err(ManifoldError::Invalid {
                field: "n",
                reason: "the complex circle needs n ≥ 1 entries".into(),
            })
        }
    }

    /// The circle manifold of n entries, as n × 1 columns: O(n) per operation where the
    /// matrix form passes over n × n buffers (at n = 256 those passes were most of a
    /// single-connected CG iteration).
    ///
    /// # Panics
    /// If n = 0; see [`ComplexCircle::try_column`].
    pub fn column(n: usize) -> Self {
        Self::try_column(n).expect("ComplexCircle::column: need n ≥ 1")
    }

    /// [`ComplexCircle::column`]; an error if n = 0.
    pub fn try_column(n: usize) -> Result<Self, ManifoldError> {
        Self::try_new(n).map(|c| ComplexCircle { column: true, ..c })
    }

    /// Entry l's position in a point's or tangent's column-major storage.
    fn at(&self, l: usize) -> usize {
        if self.column { l } else { l * (self.n + 1) }
    }

    /// A zero point or tangent of this layout.
    fn zeros(&self) -> CMat {
        let (r, c) = self.shape();
        CMat::zeros(r, c)
    }
}

impl Manifold for ComplexCircle {
    fn shape(&self) -> (usize, usize) {
        (self.n, if self.column { 1 } else { self.n })
    }

    fn dim(&self) -> usize {
        self.n
    }

    fn inner(&self, _x: &CMat, a: &CMat, b: &CMat) -> f64 {
        let (a, b) = (a.as_slice(), b.as_slice());
        (0..self.n)
            .map(|l| (a[self.at(l)].conj() * b[self.at(l)]).re)
            .sum()
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        if !self.column {
            out.fill(C64::new(0.0, 0.0));
        }
        let (x, z, o) = (x.as_slice(), z.as_slice(), out.as_mut_slice());
        for l in 0..self.n {
            let k = self.at(l);
            let (xl, zl) = (x[k], z[k]);
            o[k] = zl - xl * (xl.conj() * zl).re;
        }
    }

    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        // Only the diagonal of A·Bᴴ enters the projection: O(n r). (In the column form
        // the same diagonal is the gradient's column.)
        if !self.column {
            out.fill(C64::new(0.0, 0.0));
        }
        for l in 0..self.n {
            let zl: C64 = (0..a.ncols()).map(|k| a[(l, k)] * b[(l, k)].conj()).sum();
            let k = self.at(l);
            let xl = x.as_slice()[k];
            out.as_mut_slice()[k] = zl - xl * (xl.conj() * zl).re;
        }
    }

    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the orthogonal projection and ξ is tangent: ⟨ξ, P(old)⟩ = ⟨ξ, old⟩.
        self.inner(x_new, xi, old)
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let mut y = self.zeros();
        let (x, xi) = (x.as_slice(), xi.as_slice());
        for l in 0..self.n {
            let k = self.at(l);
            y.as_mut_slice()[k] = retracted_entry(x[k], xi[k], t);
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
        let mut y = self.zeros();
        for l in 0..self.n {
            let k = self.at(l);
            let v = a.as_slice()[k];
            let m = v.norm();
            // A zero entry is equally near every phase: take 1.
            y.as_mut_slice()[k] = if m > 0.0 { v / m } else { C64::new(1.0, 0.0) };
        }
        y
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        let mut y = self.zeros();
        for l in 0..self.n {
            let z = complex_normal(rng);
            y.as_mut_slice()[self.at(l)] = z / z.norm();
        }
        y
    }

    fn offmanifold(&self, x: &CMat) -> f64 {
        let mut s = 0.0;
        for (k, z) in x.as_slice().iter().enumerate() {
            let on_diagonal = if self.column {
                k < self.n
            } else {
                k % x.nrows() == k / x.nrows()
            };
            s += if on_diagonal {
                (z.norm() - 1.0).powi(2)
            } else {
                z.norm_sqr()
            };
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
/// multiplies by it, an O(n²) step per trial that would dominate the design of a
/// single-connected RIS at large n.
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
        // A column θ has no product θ·B: a cost in the column form is written in θ.
        if self.manifold.column || b.nrows() != self.manifold.n {
            return false;
        }
        self.b = Some(b.clone());
        true
    }

    fn product_at(&self, t: f64) -> Option<CMat> {
        let b = self.b.as_ref()?;
        let (x, xi) = (self.x.as_slice(), self.xi.as_slice());
        let theta: Vec<C64> = (0..self.manifold.n)
            .map(|l| {
                let k = self.manifold.at(l);
                retracted_entry(x[k], xi[k], t)
            })
            .collect();
        Some(CMat::from_fn(b.nrows(), b.ncols(), |l, k| {
            theta[l] * b[(l, k)]
        }))
    }
}
