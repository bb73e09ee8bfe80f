//! Known optima: Brockett on Stiefel, and the single-user BD-RIS bounds on the unitary
//! group, the complex circle and block-diagonal unitaries.

mod common;
use bdris_manifold::*;
use common::*;

fn tight() -> Settings {
    let mut s = Settings::default();
    s.grad_tol = 1e-9;
    s.rel_cost_tol = 0.0;
    s.max_iters = 5000;
    s
}

fn solve_single_user<M: Manifold + ?Sized>(
    m: &M,
    p: &mut SingleUser,
    seed: u64,
    beta: BetaRule,
) -> Report {
    let mut r = rng(seed);
    let x0 = m.random_point(&mut r);
    let mut settings = tight();
    // Scale the gradient tolerance with the problem: the cost is O(‖g‖²‖h‖²).
    settings.grad_tol = 1e-9 * p.unitary_bound();
    ConjugateGradient::new(settings, beta)
        .solve(m, p, x0)
        .unwrap()
}

/// The solver stops at a gradient norm of 1e-9 × bound, which puts the cost within
/// ~1e-12 relative of a nondegenerate maximum (every known answer here passes at 1e-11);
/// 1e-10 leaves room for another platform's round-off (it was 1e-6).
const REL: f64 = 1e-10;

/// Solves the single-user instance of `rng(instance_seed)` on `m` from a random start of
/// `start_seed` and checks the bound `bound(p)` is reached to `rel` and the point is on
/// the manifold to `on`; returns the report.
fn reaches<M: Manifold + ?Sized>(
    m: &M,
    n: usize,
    (instance_seed, start_seed): (u64, u64),
    bound: impl Fn(&SingleUser) -> f64,
    (rel, on): (f64, f64),
) -> Report {
    let mut p = SingleUser::random(&mut rng(instance_seed), n);
    let rep = solve_single_user(m, &mut p, start_seed, BetaRule::PolakRibierePlus);
    let b = bound(&p);
    assert!(
        (-rep.cost - b).abs() <= rel * b,
        "n = {n}: {} vs {b} ({}, {} iterations)",
        -rep.cost,
        rep.stop_reason,
        rep.iterations
    );
    assert!(
        m.offmanifold(&rep.x) <= on,
        "n = {n}: {}",
        m.offmanifold(&rep.x)
    );
    rep
}

#[test]
fn single_user_bound_on_unitary_group() {
    for (i, n) in [8usize, 32, 64].into_iter().enumerate() {
        let seeds = (100 + i as u64, 7 + i as u64);
        reaches(
            &Unitary::new(n),
            n,
            seeds,
            SingleUser::unitary_bound,
            (REL, 1e-12 * n as f64),
        );
    }
}

/// A reciprocal surface reaches the same single-user bound (|f| + ‖g‖‖h‖)² as the
/// non-reciprocal one (a symmetric unitary Θ can map h/‖h‖ to any unit vector with any
/// phase; Nerini et al., arXiv 2305.05013, for the tree-connected subset), and stays
/// symmetric to the bit.
#[test]
fn single_user_bound_on_symmetric_unitaries() {
    for (i, n) in [1usize, 2, 8, 32].into_iter().enumerate() {
        let seeds = (300 + i as u64, 31 + i as u64);
        // Ambient and Lie-algebra tangents: another transport, the same optimum.
        let both: [Box<dyn Manifold>; 2] = [
            Box::new(SymmetricUnitary::new(n)),
            Box::new(SymmetricUnitaryLie::new(n)),
        ];
        for m in &both {
            let bound = SingleUser::unitary_bound;
            let rep = reaches(m.as_ref(), n, seeds, bound, (REL, 1e-12 * n as f64));
            assert_eq!(rep.x, rep.x.transpose(), "n = {n}");
        }
    }
    // Block by block (reciprocal group-connected, groups of 4): the block bound
    // (|f| + Σ_b ‖g_b‖‖h_b‖)², as for unitary blocks.
    for (i, n) in [8usize, 32].into_iter().enumerate() {
        let m = SymmetricUnitary::block_diagonal(n, 4).unwrap();
        let seeds = (310 + i as u64, 51 + i as u64);
        reaches(&m, n, seeds, |p| p.block_bound(4), (REL, 1e-12 * n as f64));
    }
}

