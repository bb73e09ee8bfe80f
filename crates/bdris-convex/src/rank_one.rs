//! Recovering vectors from SDR solutions: principal eigenpairs and Gaussian
//! randomization.

use crate::error::ConvexError;
use crate::{C64, CMat, CVec};
use rand::Rng;

/// The principal rank-one part of a PSD matrix X ≈ v vᴴ, v = √λ₁ u₁.
#[derive(Clone, Debug)]
pub struct RankOne {
    /// √λ₁ u₁ (zero if X is zero).
    pub v: CVec,
    /// Largest eigenvalue λ₁ (≥ 0 after clipping).
    pub lambda1: f64,
    /// λ₂ / λ₁ (0 for a rank-one or zero matrix): how far from rank one.
    pub ratio: f64,
    /// Eigenvalues above `rank_tol · λ₁`.
    pub numerical_rank: usize,
}

fn eigen_sorted(x: &CMat) -> (Vec<f64>, CMat) {
    // nalgebra's Hermitian eigensolver does not sort: sort descending here.
    let h = (x + x.adjoint()) * C64::new(0.5, 0.0);
    let e = h.symmetric_eigen();
    let mut idx: Vec<usize> = (0..e.eigenvalues.len()).collect();
    idx.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    let vals = idx.iter().map(|&i| e.eigenvalues[i].max(0.0)).collect();
    let vecs = CMat::from_fn(x.nrows(), idx.len(), |r, c| e.eigenvectors[(r, idx[c])]);
    (vals, vecs)
}

fn check_square(x: &CMat, field: &'static str) -> Result<(), ConvexError> {
    if x.nrows() != x.ncols() || x.nrows() == 0 {
        return Err(ConvexError::InvalidInput {
            field,
            reason: format!(
                "expected a non-empty square matrix, got {}×{}",
                x.nrows(),
                x.ncols()
            ),
        });
    }
    if x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(ConvexError::InvalidInput {
            field,
            reason: "entries must be finite".into(),
        });
    }
    Ok(())
}

/// The principal eigenpair of the Hermitian part of X, with negative eigenvalues (solver
/// noise of order −1e-8) clipped to 0. `rank_tol` sets the numerical rank (e.g. 1e-6).
pub fn principal_rank_one(x: &CMat, rank_tol: f64) -> Result<RankOne, ConvexError> {
    check_square(x, "x")?;
    let (vals, vecs) = eigen_sorted(x);
    let l1 = vals[0];
    let v = vecs.column(0) * C64::new(l1.sqrt(), 0.0);
    let ratio = if l1 > 0.0 && vals.len() > 1 {
        vals[1] / l1
    } else {
        0.0
    };
    let numerical_rank = if l1 > 0.0 {
        vals.iter().filter(|&&l| l > rank_tol * l1).count()
    } else {
        0
    };
    Ok(RankOne {
        v,
        lambda1: l1,
        ratio,
        numerical_rank,
    })
}

