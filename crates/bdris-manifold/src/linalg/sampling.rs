//! Seeded Gaussian samples whose bits depend only on the generator.

use crate::{C64, CMat};
use rand::Rng;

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
