//! The polar factor: the nearest matrix with orthonormal columns (the polar retraction's
//! point).

use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::{C64, CMat};
use faer::Accum::{Add, Replace};
use faer::linalg::matmul::matmul;

/// Smallest λ_min/λ_max of AᴴA for which the polar factor is taken from its
/// eigendecomposition. Forming AᴴA squares the condition number, so the orthonormality
/// error of A (AᴴA)^{-1/2} is about ε·cond(A)² = ε·λ_max/λ_min: at this bound ~1e-12.
/// Retraction steps X + tξ with ξ tangent have AᴴA = I + t²ξᴴξ (eigenvalues ≥ 1), far
/// inside it for any reasonable step; beyond it the SVD is used.
const POLAR_EIG_MIN_RATIO: f64 = 1e-4;

/// The polar factor U Vᴴ of A = U Σ Vᴴ (thin SVD), i.e. A (AᴴA)^{-1/2}: the nearest
/// matrix with orthonormal columns. With AᴴA = I + E and E = Q diag(μ) Qᴴ (faer's
/// Hermitian eigendecomposition, 2–3× cheaper than an SVD) it is computed as
/// A + (A Q) diag((1 + μ)^{-1/2} − 1) Qᴴ: a retraction step A = X + tξ differs from the
/// current point by a small correction, and computing only the correction keeps the
/// retracted point smooth in t down to rounding (what an Armijo search near an optimum
/// compares). Used when AᴴA is well conditioned (always so for a retraction step, see
/// [`POLAR_EIG_MIN_RATIO`]); otherwise faer's SVD, with nalgebra's as the last fallback.
/// faer is built without rayon, so it runs sequentially and gives the same bits on every
/// run.
pub(crate) fn polar(a: CMat) -> CMat {
    let (n, p) = a.shape();
    let one = C64::new(1.0, 0.0);
    let fa = fref(&a);
    let mut e = faer::Mat::<C64>::zeros(p, p);
    matmul(e.as_mut(), Replace, fa.adjoint(), fa, one, SEQ);
    for i in 0..p {
        e[(i, i)] -= one;
    }
    if let Ok(eig) = e.self_adjoint_eigen(faer::Side::Lower) {
        let mu: Vec<f64> = (0..p).map(|i| eig.S()[i].re).collect();
        // Eigenvalues are sorted in nondecreasing order.
        let (lo, hi) = (1.0 + mu[0], 1.0 + mu[p - 1]);
        if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo >= POLAR_EIG_MIN_RATIO * hi {
            let q = eig.U();
            let mut aq = faer::Mat::<C64>::zeros(n, p);
            matmul(aq.as_mut(), Replace, fa, q, one, SEQ);
            for (j, m) in mu.iter().enumerate() {
                // (1 + μ)^{-1/2} − 1 without cancellation for small μ.
                let s = C64::new(-m / ((1.0 + m).sqrt() * (1.0 + (1.0 + m).sqrt())), 0.0);
                aq.col_mut(j).iter_mut().for_each(|x| *x *= s);
            }
            let mut out = a.clone();
            matmul(fmut(&mut out), Add, aq.as_ref(), q.adjoint(), one, SEQ);
            return out;
        }
    }
    match fa.thin_svd() {
        Ok(svd) => {
            let mut out = CMat::zeros(n, p);
            matmul(
                fmut(&mut out),
                Replace,
                svd.U(),
                svd.V().adjoint(),
                one,
                SEQ,
            );
            out
        }
        // faer's SVD reports non-convergence instead of panicking; nalgebra's iterates
        // further and is the fallback.
        Err(_) => {
            let svd = a.svd(true, true);
            let u = svd.u.expect("SVD computed with U");
            let v_t = svd.v_t.expect("SVD computed with Vᴴ");
            u * v_t
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense::{orthonormality_error, qf, stiefel_project};
    use super::super::sampling::gaussian_matrix;
    use super::*;
    use rand::SeedableRng;

    /// U Vᴴ from nalgebra's SVD: an independent reference for the polar factor.
    fn reference_polar(a: &CMat) -> CMat {
        let svd = a.clone().svd(true, true);
        svd.u.unwrap() * svd.v_t.unwrap()
    }

    #[test]
    fn polar_matches_the_svd_on_both_paths() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (n, p) in [(1, 1), (5, 5), (12, 4), (30, 30)] {
            let x = qf(gaussian_matrix(&mut rng, n, p));
            let z = gaussian_matrix(&mut rng, n, p);
            let mut xi = CMat::zeros(n, p);
            stiefel_project(&x, &z, &mut xi, &mut CMat::zeros(p, p));
            // A retraction step (eigendecomposition path) at small and large t, and an
            // ill-conditioned matrix (σ from 1 to 1e-6: the SVD path).
            let mut ill = gaussian_matrix(&mut rng, n, p);
            for j in 0..p {
                let s = 10f64.powf(-6.0 * j as f64 / (p.max(2) - 1) as f64);
                ill.column_mut(j).scale_mut(s);
            }
            // Backward stable both: agreement to a few ulps times cond(A)² on the
            // eigendecomposition path (cond(A) ≤ 1 + 3‖ξ‖ here), to ~ε·cond(A) = 1e-10 on
            // the SVD path.
            for (a, tol) in [
                (&x + &xi * C64::new(1e-9, 0.0), 1e-13 * n as f64),
                (&x + &xi * C64::new(3.0, 0.0), 1e-11 * n as f64),
                (ill, 1e-9),
            ] {
                let got = polar(a.clone());
                let want = reference_polar(&a);
                let d = (&got - &want).norm();
                assert!(d <= tol, "({n}, {p}): {d} > {tol}");
                assert!(orthonormality_error(&got) <= 1e-12 * n as f64);
            }
        }
    }

    #[test]
    fn polar_of_an_orthonormal_matrix_is_itself() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let x = qf(gaussian_matrix(&mut rng, 16, 16));
        assert!((polar(x.clone()) - &x).norm() <= 1e-14 * 16.0);
    }
}