/// The Cayley chart Θ(X) = (I + jX)⁻¹(I − jX) on the complete graph (every admittance
/// tunable: the reciprocal fully-connected network) reaches the single-user bound
/// (|f| + ‖g‖‖h‖)², with CG in the susceptances X. (On a tree, which reaches the same
/// bound in theory, CG in X from a random start stalls at n ≥ 8: docs/schemes.md.)
#[test]
fn single_user_bound_through_the_cayley_chart() {
    for (i, n) in [2usize, 4, 8, 16].into_iter().enumerate() {
        let m = GraphConnected::new(Graph::complete(n).unwrap());
        let seeds = (400 + i as u64, 41 + i as u64);
        reaches(&m, n, seeds, SingleUser::unitary_bound, (1e-8, 1e-10));
    }
}

/// The tree reaches the bound in closed form (arXiv 2305.05013): the path-graph network
/// that maps h to t = ‖h‖ e^{j arg f} g/‖g‖ makes f + gᴴΘh = (|f| + ‖g‖‖h‖) e^{j arg f};
/// 2n − 1 admittances, n = 2…64. (CG in X from a random start does not get there:
/// docs/schemes.md.)
#[test]
fn single_user_bound_of_the_tree_in_closed_form() {
    for (i, n) in [2usize, 5, 16, 64].into_iter().enumerate() {
        let mut p = SingleUser::random(&mut rng(500 + i as u64), n);
        let phase = p.f / p.f.norm();
        let t: Vec<C64> =
            p.g.iter()
                .map(|g| g * C64::new(p.h.norm() / p.g.norm(), 0.0) * phase)
                .collect();
        let theta = path_mapping(p.h.as_slice(), &t).unwrap();
        let bound = p.unitary_bound();
        assert!((-p.cost(&theta) - bound).abs() <= 1e-12 * bound, "n = {n}");
        let m = GraphConnected::new(Graph::path(n).unwrap());
        assert!(
            m.offmanifold(&theta) <= 1e-12,
            "n = {n}: {}",
            m.offmanifold(&theta)
        );
    }
    assert!(path_mapping(&[C64::new(1.0, 0.0)], &[C64::new(2.0, 0.0)]).is_err());
}

#[test]
fn single_user_bound_on_unitary_group_with_qr_and_every_beta_rule() {
    let n = 16;
    let m = Unitary::try_new(n, Retraction::Qr).unwrap();
    for (i, beta) in [
        BetaRule::PolakRibierePlus,
        BetaRule::FletcherReeves,
        BetaRule::HestenesStiefel,
    ]
    .into_iter()
    .enumerate()
    {
        let mut p = SingleUser::random(&mut rng(200 + i as u64), n);
        let rep = solve_single_user(&m, &mut p, 9, beta);
        let bound = p.unitary_bound();
        assert!(
            (-rep.cost - bound).abs() <= REL * bound,
            "{beta:?}: {} vs {bound}",
            -rep.cost
        );
    }
}

#[test]
fn single_user_bound_on_complex_circle() {
    for (i, n) in [8usize, 32, 64].into_iter().enumerate() {
        let mut p = SingleUser::random(&mut rng(300 + i as u64), n);
        let m = ComplexCircle::new(n);
        let rep = solve_single_user(&m, &mut p, 11 + i as u64, BetaRule::PolakRibierePlus);
        let bound = p.circle_bound();
        assert!(
            (-rep.cost - bound).abs() <= REL * bound,
            "n = {n}: {} vs {bound}",
            -rep.cost
        );
        assert!(m.offmanifold(&rep.x) <= 1e-12 * n as f64);
        // The circle can do no better than the unitary group.
        assert!(bound <= p.unitary_bound() * (1.0 + 1e-12));
    }
}

