//! Small dense helpers shared by the manifolds.

use crate::{C64, CMat};
use rand::Rng;

/// ⟨A, B⟩ = Re tr(Aᴴ B) = Σ Re(conj(a_ij) b_ij), without forming Aᴴ B.
pub(crate) fn inner(a: &CMat, b: &CMat) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| x.re * y.re + x.im * y.im)
        .sum()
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

/// A CN(0, 1) sample from any `rand` generator (Box–Muller on 53-bit uniforms, written
/// here so the bits do not depend on a distribution crate's algorithm).
pub fn complex_normal<R: Rng + ?Sized>(rng: &mut R) -> C64 {
    let u1 = ((rng.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
    let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let r = (-u1.ln()).sqrt(); // = √(−2 ln u1) · (1/√2)
    let phi = std::f64::consts::TAU * u2;
    C64::new(r * phi.cos(), r * phi.sin())
}

/// An `n × p` matrix of i.i.d. CN(0, 1) entries, filled column by column.
pub fn gaussian_matrix<R: Rng + ?Sized>(rng: &mut R, n: usize, p: usize) -> CMat {
    CMat::from_fn(n, p, |_, _| complex_normal(rng))
}

/// The Q factor of a thin QR with the sign fix (diag R real and positive), which makes it
/// unique and, applied to a Gaussian matrix, Haar distributed.
pub(crate) fn qf(a: CMat) -> CMat {
    let qr = a.qr();
    let mut q = qr.q();
    let r = qr.r();
    for j in 0..q.ncols() {
        let d = r[(j, j)];
        let m = d.norm();
        if m > 0.0 {
            let phase = d / m;
            for i in 0..q.nrows() {
                q[(i, j)] *= phase;
            }
        }
    }
    q
}

/// The polar factor U Vᴴ of A = U Σ Vᴴ (thin SVD): the nearest matrix with orthonormal
/// columns. The SVD is faer's: it dominates the retraction, and faer's complex SVD is
/// several times faster than nalgebra's from n ≈ 32 on (docs/benchmarks.md). faer is
/// built without rayon, so it runs sequentially and gives the same bits on every run.
pub(crate) fn polar(a: CMat) -> CMat {
    let (n, p) = a.shape();
    let fa = faer::Mat::<C64>::from_fn(n, p, |i, j| a[(i, j)]);
    match fa.thin_svd() {
        Ok(svd) => {
            let q = svd.U() * svd.V().adjoint();
            CMat::from_fn(n, p, |i, j| q[(i, j)])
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

/// ‖Aᴴ A − I‖_F for an n × p matrix.
pub(crate) fn orthonormality_error(a: &CMat) -> f64 {
    let mut g = a.adjoint() * a;
    for i in 0..g.nrows() {
        g[(i, i)] -= C64::new(1.0, 0.0);
    }
    g.norm()
}

/// Z ← Z − X herm(Xᴴ Z) written into `out`, using `s` (p × p) and `tmp` (n × p) as scratch:
/// the tangent projection of the Stiefel manifold and of the unitary group.
pub(crate) fn stiefel_project(x: &CMat, z: &CMat, out: &mut CMat, s: &mut CMat, tmp: &mut CMat) {
    let one = C64::new(1.0, 0.0);
    let zero = C64::new(0.0, 0.0);
    s.gemm_ad(one, x, z, zero);
    hermitian_part_in_place(s);
    tmp.gemm(one, x, s, zero);
    out.copy_from(z);
    *out -= &*tmp;
}
