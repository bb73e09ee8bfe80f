//! The S-procedure worst cases of a quadratic form against closed forms and against
//! brute force over sampled errors.

mod common;

use bdris_convex::{
    CMat, CVec, Herm, Model, SolverSettings, rank_one_worst_cases, worst_case_quadratic_ge,
    worst_case_quadratic_le,
};
use common::{random_vec, rng};
use rand::Rng;

/// Fixes the Hermitian variable `v` to the constant `c`.
fn fix(m: &mut Model, v: &Herm, c: &CMat) {
    for j in 0..v.n() {
        for i in 0..=j {
            let (re, im) = v.entry(i, j);
            m.constrain_eq(re, c[(i, j)].re).unwrap();
            if i < j {
                m.constrain_eq(im, c[(i, j)].im).unwrap();
            }
        }
    }
}

/// (min, max) of (h + Δ)ᴴ C (h + Δ) over ‖Δ‖ ≤ δ, by the two SDPs.
fn sdp_worst_cases(c: &CMat, h: &CVec, delta: f64) -> (f64, f64) {
    let tight = {
        let mut s = SolverSettings::default();
        s.tol_gap_abs = 1e-10;
        s.tol_gap_rel = 1e-10;
        s.tol_feas = 1e-10;
        s
    };
    let mut lo = Model::new();
    let v = lo.hermitian_psd(c.nrows());
    fix(&mut lo, &v, c);
    let t = lo.scalar();
    worst_case_quadratic_ge(&mut lo, &v, h, delta, t).unwrap();
    lo.maximize(t).unwrap();
    let min = lo.solve(&tight).unwrap().value(t);
    let mut hi = Model::new();
    let v = hi.hermitian_psd(c.nrows());
    fix(&mut hi, &v, c);
    let t = hi.scalar();
    worst_case_quadratic_le(&mut hi, &v, h, delta, t).unwrap();
    hi.minimize(t).unwrap();
    let max = hi.solve(&tight).unwrap().value(t);
    (min, max)
}

/// Clarabel at a 1e-10 gap. At the optimum the bordered matrix is singular, and with a
/// rank-one V (or δ = 0) its optimal face is degenerate, where an interior-point method
/// reaches about the square root of its gap: seen 1.0e-7 relative (K = 5, δ = 0).
/// 1e-6 keeps a factor 10 of room and still fails a bound that misstates δ by 1e-4.
const SDP_TOL: f64 = 1e-6;

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= SDP_TOL * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn identity_by_hand() {
    // ‖h + Δ‖² over ‖Δ‖ ≤ δ: (‖h‖ − δ)²₊ and (‖h‖ + δ)²; ‖h‖ = 5.
    let h = CVec::from_vec(vec![cn0(3.0, 0.0), cn0(0.0, 4.0)]);
    for (delta, lo, hi) in [(1.0, 16.0, 36.0), (2.5, 6.25, 56.25), (7.0, 0.0, 144.0)] {
        let (a, b) = sdp_worst_cases(&CMat::identity(2, 2), &h, delta);
        close(a, lo, &format!("min at δ = {delta}"));
        close(b, hi, &format!("max at δ = {delta}"));
    }
}

fn cn0(re: f64, im: f64) -> bdris_convex::C64 {
    bdris_convex::C64::new(re, im)
}

#[test]
fn rank_one_matches_the_closed_form() {
    let mut r = rng(11);
    for k in [2usize, 3, 5] {
        let h = random_vec(&mut r, k);
        let v = random_vec(&mut r, k);
        let c = &v * v.adjoint();
        // δ below and above |hᴴv| / ‖v‖ (where the minimum reaches 0).
        let edge = h.dotc(&v).norm() / v.norm();
        for delta in [0.0, 0.3 * edge, 0.9 * edge, 1.5 * edge] {
            let (lo, hi) = rank_one_worst_cases(&v, &h, delta);
            let (a, b) = sdp_worst_cases(&c, &h, delta);
            close(a, lo, &format!("K {k} δ {delta} min"));
            close(b, hi, &format!("K {k} δ {delta} max"));
        }
    }
}

/// Brute force: sampled errors on the sphere ‖Δ‖ = δ and inside the ball, plus the
/// directions ∓δ h/‖h‖, never beat the bounds (safety), and the best sample comes within
/// 2 % of each (tightness: a bound with δ doubled or halved misses by far more).
#[test]
fn rank_two_against_sampled_errors() {
    let mut r = rng(12);
    for case in 0..4 {
        let k = 3;
        let a = random_vec(&mut r, k);
        let b = random_vec(&mut r, k);
        let c = &a * a.adjoint() + &b * b.adjoint() * cn0(0.5, 0.0);
        let h = random_vec(&mut r, k);
        let delta = 0.4 * h.norm();
        let (lo, hi) = sdp_worst_cases(&c, &h, delta);
        let f = |d: &CVec| {
            let x = &h + d;
            (x.adjoint() * &c * &x)[(0, 0)].re
        };
        let (mut smin, mut smax) = (f64::INFINITY, f64::NEG_INFINITY);
        let unit = h.clone() / cn0(h.norm(), 0.0);
        let mut draws: Vec<CVec> = vec![&unit * cn0(-delta, 0.0), &unit * cn0(delta, 0.0)];
        for _ in 0..40_000 {
            let d = random_vec(&mut r, k);
            let radius = if r.next_u64() & 1 == 0 {
                delta
            } else {
                delta * ((r.next_u64() >> 11) as f64 / (1u64 << 53) as f64).sqrt()
            };
            draws.push(&d * cn0(radius / d.norm(), 0.0));
        }
        for d in &draws {
            let y = f(d);
            smin = smin.min(y);
            smax = smax.max(y);
        }
        assert!(
            smin >= lo - SDP_TOL * lo.abs().max(1.0),
            "case {case}: sample {smin} below the bound {lo}"
        );
        assert!(
            smax <= hi + SDP_TOL * hi.abs().max(1.0),
            "case {case}: sample {smax} above the bound {hi}"
        );
        assert!(
            smin <= lo + 0.02 * hi,
            "case {case}: min bound {lo} loose (best sample {smin})"
        );
        assert!(
            smax >= hi * 0.98,
            "case {case}: max bound {hi} loose (best sample {smax})"
        );
    }
}

#[test]
fn bad_inputs_are_model_errors() {
    let mut m = Model::new();
    let v = m.hermitian_psd(2);
    let t = m.scalar();
    let h3 = CVec::from_vec(vec![cn0(1.0, 0.0); 3]);
    assert!(
        worst_case_quadratic_ge(&mut m, &v, &h3, 0.1, t)
            .unwrap_err()
            .to_string()
            .contains("length 3")
    );
    let h2 = CVec::from_vec(vec![cn0(1.0, 0.0); 2]);
    assert!(worst_case_quadratic_le(&mut m, &v, &h2, f64::NAN, t).is_err());
    assert!(worst_case_quadratic_le(&mut m, &v, &h2, -1.0, t).is_err());
}