#[test]
fn single_user_bound_on_block_diagonal_unitaries() {
    for (i, (n, g)) in [(8usize, 2usize), (32, 4), (64, 8)].into_iter().enumerate() {
        let mut p = SingleUser::random(&mut rng(400 + i as u64), n);
        let m = BlockDiagonalUnitary::uniform(n, g);
        let rep = solve_single_user(&m, &mut p, 13 + i as u64, BetaRule::PolakRibierePlus);
        let bound = p.block_bound(g);
        assert!(
            (-rep.cost - bound).abs() <= REL * bound,
            "n = {n}, g = {g}: {} vs {bound}",
            -rep.cost
        );
        assert!(m.offmanifold(&rep.x) <= 1e-12 * n as f64);
        assert!(
            p.circle_bound() <= bound * (1.0 + 1e-12) && bound <= p.unitary_bound() * (1.0 + 1e-12)
        );
    }
}

/// Brockett's cost on St(n, p) with one retraction: the optimum is the weighted sum of
/// the p smallest eigenvalues. CG stops at ‖grad‖ ≤ 1e-10, so the cost is within
/// ~1e-20 × curvature of it; 1e-8 relative leaves room for rounding.
fn brockett_reaches_its_optimum(m: &Stiefel, seed: u64, n: usize, p: usize) {
    let mut prob = Brockett::random(&mut rng(seed), n, p);
    let x0 = m.random_point(&mut rng(seed + 50));
    let mut settings = tight();
    settings.grad_tol = 1e-10;
    let cg = ConjugateGradient::new(settings, BetaRule::default());
    let rep = cg.solve(m, &mut prob, x0).unwrap();
    let opt = prob.optimum();
    assert!(
        (rep.cost - opt).abs() <= 1e-8 * opt.abs().max(1.0),
        "n {n} p {p}: {} vs {opt}",
        rep.cost
    );
    assert!(m.offmanifold(&rep.x) < 1e-12 * n as f64);
}

#[test]
fn brockett_on_stiefel_reaches_weighted_smallest_eigenvalues() {
    for (seed, n, p) in [(1u64, 10usize, 3usize), (2, 20, 5)] {
        brockett_reaches_its_optimum(&Stiefel::new(n, p), seed, n, p);
    }
}

#[test]
fn brockett_on_stiefel_with_the_qr_retraction() {
    // A QR retraction that lost the sign normalization of R (columns flipped between
    // iterations) or left the manifold would stall the line search or end off it.
    for (seed, n, p) in [(3u64, 12usize, 4usize), (4, 7, 7)] {
        let m = Stiefel::try_new(n, p, Retraction::Qr).unwrap();
        brockett_reaches_its_optimum(&m, seed, n, p);
    }
}

#[test]
fn steepest_descent_also_converges() {
    let n = 8;
    let mut p = SingleUser::random(&mut rng(500), n);
    let m = Unitary::new(n);
    let mut settings = tight();
    // 1e-7 × the optimum: steps then still lower the cost by ~‖grad‖² ≈ 1e-10, far above
    // its rounding (~1e-14 here). At 1e-8 × the optimum the decrease reaches rounding and
    // whether the line search still sees it depends on the last bits of the retraction.
    settings.grad_tol = 1e-7 * p.unitary_bound();
    let sd = SteepestDescent::new(settings);
    let rep = sd.solve(&m, &mut p, m.random_point(&mut rng(501))).unwrap();
    let bound = p.unitary_bound();
    assert!((-rep.cost - bound).abs() <= REL * bound);
    assert_eq!(rep.stop_reason, StopReason::GradientTolerance);
    // Monotone: every accepted step lowers the cost.
    assert!(rep.cost_history.windows(2).all(|w| w[1] <= w[0]));
}

#[test]
fn report_is_consistent() {
    let n = 8;
    let mut p = SingleUser::random(&mut rng(600), n);
    let m = Unitary::new(n);
    let mut cg = ConjugateGradient::default();
    cg.settings.max_iters = 5;
    cg.settings.grad_tol = 0.0;
    let rep = cg.solve(&m, &mut p, m.random_point(&mut rng(601))).unwrap();
    assert_eq!(rep.stop_reason, StopReason::MaxIterations);
    assert_eq!(rep.iterations, 5);
    assert_eq!(rep.cost_history.len(), 6);
    assert_eq!(rep.grad_norm_history.len(), 6);
    assert_eq!(*rep.cost_history.last().unwrap(), rep.cost);
    assert!(rep.cost_history.windows(2).all(|w| w[1] <= w[0]));
    assert!(rep.gradient_evaluations == 6 && rep.cost_evaluations >= 6);
}

