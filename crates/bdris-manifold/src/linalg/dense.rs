//! Dense algebra the manifolds share: the real inner product, Hermitian parts, the Q
//! factor with its sign fix, the orthonormality error and the Stiefel tangent projection.

use crate::faer_bridge::{SEQ, view as fref, view_mut as fmut};
use crate::{C64, CMat};
use faer::Accum::{Add, Replace};
use faer::linalg::matmul::matmul;

/// ⟨A, B⟩ = Re tr(Aᴴ B) = Σ Re(conj(a_ij) b_ij), without forming Aᴴ B.
/// On the contiguous storage: nalgebra's element iterator handles general strides, too
/// slow for a product taken at every CG step. The sum is taken in the same order.
pub(crate) fn inner(a: &CMat, b: &CMat) -> f64 {
    debug_assert_eq!(a.shape(), b.shape());
    a.as_slice()
        .iter()
        .zip(b.as_slice())
        .fold(-0.0, |s, (x, y)| s + (x.re * y.re + x.im * y.im))
}

/// In place: S ← (S + Sᴴ)/2 for square S.
pub(crate) fn hermitian_part_in_place(s: &mut CMat) {
    let n = s.nrows();
    for j in 0..n {
        s[(j, j)].im = 0.0;
        for i in 0..j {
            let v = (s[(i, j)] + s[(j, i)].conj()) * 0.5;
            s[(i, j)] = v;
            s[(j, i)] = v.conj();
        }
    }
}

/// The Q factor of a thin QR with the sign fix (diag R real and positive), which makes it
/// unique and, applied to a Gaussian matrix, Haar distributed. The QR is faer's
/// (Householder, sequential): 2–4× faster than nalgebra's from n ≈ 64 on.
pub(crate) fn qf(a: CMat) -> CMat {
    let (n, p) = a.shape();
    let qr = fref(&a).qr();
    let q = qr.compute_thin_Q();
    let r = qr.thin_R();
    let mut out = CMat::zeros(n, p);
    for j in 0..p {
        let d = r[(j, j)];
        let m = d.norm();
        let phase = if m > 0.0 { d / m } else { C64::new(1.0, 0.0) };
        for i in 0..n {
            out[(i, j)] = q[(i, j)] * phase;
        }
    }
    out
}

/// ‖Aᴴ A − I‖_F for an n × p matrix (faer's product, faster than nalgebra's at large n:
/// every solve checks its start with it).
pub(crate) fn orthonormality_error(a: &CMat) -> f64 {
    let p = a.ncols();
    let mut g = faer::Mat::<C64>::zeros(p, p);
    matmul(
        g.as_mut(),
        Replace,
        fref(a).adjoint(),
        fref(a),
        C64::new(1.0, 0.0),
        SEQ,
    );
    let mut sum = 0.0;
    for j in 0..p {
        for i in 0..p {
            let e = if i == j { g[(i, j)] - 1.0 } else { g[(i, j)] };
            sum += e.norm_sqr();
        }
    }
    sum.sqrt()
}

/// Z ← Z − X herm(Xᴴ Z) written into `out`, using `s` (p × p) as scratch: the tangent
/// projection of the Stiefel manifold and of the unitary group.
pub(crate) fn stiefel_project(x: &CMat, z: &CMat, out: &mut CMat, s: &mut CMat) {
    let one = C64::new(1.0, 0.0);
    matmul(fmut(s), Replace, fref(x).adjoint(), fref(z), one, SEQ);
    hermitian_part_in_place(s);
    out.copy_from(z);
    matmul(fmut(out), Add, fref(x), fref(s), -one, SEQ);
}

/// A⁻¹·R by faer's partial-pivoting LU (sequential: the same bits on any thread count),
/// written over R; a singular A leaves non-finite entries, which every caller reads as
/// "no point here".
pub(crate) fn lu_solve(a: &CMat, mut r: CMat) -> CMat {
    use faer::linalg::solvers::Solve;
    let lu = fref(a).partial_piv_lu();
    lu.solve_in_place(fmut(&mut r));
    r
}

