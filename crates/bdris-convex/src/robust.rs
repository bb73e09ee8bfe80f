//! Worst cases of a quadratic form over a ball of channel errors, by the S-procedure.
//!
//! For a Hermitian PSD variable V, a nominal vector h and a radius δ ≥ 0:
//! - min_{‖Δ‖ ≤ δ} (h + Δ)ᴴ V (h + Δ) ≥ t  ⇔  ∃ λ ≥ 0:
//!   [[V + λI, V h], [hᴴ V, hᴴ V h − t − λ δ²]] ⪰ 0;
//! - max_{‖Δ‖ ≤ δ} (h + Δ)ᴴ V (h + Δ) ≤ t  ⇔  ∃ λ ≥ 0:
//!   [[λI − V, −V h], [−hᴴ V, t − hᴴ V h − λ δ²]] ⪰ 0.
//!
//! Both are exact (the S-lemma is lossless for one quadratic constraint over ℂ). For a
//! rank-one V = v vᴴ the two values are (max(0, |hᴴv| − δ‖v‖))² and (|hᴴv| + δ‖v‖)².

use crate::affine::{Affine, Herm, HermExpr, Scalar};
use crate::error::ConvexError;
use crate::model::Model;
use crate::{CMat, CVec};

fn check(v: &Herm, h: &CVec, delta: f64, what: &str) -> Result<(), ConvexError> {
    if h.len() != v.n() {
        return Err(ConvexError::InvalidModel(format!(
            "{what}: h has length {} for a {}×{} matrix",
            h.len(),
            v.n(),
            v.n()
        )));
    }
    if !(delta.is_finite() && delta >= 0.0)
        || h.iter().any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(ConvexError::InvalidModel(format!(
            "{what}: δ must be finite and ≥ 0 and h finite (δ = {delta})"
        )));
    }
    Ok(())
}

/// The (n+1)×(n+1) matrix sign·[[V, V h], [hᴴ V, hᴴ V h]] + [[λI, 0], [0, c]].
fn bordered(v: &Herm, h: &CVec, sign: f64, lambda: Scalar, corner: Affine) -> HermExpr {
    let n = v.n();
    let mut m = HermExpr::zeros(n + 1);
    for j in 0..n {
        for i in 0..=j {
            let (re, im) = v.entry(i, j);
            m.add(i, j, &(re * sign), &(im * sign));
        }
        m.add(j, j, &Affine::from(lambda), &Affine::zero());
    }
    for (i, (re, im)) in v.times_vector(h).into_iter().enumerate() {
        m.add(i, n, &(re * sign), &(im * sign));
    }
    let hh: CMat = h * h.adjoint();
    let quad = v.trace(&hh) * sign;
    m.add(n, n, &(quad + corner), &Affine::zero());
    m
}

/// The S-procedure LMI of either bound: sign +1 for t ≤ min (corner −t − λδ²), −1 for
/// t ≥ max (corner t − λδ²).
fn bound(
    model: &mut Model,
    v: &Herm,
    h: &CVec,
    delta: f64,
    t: Affine,
    sign: f64,
    what: &str,
) -> Result<Scalar, ConvexError> {
    check(v, h, delta, what)?;
    let lambda = model.nonneg();
    let corner = t * -sign - Affine::term(lambda, delta * delta);
    model.constrain_psd(bordered(v, h, sign, lambda, corner))?;
    Ok(lambda)
}

/// Constrains t ≤ min_{‖Δ‖ ≤ δ} (h + Δ)ᴴ V (h + Δ) (the worst-case received power of a
/// covariance V under a bounded channel error) and returns the S-procedure multiplier λ.
///
/// # Examples
/// ```
/// use bdris_convex::{Affine, Model, SolverSettings, worst_case_quadratic_ge, C64, CVec};
///
/// // V = I₂, h = (3, 4): min over ‖Δ‖ ≤ 1 of ‖h + Δ‖² = (5 − 1)² = 16.
/// let mut m = Model::new();
/// let v = m.hermitian_psd(2);
/// for (i, j, x) in [(0, 0, 1.0), (1, 1, 1.0), (0, 1, 0.0)] {
///     let (re, im) = v.entry(i, j);
///     m.constrain_eq(re, x).unwrap();
///     if i != j { m.constrain_eq(im, 0.0).unwrap(); }
/// }
/// let t = m.scalar();
/// let h = CVec::from_vec(vec![C64::new(3.0, 0.0), C64::new(4.0, 0.0)]);
/// worst_case_quadratic_ge(&mut m, &v, &h, 1.0, t).unwrap();
/// m.maximize(t).unwrap();
/// let sol = m.solve(&SolverSettings::default()).unwrap();
/// assert!((sol.value(t) - 16.0).abs() < 1e-6);
/// ```
pub fn worst_case_quadratic_ge(
    model: &mut Model,
    v: &Herm,
    h: &CVec,
    delta: f64,
    t: impl Into<Affine>,
) -> Result<Scalar, ConvexError> {
    bound(model, v, h, delta, t.into(), 1.0, "worst_case_quadratic_ge")
}

/// Constrains t ≥ max_{‖Δ‖ ≤ δ} (h + Δ)ᴴ V (h + Δ) (the worst-case interference of a
/// covariance V) and returns the S-procedure multiplier λ.
pub fn worst_case_quadratic_le(
    model: &mut Model,
    v: &Herm,
    h: &CVec,
    delta: f64,
    t: impl Into<Affine>,
) -> Result<Scalar, ConvexError> {
    bound(
        model,
        v,
        h,
        delta,
        t.into(),
        -1.0,
        "worst_case_quadratic_le",
    )
}

/// (max(0, |hᴴv| − δ‖v‖))² and (|hᴴv| + δ‖v‖)²: the two worst cases for V = v vᴴ, in
/// closed form.
pub fn rank_one_worst_cases(v: &CVec, h: &CVec, delta: f64) -> (f64, f64) {
    let r = h.dotc(v).norm();
    let e = delta * v.norm();
    let low = (r - e).max(0.0);
    (low * low, (r + e) * (r + e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::C64;

    /// A negative, infinite or NaN radius, or a non-finite h, is refused by both bounds
    /// with the function's name; δ = 0 is the nominal constraint, valid.
    #[test]
    fn the_radius_and_the_channel_are_checked() {
        let h = CVec::from_vec(vec![C64::new(1.0, 0.0), C64::new(0.0, 2.0)]);
        for delta in [-1.0, f64::INFINITY, f64::NAN] {
            let mut m = Model::new();
            let v = m.hermitian_psd(2);
            let t = m.scalar();
            let e = worst_case_quadratic_ge(&mut m, &v, &h, delta, t).unwrap_err();
            assert!(e.to_string().contains("worst_case_quadratic_ge"), "{e}");
            let e = worst_case_quadratic_le(&mut m, &v, &h, delta, t).unwrap_err();
            assert!(e.to_string().contains("worst_case_quadratic_le"), "{e}");
        }
        let mut m = Model::new();
        let v = m.hermitian_psd(2);
        let t = m.scalar();
        assert!(worst_case_quadratic_ge(&mut m, &v, &h, 0.0, t).is_ok());
        let mut bad = h.clone();
        bad[1] = C64::new(0.0, f64::NAN);
        // Refused by the check itself, before the model sees a NaN coefficient.
        let e = worst_case_quadratic_le(&mut m, &v, &bad, 0.1, t).unwrap_err();
        assert!(e.to_string().contains("h finite"), "{e}");
    }
}