#[test]
fn bad_inputs_are_errors() {
    let m = Unitary::new(4);
    let mut p = SingleUser::random(&mut rng(700), 4);
    let cg = ConjugateGradient::default();
    let e = cg.solve(&m, &mut p, CMat::identity(3, 3)).unwrap_err();
    assert!(matches!(e, ManifoldError::Shape { .. }), "{e}");
    let e = cg
        .solve(&m, &mut p, CMat::identity(4, 4) * C64::new(2.0, 0.0))
        .unwrap_err();
    assert!(matches!(e, ManifoldError::NotOnManifold { .. }), "{e}");
    // Without the start check (a caller that checked its point), a start 1e-6 off U(4)
    // runs, and the retraction brings the iterates back onto the manifold.
    let off = CMat::identity(4, 4) * C64::new(1.0 + 1e-6, 0.0);
    assert!(cg.solve(&m, &mut p, off.clone()).is_err());
    let trusting = ConjugateGradient::default().settings(Settings::default().check_start(false));
    let r = trusting.solve(&m, &mut p, off).unwrap();
    assert!(r.iterations > 0 && m.offmanifold(&r.x) < 1e-12);
    let mut bad = ConjugateGradient::default();
    bad.settings.line_search.c1 = 1.5;
    assert!(bad.solve(&m, &mut p, CMat::identity(4, 4)).is_err());
    let mut nan = FnProblem::new(|_: &CMat, _g: Option<&mut CMat>| f64::NAN);
    assert!(matches!(
        cg.solve(&m, &mut nan, CMat::identity(4, 4)),
        Err(ManifoldError::NonFinite { .. })
    ));
    assert!(BlockDiagonalUnitary::try_uniform(10, 3, Retraction::Polar).is_err());
    assert!(Unitary::try_new(0, Retraction::Polar).is_err());
    assert!(Stiefel::try_new(3, 4, Retraction::Polar).is_err());
}

#[test]
fn gradient_checks_pass_on_every_test_cost_and_fail_on_a_wrong_gradient() {
    let mut r = rng(800);
    let n = 12;
    let mut su = SingleUser::random(&mut r, n);
    let manifolds: Vec<Box<dyn Manifold>> = vec![
        Box::new(Unitary::new(n)),
        Box::new(Unitary::try_new(n, Retraction::Qr).unwrap()),
        Box::new(ComplexCircle::new(n)),
        Box::new(BlockDiagonalUnitary::uniform(n, 3)),
        Box::new(SymmetricUnitary::new(n)),
        Box::new(SymmetricUnitaryLie::new(n)),
        Box::new(GraphConnected::new(Graph::path(n).unwrap())),
        Box::new(GraphConnected::new(Graph::stem(n, 2).unwrap())),
    ];
    for m in &manifolds {
        let x = m.random_point(&mut r);
        su.grad_scale = 1.0;
        let ok = check_gradient(m.as_ref(), &mut su, &x, &mut r);
        assert!(ok.passed, "correct gradient rejected: slope {}", ok.slope);
        assert!((ok.slope - 2.0).abs() < 0.2, "slope {}", ok.slope);
        su.grad_scale = 1.05;
        let wrong = check_gradient(m.as_ref(), &mut su, &x, &mut r);
        assert!(
            !wrong.passed,
            "5 % wrong gradient accepted: slope {}",
            wrong.slope
        );
        assert!((wrong.slope - 1.0).abs() < 0.2, "slope {}", wrong.slope);
    }
    let mut b = Brockett::random(&mut r, 9, 3);
    let st = Stiefel::new(9, 3);
    let x = st.random_point(&mut r);
    let ok = check_gradient(&st, &mut b, &x, &mut r);
    assert!(ok.passed, "Brockett gradient rejected: slope {}", ok.slope);
    // A gradient with the conjugate convention (∂f/∂X instead of 2∂f/∂X̄) is wrong.
    let a = b.a.clone();
    let mut conj = FnProblem::new(move |x: &CMat, g: Option<&mut CMat>| {
        let ax = &a * x;
        if let Some(g) = g {
            g.copy_from(&(ax.map(|z| z.conj()) * C64::new(2.0, 0.0)));
        }
        x.iter()
            .zip(ax.iter())
            .map(|(p, q)| (p.conj() * q).re)
            .sum()
    });
    let wrong = check_gradient(&st, &mut conj, &x, &mut r);
    assert!(
        !wrong.passed,
        "conjugated gradient accepted: slope {}",
        wrong.slope
    );
}