/// The minimum-norm least-squares solution of the real system A x ≈ b (A stored column
/// by column, `rows` × `cols`); `None` when the SVD does not converge. A system with at
/// least as many rows as columns whose Householder QR has every |R_ii| above
/// [`QR_RANK_RATIO`] of the largest has full column rank, and its least-squares solution
/// (unique, so the minimum-norm one) comes from the QR; any other by faer's thin SVD, the
/// directions whose singular value is at most `rel_cut` times the largest counted as null
/// (so rounding never makes x blow up). The QR is faer's blocked one, or, where A's
/// nonzeros lie in an envelope that makes it at least [`ENVELOPE_GAIN`] times cheaper
/// (a banded system, as a band or forest network's), [`envelope_qr_solve`]: the same
/// Householder reflections with the known zeros skipped.
pub(crate) fn min_norm_lstsq(
    a: &[f64],
    rows: usize,
    cols: usize,
    b: &[f64],
    rel_cut: f64,
) -> Option<Vec<f64>> {
    lstsq_by(a, rows, cols, b, rel_cut).map(|(x, _)| x)
}

/// Which factorization [`min_norm_lstsq`] solved with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LstsqPath {
    Qr,
    Envelope,
    Svd,
}

/// How much cheaper (in multiply-adds) than the dense QR the envelope must make the
/// factorization for [`min_norm_lstsq`] to take [`envelope_qr_solve`]: below that the
/// blocked dense QR is the faster.
const ENVELOPE_GAIN: usize = 4;

/// Where Householder QR of A (column-major, `rows` ≥ `cols`) can leave nonzeros: the
/// reflection of column j acts on rows j…`last_row[j]` (every row below holds zeros in
/// columns ≤ j, before and after the earlier reflections) and touches columns
/// j…`last_col[j]` (no row it acts on has a nonzero beyond, fill included). Both are
/// nondecreasing.
struct Envelope {
    last_row: Vec<usize>,
    last_col: Vec<usize>,
    /// Σ_j (rows acted on) × (columns touched).
    cost: usize,
}

impl Envelope {
    fn of(a: &[f64], rows: usize, cols: usize) -> Self {
        // The last nonzero row of each column and the last nonzero column of each row.
        let mut row_end = vec![0usize; rows];
        let mut last_row = Vec::with_capacity(cols);
        let mut reach = 0;
        for j in 0..cols {
            let col = &a[j * rows..(j + 1) * rows];
            if let Some(r) = col.iter().rposition(|&v| v != 0.0) {
                reach = reach.max(r);
            }
            for (r, &v) in col.iter().enumerate() {
                if v != 0.0 {
                    row_end[r] = j;
                }
            }
            // j < cols ≤ rows: a row index.
            last_row.push(reach.max(j));
        }
        // The last column of rows 0…r, for every r.
        let mut prefix = row_end;
        for r in 1..rows {
            prefix[r] = prefix[r].max(prefix[r - 1]);
        }
        let last_col: Vec<usize> = (0..cols).map(|j| prefix[last_row[j]].max(j)).collect();
        let cost = (0..cols)
            .map(|j| (last_row[j] - j + 1) * (last_col[j] - j + 1))
            .sum();
        Envelope {
            last_row,
            last_col,
            cost,
        }
    }
}

