#![allow(dead_code)]
use bdris_convex::{Affine, C64, CMat, CVec, Herm, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn cn(r: &mut ChaCha8Rng) -> C64 {
    let u1 = ((r.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
    let u2 = (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    C64::from_polar((-u1.ln()).sqrt(), std::f64::consts::TAU * u2)
}

pub fn random_vec(r: &mut ChaCha8Rng, n: usize) -> CVec {
    CVec::from_fn(n, |_, _| cn(r))
}

pub fn random_hermitian(r: &mut ChaCha8Rng, n: usize) -> CMat {
    let a = CMat::from_fn(n, n, |_, _| cn(r));
    (&a + a.adjoint()) * C64::new(0.5, 0.0)
}

/// Eigenvalues ascending and matching eigenvectors.
pub fn eig_ascending(a: &CMat) -> (Vec<f64>, CMat) {
    let e = a.clone().symmetric_eigen();
    let mut idx: Vec<usize> = (0..e.eigenvalues.len()).collect();
    idx.sort_by(|&i, &j| e.eigenvalues[i].total_cmp(&e.eigenvalues[j]));
    let vals = idx.iter().map(|&i| e.eigenvalues[i]).collect();
    let vecs = CMat::from_fn(a.nrows(), a.ncols(), |r, c| e.eigenvectors[(r, idx[c])]);
    (vals, vecs)
}

/// The MISO SDR power minimization min Σ tr W_k s.t. h_kᴴ W_k h_k / γ_k −
/// Σ_{j≠k} h_kᴴ W_j h_k ≥ 1 (unit noise), W_k ⪰ 0, with its variables.
pub fn miso_power_model(h: &[CVec], gamma: &[f64]) -> (Model, Vec<Herm>) {
    let n = h[0].len();
    let users = h.len();
    let hh: Vec<CMat> = h.iter().map(|v| v * v.adjoint()).collect();
    let mut m = Model::new();
    let w: Vec<Herm> = (0..users).map(|_| m.hermitian_psd(n)).collect();
    for k in 0..users {
        let mut e = w[k].trace(&hh[k]) * (1.0 / gamma[k]);
        for j in (0..users).filter(|&j| j != k) {
            w[j].add_trace_to(&mut e, &hh[k], -1.0);
        }
        m.constrain_ge(e, 1.0).unwrap();
    }
    let mut power = Affine::zero();
    for wk in &w {
        power += &wk.trace_identity();
    }
    m.minimize(power).unwrap();
    (m, w)
}
