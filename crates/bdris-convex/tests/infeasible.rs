//! Infeasible and unbounded problems are reported, with Clarabel's status, never a panic.

use bdris_convex::*;

#[test]
fn contradictory_bounds_are_infeasible() {
    let mut m = Model::new();
    let x = m.scalar();
    m.constrain_ge(x, 1.0).unwrap();
    m.constrain_le(x, 0.0).unwrap();
    m.maximize(x).unwrap();
    let e = m.solve(&SolverSettings::default()).unwrap_err();
    assert!(matches!(e, ConvexError::Infeasible { .. }), "{e}");
    assert!(e.to_string().contains("infeasible"));
}

#[test]
fn negative_trace_of_psd_is_infeasible() {
    let mut m = Model::new();
    let x = m.hermitian_psd(3);
    m.constrain_eq(x.trace_identity(), -1.0).unwrap();
    m.minimize(x.trace_identity()).unwrap();
    assert!(matches!(
        m.solve(&SolverSettings::default()),
        Err(ConvexError::Infeasible { .. })
    ));
}

#[test]
fn log_of_nonpositive_is_infeasible() {
    let mut m = Model::new();
    let t = m.scalar();
    let u = m.scalar();
    m.constrain_le(u, -1.0).unwrap();
    m.constrain_log(t, u).unwrap();
    m.maximize(t).unwrap();
    assert!(matches!(
        m.solve(&SolverSettings::default()),
        Err(ConvexError::Infeasible { .. })
    ));
}

#[test]
fn unbounded_is_reported() {
    let mut m = Model::new();
    let x = m.nonneg();
    m.maximize(x).unwrap();
    assert!(matches!(
        m.solve(&SolverSettings::default()),
        Err(ConvexError::Unbounded { .. })
    ));
}

#[test]
fn iteration_limit_is_not_solved() {
    let mut m = Model::new();
    let x = m.hermitian_psd(4);
    m.constrain_eq(x.trace_identity(), 1.0).unwrap();
    m.minimize(x.trace(&nalgebra::DMatrix::from_fn(4, 4, |i, j| {
        C64::new((i * j) as f64, 0.0)
    })))
    .unwrap();
    let mut s = SolverSettings::default();
    s.max_iter = 1;
    assert!(matches!(m.solve(&s), Err(ConvexError::NotSolved { .. })));
}