/// The least-squares solution of A x ≈ b (column-major, `rows` ≥ `cols`) by unblocked
/// Householder QR within `env` (zeros outside it are never touched, so this is the dense
/// Householder QR to rounding), or `None` when some |R_jj| is at most [`QR_RANK_RATIO`]
/// of the largest (rank deficient: the caller takes the SVD) or x is not finite.
fn envelope_qr_solve(
    a: &[f64],
    rows: usize,
    cols: usize,
    b: &[f64],
    env: &Envelope,
) -> Option<Vec<f64>> {
    let mut r = a.to_vec();
    let mut y = b.to_vec();
    let mut diag = vec![0.0; cols];
    for j in 0..cols {
        let (top, bottom) = (j, env.last_row[j]);
        let col = &r[j * rows + top..=j * rows + bottom];
        let norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
        // v = x − α e₁ with α = −sign(x₀) ‖x‖ (no cancellation); H = I − 2 v vᵀ / vᵀv.
        // A zero or non-finite column leaves a zero or NaN α, which the rank test below
        // refuses. Column j itself is not updated: R_jj = α is kept in `diag`, and no
        // later step reads column j's rows ≥ j.
        let x0 = col[0];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = col.to_vec();
        v[0] = x0 - alpha;
        let vtv = v.iter().map(|t| t * t).sum::<f64>();
        diag[j] = alpha;
        let apply = |w: &mut [f64]| {
            let s = 2.0 * v.iter().zip(w.iter()).map(|(p, q)| p * q).sum::<f64>() / vtv;
            for (q, p) in w.iter_mut().zip(&v) {
                *q -= s * p;
            }
        };
        for c in j + 1..=env.last_col[j] {
            apply(&mut r[c * rows + top..=c * rows + bottom]);
        }
        apply(&mut y[top..=bottom]);
    }
    let top = diag.iter().map(|d| d.abs()).fold(0.0, f64::max);
    if !(top.is_finite() && diag.iter().all(|d| d.abs() > QR_RANK_RATIO * top)) {
        return None;
    }
    // R x = Qᵀ b, row j of R nonzero up to column last_col[j].
    let mut x = vec![0.0; cols];
    for j in (0..cols).rev() {
        let mut acc = y[j];
        for c in j + 1..=env.last_col[j] {
            acc -= r[c * rows + j] * x[c];
        }
        x[j] = acc / diag[j];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// [`min_norm_lstsq`] and the factorization it took.
fn lstsq_by(
    a: &[f64],
    rows: usize,
    cols: usize,
    b: &[f64],
    rel_cut: f64,
) -> Option<(Vec<f64>, LstsqPath)> {
    use faer::linalg::solvers::SolveLstsq;
    debug_assert_eq!(a.len(), rows * cols);
    debug_assert_eq!(b.len(), rows);
    let fa = faer::MatRef::from_column_major_slice(a, rows, cols);
    if rows >= cols && cols > 0 {
        let env = Envelope::of(a, rows, cols);
        let dense = (0..cols).map(|j| (rows - j) * (cols - j)).sum::<usize>();
        if env.cost * ENVELOPE_GAIN <= dense {
            if let Some(x) = envelope_qr_solve(a, rows, cols, b, &env) {
                return Some((x, LstsqPath::Envelope));
            }
            // Rank deficient (or not finite): the SVD below.
        } else {
            let qr = fa.qr();
            let r = qr.thin_R();
            let diag: Vec<f64> = (0..cols).map(|i| r[(i, i)].abs()).collect();
            let top = diag.iter().cloned().fold(0.0, f64::max);
            if top.is_finite() && diag.iter().all(|&d| d > QR_RANK_RATIO * top) {
                let rhs = faer::MatRef::from_column_major_slice(b, rows, 1);
                let x = qr.solve_lstsq(rhs);
                let x: Vec<f64> = (0..cols).map(|i| x[(i, 0)]).collect();
                if x.iter().all(|v| v.is_finite()) {
                    return Some((x, LstsqPath::Qr));
                }
            }
        }
    }
    let svd = fa.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S(), svd.V());
    let k = rows.min(cols);
    let top = (0..k).map(|i| s[i]).fold(0.0, f64::max);
    let cut = rel_cut * top;
    let mut x = vec![0.0; cols];
    for i in 0..k {
        if s[i].is_nan() || s[i] <= cut {
            continue;
        }
        let c = (0..rows).map(|r| u[(r, i)] * b[r]).sum::<f64>() / s[i];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += c * v[(j, i)];
        }
    }
    Some((x, LstsqPath::Svd))
}

/// The smallest |R_ii| / max |R_ii| of a Householder QR that [`min_norm_lstsq`] takes for
/// full column rank: far above the 1e-12 singular-value cut, so a system the SVD would
/// truncate never takes the QR path for want of a small diagonal entry.
const QR_RANK_RATIO: f64 = 1e-8;