/// The manifolds carry no interior scratch: one value can be shared across threads (a
/// `RefCell` inside would fail this at compile time).
#[test]
fn manifolds_are_send_and_sync_and_stop_reasons_display() {
    fn shareable<T: Send + Sync>() {}
    shareable::<Unitary>();
    shareable::<Stiefel>();
    shareable::<ComplexCircle>();
    shareable::<BlockDiagonalUnitary>();
    assert_eq!(
        bdris_manifold::StopReason::GradientTolerance.to_string(),
        "gradient norm below tolerance"
    );
    let e = Stiefel::try_new(3, 4, Retraction::Qr).unwrap_err();
    assert!(e.to_string().contains("1 ≤ p ≤ n"), "{e}");
    let bad = bdris_manifold::Settings::default().grad_tol(-1.0);
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("grad_tol")
    );
}

/// A cost with a barrier (+∞ a little way from x, as Stage 3's is at a tight constraint):
/// the steps that leave its domain are skipped, a correct gradient still passes and a
/// wrong one still fails.
#[test]
fn gradient_check_skips_steps_outside_the_cost_domain() {
    let mut rng = rng(21);
    let m = Unitary::new(4);
    let a = gaussian_matrix(&mut rng, 4, 4);
    let x = m.random_point(&mut rng);
    let f0 = (a.adjoint() * &x).trace().re;
    let make = |scale: f64| {
        let a = a.clone();
        FnProblem::new(move |y: &CMat, g: Option<&mut CMat>| {
            if let Some(g) = g {
                g.copy_from(&(&a * C64::new(scale, 0.0)));
            }
            let f = (a.adjoint() * y).trace().re;
            // A wall at a distance ~1e-2 in cost on both sides.
            if (f - f0).abs() > 1e-2 {
                f64::INFINITY
            } else {
                f
            }
        })
    };
    let ok = check_gradient(&m, &mut make(1.0), &x, &mut rng);
    assert!(ok.errors.iter().any(|e| e.is_infinite()), "the wall is hit");
    assert!(ok.passed, "slope {}", ok.slope);
    assert!(!check_gradient(&m, &mut make(2.0), &x, &mut rng).passed);
}

/// n × d matrix of standard complex Gaussian columns.
fn random_columns(r: &mut rand_chacha::ChaCha8Rng, n: usize, d: usize) -> CMat {
    let cols: Vec<CVec> = (0..d).map(|_| random_vec(r, n)).collect();
    CMat::from_columns(&cols)
}

/// Known answer: where a network on the graph maps H to T, `mapping` finds one that does
/// (the least-squares system is then exact: residual at rounding, 1e-10), on the path,
/// a forest, bands and stems, for D = 1…3 columns.
#[test]
fn the_mapping_recovers_what_a_network_on_its_graph_does() {
    let graphs = [
        Graph::path(9).unwrap(),
        Graph::forest(12, 4).unwrap(),
        Graph::band(10, 2).unwrap(),
        Graph::stem(11, 3).unwrap(),
    ];
    for (i, graph) in graphs.into_iter().enumerate() {
        let n = graph.ports();
        let m = GraphConnected::new(graph);
        for d in 1..=3 {
            let mut r = rng(600 + 10 * i as u64 + d as u64);
            let theta0 = m.random_point(&mut r);
            let h = random_columns(&mut r, n, d);
            let found = m.mapping(&h, &(&theta0 * &h)).unwrap();
            assert!(
                found.residual < 1e-10,
                "graph {i}, D = {d}: {}",
                found.residual
            );
            assert!(m.offmanifold(&found.theta) < 1e-12, "graph {i}, D = {d}");
        }
    }
}

