//! Block-diagonal matrices with unitary blocks: the group-connected BD-RIS.

use crate::error::ManifoldError;
use crate::linalg::{gaussian_matrix, hermitian_part_in_place, orthonormality_error, polar, qf};
use crate::manifold::{Manifold, Retraction};
use crate::{C64, CMat};
use rand::Rng;

/// diag(Θ₁, …, Θ_G) with Θ_g ∈ U(n_g), stored as a full matrix with zeros outside the
/// blocks. `sizes = [1; n]` is the complex circle and `sizes = [n]` the unitary group;
/// those have their own faster types ([`crate::ComplexCircle`], [`crate::Unitary`]).
///
/// It holds no scratch state, so it is `Send + Sync`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BlockDiagonalUnitary {
    sizes: Vec<usize>,
    offsets: Vec<usize>,
    n: usize,
    retraction: Retraction,
}

impl BlockDiagonalUnitary {
    /// Blocks of the given sizes, polar retraction.
    ///
    /// # Panics
    /// If `sizes` is empty or holds a 0; see [`BlockDiagonalUnitary::try_new`].
    pub fn new(sizes: Vec<usize>) -> Self {
        Self::try_new(sizes, Retraction::Polar)
            .expect("BlockDiagonalUnitary::new: need at least one block, each of size ≥ 1")
    }

    /// `n / g` blocks of size `g`, polar retraction.
    ///
    /// # Panics
    /// Unless g divides n; see [`BlockDiagonalUnitary::try_uniform`].
    pub fn uniform(n: usize, g: usize) -> Self {
        Self::try_uniform(n, g, Retraction::Polar)
            .expect("BlockDiagonalUnitary::uniform: the group size must divide n")
    }

    /// `n / g` blocks of size `g`; an error unless g divides n.
    pub fn try_uniform(n: usize, g: usize, retraction: Retraction) -> Result<Self, ManifoldError> {
        if g == 0 || n == 0 || n % g != 0 {
            return Err(ManifoldError::Invalid {
                field: "group size",
                reason: format!("{g} does not divide {n}"),
            });
        }
        Self::try_new(vec![g; n / g], retraction)
    }

    /// Blocks of the given sizes (each ≥ 1, any mix) with a chosen retraction.
    pub fn try_new(sizes: Vec<usize>, retraction: Retraction) -> Result<Self, ManifoldError> {
        if sizes.is_empty() || sizes.contains(&0) {
            return Err(ManifoldError::Invalid {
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
        Ok(BlockDiagonalUnitary {
            sizes,
            offsets,
            n,
            retraction,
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
        for (o, s) in self.blocks() {
            let (xb, zb) = (x.view((o, o), (s, s)), z.view((o, o), (s, s)));
            // g × g per block: cheap, and keeps the type free of shared scratch.
            let mut sm = CMat::zeros(s, s);
            sm.gemm_ad(one, &xb, &zb, zero);
            hermitian_part_in_place(&mut sm);
            let mut ob = out.view_mut((o, o), (s, s));
            ob.copy_from(&zb);
            ob.gemm(-one, &xb, &sm, one);
        }
    }

    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        // Only the diagonal blocks of A·Bᴴ enter the projection.
        let one = C64::new(1.0, 0.0);
        let mut z = CMat::zeros(self.n, self.n);
        for (o, s) in self.blocks() {
            let (ab, bb) = (a.rows(o, s), b.rows(o, s));
            z.view_mut((o, o), (s, s))
                .gemm(one, &ab, &bb.adjoint(), C64::new(0.0, 0.0));
        }
        self.project_into(x, &z, out);
    }

    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        // The transport is the orthogonal projection and ξ is tangent: ⟨ξ, P(old)⟩ = ⟨ξ, old⟩.
        self.inner(x_new, xi, old)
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

    fn nearest_point(&self, a: &CMat) -> CMat {
        let mut y = CMat::zeros(self.n, self.n);
        for (o, s) in self.blocks() {
            let p = polar(a.view((o, o), (s, s)).into_owned());
            y.view_mut((o, o), (s, s)).copy_from(&p);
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

    fn offmanifold(&self, x: &CMat) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Sizes are kept in order; a group size of 0 or one that does not divide n, no
    /// blocks, and a block of size 0 are errors naming the field (never a panic on n % 0).
    #[test]
    fn sizes_are_checked_and_kept() {
        let m = BlockDiagonalUnitary::new(vec![1, 3, 2]);
        assert_eq!(m.sizes(), &[1, 3, 2]);
        assert_eq!(BlockDiagonalUnitary::uniform(6, 2).sizes(), &[2, 2, 2]);
        for (n, g) in [(6, 0), (0, 2), (6, 4)] {
            let e = BlockDiagonalUnitary::try_uniform(n, g, Retraction::Polar).unwrap_err();
            assert!(
                e.to_string().contains("group size"),
                "n = {n}, g = {g}: {e}"
            );
        }
        for sizes in [vec![], vec![2, 0], vec![0]] {
            let e = BlockDiagonalUnitary::try_new(sizes.clone(), Retraction::Qr).unwrap_err();
            assert!(e.to_string().contains("sizes"), "{sizes:?}: {e}");
        }
    }

    /// Known answers: a point is on the manifold; 2X is off by ‖(2X_b)ᴴ(2X_b) − I‖ summed
    /// over the blocks, 3√n; an entry 2 outside the blocks of a point is off by 2. The
    /// nearest point of 2X plus entries outside the blocks is X (the polar factor of each
    /// block, zeros elsewhere).
    #[test]
    fn offmanifold_and_nearest_point_by_known_answers() {
        use rand::SeedableRng;
        let m = BlockDiagonalUnitary::new(vec![1, 3, 2]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let x = m.random_point(&mut rng);
        assert!(m.offmanifold(&x) <= 1e-14);
        let twice = &x * C64::new(2.0, 0.0);
        let off = m.offmanifold(&twice);
        assert!((off - 3.0 * 6f64.sqrt()).abs() <= 1e-13, "{off}");
        let mut outside = x.clone();
        outside[(0, 5)] = C64::new(2.0, 0.0);
        let off = m.offmanifold(&outside);
        assert!((off - 2.0).abs() <= 1e-14, "{off}");
        let mut a = twice.clone();
        a[(0, 5)] = C64::new(2.0, 0.0);
        a[(4, 1)] = C64::new(0.0, -1.0);
        assert!((m.nearest_point(&a) - &x).norm() <= 1e-13);
    }
}
