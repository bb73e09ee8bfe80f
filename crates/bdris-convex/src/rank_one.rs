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
/// the highest score is returned with its score; `None` if none was feasible.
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
