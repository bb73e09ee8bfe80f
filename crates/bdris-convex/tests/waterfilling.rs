//! max Σ log2(1 + g_i p_i) s.t. Σ p_i ≤ P, p ≥ 0 against the water-filling closed form.

mod common;
use bdris_convex::*;

/// p_i = max(0, μ − 1/g_i) with μ set by Σ p_i = P (bisection to 1e-14).
fn water_fill(g: &[f64], p: f64) -> Vec<f64> {
    let (mut lo, mut hi) = (0.0, p + g.iter().map(|x| 1.0 / x).fold(0.0, f64::max));
    for _ in 0..200 {
        let mu = 0.5 * (lo + hi);
        let s: f64 = g.iter().map(|x| (mu - 1.0 / x).max(0.0)).sum();
        if s > p { hi = mu } else { lo = mu }
    }
    let mu = 0.5 * (lo + hi);
    g.iter().map(|x| (mu - 1.0 / x).max(0.0)).collect()
}

#[test]
fn matches_closed_form() {
    for (g, p) in [
        (vec![1.0, 0.5, 0.1], 1.0),       // one channel off
        (vec![2.0, 1.5, 1.0, 0.8], 10.0), // all on
        (vec![0.3], 2.0),
        (vec![5.0, 0.01, 1.0, 0.02, 3.0], 0.5),
    ] {
        let mut m = Model::new();
        let ps: Vec<Scalar> = g.iter().map(|_| m.nonneg()).collect();
        let ts: Vec<Scalar> = g.iter().map(|_| m.scalar()).collect();
        let mut total = Affine::zero();
        let mut obj = Affine::zero();
        for i in 0..g.len() {
            m.constrain_log2(ts[i], Affine::constant(1.0) + Affine::term(ps[i], g[i]))
                .unwrap();
            total = total + ps[i];
            obj = obj + ts[i];
        }
        m.constrain_le(total, p).unwrap();
        m.maximize(obj).unwrap();
        // Tight gaps so the powers, not only the rate, can be compared at 1e-4.
        let mut st = SolverSettings::default();
        st.tol_gap_abs = 1e-11;
        st.tol_gap_rel = 1e-11;
        st.tol_feas = 1e-11;
        let sol = m.solve(&st).unwrap();
        let wf = water_fill(&g, p);
        let rate: f64 = g
            .iter()
            .zip(&wf)
            .map(|(gi, pi)| (1.0 + gi * pi).log2())
            .sum();
        // Clarabel's default gaps are 1e-8: 1e-7 relative leaves a factor 10 (was 1e-6).
        assert!(
            (sol.objective - rate).abs() < 1e-7 * (1.0 + rate),
            "{} vs {rate}",
            sol.objective
        );
        for (i, &pi) in wf.iter().enumerate() {
            assert!(
                (sol.value(ps[i]) - pi).abs() < 1e-4,
                "p[{i}] = {} vs {pi}",
                sol.value(ps[i])
            );
        }
        assert!(sol.iterations > 0 && sol.iterations < 100);
    }
}
