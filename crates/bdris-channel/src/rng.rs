//! Portable, counter-based randomness.
//!
//! A realization is a pure function of `(seed, index)`: the 256-bit ChaCha20 key is built
//! from `seed` and the ChaCha stream number is `index`. ChaCha20's output is specified bit
//! for bit, and the conversions to uniform and Gaussian numbers below are written here
//! (not taken from a distribution crate whose algorithm may change between versions), so
//! the same `(seed, index)` gives the same channels on every platform, thread count and
//! future build.

use crate::C64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// The generator used for every random draw in bdris.
#[derive(Clone, Debug)]
pub struct StreamRng {
    inner: ChaCha20Rng,
}

impl StreamRng {
    /// Generator for `(seed, stream)`. Different streams of one seed are independent.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        // A fixed tag in the rest of the key keeps bdris streams apart from other users
        // of ChaCha20 seeded with small integers.
        key[8..16].copy_from_slice(b"bdris-v1");
        let mut inner = ChaCha20Rng::from_seed(key);
        inner.set_stream(stream);
        StreamRng { inner }
    }

    /// A derived generator for a sub-task (e.g. figure point × realization), mixing
    /// `parts` into the stream number with SplitMix64 so that nearby tuples do not collide.
    pub fn derive(seed: u64, parts: &[u64]) -> Self {
        StreamRng::new(seed, stream_id(parts))
    }

    /// Next raw 64-bit word.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1]: safe inside a logarithm.
    pub fn uniform_open0(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A pair of independent standard normals (Box–Muller).
    pub fn normal_pair(&mut self) -> (f64, f64) {
        let r = (-2.0 * self.uniform_open0().ln()).sqrt();
        let phi = std::f64::consts::TAU * self.uniform();
        (r * phi.cos(), r * phi.sin())
    }

    /// A standard normal.
    pub fn normal(&mut self) -> f64 {
        self.normal_pair().0
    }

    /// A circularly-symmetric complex Gaussian CN(0, 1): E|z|² = 1.
    pub fn complex_normal(&mut self) -> C64 {
        let (a, b) = self.normal_pair();
        C64::new(a, b) * std::f64::consts::FRAC_1_SQRT_2
    }
}

/// A stream number for a tuple of indices (figure, point, realization, …), mixed with
/// SplitMix64 so nearby tuples do not collide.
pub fn stream_id(parts: &[u64]) -> u64 {
    let mut h = 0x9E37_79B9_7F4A_7C15u64;
    for &p in parts {
        h = splitmix64(h ^ p);
    }
    h
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(seed: u64, stream: u64) -> Vec<u64> {
        let mut r = StreamRng::new(seed, stream);
        (0..8).map(|_| r.next_u64()).collect()
    }

    #[test]
    fn same_stream_same_bits_other_streams_differ() {
        assert_eq!(words(7, 3), words(7, 3));
        assert_ne!(words(7, 3), words(7, 4));
        assert_ne!(words(7, 3), words(8, 3));
        let mut a = StreamRng::derive(1, &[6, 2, 0]);
        let mut b = StreamRng::derive(1, &[6, 0, 2]);
        assert_ne!(a.next_u64(), b.next_u64());
    }

    #[test]
    fn moments_of_complex_normal() {
        // 200k draws: the standard error of the mean of |z|² (variance 1) is 0.0022, so a
        // 0.01 tolerance is > 4 standard errors.
        let mut r = StreamRng::new(1, 0);
        let n = 200_000;
        let (mut m2, mut mre, mut mim) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.complex_normal();
            m2 += z.norm_sqr();
            mre += z.re;
            mim += z.im;
        }
        let n = n as f64;
        assert!((m2 / n - 1.0).abs() < 0.01, "E|z|² = {}", m2 / n);
        assert!((mre / n).abs() < 0.01 && (mim / n).abs() < 0.01);
    }

    #[test]
    fn uniform_in_range() {
        let mut r = StreamRng::new(2, 9);
        for _ in 0..10_000 {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            let v = r.uniform_open0();
            assert!(v > 0.0 && v <= 1.0);
        }
    }
}
