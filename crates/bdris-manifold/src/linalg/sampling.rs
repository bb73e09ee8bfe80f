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

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    /// A generator that returns the given u64 values in turn.
    struct Sequence(Vec<u64>, usize);

    impl rand::TryRng for Sequence {
        type Error = Infallible;
        fn try_next_u32(&mut self) -> Result<u32, Infallible> {
            Ok(self.try_next_u64()? as u32)
        }
        fn try_next_u64(&mut self) -> Result<u64, Infallible> {
            let v = self.0[self.1 % self.0.len()];
            self.1 += 1;
            Ok(v)
        }
        fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
            dst.fill(0);
            Ok(())
        }
    }

    /// A sample maps the generator's words u, w to √(−ln u₁) e^{2πj u₂} with
    /// u₁ = (⌊u/2¹¹⌋ + 1)/2⁵³ ∈ (0, 1] and u₂ = ⌊w/2¹¹⌋/2⁵³ ∈ [0, 1): known answers at
    /// the ends of both ranges and at u₂ = 1/4, 1/2; a matrix is filled column by column.
    #[test]
    fn a_sample_is_the_documented_map_of_the_generators_words() {
        let radius = (53.0 * std::f64::consts::LN_2).sqrt();
        for (words, want) in [
            ([u64::MAX, 0], C64::new(0.0, 0.0)),
            ([0, 0], C64::new(radius, 0.0)),
            ([0, 1 << 62], C64::new(0.0, radius)),
            ([0, 1 << 63], C64::new(-radius, 0.0)),
        ] {
            let z = complex_normal(&mut Sequence(words.to_vec(), 0));
            assert!((z - want).norm() <= 1e-14, "{words:?}: {z}");
        }
        let m = gaussian_matrix(&mut Sequence(vec![u64::MAX, 0, 0, 0], 0), 2, 1);
        assert_eq!(m[(0, 0)].norm(), 0.0);
        assert!((m[(1, 0)] - C64::new(radius, 0.0)).norm() <= 1e-14);
        assert_eq!(
            gaussian_matrix(&mut Sequence(vec![0], 0), 3, 2).shape(),
            (3, 2)
        );
    }
}
