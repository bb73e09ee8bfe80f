//! The resolver: a sequence of models of one structure solved with one Clarabel setup
//! gives the fresh-setup answers; a structure change or a failed solve sets up afresh.

mod common;
use bdris_convex::*;
use common::*;

/// The MISO SDR power minimization (tests/common) with one SINR target γ for every
/// user: the same structure for every γ, coefficients scaled by 1/γ.
fn miso(h: &[CVec], gamma: f64) -> Model {
    miso_power_model(h, &vec![gamma; h.len()]).0
}

#[test]
fn one_setup_for_a_sequence_and_the_fresh_answers() {
    let mut r = rng(11);
    let h: Vec<CVec> = (0..3).map(|_| random_vec(&mut r, 4)).collect();
    let settings = SolverSettings::default();
    let mut resolver = Resolver::new(settings.clone());
    for g_db in [0.0, 3.0, 6.0, -3.0, 10.0] {
        let gamma = 10f64.powf(g_db / 10.0);
        let model = miso(&h, gamma);
        let kept = resolver.solve(&model).unwrap();
        let fresh = model.solve(&settings).unwrap();
        // Both are solved to Clarabel's 1e-8 gaps; they differ only by the equilibration.
        assert!(
            (kept.objective - fresh.objective).abs() <= 1e-6 * fresh.objective,
            "γ = {g_db} dB: {} vs {}",
            kept.objective,
            fresh.objective
        );
    }
    assert_eq!((resolver.setups(), resolver.solves()), (1, 5));
}

#[test]
fn a_structure_change_or_a_failure_sets_up_afresh() {
    let mut r = rng(12);
    let h3: Vec<CVec> = (0..3).map(|_| random_vec(&mut r, 4)).collect();
    let mut resolver = Resolver::new(SolverSettings::default());
    let a = resolver.solve(&miso(&h3, 1.0)).unwrap();
    // Fewer users: other variables and rows.
    let b = resolver.solve(&miso(&h3[..2], 1.0)).unwrap();
    assert_eq!(resolver.setups(), 2);
    assert!(b.objective < a.objective);
    // An infeasible model of a new structure, then the first one again.
    let mut bad = Model::new();
    let x = bad.nonneg();
    bad.constrain_le(x, -1.0).unwrap();
    bad.minimize(x).unwrap();
    assert!(matches!(
        resolver.solve(&bad),
        Err(ConvexError::Infeasible { .. })
    ));
    let again = resolver.solve(&miso(&h3, 1.0)).unwrap();
    assert!((again.objective - a.objective).abs() <= 1e-9 * a.objective);
    assert_eq!((resolver.setups(), resolver.solves()), (4, 4));
}

#[test]
fn same_bits_on_every_run() {
    let mut r = rng(13);
    let h: Vec<CVec> = (0..3).map(|_| random_vec(&mut r, 3)).collect();
    let run = || {
        let mut resolver = Resolver::new(SolverSettings::default());
        [1.0, 2.0, 4.0]
            .iter()
            .map(|&g| resolver.solve(&miso(&h, g)).unwrap().objective.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_time_limit_disables_reuse() {
    // Clarabel's clock runs on across re-solves, so a kept setup could stop early.
    let mut r = rng(14);
    let h: Vec<CVec> = (0..2).map(|_| random_vec(&mut r, 3)).collect();
    let mut settings = SolverSettings::default();
    settings.time_limit = Some(std::time::Duration::from_secs(10));
    let mut resolver = Resolver::new(settings);
    for g in [1.0, 2.0, 3.0] {
        let sol = resolver.solve(&miso(&h, g)).unwrap();
        assert!(sol.solve_time < std::time::Duration::from_secs(10));
    }
    assert_eq!((resolver.setups(), resolver.solves()), (3, 3));
}