/// A·B·C by faer's products (nalgebra's complex products are plain loops).
pub(crate) fn product3(a: &CMat, b: &CMat, c: &CMat) -> CMat {
    let mut ab = CMat::zeros(a.nrows(), b.ncols());
    matmul(
        fmut(&mut ab),
        Replace,
        fref(a),
        fref(b),
        C64::new(1.0, 0.0),
        SEQ,
    );
    let mut out = CMat::zeros(a.nrows(), c.ncols());
    matmul(
        fmut(&mut out),
        Replace,
        fref(&ab),
        fref(c),
        C64::new(1.0, 0.0),
        SEQ,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::super::sampling::gaussian_matrix;
    use super::*;
    use rand::SeedableRng;

    /// A zero column (R_jj = 0) takes phase 1, not 0/0: the factor stays finite and
    /// orthonormal.
    #[test]
    fn qf_of_a_rank_deficient_matrix_is_finite() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut a = gaussian_matrix(&mut rng, 5, 3);
        a.column_mut(0).fill(C64::new(0.0, 0.0));
        let q = qf(a);
        assert!(q.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
        assert!(
            orthonormality_error(&q) <= 1e-12,
            "{}",
            orthonormality_error(&q)
        );
    }

    #[test]
    fn qf_is_the_unique_q_with_a_positive_r_diagonal() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for (n, p) in [(1, 1), (6, 6), (20, 7), (64, 64)] {
            let a = gaussian_matrix(&mut rng, n, p);
            let q = qf(a.clone());
            assert!(orthonormality_error(&q) <= 1e-13 * n as f64);
            // R = Qᴴ A is upper triangular with a real positive diagonal.
            let r = q.adjoint() * &a;
            let scale = a.norm();
            for j in 0..p {
                assert!(r[(j, j)].re > 0.0 && r[(j, j)].im.abs() <= 1e-13 * scale);
                for i in j + 1..p {
                    assert!(
                        r[(i, j)].norm() <= 1e-13 * scale,
                        "R[{i},{j}] = {}",
                        r[(i, j)]
                    );
                }
            }
        }
    }

    /// Known answers of the minimum-norm least-squares solve: an underdetermined full-rank
    /// system gives Aᵀ(AAᵀ)⁻¹b (formed here by nalgebra's Cholesky), an overdetermined one
    /// nalgebra's SVD solution, and a repeated column splits its coefficient equally
    /// (rank deficient: the minimum norm). 1e-12: well-conditioned 5 × 8 and 8 × 5
    /// Gaussian systems, a few ulps times their condition number. The full-rank 8 × 5
    /// system takes the QR, the others the SVD (both give the same solution where both
    /// apply; the QR is the faster).
    #[test]
    fn min_norm_lstsq_is_the_pseudo_inverse_solution() {
        use nalgebra::{DMatrix, DVector};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let real = |rng: &mut rand_chacha::ChaCha8Rng, r, c| {
            gaussian_matrix(rng, r, c).map(|z| z.re * std::f64::consts::SQRT_2)
        };
        for (rows, cols) in [(5, 8), (8, 5)] {
            let a: DMatrix<f64> = real(&mut rng, rows, cols);
            let b: DVector<f64> = real(&mut rng, rows, 1).column(0).into_owned();
            let (x, path) = lstsq_by(a.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
            // Full column rank takes the QR, an underdetermined system the SVD.
            let want_path = if rows < cols {
                LstsqPath::Svd
            } else {
                LstsqPath::Qr
            };
            assert_eq!(path, want_path, "{rows} × {cols}");
            let want = if rows < cols {
                a.transpose() * (&a * a.transpose()).cholesky().unwrap().solve(&b)
            } else {
                a.clone().svd(true, true).solve(&b, 1e-12).unwrap()
            };
            let err = (DVector::from_vec(x) - &want).norm();
            assert!(err < 1e-12 * want.norm(), "{rows} × {cols}: {err}");
        }
        // An overdetermined system with a repeated column (rank deficient: the SVD path)
        // splits the coefficient equally: x₁ + x₂ = 2 on three rows.
        let a = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let (x, path) = lstsq_by(&a, 3, 2, &[2.0, 2.0, 2.0], 1e-12).unwrap();
        assert_eq!(
            path,
            LstsqPath::Svd,
            "rank deficient: R's second diagonal entry is 0"
        );
        assert!(
            (x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14,
            "{x:?}"
        );
        // x₁ + x₂ = 2, twice: the minimum-norm solution is (1, 1), not (2, 0).
        let a = [1.0, 1.0, 1.0, 1.0];
        let x = min_norm_lstsq(&a, 2, 2, &[2.0, 2.0], 1e-12).unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14,
            "{x:?}"
        );
        assert!(min_norm_lstsq(&[0.0; 4], 2, 2, &[1.0, 1.0], 1e-12) == Some(vec![0.0, 0.0]));
    }

    /// A banded system (a random band of half-width 3 in a 120 × 100 matrix, each row's
    /// nonzeros in a window that moves right) takes the envelope QR, with the solution
    /// of the dense SVD to 1e-12 (relative; a well-conditioned system), while the same
    /// system made dense takes faer's QR. Made rank deficient (a column repeated), it
    /// takes the SVD and splits the repeated column's coefficient equally.
    #[test]
    fn a_banded_system_is_solved_within_its_envelope() {
        use nalgebra::{DMatrix, DVector};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (rows, cols) = (120, 100);
        let g = gaussian_matrix(&mut rng, rows, cols + 1).map(|z| z.re);
        let mut a = DMatrix::<f64>::zeros(rows, cols);
        for j in 0..cols {
            let centre = j * rows / cols;
            for i in centre.saturating_sub(3)..(centre + 4).min(rows) {
                a[(i, j)] = g[(i, j)] + if i == centre { 3.0 } else { 0.0 };
            }
        }
        let b: DVector<f64> = g.column(cols).into_owned();
        let want = a.clone().svd(true, true).solve(&b, 1e-14).unwrap();
        let env = Envelope::of(a.as_slice(), rows, cols);
        let dense: usize = (0..cols).map(|j| (rows - j) * (cols - j)).sum();
        assert!(env.cost * 20 < dense, "{} vs {dense}", env.cost);
        let (x, path) = lstsq_by(a.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Envelope);
        let err = (DVector::from_vec(x) - &want).norm();
        assert!(err < 1e-12 * want.norm(), "{err}");
        let full = &a + DMatrix::from_element(rows, cols, 1e-3);
        let (_, path) = lstsq_by(full.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Qr);
        let mut deficient = a.clone();
        let c = deficient.column(10).into_owned();
        deficient.set_column(11, &c);
        let (x, path) = lstsq_by(deficient.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Svd);
        assert!(
            (x[10] - x[11]).abs() < 1e-10 * x[10].abs().max(1.0),
            "{} {}",
            x[10],
            x[11]
        );
        // Nearly so (column 11 = column 10 + 1e-9 e₁₃, inside the band; entries ×100:
        // R_11 about 1e-9, far below 1e-8 of the largest |R_jj|, far above rounding): the
        // rank test refuses the envelope QR's solution, whose x would be of order 1e9.
        let mut near = &a * 100.0;
        let mut c = near.column(10).into_owned();
        c[13] += 1e-9;
        near.set_column(11, &c);
        let env_near = Envelope::of(near.as_slice(), rows, cols);
        assert!(env_near.cost * ENVELOPE_GAIN <= dense, "still banded");
        let (_, path) = lstsq_by(near.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Svd);
        // One row late in the band reaches the last column: the reflections acting on it
        // and the rows below must touch every column to its right (the envelope's prefix
        // maximum over the rows), still far cheaper than dense.
        let mut reach = a.clone();
        reach[(105, cols - 1)] = 1.0;
        let want = reach.clone().svd(true, true).solve(&b, 1e-14).unwrap();
        let (x, path) = lstsq_by(reach.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Envelope);
        let err = (DVector::from_vec(x) - &want).norm();
        assert!(err < 1e-12 * want.norm(), "{err}");

        // Columns almost along e_j (subdiagonal 1e-9): the reflection's sign must avoid
        // the cancellation x₀ − ‖x‖ = 0, which would leave the 1e-9 entries in place and
        // the solution wrong at 1e-9.
        let (rows, cols) = (40, 30);
        let mut tri = DMatrix::<f64>::zeros(rows, cols);
        for j in 0..cols {
            tri[(j, j)] = 1.0 + j as f64 / 10.0;
            tri[(j + 1, j)] = 1e-9;
        }
        let b = DVector::from_fn(rows, |i, _| 1.0 / (1.0 + i as f64));
        // The reference: faer's dense QR (nalgebra's SVD is off by 4e-11 on this one).
        let want = {
            use faer::linalg::solvers::SolveLstsq;
            let fa = faer::MatRef::from_column_major_slice(tri.as_slice(), rows, cols);
            let rhs = faer::MatRef::from_column_major_slice(b.as_slice(), rows, 1);
            let x = fa.qr().solve_lstsq(rhs);
            DVector::from_fn(cols, |i, _| x[(i, 0)])
        };
        let (x, path) = lstsq_by(tri.as_slice(), rows, cols, b.as_slice(), 1e-12).unwrap();
        assert_eq!(path, LstsqPath::Envelope);
        let err = (DVector::from_vec(x) - &want).norm();
        assert!(err < 1e-13 * want.norm(), "{err}");
    }

    /// Known answer of the envelope of a small staircase: columns 0–1 reach rows 0–2,
    /// column 2 row 3, column 3 row 4 (of 5); the rows' last columns are 0, 1, 2, 3, 3.
    #[test]
    fn the_envelope_follows_the_staircase() {
        let (rows, cols) = (5, 4);
        let mut a = vec![0.0; rows * cols];
        for (r, c) in [
            (0, 0),
            (1, 0),
            (1, 1),
            (2, 1),
            (2, 2),
            (3, 2),
            (3, 3),
            (4, 3),
        ] {
            a[r + c * rows] = 1.0 + r as f64;
        }
        let env = Envelope::of(&a, rows, cols);
        assert_eq!(env.last_row, vec![1, 2, 3, 4]);
        assert_eq!(env.last_col, vec![1, 2, 3, 3]);
        assert_eq!(env.cost, 2 * 2 + 2 * 2 + 2 * 2 + 2);
    }
}
