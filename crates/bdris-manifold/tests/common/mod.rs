//! Test problems with known optima.
#![allow(dead_code)]

use bdris_manifold::{C64, CMat, Problem, complex_normal};
use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub type CVec = DVector<C64>;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn random_vec(rng: &mut ChaCha8Rng, n: usize) -> CVec {
    CVec::from_fn(n, |_, _| complex_normal(rng))
}

/// −|f + gᴴ Θ h|²: the single-user BD-RIS gain, negated for minimization.
/// Euclidean gradient: −2 s g hᴴ with s = f + gᴴ Θ h.
pub struct SingleUser {
    pub f: C64,
    pub g: CVec,
    pub h: CVec,
    /// Scales the gradient (1 = correct) to build deliberately wrong gradients.
    pub grad_scale: f64,
}

impl SingleUser {
    pub fn random(rng: &mut ChaCha8Rng, n: usize) -> Self {
        SingleUser {
            f: complex_normal(rng),
            g: random_vec(rng, n),
            h: random_vec(rng, n),
            grad_scale: 1.0,
        }
    }

    fn s(&self, x: &CMat) -> C64 {
        // gᴴ (Θ h) without forming a 1×1 matrix product chain twice.
        self.f + self.g.dotc(&(x * &self.h))
    }

    /// Bound over U(n): (|f| + ‖g‖ ‖h‖)².
    pub fn unitary_bound(&self) -> f64 {
        (self.f.norm() + self.g.norm() * self.h.norm()).powi(2)
    }

    /// Bound over the circle: (|f| + Σ |g_l h_l|)².
    pub fn circle_bound(&self) -> f64 {
        (self.f.norm()
            + self
                .g
                .iter()
                .zip(self.h.iter())
                .map(|(a, b)| (a * b).norm())
                .sum::<f64>())
        .powi(2)
    }

    /// Bound over blocks of size `gs`: (|f| + Σ_G ‖g_G‖ ‖h_G‖)².
    pub fn block_bound(&self, gs: usize) -> f64 {
        let n = self.g.len();
        let mut s = self.f.norm();
        for o in (0..n).step_by(gs) {
            s += self.g.rows(o, gs).norm() * self.h.rows(o, gs).norm();
        }
        s * s
    }
}

impl Problem for SingleUser {
    fn cost(&mut self, x: &CMat) -> f64 {
        -self.s(x).norm_sqr()
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        let s = self.s(x);
        egrad.gerc(
            C64::new(-2.0 * self.grad_scale, 0.0) * s,
            &self.g,
            &self.h,
            C64::new(0.0, 0.0),
        );
        -s.norm_sqr()
    }
}

/// Brockett cost tr(Xᴴ A X N) on St(n, p) with N = diag(p, p−1, …, 1); gradient 2 A X N.
pub struct Brockett {
    pub a: CMat,
    pub nw: Vec<f64>,
}

impl Brockett {
    pub fn random(rng: &mut ChaCha8Rng, n: usize, p: usize) -> Self {
        let b = CMat::from_fn(n, n, |_, _| complex_normal(rng));
        let a = (&b + b.adjoint()) * C64::new(0.5, 0.0);
        Brockett {
            a,
            nw: (0..p).map(|i| (p - i) as f64).collect(),
        }
    }

    /// Σ N_ii λ_i with eigenvalues ascending: the largest weight on the smallest one.
    pub fn optimum(&self) -> f64 {
        let mut ev: Vec<f64> = self
            .a
            .clone()
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        ev.sort_by(f64::total_cmp);
        self.nw.iter().zip(ev).map(|(w, l)| w * l).sum()
    }

    fn axn(&self, x: &CMat) -> CMat {
        let mut ax = &self.a * x;
        for (j, w) in self.nw.iter().enumerate() {
            ax.column_mut(j).scale_mut(*w);
        }
        ax
    }
}

impl Problem for Brockett {
    fn cost(&mut self, x: &CMat) -> f64 {
        x.iter()
            .zip(self.axn(x).iter())
            .map(|(a, b)| (a.conj() * b).re)
            .sum()
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        let axn = self.axn(x);
        let c = x
            .iter()
            .zip(axn.iter())
            .map(|(a, b)| (a.conj() * b).re)
            .sum();
        egrad.copy_from(&(axn * C64::new(2.0, 0.0)));
        c
    }
}
