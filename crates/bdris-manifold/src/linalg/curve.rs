//! The polar retraction curve on U(n), prepared once per direction: from the direction's
//! Lie coordinates (full or thin eigendecomposition) or from its n × r factors.

use super::dense::hermitian_part_in_place;
use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::{C64, CMat};
use faer::Accum::{Add, Replace};
use faer::linalg::matmul::matmul;

/// The polar retraction curve t ↦ polar(X + tξ) on U(n), for X unitary and ξ = XΩ
/// tangent (Ω skew-Hermitian). With Ω = iH and H = Q diag(λ) Qᴴ, X + tξ = XQ (I + itΛ) Qᴴ
/// and, XQ being unitary, its polar factor is XQ e^{iΦ(t)} Qᴴ with φ_j = atan(t λ_j). One
/// eigendecomposition of the n × n Hermitian H serves every step; a step costs one
/// product, computed as the correction X + (XQ)(e^{iΦ} − I)Qᴴ so the point stays smooth
/// in t down to rounding (as [`polar`] does). The result is the polar retraction up to
/// rounding, and unitary to rounding whatever t. Only the eigenvectors of nonzero
/// eigenvalues enter the correction, so for H of low rank r Q is n × r
/// ([`thin_eigen`]) and every step costs O(n²r) instead of O(n³).
pub(crate) struct UnitaryPolarCurve<'a> {
    x: &'a CMat,
    xq: faer::Mat<C64>,
    q: faer::Mat<C64>,
    lambda: Vec<f64>,
    /// X·B and Qᴴ·B for a right factor B ([`UnitaryPolarCurve::prepare_product`]).
    product: Option<(faer::Mat<C64>, faer::Mat<C64>)>,
}

/// A direction whose coordinates have rank at most n / this is moved along through its
/// thin eigendecomposition ([`thin_eigen`]). The gradient of a cost through an n × r
/// factor B (an RIS cost through Θ·H_r) is ½(C Bᴴ − B Cᴴ) in Lie coordinates, of rank
/// ≤ 2r; a CG direction adds r per iteration (B is the same), so at large n most
/// directions qualify. The thin path costs ~4 n²·rank against ~5 n³ for the full
/// eigendecomposition and the n × n product after it (measured: docs/benchmarks.md; the
/// bounds n / 4 and n / 2 measure alike).
const THIN_RANK_DIVISOR: usize = 2;

/// Below this order the full eigendecomposition is taken at once: a thin one could save
/// at most a few microseconds, and the directions there (a subspace's Stage 3, n = 2(K +
/// M)) are mostly of full rank, where the thin attempt is wasted.
const THIN_MIN_ORDER: usize = 32;

/// The thin path's accuracy: it is taken only when the Hermitian H is reproduced by its
/// projection on the basis found to ‖H − QQᴴH‖_F ≤ this · ‖H‖_F. A CG direction of
/// rank r built in floating point is of rank r to ~1e-15 relative; anything not of low
/// rank fails the check and gets the full eigendecomposition.
const THIN_TOL: f64 = 1e-11;

