//! Block-diagonal matrices with unitary blocks: the group-connected BD-RIS.

use crate::linalg::{gaussian_matrix, hermitian_part_in_place, orthonormality_error, polar, qf};
use crate::manifold::{Manifold, Retraction};
use crate::{C64, CMat};
use rand::Rng;

/// diag(Θ₁, …, Θ_G) with Θ_g ∈ U(n_g), stored as a full matrix with zeros outside the
/// blocks. `sizes = [1; n]` is the complex circle and `sizes = [n]` the unitary group;
/// those have their own faster types ([`crate::ComplexCircle`], [`crate::Unitary`]).
#[derive(Clone, Debug)]
pub struct BlockDiagonalUnitary {
    sizes: Vec<usize>,
    offsets: Vec<usize>,
    n: usize,
    retraction: Retraction,
    // One g×g scratch matrix per block for the projection, so solvers do not allocate.
    scratch: std::cell::RefCell<Vec<CMat>>,
}

impl BlockDiagonalUnitary {
    /// Blocks of the given sizes (each ≥ 1), polar retraction.
    pub fn new(sizes: Vec<usize>) -> Result<Self, crate::ManifoldError> {
        Self::with_retraction(sizes, Retraction::Polar)
    }

    /// `n / g` blocks of size `g`; an error unless g divides n.
    pub fn uniform(n: usize, g: usize) -> Result<Self, crate::ManifoldError> {
        if g == 0 || n == 0 || n % g != 0 {
            return Err(crate::ManifoldError::Invalid {
                field: "group size",
                reason: format!("{g} does not divide {n}"),
            });
        }
        Self::new(vec![g; n / g])
    }

    /// Blocks of the given sizes with a chosen retraction.
    pub fn with_retraction(
        sizes: Vec<usize>,
        retraction: Retraction,
    ) -> Result<Self, crate::ManifoldError> {
        if sizes.is_empty() || sizes.contains(&0) {
            return Err(crate::ManifoldError::Invalid {
                field: "sizes",
                reason: "need at least one block, each of size ≥ 1".into(),
            });
        }
        let mut offsets = Vec::with_capacity(sizes.len());
        let mut n = 0;
        for &s in &sizes {
            offsets.push(n);
            n += s;
        }
        let scratch = std::cell::RefCell::new(sizes.iter().map(|&s| CMat::zeros(s, s)).collect());
        Ok(BlockDiagonalUnitary {
            sizes,
            offsets,
            n,
            retraction,
            scratch,
        })
    }

    /// The block sizes.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    fn blocks(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.offsets.iter().copied().zip(self.sizes.iter().copied())
    }
}

impl Manifold for BlockDiagonalUnitary {
    fn shape(&self) -> (usize, usize) {
        (self.n, self.n)
    }

    fn dim(&self) -> usize {
        self.sizes.iter().map(|s| s * s).sum()
    }

    fn inner(&self, _x: &CMat, a: &CMat, b: &CMat) -> f64 {
        self.blocks()
            .map(|(o, s)| {
                let mut acc = 0.0;
                for j in o..o + s {
                    for i in o..o + s {
                        acc += (a[(i, j)].conj() * b[(i, j)]).re;
                    }
                }
                acc
            })
            .sum()
    }

    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        // Per block: Z_b − X_b herm(X_bᴴ Z_b); zero outside the blocks.
        let one = C64::new(1.0, 0.0);
        let zero = C64::new(0.0, 0.0);
        out.fill(zero);
        let mut scratch = self.scratch.borrow_mut();
        for ((o, s), sm) in self.blocks().zip(scratch.iter_mut()) {
            let (xb, zb) = (x.view((o, o), (s, s)), z.view((o, o), (s, s)));
            sm.gemm_ad(one, &xb, &zb, zero);
            hermitian_part_in_place(sm);
            let mut ob = out.view_mut((o, o), (s, s));
            ob.copy_from(&zb);
            ob.gemm(-one, &xb, &*sm, one);
        }
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for (o, s) in self.blocks() {
            let b = x.view((o, o), (s, s)) + xi.view((o, o), (s, s)) * C64::new(t, 0.0);
            let r = match self.retraction {
                Retraction::Polar => polar(b),
                Retraction::Qr => qf(b),
            };
            y.view_mut((o, o), (s, s)).copy_from(&r);
        }
        y
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for (o, s) in self.blocks() {
            let q = qf(gaussian_matrix(rng, s, s));
            y.view_mut((o, o), (s, s)).copy_from(&q);
        }
        y
    }

    fn distance(&self, x: &CMat) -> f64 {
        // Off-block entries are summed directly: subtracting block norms from ‖x‖² would
        // leave a roundoff residue whose square root is ~1e-8.
        let mut block_of = vec![0usize; self.n];
        for (b, (o, s)) in self.blocks().enumerate() {
            block_of[o..o + s].fill(b);
        }
        let mut dev = 0.0;
        for j in 0..x.ncols().min(self.n) {
            for i in 0..x.nrows().min(self.n) {
                if block_of[i] != block_of[j] {
                    dev += x[(i, j)].norm_sqr();
                }
            }
        }
        for (o, s) in self.blocks() {
            dev += orthonormality_error(&x.view((o, o), (s, s)).into_owned()).powi(2);
        }
        dev.sqrt()
    }
}