/// Known answer: on a path with one column the least-squares network is the closed-form
/// one of [`path_mapping`] (2n − 1 unknowns, 2n real equations of which one holds for any
/// t with ‖t‖ = ‖h‖: a unique solution), to 1e-9.
#[test]
fn the_mapping_on_a_path_is_the_closed_form() {
    for n in [3usize, 8, 20] {
        let mut r = rng(700 + n as u64);
        let h = random_vec(&mut r, n);
        let t0 = random_vec(&mut r, n);
        let scale = h.norm() / t0.norm();
        let t = t0 * C64::new(scale, 0.0);
        let closed = path_mapping(h.as_slice(), t.as_slice()).unwrap();
        let m = GraphConnected::new(Graph::path(n).unwrap());
        let found = m
            .mapping(&CMat::from_columns(&[h]), &CMat::from_columns(&[t]))
            .unwrap();
        let diff = (&found.theta - &closed).norm();
        assert!(diff < 1e-9, "n = {n}: ‖Θ − Θ_closed‖ = {diff}");
    }
}

/// The counting rule of the mapping's documentation: a reciprocal network's action on D
/// columns (T = Θ₀H, Θ₀ any symmetric unitary) needs 2nD − 2D² + D admittances. The
/// band of half-width 2D − 1 = 3 on 12 ports has 42 = 2·12·2 − 8 + 2 and carries it
/// exactly; that of half-width 2 (33) cannot and misses by more than 1e-3; and the least-squares residual
/// in X bounds the one in Θ (‖ΘH − T‖ ≤ ‖XU − V‖, since ‖(I + jX)⁻¹‖₂ ≤ 1).
#[test]
fn a_band_with_enough_admittances_carries_a_reciprocal_map() {
    let n = 12;
    for seed in 0..4u64 {
        let mut r = rng(800 + seed);
        let theta0 = SymmetricUnitary::new(n).random_point(&mut r);
        let h = random_columns(&mut r, n, 2);
        let t = &theta0 * &h;
        let wide = GraphConnected::new(Graph::band(n, 3).unwrap());
        assert_eq!(wide.graph().admittances(), 42);
        let found = wide.mapping(&h, &t).unwrap();
        assert!(found.residual < 1e-10, "seed {seed}: {}", found.residual);
        let narrow = GraphConnected::new(Graph::band(n, 2).unwrap());
        let short = narrow.mapping(&h, &t).unwrap();
        assert!(short.residual > 1e-3, "seed {seed}: {}", short.residual);
        let u = &h + &t;
        let v = (&h - &t) * C64::new(0.0, -1.0);
        let in_x = (&short.susceptances * u - v).norm();
        let in_theta = (&short.theta * &h - &t).norm();
        assert!(
            in_theta <= in_x * (1.0 + 1e-12),
            "seed {seed}: {in_theta} > {in_x}"
        );
        assert!(narrow.offmanifold(&short.theta) < 1e-12);
    }
}

/// Bad input to the mapping is an error naming the argument: shapes, no columns, NaN.
#[test]
fn the_mapping_names_bad_input() {
    let m = GraphConnected::new(Graph::path(4).unwrap());
    let h = CMat::from_element(4, 2, C64::new(1.0, 0.5));
    let field = |r: Result<Mapping, ManifoldError>| match r {
        Err(ManifoldError::Invalid { field, .. }) => field,
        other => panic!("expected an error, got {other:?}"),
    };
    assert_eq!(field(m.mapping(&h, &CMat::zeros(4, 1))), "t");
    assert_eq!(field(m.mapping(&CMat::zeros(3, 2), &h)), "h");
    assert_eq!(
        field(m.mapping(&CMat::zeros(4, 0), &CMat::zeros(4, 0))),
        "h"
    );
    let mut bad = h.clone();
    bad[(2, 1)] = C64::new(f64::NAN, 0.0);
    assert_eq!(field(m.mapping(&h, &bad)), "t");
    // A non-finite imaginary part alone is refused too, in either argument.
    let mut bad = h.clone();
    bad[(0, 0)] = C64::new(1.0, f64::INFINITY);
    assert_eq!(field(m.mapping(&bad, &h)), "h");
    assert_eq!(field(m.mapping(&h, &bad)), "t");
}
