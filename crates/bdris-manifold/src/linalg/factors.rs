//! Tangent vectors of the low-rank form skew(C·Bᴴ) and Euclidean gradients A·Bᴴ given by
//! their n × r factors: forming, projecting and inner products from r × r Gram matrices.

use super::dense::hermitian_part_in_place;
use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::{C64, CMat};
use faer::Accum::{Add, Replace};
use faer::linalg::matmul::matmul;

/// skew(Xᴴ Z) = ½(XᴴZ − ZᴴX) of Z = A·Bᴴ (A and B n × r, X n × n) into `out`:
/// ½((XᴴA)Bᴴ − B(XᴴA)ᴴ), three n × n × r products.
pub(crate) fn factored_skew(x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
    let mut xa = CMat::zeros(x.ncols(), a.ncols());
    adjoint_times(x, a, &mut xa);
    skew_of_factors(&xa, b, out);
}

/// `out` ← Xᴴ A.
pub(crate) fn adjoint_times(x: &CMat, a: &CMat, out: &mut CMat) {
    let one = C64::new(1.0, 0.0);
    matmul(fmut(out), Replace, fref(x).adjoint(), fref(a), one, SEQ);
}

/// `out` ← skew(C Bᴴ) = ½(C Bᴴ − B Cᴴ) for n × r factors: two n × n × r products.
pub(crate) fn skew_of_factors(c: &CMat, b: &CMat, out: &mut CMat) {
    let half = C64::new(0.5, 0.0);
    matmul(fmut(out), Replace, fref(c), fref(b).adjoint(), half, SEQ);
    matmul(fmut(out), Add, fref(b), fref(c).adjoint(), -half, SEQ);
}

/// ⟨skew(P Bᴴ), skew(Q Bᴴ)⟩ = ½ Re[tr((PᴴQ)(BᴴB)) − tr((PᴴB)(QᴴB))] for n × r factors,
/// from four r × r Gram matrices (O(n r²)), and a bound on its rounding error. Each Gram
/// entry is an n-term complex sum, off by at most γ ‖p_i‖‖q_j‖ (γ = 2(n + r + 2) ε, the
/// product of two Gram matrices and the trace's r² terms included), so by Cauchy–Schwarz
/// each trace is off by at most 2γ ‖P‖_F‖Q‖_F‖B‖_F²: the bound is 2γ ‖P‖‖Q‖‖B‖², a worst
/// case (rounding errors rarely add up so), large against the value only where the two
/// traces cancel.
pub(crate) fn skew_factor_inner(p: &CMat, q: &CMat, b: &CMat) -> crate::FactoredInner {
    let r = b.ncols();
    let one = C64::new(1.0, 0.0);
    let gram = |a: &CMat, c: &CMat| {
        let mut g = faer::Mat::<C64>::zeros(r, r);
        matmul(g.as_mut(), Replace, fref(a).adjoint(), fref(c), one, SEQ);
        g
    };
    let (pq, bb, pb, qb) = (gram(p, q), gram(b, b), gram(p, b), gram(q, b));
    // tr(XY) = Σ_ij X_ij Y_ji.
    let mut t = C64::new(0.0, 0.0);
    for i in 0..r {
        for j in 0..r {
            t += pq[(i, j)] * bb[(j, i)] - pb[(i, j)] * qb[(j, i)];
        }
    }
    let gamma = 2.0 * (p.nrows() + r + 2) as f64 * f64::EPSILON;
    crate::FactoredInner {
        value: 0.5 * t.re,
        error_bound: 2.0 * gamma * p.norm() * q.norm() * b.norm_squared(),
    }
}

/// The tangent projection Z − X herm(Xᴴ Z) of Z = A·Bᴴ (A n × r, B p × r) on St(n, p),
/// into `out`, without forming Z when it pays. On U(n) (p = n, X X ᴴ = I) it is
/// ½(Z − X Zᴴ X) = ½(A Bᴴ − (XB)(XᴴA)ᴴ): three n × n × r products, no n³ one. For p < n,
/// Xᴴ Z = (Xᴴ A) Bᴴ is p × p and the rest as [`stiefel_project`].
pub(crate) fn factored_projection(x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
    let (n, p) = x.shape();
    let r = a.ncols();
    let one = C64::new(1.0, 0.0);
    let mut xa = faer::Mat::<C64>::zeros(p, r);
    matmul(xa.as_mut(), Replace, fref(x).adjoint(), fref(a), one, SEQ);
    if n == p {
        let mut xb = faer::Mat::<C64>::zeros(n, r);
        matmul(xb.as_mut(), Replace, fref(x), fref(b), one, SEQ);
        let half = C64::new(0.5, 0.0);
        matmul(fmut(out), Replace, fref(a), fref(b).adjoint(), half, SEQ);
        matmul(fmut(out), Add, xb.as_ref(), xa.adjoint(), -half, SEQ);
    } else {
        let mut s = CMat::zeros(p, p);
        matmul(
            fmut(&mut s),
            Replace,
            xa.as_ref(),
            fref(b).adjoint(),
            one,
            SEQ,
        );
        hermitian_part_in_place(&mut s);
        matmul(fmut(out), Replace, fref(a), fref(b).adjoint(), one, SEQ);
        matmul(fmut(out), Add, fref(x), fref(&s), -one, SEQ);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sampling::gaussian_matrix;
    use rand::SeedableRng;

    /// The value against the formed skew parts, and the bound as documented:
    /// 2γ‖P‖‖Q‖‖B‖² with γ = 2(n + r + 2)ε (n = 7, r = 3: γ = 24ε).
    #[test]
    fn the_factored_inner_and_its_bound_are_the_documented_ones() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (n, r) = (7, 3);
        let (p, q, b) = (
            gaussian_matrix(&mut rng, n, r),
            gaussian_matrix(&mut rng, n, r),
            gaussian_matrix(&mut rng, n, r),
        );
        let skew = |a: &CMat| (a * b.adjoint() - &b * a.adjoint()) * C64::new(0.5, 0.0);
        let formed = crate::linalg::inner(&skew(&p), &skew(&q));
        let got = skew_factor_inner(&p, &q, &b);
        assert!((got.value - formed).abs() <= 1e-12 * formed.abs().max(1.0));
        let bound = 2.0 * 24.0 * f64::EPSILON * p.norm() * q.norm() * b.norm_squared();
        assert!(
            (got.error_bound - bound).abs() <= 1e-12 * bound,
            "{}",
            got.error_bound
        );
    }
}
