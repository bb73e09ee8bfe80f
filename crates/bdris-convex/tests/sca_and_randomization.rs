//! Taylor bounds, the SCA loop on a DC program with a known optimum, rank-one extraction
//! and seeded Gaussian randomization.

mod common;
use bdris_convex::*;
use common::*;

#[test]
fn log2_taylor_is_a_tight_upper_bound() {
    let t = Log2Taylor::at(3.0).unwrap();
    assert!((t.eval(3.0) - 3f64.log2()).abs() < 1e-15);
    for u in [0.1, 1.0, 2.9, 3.1, 10.0, 100.0] {
        assert!(t.eval(u) >= u.log2() - 1e-15, "not an upper bound at {u}");
    }
    // Slope by central differences.
    let h = 1e-6f64;
    assert!((t.slope - ((3.0f64 + h).log2() - (3.0f64 - h).log2()) / (2.0 * h)).abs() < 1e-8);
    assert!(Log2Taylor::at(0.0).is_err() && Log2Taylor::at(f64::NAN).is_err());
    // Matrix gradient of log2(Re tr(A X) + c) against finite differences.
    let mut r = rng(3);
    let a = random_hermitian(&mut r, 3);
    let x0 = CMat::identity(3, 3);
    let u0 = (&a * &x0).trace().re + 10.0;
    let g = Log2Taylor::at(u0).unwrap().gradient(&a);
    let xi = random_hermitian(&mut r, 3);
    let f = |x: &CMat| ((&a * x).trace().re + 10.0).log2();
    let fd = (f(&(&x0 + &xi * C64::new(h, 0.0))) - f(&(&x0 - &xi * C64::new(h, 0.0)))) / (2.0 * h);
    let an = (g.adjoint() * &xi).trace().re;
    assert!((fd - an).abs() < 1e-7 * (1.0 + an.abs()), "{fd} vs {an}");
}

/// max log2(1 + 3p) − log2(1 + p) over 0 ≤ p ≤ 2: increasing, so p* = 2. SCA linearizes
/// the subtracted concave term at the current point; the iterates rise monotonically.
#[test]
fn sca_reaches_the_optimum_of_a_dc_program() {
    let mut settings = ScaSettings::default();
    settings.max_iters = 50;
    settings.rel_tol = 1e-9;
    let report = sca_loop(&settings, 0.1f64, |&p0, _k| {
        let tay = Log2Taylor::at(1.0 + p0)?;
        let mut m = Model::new();
        let p = m.nonneg();
        let t = m.scalar();
        m.constrain_le(p, 2.0)?;
        m.constrain_log2(t, Affine::constant(1.0) + Affine::term(p, 3.0))?;
        m.maximize(Affine::from(t) - tay.bound(&(Affine::constant(1.0) + p)))?;
        let sol = m.solve(&SolverSettings::default())?;
        let pv = sol.value(p);
        Ok::<_, ConvexError>((pv, (1.0 + 3.0 * pv).log2() - (1.0 + pv).log2()))
    })
    .unwrap();
    assert!(report.converged);
    assert!((report.state - 2.0).abs() < 1e-5, "p = {}", report.state);
    assert!(
        report.history.windows(2).all(|w| w[1] >= w[0] - 1e-9),
        "{:?}",
        report.history
    );
    assert_eq!(report.iterations, report.history.len());
}

#[test]
fn sca_stops_at_the_iteration_limit_and_propagates_first_errors() {
    let mut settings = ScaSettings::default();
    settings.max_iters = 3;
    settings.rel_tol = 0.0;
    let r = sca_loop(&settings, 0, |&s: &i32, _| {
        Ok::<_, ()>((s + 1, (s + 1) as f64))
    })
    .unwrap();
    assert_eq!((r.state, r.iterations, r.converged), (3, 3, false));
    assert!(sca_loop(&settings, 0, |_: &i32, _| Err::<(i32, f64), _>("bad")).is_err());
    // A later failure keeps the last good state.
    let r = sca_loop(&settings, 0, |&s: &i32, k| {
        if k == 2 {
            Err("bad")
        } else {
            Ok((s + 1, s as f64))
        }
    })
    .unwrap();
    assert_eq!(r.state, 2);
}