/// The nonzero eigenpairs of a Hermitian n × n H of rank ≤ `max_rank` (numerically, to
/// [`THIN_TOL`]) as (Q, λ) with Q n × r orthonormal and H = Q diag(λ) Qᴴ, in O(n²·r):
/// a basis of H's range by pivoted Gram–Schmidt on its columns (each new vector
/// orthogonalized twice), H's projection S = Qᴴ H Q (r × r) and S's eigendecomposition.
/// `None` when H is not of such rank (the caller takes the full eigendecomposition): the
/// range found is checked, so the result is never a truncation beyond the tolerance.
/// The zero matrix gives r = 0.
///
/// The pivots stop where the downdated column norms reach their rounding floor (~1e-7 of
/// a column's norm); a direction of the range smaller than that but above the tolerance
/// (CG directions after long runs without restart have one at 1e-10–1e-7) fails the
/// check, and the search resumes from the exact norms of the residual's columns, so such
/// a direction still takes the thin path.
fn thin_eigen(h: faer::MatRef<'_, C64>, max_rank: usize) -> Option<(faer::Mat<C64>, Vec<f64>)> {
    let n = h.nrows();
    let one = C64::new(1.0, 0.0);
    let mut nu: Vec<f64> = (0..n)
        .map(|j| h.col(j).iter().map(|v| v.norm_sqr()).sum())
        .collect();
    let fro2: f64 = nu.iter().sum();
    if !fro2.is_finite() {
        return None;
    }
    let tol2 = THIN_TOL * THIN_TOL * fro2;
    let max_rank = max_rank.min(n);
    // The basis, column-major, grown one column at a time: the rank is typically a few
    // (2M for an RIS gradient), and zeroing an n × max_rank buffer would cost more than
    // the curve.
    let mut q: Vec<C64> = Vec::with_capacity(n * max_rank.min(16));
    let mut r = 0;
    let mut c = faer::Mat::<C64>::zeros(max_rank, 1);
    let mut hu = faer::Mat::<C64>::zeros(n, 1);
    let mut t;
    // A resumed search starts from exact norms, so a few rounds always suffice.
    let mut rounds = 0;
    loop {
        // The downdated norms lose digits below ~ε of a column's own norm²: pivots stop
        // there, and the check below judges what is left.
        let floor = tol2.max(1e-14 * nu.iter().cloned().fold(0.0, f64::max));
        loop {
            let (j, &top) =
                nu.iter().enumerate().fold(
                    (0, &f64::NEG_INFINITY),
                    |b, a| if a.1 > b.1 { a } else { b },
                );
            if top <= floor {
                break;
            }
            if r == max_rank {
                return None;
            }
            let mut v = h.col(j).to_owned();
            orthogonalize_twice(
                faer::MatRef::from_column_major_slice(&q, n, r),
                v.as_mat_mut(),
                &mut c,
            );
            let norm2: f64 = v.iter().map(|x| x.norm_sqr()).sum();
            if norm2 <= tol2 {
                // Already in the span (the downdated norm was stale).
                nu[j] = 0.0;
                continue;
            }
            let inv = C64::new(1.0 / norm2.sqrt(), 0.0);
            q.extend(v.iter().map(|x| *x * inv));
            // |uᴴ h_j|² = |(H u)_j|² for Hermitian H.
            matmul(
                hu.as_mut(),
                Replace,
                h,
                faer::MatRef::from_column_major_slice(&q[r * n..], n, 1),
                one,
                SEQ,
            );
            for (nu, x) in nu.iter_mut().zip(hu.col(0).iter()) {
                *nu = (*nu - x.norm_sqr()).max(0.0);
            }
            nu[j] = 0.0;
            r += 1;
        }
        let basis = faer::MatRef::from_column_major_slice(&q, n, r);
        // T = Qᴴ H; the residual H − Q T must vanish to the tolerance. It is formed a
        // block of columns at a time (an n × n copy per curve cost more than the
        // products), keeping its columns' norms for a resumed search.
        t = faer::Mat::<C64>::zeros(r, n);
        matmul(t.as_mut(), Replace, basis.adjoint(), h, one, SEQ);
        const BLOCK: usize = 32;
        let mut res = faer::Mat::<C64>::zeros(n, BLOCK.min(n));
        for j0 in (0..n).step_by(BLOCK) {
            let w = BLOCK.min(n - j0);
            let mut block = res.as_mut().subcols_mut(0, w);
            block.copy_from(h.subcols(j0, w));
            matmul(
                block.as_mut(),
                Add,
                basis,
                t.as_ref().subcols(j0, w),
                -one,
                SEQ,
            );
            for (j, nu) in nu[j0..j0 + w].iter_mut().enumerate() {
                *nu = block.as_ref().col(j).iter().map(|v| v.norm_sqr()).sum();
            }
        }
        let res2: f64 = nu.iter().sum();
        if res2.is_nan() {
            return None;
        }
        if res2 <= tol2 {
            break;
        }
        rounds += 1;
        if rounds == 3 || r == max_rank {
            return None;
        }
    }
    let basis = faer::MatRef::from_column_major_slice(&q, n, r);
    let mut sm = CMat::zeros(r, r);
    matmul(fmut(&mut sm), Replace, t.as_ref(), basis, one, SEQ);
    eigenpairs_in_basis(basis, sm)
}

