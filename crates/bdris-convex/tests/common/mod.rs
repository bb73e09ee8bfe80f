#![allow(dead_code)]
use bdris_convex::{C64, CMat, CVec};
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
