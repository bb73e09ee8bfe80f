//! CSI-error helpers (paper Section II, Lemma 1).
//!
//! The design's error bound is δ_m² = ϱ ‖h_m‖² (model.md). The paper states a *vector*
//! error ‖Δh_m‖ ≤ δ_m while its Lemma 1 bounds a *covariance* error ‖ΔH_m‖₂ ≤ δ_m²; both
//! samplers are here so that a design can be checked against either by Monte Carlo.

use crate::rng::StreamRng;
use crate::{C64, CMat, CVec};

/// δ_m² = ϱ ‖h_m‖².
pub fn error_bound_sq(csi_error_ratio: f64, h: &CVec) -> f64 {
    csi_error_ratio * h.norm_squared()
}

/// A vector drawn uniformly from the ball ‖Δh‖ ≤ `radius` in ℂⁿ (= the real ball in
/// ℝ²ⁿ): a Gaussian direction times `radius · u^{1/(2n)}`.
pub fn sample_in_ball(rng: &mut StreamRng, n: usize, radius: f64) -> CVec {
    let dir = sample_on_sphere(rng, n, 1.0);
    let r = radius * rng.uniform().powf(1.0 / (2.0 * n as f64));
    dir * C64::from(r)
}

/// A vector drawn uniformly from the sphere ‖Δh‖ = `radius` in ℂⁿ (the worst errors lie
/// on it).
pub fn sample_on_sphere(rng: &mut StreamRng, n: usize, radius: f64) -> CVec {
    loop {
        let v = CVec::from_fn(n, |_, _| rng.complex_normal());
        let norm = v.norm();
        // A zero Gaussian vector has probability 0; the loop only guards the division.
        if norm > 0.0 {
            return v * C64::from(radius / norm);
        }
    }
}

/// A Hermitian ΔH with spectral norm `bound · u`, u uniform in [0, 1]: a random Hermitian
/// direction (GUE-like) scaled to that norm. Together with the extreme points ±bound·I
/// these cover the covariance error set ‖ΔH‖₂ ≤ bound.
pub fn sample_hermitian_bounded(rng: &mut StreamRng, n: usize, bound: f64) -> CMat {
    let a = CMat::from_fn(n, n, |_, _| rng.complex_normal());
    let h = (&a + a.adjoint()) * C64::from(0.5);
    let spec = h
        .clone()
        .symmetric_eigenvalues()
        .iter()
        .fold(0.0f64, |m, &x| m.max(x.abs()));
    let target = bound * rng.uniform();
    if spec > 0.0 {
        h * C64::from(target / spec)
    } else {
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ball_samples_stay_inside_and_fill_radially() {
        let mut rng = StreamRng::new(5, 1);
        let n = 3;
        let draws = 20_000;
        let mut outer = 0;
        for _ in 0..draws {
            let v = sample_in_ball(&mut rng, n, 2.0);
            let r = v.norm();
            assert!(r <= 2.0 + 1e-12);
            if r > 2.0 * 0.5f64.powf(1.0 / 6.0) {
                outer += 1;
            }
        }
        // Uniform in the 6-dimensional real ball: half the volume lies beyond radius
        // R·(1/2)^{1/6}. Standard error 0.0035, tolerance 0.015.
        let frac = outer as f64 / draws as f64;
        assert!((frac - 0.5).abs() < 0.015, "outer fraction {frac}");
    }

    #[test]
    fn hermitian_samples_are_hermitian_and_bounded() {
        let mut rng = StreamRng::new(5, 2);
        for _ in 0..50 {
            let h = sample_hermitian_bounded(&mut rng, 4, 0.3);
            assert!((&h - h.adjoint()).norm() < 1e-14);
            let spec = h
                .symmetric_eigenvalues()
                .iter()
                .fold(0.0f64, |m, &x| m.max(x.abs()));
            assert!(spec <= 0.3 + 1e-12);
        }
    }

    /// The spectral norm is bound·u with u uniform (mean 1/2: 2000 draws, standard error
    /// 0.0065, tolerance 0.03; the extremes are reached), and the direction is a
    /// Hermitian one with eigenvalues of both signs (a GUE matrix of size 4 has both in
    /// all but a few per cent of draws; a positive semidefinite one never does).
    #[test]
    fn hermitian_samples_spread_over_the_bound_with_both_signs() {
        let mut rng = StreamRng::new(7, 3);
        let draws = 2000;
        let (mut sum, mut lo, mut hi, mut both) = (0.0, 1.0f64, 0.0f64, 0);
        for _ in 0..draws {
            let e = sample_hermitian_bounded(&mut rng, 4, 0.3).symmetric_eigenvalues();
            let (min, max) = e
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            let u = min.abs().max(max.abs()) / 0.3;
            sum += u;
            (lo, hi) = (lo.min(u), hi.max(u));
            if min < 0.0 && max > 0.0 {
                both += 1;
            }
        }
        let mean = sum / draws as f64;
        assert!(
            (mean - 0.5).abs() < 0.03,
            "mean spectral norm / bound {mean}"
        );
        assert!(lo < 0.01 && hi > 0.99, "range [{lo}, {hi}]");
        assert!(
            both as f64 > 0.9 * draws as f64,
            "both signs in {both} of {draws}"
        );
    }

    #[test]
    fn error_bound_is_ratio_times_gain() {
        let h = CVec::from_vec(vec![C64::new(3.0, 0.0), C64::new(0.0, 4.0)]);
        assert!((error_bound_sq(0.01, &h) - 0.25).abs() < 1e-15);
    }
}