#[test]
fn rank_one_extraction() {
    let mut r = rng(4);
    let v = random_vec(&mut r, 4);
    let x = &v * v.adjoint();
    let ro = principal_rank_one(&x, 1e-9).unwrap();
    assert_eq!(ro.numerical_rank, 1);
    assert!(ro.ratio < 1e-12);
    // Equal up to a global phase: |⟨v, v̂⟩| = ‖v‖².
    assert!((v.dotc(&ro.v).norm() - v.norm_squared()).abs() < 1e-10 * v.norm_squared());
    let y = &x + CMat::identity(4, 4) * C64::new(0.5 * ro.lambda1, 0.0);
    let ro2 = principal_rank_one(&y, 1e-9).unwrap();
    assert_eq!(ro2.numerical_rank, 4);
    assert!((ro2.ratio - 0.5 / 1.5).abs() < 1e-10);
    // Slightly negative eigenvalues (solver noise) are clipped.
    let z = CMat::identity(2, 2) * C64::new(-1e-9, 0.0);
    let ro3 = principal_rank_one(&z, 1e-6).unwrap();
    assert_eq!((ro3.lambda1, ro3.numerical_rank), (0.0, 0));
    assert!(principal_rank_one(&CMat::zeros(2, 3), 1e-6).is_err());
}

#[test]
fn gaussian_randomization_is_reproducible_and_keeps_the_best_feasible() {
    let mut r = rng(5);
    let a = random_hermitian(&mut r, 3);
    let x0 = &a * &a + CMat::identity(3, 3);
    let x1 = CMat::identity(2, 2);
    let run = |seed: u64| {
        let mut judged = 0;
        let mut scores: Vec<Option<f64>> = Vec::new();
        let out = gaussian_randomization(
            &[x0.clone(), x1.clone()],
            50,
            &mut rng(seed),
            |c| {
                // Scale the first stream to unit norm.
                let n = c[0].norm();
                c[0] /= C64::new(n, 0.0);
            },
            |c| {
                judged += 1;
                // Feasible if the second stream's first entry has positive real part.
                let s = (c[1][0].re > 0.0).then(|| c[1].norm());
                scores.push(s);
                s
            },
        )
        .unwrap();
        (out, judged, scores)
    };
    let (a1, n1, scores) = run(7);
    let (a2, ..) = run(7);
    let (a3, ..) = run(8);
    // The kept candidate is the maximum of every feasible score, not the first or last
    // feasible one (a judge that kept either would fail here).
    let feasible: Vec<f64> = scores.iter().flatten().copied().collect();
    let max = feasible.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(feasible.len() >= 3, "the test needs several feasible draws");
    assert_ne!(
        feasible[0], max,
        "the first feasible draw is not the best here"
    );
    assert_ne!(*feasible.last().unwrap(), max, "nor is the last");
    assert_eq!(a1.as_ref().unwrap().1, max);
    assert_eq!(n1, 50);
    let (best, score) = a1.clone().unwrap();
    assert_eq!(a1.unwrap().0, a2.unwrap().0, "same seed, same result");
    assert_ne!(best, a3.unwrap().0);
    assert!((best[0].norm() - 1.0).abs() < 1e-12 && best[1][0].re > 0.0);
    assert!((best[1].norm() - score).abs() < 1e-15);
    // Never feasible: None.
    let none = gaussian_randomization(std::slice::from_ref(&x1), 10, &mut rng(1), |_| {}, |_| None)
        .unwrap();
    assert!(none.is_none());
}

#[test]
fn gaussian_draws_have_the_requested_covariance() {
    // 20 000 draws: each entry of the sample covariance has standard error ≤ ‖X‖/√N ≈ 0.03
    // here; 0.1 is > 3 standard errors.
    let mut r = rng(6);
    let a = random_hermitian(&mut r, 3);
    let x = &a * &a + CMat::identity(3, 3);
    let (vals, vecs) = eig_ascending(&x);
    let mut root = vecs;
    for (c, l) in vals.iter().enumerate() {
        root.column_mut(c).scale_mut(l.sqrt());
    }
    let n = 20_000;
    let mut s = CMat::zeros(3, 3);
    for _ in 0..n {
        let v = sample_complex_gaussian(&root, &mut r);
        s += &v * v.adjoint();
    }
    s /= C64::new(n as f64, 0.0);
    assert!(
        (&s - &x).norm() < 0.1 * x.norm(),
        "‖Ŝ − X‖ = {}",
        (&s - &x).norm()
    );
}