/// The eigenpairs (Q₀U, λ) of a Hermitian H from an orthonormal basis Q₀ (n × k) of its
/// range and its projection S = Q₀ᴴ H Q₀ (k × k, Hermitian to rounding: its Hermitian
/// part is taken), S = U diag(λ) Uᴴ.
fn eigenpairs_in_basis(
    basis: faer::MatRef<'_, C64>,
    mut sm: CMat,
) -> Option<(faer::Mat<C64>, Vec<f64>)> {
    let (n, k) = (basis.nrows(), basis.ncols());
    hermitian_part_in_place(&mut sm);
    let mut qp = faer::Mat::<C64>::zeros(n, k);
    let mut lambda = Vec::with_capacity(k);
    if k > 0 {
        let eig = fref(&sm).self_adjoint_eigen(faer::Side::Lower).ok()?;
        let one = C64::new(1.0, 0.0);
        matmul(qp.as_mut(), Replace, basis, eig.U(), one, SEQ);
        lambda.extend((0..k).map(|i| eig.S()[i].re));
    }
    Some((qp, lambda))
}

/// v ← v − Q(Qᴴv) for an orthonormal n × k basis Q, twice: once loses orthogonality when
/// v lies nearly in the span (classical Gram–Schmidt's "twice is enough"). `c` (at least
/// k × 1) is scratch.
fn orthogonalize_twice(
    basis: faer::MatRef<'_, C64>,
    mut v: faer::MatMut<'_, C64>,
    c: &mut faer::Mat<C64>,
) {
    let (one, k) = (C64::new(1.0, 0.0), basis.ncols());
    for _ in 0..2 {
        matmul(
            c.as_mut().subrows_mut(0, k),
            Replace,
            basis.adjoint(),
            v.as_ref(),
            one,
            SEQ,
        );
        matmul(v.as_mut(), Add, basis, c.as_ref().subrows(0, k), -one, SEQ);
    }
}

/// Largest ‖herm(Xᴴξ)‖ / ‖Xᴴξ‖ for which ξ counts as tangent at X (and X as unitary): a
/// projected direction at a point on the manifold to rounding has ~1e-15; beyond this the
/// identity behind [`UnitaryPolarCurve`] does not hold and the plain retraction is used.
const TANGENT_TOL: f64 = 1e-10;

impl<'a> UnitaryPolarCurve<'a> {
    /// The curve, or `None` when ξ is not tangent at X (or X is not unitary) to
    /// [`TANGENT_TOL`], or the eigendecomposition fails: the caller retracts plainly.
    pub(crate) fn new(x: &'a CMat, xi: &CMat) -> Option<Self> {
        let n = x.nrows();
        if x.ncols() != n || xi.shape() != (n, n) {
            return None;
        }
        let mut w = CMat::zeros(n, n);
        matmul(
            fmut(&mut w),
            Replace,
            fref(x).adjoint(),
            fref(xi),
            C64::new(1.0, 0.0),
            SEQ,
        );
        Self::from_algebra(x, &w)
    }

    /// The curve t ↦ polar(X + tXΩ) for the direction given by Ω = Xᴴξ (skew-Hermitian to
    /// [`TANGENT_TOL`], else `None`), as [`UnitaryLie`](crate::UnitaryLie) keeps its
    /// tangent vectors.
    pub(crate) fn from_algebra(x: &'a CMat, w: &CMat) -> Option<Self> {
        let n = x.nrows();
        if x.ncols() != n || w.shape() != (n, n) {
            return None;
        }
        // H = −i skew(W) is Hermitian; herm(W) must vanish for a tangent ξ. Built tile by
        // tile, so that W's transpose is read from cache (reading whole columns misses it
        // at every element for large n).
        const TILE: usize = 32;
        let (ws, mut hm) = (w.as_slice(), CMat::zeros(n, n));
        let hs = hm.as_mut_slice();
        let (mut herm2, mut all2) = (0.0, 0.0);
        for jb in (0..n).step_by(TILE) {
            for ib in (0..n).step_by(TILE) {
                for j in jb..(jb + TILE).min(n) {
                    for i in ib..(ib + TILE).min(n) {
                        let (a, b) = (ws[i + j * n], ws[j + i * n].conj());
                        herm2 += ((a + b) * 0.5).norm_sqr();
                        all2 += a.norm_sqr();
                        let skew = (a - b) * 0.5;
                        hs[i + j * n] = C64::new(skew.im, -skew.re);
                    }
                }
            }
        }
        let h = fref(&hm);
        if !(herm2.is_finite() && all2.is_finite()) || herm2 > TANGENT_TOL * TANGENT_TOL * all2 {
            return None;
        }
        let thin = (n >= THIN_MIN_ORDER)
            .then(|| thin_eigen(h, n / THIN_RANK_DIVISOR))
            .flatten();
        let (q, lambda) = match thin {
            Some(thin) => thin,
            None => {
                let eig = h.self_adjoint_eigen(faer::Side::Lower).ok()?;
                (eig.U().to_owned(), (0..n).map(|i| eig.S()[i].re).collect())
            }
        };
        Self::with_eigenpairs(x, q, lambda)
    }