/// One draw v ~ CN(0, X): v = U Λ^{1/2} z with z ~ CN(0, I), so E[v vᴴ] = X.
pub fn sample_complex_gaussian<R: Rng + ?Sized>(sqrt_x: &CMat, rng: &mut R) -> CVec {
    let n = sqrt_x.ncols();
    let z = CVec::from_fn(n, |_, _| {
        let u1 = ((rng.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        C64::from_polar((-u1.ln()).sqrt(), std::f64::consts::TAU * u2)
    });
    sqrt_x * z
}

/// Gaussian randomization over several PSD matrices at once (one per stream): each of
/// `count` candidates draws v_j ~ CN(0, X_j) for every j, `scale` rescales the candidate
/// in place (e.g. each stream to its SDR power, the whole to the power budget), and
/// `judge` returns `Some(score)` if the candidate is feasible. The feasible candidate with
/// the highest score (the first of equal ones; a non-finite score never counts) is returned
/// with its score; `None` if none was feasible.
///
/// The draws come from `rng` in a fixed order, so a seeded generator gives the same result
/// on every run.
pub fn gaussian_randomization<R, S, J>(
    covariances: &[CMat],
    count: usize,
    rng: &mut R,
    mut scale: S,
    mut judge: J,
) -> Result<Option<(Vec<CVec>, f64)>, ConvexError>
where
    R: Rng + ?Sized,
    S: FnMut(&mut [CVec]),
    J: FnMut(&[CVec]) -> Option<f64>,
{
    let roots: Vec<CMat> = covariances
        .iter()
        .map(|x| {
            check_square(x, "covariances")?;
            let (vals, vecs) = eigen_sorted(x);
            let mut r = vecs;
            for (c, l) in vals.iter().enumerate() {
                r.column_mut(c).scale_mut(l.sqrt());
            }
            Ok(r)
        })
        .collect::<Result<_, ConvexError>>()?;
    let mut best: Option<(Vec<CVec>, f64)> = None;
    let mut cand: Vec<CVec> = roots.iter().map(|r| CVec::zeros(r.nrows())).collect();
    for _ in 0..count {
        for (c, r) in cand.iter_mut().zip(&roots) {
            *c = sample_complex_gaussian(r, rng);
        }
        scale(&mut cand);
        if let Some(score) = judge(&cand) {
            if score.is_finite() && best.as_ref().is_none_or(|b| score > b.1) {
                best = Some((cand.clone(), score));
            }
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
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

    fn diag(values: &[f64]) -> CMat {
        CMat::from_diagonal(&CVec::from_iterator(
            values.len(),
            values.iter().map(|&v| C64::new(v, 0.0)),
        ))
    }

    /// An entry with a non-finite real or imaginary part is refused, naming the field.
    #[test]
    fn a_non_finite_entry_is_refused() {
        for z in [C64::new(f64::NAN, 0.0), C64::new(1.0, f64::INFINITY)] {
            let mut x = diag(&[1.0, 2.0]);
            x[(0, 1)] = z;
            let e = principal_rank_one(&x, 1e-6).unwrap_err();
            assert!(e.to_string().contains("finite"), "{e}");
            assert!(
                gaussian_randomization(&[x], 1, &mut Sequence(vec![1], 0), |_| {}, |_| Some(0.0))
                    .is_err()
            );
        }
    }

    /// Known answers: the ratio λ₂/λ₁ and the numerical rank (eigenvalues strictly above
    /// rank_tol·λ₁) of diagonal matrices, and 0 for a 1 × 1 or a zero matrix.
    #[test]
    fn ratio_and_numerical_rank_by_known_answers() {
        let r = principal_rank_one(&diag(&[1.0, 4.0, 0.0]), 0.25).unwrap();
        assert_eq!((r.lambda1, r.ratio, r.numerical_rank), (4.0, 0.25, 1));
        assert!((r.v.norm() - 2.0).abs() <= 1e-15);
        let r = principal_rank_one(&diag(&[1.0, 4.0, 0.0]), 0.2).unwrap();
        assert_eq!(r.numerical_rank, 2);
        let r = principal_rank_one(&diag(&[9.0]), 1e-6).unwrap();
        assert_eq!((r.lambda1, r.ratio, r.numerical_rank), (9.0, 0.0, 1));
        let r = principal_rank_one(&CMat::zeros(3, 3), 1e-6).unwrap();
        assert_eq!((r.lambda1, r.ratio, r.numerical_rank), (0.0, 0.0, 0));
        assert_eq!(r.v.norm(), 0.0);
    }

    /// A draw maps the generator's words u, w to z = √(−ln u₁) e^{2πj u₂} with
    /// u₁ = (⌊u/2¹¹⌋ + 1)/2⁵³ ∈ (0, 1] and u₂ = ⌊w/2¹¹⌋/2⁵³ ∈ [0, 1), then returns √X·z.
    #[test]
    fn a_draw_is_the_documented_map_of_the_generators_words() {
        let sqrt_x = diag(&[1.0, 3.0]);
        // Words: all ones (u₁ = 1, so |z| = 0), then 0 (u₁ = 2⁻⁵³) and 2⁶² (u₂ = 1/4).
        let mut rng = Sequence(vec![u64::MAX, 0, 0, 1 << 62], 0);
        let v = sample_complex_gaussian(&sqrt_x, &mut rng);
        assert_eq!(v[0].norm(), 0.0);
        let radius = (53.0 * std::f64::consts::LN_2).sqrt();
        let want = C64::new(0.0, 3.0 * radius);
        assert!((v[1] - want).norm() <= 1e-14, "{}", v[1]);
    }

    /// Of candidates with equal scores the first is kept: a later one must score higher.
    #[test]
    fn randomization_keeps_the_first_of_equal_scores() {
        let x = [diag(&[1.0, 2.0])];
        let run = |count, scores: Vec<f64>| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
            let mut k = 0;
            gaussian_randomization(
                &x,
                count,
                &mut rng,
                |_| {},
                |_| {
                    k += 1;
                    Some(scores[k - 1])
                },
            )
            .unwrap()
            .unwrap()
        };
        let first = run(1, vec![1.0]);
        let tied = run(4, vec![1.0; 4]);
        assert_eq!(tied.1, 1.0);
        assert_eq!(tied.0, first.0);
        // A higher later score wins, a non-finite one never does.
        let higher = run(3, vec![1.0, f64::INFINITY, 2.0]);
        assert_eq!(higher.1, 2.0);
        assert_ne!(higher.0, first.0);
    }
}
