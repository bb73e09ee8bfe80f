//! The complex Stiefel manifold St(n, p) = {X ∈ ℂ^{n×p} : Xᴴ X = I_p}.

use crate::linalg::{gaussian_matrix, orthonormality_error, polar, qf, stiefel_project};
use crate::manifold::{Manifold, Retraction};
use crate::{C64, CMat};
use rand::Rng;
use std::cell::RefCell;

/// St(n, p), p ≤ n. Tangent space at X: {ξ : Xᴴ ξ skew-Hermitian}; projection
/// Z − X herm(Xᴴ Z).
#[derive(Debug)]
pub struct Stiefel {
    n: usize,
    p: usize,
    retraction: Retraction,
    // Scratch for the projection (p × p), so solvers do not allocate per call.
    scratch: RefCell<CMat>,
}

impl Clone for Stiefel {
    fn clone(&self) -> Self {
        Stiefel::with_retraction(self.n, self.p, self.retraction)
    }
}

impl Stiefel {
    /// St(n, p) with the polar retraction.
    ///
    /// # Panics
    /// If p > n or p = 0; see [`Stiefel::try_new`].
    pub fn new(n: usize, p: usize) -> Self {
        Self::try_new(n, p, Retraction::Polar).expect("Stiefel::new: need 1 ≤ p ≤ n")
    }

    /// St(n, p) with a chosen retraction, or `None` unless 1 ≤ p ≤ n.
    pub fn try_new(n: usize, p: usize, retraction: Retraction) -> Option<Self> {
        (p >= 1 && p <= n).then(|| Self::with_retraction(n, p, retraction))
    }

    fn with_retraction(n: usize, p: usize, retraction: Retraction) -> Self {
        Stiefel {
            n,
            p,
            retraction,
            scratch: RefCell::new(CMat::zeros(p, p)),
        }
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
        stiefel_project(x, z, out, &mut self.scratch.borrow_mut());
    }

    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        let y = x + xi * C64::new(t, 0.0);
        match self.retraction {
            Retraction::Polar => polar(y),
            Retraction::Qr => qf(y),
        }
    }

    fn random_point(&self, rng: &mut dyn Rng) -> CMat {
        qf(gaussian_matrix(rng, self.n, self.p))
    }

    fn distance(&self, x: &CMat) -> f64 {
        orthonormality_error(x)
    }
}