    /// The curve t ↦ polar(X + tXΩ) for Ω = skew(D Bᴴ) given by its n × r factors (the
    /// CG direction of a cost through X·B, [`FactoredTangents::curve_from_factor`]): H = −iΩ has
    /// its range in span[D, B], so an orthonormal basis Q₀ of that span (Gram–Schmidt,
    /// twice, on the 2r columns) and the 2r × 2r projection Q₀ᴴ H Q₀, formed from the
    /// factors, give the nonzero eigenpairs in O(n r²): no n × n matrix is formed or
    /// searched ([`UnitaryPolarCurve::from_algebra`] needs O(n² r) for that). A column
    /// within 1e-14 of the span of the previous ones (relative to its norm) is left out:
    /// below the rounding of D itself.
    ///
    /// [`FactoredTangents::curve_from_factor`]: crate::FactoredTangents::curve_from_factor
    pub(crate) fn from_factor(x: &'a CMat, d: &CMat, b: &CMat) -> Option<Self> {
        let (n, r) = (x.nrows(), d.ncols());
        if x.ncols() != n || d.nrows() != n || b.shape() != (n, r) {
            return None;
        }
        let one = C64::new(1.0, 0.0);
        let mut q: Vec<C64> = Vec::with_capacity(2 * n * r);
        let mut k = 0;
        let mut c = faer::Mat::<C64>::zeros(2 * r, 1);
        for col in (0..r)
            .map(|j| d.column(j))
            .chain((0..r).map(|j| b.column(j)))
        {
            let norm0: f64 = col.norm_squared();
            if !norm0.is_finite() {
                return None;
            }
            let mut v = faer::Mat::<C64>::from_fn(n, 1, |i, _| col[i]);
            orthogonalize_twice(
                faer::MatRef::from_column_major_slice(&q, n, k),
                v.as_mut(),
                &mut c,
            );
            let norm2: f64 = v.col(0).iter().map(|x| x.norm_sqr()).sum();
            if norm2 <= 1e-28 * norm0 {
                continue;
            }
            let inv = C64::new(1.0 / norm2.sqrt(), 0.0);
            q.extend(v.col(0).iter().map(|x| *x * inv));
            k += 1;
        }
        let q0 = faer::MatRef::from_column_major_slice(&q, n, k);
        // H Q₀ = −(i/2)(D (BᴴQ₀) − B (DᴴQ₀)); S = Q₀ᴴ H Q₀.
        let mut bq = faer::Mat::<C64>::zeros(r, k);
        matmul(bq.as_mut(), Replace, fref(b).adjoint(), q0, one, SEQ);
        let mut dq = faer::Mat::<C64>::zeros(r, k);
        matmul(dq.as_mut(), Replace, fref(d).adjoint(), q0, one, SEQ);
        let mut hq = faer::Mat::<C64>::zeros(n, k);
        let mi2 = C64::new(0.0, -0.5);
        matmul(hq.as_mut(), Replace, fref(d), bq.as_ref(), mi2, SEQ);
        matmul(hq.as_mut(), Add, fref(b), dq.as_ref(), -mi2, SEQ);
        let mut sm = CMat::zeros(k, k);
        matmul(fmut(&mut sm), Replace, q0.adjoint(), hq.as_ref(), one, SEQ);
        let (q, lambda) = eigenpairs_in_basis(q0, sm)?;
        Self::with_eigenpairs(x, q, lambda)
    }

    /// The curve at X from the nonzero eigenpairs (Q, λ) of H; `None` for a non-finite λ.
    fn with_eigenpairs(x: &'a CMat, q: faer::Mat<C64>, lambda: Vec<f64>) -> Option<Self> {
        if lambda.iter().any(|l| !l.is_finite()) {
            return None;
        }
        let mut xq = faer::Mat::<C64>::zeros(x.nrows(), q.ncols());
        matmul(
            xq.as_mut(),
            Replace,
            fref(x),
            q.as_ref(),
            C64::new(1.0, 0.0),
            SEQ,
        );
        Some(UnitaryPolarCurve {
            x,
            xq,
            q,
            lambda,
            product: None,
        })
    }

    /// e^{iφ_j(t)} − 1 for every eigenvalue, without cancellation for small φ
    /// (cos φ − 1 = −2 sin²(φ/2)).
    fn phase_steps(&self, t: f64) -> impl Iterator<Item = C64> + '_ {
        self.lambda.iter().map(move |l| {
            let phi = (t * l).atan();
            let half = (0.5 * phi).sin();
            C64::new(-2.0 * half * half, phi.sin())
        })
    }

    /// Keeps X·B and Qᴴ·B, so that [`UnitaryPolarCurve::product_at`] costs O(n² r).
    pub(crate) fn prepare_product(&mut self, b: &CMat) -> bool {
        let n = self.x.nrows();
        if b.nrows() != n {
            return false;
        }
        let one = C64::new(1.0, 0.0);
        let mut xb = faer::Mat::<C64>::zeros(n, b.ncols());
        matmul(xb.as_mut(), Replace, fref(self.x), fref(b), one, SEQ);
        let mut qb = faer::Mat::<C64>::zeros(self.q.ncols(), b.ncols());
        matmul(qb.as_mut(), Replace, self.q.adjoint(), fref(b), one, SEQ);
        self.product = Some((xb, qb));
        true
    }

    /// polar(X + tξ)·B = X·B + (XQ)(e^{iΦ} − I)(Qᴴ·B), for the B of the last
    /// [`UnitaryPolarCurve::prepare_product`].
    pub(crate) fn product_at(&self, t: f64) -> Option<CMat> {
        let (xb, qb) = self.product.as_ref()?;
        let mut y = qb.clone();
        for (j, c) in self.phase_steps(t).enumerate() {
            for k in 0..y.ncols() {
                y[(j, k)] *= c;
            }
        }
        let mut out = CMat::from_fn(xb.nrows(), xb.ncols(), |i, k| xb[(i, k)]);
        matmul(
            fmut(&mut out),
            Add,
            self.xq.as_ref(),
            y.as_ref(),
            C64::new(1.0, 0.0),
            SEQ,
        );
        Some(out)
    }

    /// polar(X + tξ).
    pub(crate) fn at(&self, t: f64) -> CMat {
        let mut y = self.xq.clone();
        for (j, c) in self.phase_steps(t).enumerate() {
            y.col_mut(j).iter_mut().for_each(|v| *v *= c);
        }
        let mut out = self.x.clone();
        matmul(
            fmut(&mut out),
            Add,
            y.as_ref(),
            self.q.adjoint(),
            C64::new(1.0, 0.0),
            SEQ,
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense::{orthonormality_error, qf, stiefel_project};
    use super::super::polar::polar;
    use super::super::sampling::gaussian_matrix;
    use super::*;
    use rand::Rng;
    use rand::SeedableRng;

    /// Lie coordinates ½(C Bᴴ − B Cᴴ) of rank ≤ 2r, as the gradient of a cost through an
    /// n × r factor B has.
    fn low_rank_skew(rng: &mut impl Rng, n: usize, r: usize) -> CMat {
        let c = gaussian_matrix(rng, n, r);
        let b = gaussian_matrix(rng, n, r);
        (&c * b.adjoint() - &b * c.adjoint()) * C64::new(0.5, 0.0)
    }

    fn hermitian_of_skew(w: &CMat) -> faer::Mat<C64> {
        faer::Mat::from_fn(w.nrows(), w.ncols(), |i, j| {
            let s = (w[(i, j)] - w[(j, i)].conj()) * 0.5;
            C64::new(s.im, -s.re)
        })
    }

    #[test]
    fn the_thin_eigendecomposition_reproduces_low_rank_matrices_and_refuses_others() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for (n, r) in [(8, 1), (40, 4), (64, 8), (128, 3)] {
            let h = hermitian_of_skew(&low_rank_skew(&mut rng, n, r));
            let (q, lambda) = thin_eigen(h.as_ref(), n).expect("low rank");
            assert_eq!(q.ncols(), 2 * r, "n = {n}: rank 2r");
            // H = Q Λ Qᴴ and QᴴQ = I, to rounding (‖H‖ ~ n r).
            let scale = (0..n)
                .map(|j| h.col(j).iter().map(|v| v.norm_sqr()).sum::<f64>())
                .sum::<f64>()
                .sqrt();
            let qd = CMat::from_fn(n, q.ncols(), |i, j| q[(i, j)]);
            let lam = CMat::from_diagonal(&nalgebra::DVector::from_iterator(
                lambda.len(),
                lambda.iter().map(|l| C64::new(*l, 0.0)),
            ));
            let back = &qd * lam * qd.adjoint();
            let want = CMat::from_fn(n, n, |i, j| h[(i, j)]);
            assert!((back - want).norm() <= 1e-13 * scale, "n = {n}");
            assert!(orthonormality_error(&qd) <= 1e-13 * n as f64);
            // A rank above the cap, or a full-rank matrix, is refused.
            assert!(thin_eigen(h.as_ref(), 2 * r - 1).is_none());
            let full = hermitian_of_skew(&gaussian_matrix(&mut rng, n, n));
            assert!(thin_eigen(full.as_ref(), n / 2).is_none());
        }
        // The zero direction: rank 0.
        let zero = faer::Mat::<C64>::zeros(6, 6);
        let (q, lambda) = thin_eigen(zero.as_ref(), 1).expect("rank 0");
        assert_eq!((q.ncols(), lambda.len()), (0, 0));
    }

    /// A range direction far below the others (1e-9 … 1e-7 of them, as CG directions
    /// carry after long runs) lies under the pivots' rounding floor but above the
    /// tolerance: the search resumes and finds it, instead of refusing the matrix.
    #[test]
    fn a_small_direction_of_the_range_is_found_not_refused() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        for (n, small) in [(64, 1e-9), (256, 1e-8), (128, 1e-7)] {
            let basis = qf(gaussian_matrix(&mut rng, n, n));
            let lambda = [3.0, -2.0, 1.5, -1.0, 0.7, small];
            let h = faer::Mat::<C64>::from_fn(n, n, |i, j| {
                (0..lambda.len())
                    .map(|k| basis[(i, k)] * basis[(j, k)].conj() * lambda[k])
                    .sum::<C64>()
            });
            let (q, got) = thin_eigen(h.as_ref(), n / 2).expect("rank 6");
            assert_eq!(q.ncols(), 6, "n = {n}, small = {small}");
            let mut got = got.clone();
            got.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
            assert!((got[0] - small).abs() <= 1e-13, "{got:?}");
        }
    }

    /// The curve from the factors of Ω = skew(D Bᴴ) is the polar retraction, also where
    /// D lies almost in B's Hermitian directions (D = B S + εE, S Hermitian: Ω is then
    /// small against D and B, as a CG direction near a critical point).
    #[test]
    fn the_curve_from_factors_is_the_polar_retraction() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(24);
        for (n, r, eps) in [(16, 1, 1.0), (40, 3, 1.0), (64, 3, 1e-6), (30, 2, 1e-9)] {
            let x = qf(gaussian_matrix(&mut rng, n, n));
            let b = gaussian_matrix(&mut rng, n, r);
            let g = gaussian_matrix(&mut rng, r, r);
            let s = (&g + g.adjoint()) * C64::new(0.5, 0.0);
            let d = &b * s + gaussian_matrix(&mut rng, n, r) * C64::new(eps, 0.0);
            let omega = (&d * b.adjoint() - &b * d.adjoint()) * C64::new(0.5, 0.0);
            let curve = UnitaryPolarCurve::from_factor(&x, &d, &b).expect("finite");
            assert!(curve.lambda.len() <= 2 * r);
            // (Steps far beyond 2 would compare against the reference's own rounding.)
            for t in [0.0, 1e-6, 0.1, 2.0] {
                let want = polar(&x + &x * &omega * C64::new(t, 0.0));
                // The formed Ω (the reference's input) carries ~ε‖D‖‖B‖ of rounding,
                // which the reference's step multiplies by t.
                let tol = 1e-12 * n as f64 * (1.0 + t * d.norm() * b.norm());
                let err = (curve.at(t) - &want).norm();
                assert!(err <= tol, "n = {n}, eps = {eps}, t = {t}: {err:e}");
            }
        }
        // Factors of the wrong shape, or a point that is not square, are refused.
        let x = qf(gaussian_matrix(&mut rng, 6, 6));
        let (d, b) = (
            gaussian_matrix(&mut rng, 6, 2),
            gaussian_matrix(&mut rng, 6, 3),
        );
        assert!(UnitaryPolarCurve::from_factor(&x, &d, &b).is_none());
        let tall = qf(gaussian_matrix(&mut rng, 6, 5));
        assert!(UnitaryPolarCurve::from_factor(&tall, &d, &d).is_none());
        assert!(UnitaryPolarCurve::from_factor(&x, &d.rows(0, 5).into_owned(), &d).is_none());
    }

    /// A factor column within rounding of the span of the columns before it is left out,
    /// relative to its own norm: for D = B S (S Hermitian, invertible) B's columns lie in
    /// D's span and the basis is D's r columns, at any scale of the factors (Ω = 0 then:
    /// the curve stays at X up to Ω's rounding).
    #[test]
    fn factor_columns_in_the_span_are_left_out_at_any_scale() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(25);
        let (n, r) = (20, 2);
        let x = qf(gaussian_matrix(&mut rng, n, n));
        let g = gaussian_matrix(&mut rng, r, r);
        let s = (&g + g.adjoint()) * C64::new(0.5, 0.0) + CMat::identity(r, r) * C64::new(5.0, 0.0);
        for scale in [1e-8, 1.0, 1e8] {
            let b = gaussian_matrix(&mut rng, n, r) * C64::new(scale, 0.0);
            let d = &b * &s;
            let curve = UnitaryPolarCurve::from_factor(&x, &d, &b).expect("finite");
            assert_eq!(curve.lambda.len(), r, "scale {scale}");
            // Ω's rounding, ~ε‖D‖‖B‖, is all that moves it.
            let tol = 1e-13 * n as f64 * (1.0 + d.norm() * b.norm());
            assert!((curve.at(1.0) - &x).norm() <= tol, "scale {scale}");
        }
    }

    /// The thin path from order [`THIN_MIN_ORDER`] on (n = 40, 96), the full one below it
    /// (n = 20, the same rank 4): both the polar retraction.
    #[test]
    fn the_thin_curve_is_the_polar_retraction() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        for (n, r) in [(40, 4), (96, 2), (20, 2)] {
            let x = qf(gaussian_matrix(&mut rng, n, n));
            let omega = low_rank_skew(&mut rng, n, r);
            let mut curve = UnitaryPolarCurve::from_algebra(&x, &omega).expect("tangent");
            let rank = if n >= THIN_MIN_ORDER { 2 * r } else { n };
            assert_eq!(
                curve.lambda.len(),
                rank,
                "n = {n}: the thin path from order 32"
            );
            let b = gaussian_matrix(&mut rng, n, 3);
            assert!(curve.prepare_product(&b));
            for t in [0.0, 1e-6, 0.1, 2.0] {
                let want = polar(&x + &x * &omega * C64::new(t, 0.0));
                let tol = 1e-12 * n as f64 * (1.0 + t * omega.norm());
                assert!((curve.at(t) - &want).norm() <= tol, "n = {n}, t = {t}");
                let got = curve.product_at(t).expect("prepared");
                assert!(
                    (got - &want * &b).norm() <= tol * b.norm(),
                    "n = {n}, t = {t}"
                );
            }
        }
    }

    #[test]
    fn the_unitary_curve_is_the_polar_retraction() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [1, 2, 5, 30] {
            let x = qf(gaussian_matrix(&mut rng, n, n));
            let z = gaussian_matrix(&mut rng, n, n);
            let mut xi = CMat::zeros(n, n);
            stiefel_project(&x, &z, &mut xi, &mut CMat::zeros(n, n));
            let curve = UnitaryPolarCurve::new(&x, &xi).expect("a tangent at a unitary point");
            for t in [0.0, 1e-9, 1e-3, 0.5, 3.0, 50.0] {
                let want = polar(&x + &xi * C64::new(t, 0.0));
                let got = curve.at(t);
                // Both backward stable; the polar factor of X + tξ has condition ≤ 1 + t‖ξ‖.
                let tol = 1e-13 * n as f64 * (1.0 + t * xi.norm());
                assert!((&got - &want).norm() <= tol, "n = {n}, t = {t}");
                assert!(orthonormality_error(&got) <= 1e-13 * n as f64);
            }
            assert_eq!(curve.at(0.0), x, "t = 0 is the point itself, to the bit");
        }
    }

    /// Lie coordinates or a point of the wrong shape give no curve (the caller retracts
    /// plainly), never a read past W's entries.
    #[test]
    fn coordinates_of_the_wrong_shape_give_no_curve() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
        let x = qf(gaussian_matrix(&mut rng, 4, 4));
        let small = CMat::zeros(3, 3);
        assert!(UnitaryPolarCurve::from_algebra(&x, &small).is_none());
        assert!(UnitaryPolarCurve::from_algebra(&x, &CMat::zeros(4, 3)).is_none());
        let tall = qf(gaussian_matrix(&mut rng, 4, 3));
        assert!(UnitaryPolarCurve::from_algebra(&tall, &CMat::zeros(4, 4)).is_none());
        assert!(UnitaryPolarCurve::new(&tall, &CMat::zeros(4, 3)).is_none());
        assert!(UnitaryPolarCurve::new(&x, &small).is_none());
        // The right shapes with zero coordinates: the constant curve.
        let c = UnitaryPolarCurve::from_algebra(&x, &CMat::zeros(4, 4)).expect("tangent");
        assert_eq!(c.at(0.7), x);
    }

    /// Coordinates count as tangent when ‖herm(W)‖ ≤ TANGENT_TOL ‖W‖ (a Hermitian part of
    /// half the tolerance passes, twice it does not); non-finite coordinates, or ones
    /// whose squared norm overflows, give no curve.
    #[test]
    fn the_tangency_test_is_relative_to_the_tolerance() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let n = 5;
        let x = qf(gaussian_matrix(&mut rng, n, n));
        let g = gaussian_matrix(&mut rng, n, n);
        let mut skew = (&g - g.adjoint()) * C64::new(0.5, 0.0);
        skew /= C64::new(skew.norm(), 0.0);
        let mut herm = CMat::identity(n, n);
        herm /= C64::new(herm.norm(), 0.0);
        for (size, tangent) in [(0.5, true), (2.0, false)] {
            // ‖herm‖ / ‖W‖ = size·TOL / √(1 + (size·TOL)²) = size·TOL to 1e-20.
            let w = &skew + &herm * C64::new(size * TANGENT_TOL, 0.0);
            let got = UnitaryPolarCurve::from_algebra(&x, &w).is_some();
            assert_eq!(got, tangent, "herm part {size} × the tolerance");
        }
        let huge = &skew * C64::new(1e160, 0.0);
        assert!(UnitaryPolarCurve::from_algebra(&x, &huge).is_none());
        let mut nan = skew.clone();
        nan[(0, 1)] = C64::new(f64::NAN, 0.0);
        assert!(UnitaryPolarCurve::from_algebra(&x, &nan).is_none());
    }

    #[test]
    fn the_unitary_curve_refuses_a_direction_that_is_not_tangent() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let x = qf(gaussian_matrix(&mut rng, 6, 6));
        let z = gaussian_matrix(&mut rng, 6, 6);
        assert!(UnitaryPolarCurve::new(&x, &z).is_none());
        // Nor a point off the manifold with a direction projected there.
        let off = &x * C64::new(1.0 + 1e-6, 0.0);
        let mut xi = CMat::zeros(6, 6);
        stiefel_project(&off, &z, &mut xi, &mut CMat::zeros(6, 6));
        assert!(UnitaryPolarCurve::new(&off, &xi).is_none());
    }

    #[test]
    fn steps_along_unitary_curves_stay_on_the_manifold() {
        // 2000 chained steps (each from the previous point, in a fresh random tangent
        // direction): the deviation from U(n) grows like a random walk of rounding.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let n = 16;
        let mut x = qf(gaussian_matrix(&mut rng, n, n));
        let mut xi = CMat::zeros(n, n);
        for _ in 0..2000 {
            let z = gaussian_matrix(&mut rng, n, n);
            stiefel_project(&x, &z, &mut xi, &mut CMat::zeros(n, n));
            x = match UnitaryPolarCurve::new(&x, &xi) {
                Some(c) => c.at(0.3),
                None => polar(&x + &xi * C64::new(0.3, 0.0)),
            };
        }
        assert!(
            orthonormality_error(&x) <= 1e-12,
            "{}",
            orthonormality_error(&x)
        );
    }
}
