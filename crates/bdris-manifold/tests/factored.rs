//! The factored paths (a cost through x·B, a gradient A·Bᴴ, the Polak–Ribière inner
//! product without a transport) against the plain operations they replace.

mod common;
use bdris_manifold::*;
use common::*;
use proptest::prelude::*;

/// [`SingleUser`] declaring its structure: −|f + gᴴ (Θh)|² depends on Θ only through Θ·h,
/// and its gradient −2 s g hᴴ has the factors A = −2 s g, B = h.
struct Factored {
    plain: SingleUser,
    b: CMat,
}

impl Factored {
    fn new(plain: SingleUser) -> Self {
        let b = CMat::from_column_slice(plain.h.len(), 1, plain.h.as_slice());
        Factored { plain, b }
    }
}

impl Problem for Factored {
    fn cost(&mut self, x: &CMat) -> f64 {
        self.plain.cost(x)
    }
    fn cost_and_gradient(&mut self, x: &CMat, egrad: &mut CMat) -> f64 {
        self.plain.cost_and_gradient(x, egrad)
    }
    fn product_form(&mut self) -> Option<&mut dyn ProductForm> {
        Some(self)
    }
}

impl ProductForm for Factored {
    fn right_factor(&self) -> &CMat {
        &self.b
    }
    fn cost_of_product(&mut self, xb: &CMat) -> f64 {
        -(self.plain.f + self.plain.g.dotc(&xb.column(0))).norm_sqr()
    }
    fn cost_and_gradient_factor(&mut self, x: &CMat, a: &mut CMat) -> f64 {
        let xb = x * &self.b;
        self.cost_and_gradient_factor_from_product(x, &xb, a)
    }
    fn cost_and_gradient_factor_from_product(&mut self, _x: &CMat, xb: &CMat, a: &mut CMat) -> f64 {
        let s = self.plain.f + self.plain.g.dotc(&xb.column(0));
        a.set_column(0, &(&self.plain.g * (s * -2.0)));
        -s.norm_sqr()
    }
}

fn manifold_of(kind: u8, n: usize) -> Box<dyn Manifold> {
    match kind {
        0 => Box::new(Unitary::new(n)),
        1 => Box::new(Unitary::try_new(n, Retraction::Qr).unwrap()),
        2 => Box::new(ComplexCircle::new(n)),
        4 => Box::new(UnitaryLie::new(n)),
        6 => Box::new(SymmetricUnitary::new(n)),
        7 => Box::new(GraphConnected::new(Graph::band(n, 2).unwrap())),
        8 => Box::new(SymmetricUnitaryLie::new(n)),
        _ => {
            let g = (1..=4).rev().find(|g| n % g == 0).unwrap();
            Box::new(BlockDiagonalUnitary::uniform(n, g))
        }
    }
}

/// A manifold that overrides nothing optional: the trait's defaults, to compare with.
struct Defaults(Unitary);

impl Manifold for Defaults {
    fn shape(&self) -> (usize, usize) {
        self.0.shape()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        self.0.project_into(x, z, out)
    }
    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        self.0.retract(x, xi, t)
    }
    fn nearest_point(&self, a: &CMat) -> CMat {
        self.0.nearest_point(a)
    }
    fn random_point(&self, rng: &mut dyn rand::Rng) -> CMat {
        self.0.random_point(rng)
    }
    fn offmanifold(&self, x: &CMat) -> f64 {
        self.0.offmanifold(x)
    }
}

/// U(n) in Lie coordinates without the factored CG direction: the trait's default for
/// `factored_tangents` (none), everything else delegated.
struct LieWithoutFactors(UnitaryLie);

impl Manifold for LieWithoutFactors {
    fn shape(&self) -> (usize, usize) {
        self.0.shape()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        self.0.project_into(x, z, out)
    }
    fn tangency_error(&self, x: &CMat, xi: &CMat) -> f64 {
        self.0.tangency_error(x, xi)
    }
    fn ambient_tangent(&self, x: &CMat, xi: &CMat) -> CMat {
        self.0.ambient_tangent(x, xi)
    }
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        self.0.factored_rgrad_into(x, a, b, out)
    }
    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        self.0.inner_transported(x_new, xi, old)
    }
    fn transport_into(&self, x_new: &CMat, xi: &CMat, out: &mut CMat) {
        self.0.transport_into(x_new, xi, out)
    }
    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        self.0.retract(x, xi, t)
    }
    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        self.0.curve(x, xi)
    }
    fn nearest_point(&self, a: &CMat) -> CMat {
        self.0.nearest_point(a)
    }
    fn random_point(&self, rng: &mut dyn rand::Rng) -> CMat {
        self.0.random_point(rng)
    }
    fn offmanifold(&self, x: &CMat) -> f64 {
        self.0.offmanifold(x)
    }
}

/// CG on U(n) in Lie coordinates carrying its direction as the factor D (dir =
/// skew(D Bᴴ), curves from span[D, B]) takes the same steps as CG on the n × n
/// direction: the same iterates to rounding after 8 iterations (1e-9: the two differ
/// only in the order of floating-point operations), and the same optimum.
#[test]
fn the_factored_cg_direction_takes_the_same_steps() {
    for (n, seed) in [(12usize, 3u64), (40, 5), (64, 8)] {
        let mut rng = rng(seed);
        let fast_m = UnitaryLie::new(n);
        let slow_m = LieWithoutFactors(UnitaryLie::new(n));
        let mut p = Factored::new(SingleUser::random(&mut rng, n));
        let x0 = fast_m.random_point(&mut rng);
        let few = Settings::default()
            .max_iters(8)
            .rel_cost_tol(0.0)
            .grad_tol(0.0);
        for rule in [
            BetaRule::PolakRibierePlus,
            BetaRule::FletcherReeves,
            BetaRule::HestenesStiefel,
        ] {
            let cg = ConjugateGradient::new(few.clone(), rule);
            let a = cg.solve(&fast_m, &mut p, x0.clone()).unwrap();
            let b = cg.solve(&slow_m, &mut p, x0.clone()).unwrap();
            assert_eq!((a.iterations, a.restarts), (b.iterations, b.restarts));
            assert!(
                (&a.x - &b.x).norm() <= 1e-9 * n as f64,
                "n = {n}, {rule:?}: {}",
                (&a.x - &b.x).norm()
            );
            assert!((a.cost - b.cost).abs() <= 1e-12 * (1.0 + b.cost.abs()));
        }
        let bound = p.plain.unitary_bound();
        let tight = Settings::default().grad_tol(1e-9).max_iters(2000);
        let cg = ConjugateGradient::new(tight, BetaRule::PolakRibierePlus);
        let a = cg.solve(&fast_m, &mut p, x0).unwrap();
        assert!(
            (-a.cost - bound).abs() <= 1e-8 * bound,
            "n = {n}: {} vs {bound}",
            -a.cost
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The Riemannian gradient from the factors equals the projection of A·Bᴴ (1e-12
    /// relative: both are a few products of O(1) entries), on every manifold and on
    /// St(n, p) with p < n.
    #[test]
    fn factored_gradients_are_the_projection(kind in prop::sample::select(vec![0u8, 1, 2, 3, 4, 5, 8]), n in 1usize..=24, r in 1usize..=4, pfrac in 0.0f64..1.0, seed in 0u64..1000) {
        let mut rng = rng(seed);
        let m: Box<dyn Manifold> = if kind == 5 {
            let p = 1 + ((n - 1) as f64 * pfrac) as usize;
            Box::new(Stiefel::new(n, p))
        } else {
            manifold_of(kind, n)
        };
        let (n, p) = m.shape();
        let x = m.random_point(&mut rng);
        let a = gaussian_matrix(&mut rng, n, r);
        let b = gaussian_matrix(&mut rng, p, r);
        let mut plain = CMat::zeros(n, p);
        m.egrad_to_rgrad_into(&x, &(&a * b.adjoint()), &mut plain);
        let mut fact = CMat::zeros(n, p);
        m.factored_rgrad_into(&x, &a, &b, &mut fact);
        prop_assert!((&fact - &plain).norm() <= 1e-12 * (1.0 + plain.norm()), "{}", (&fact - &plain).norm());
    }

    /// ⟨ξ, T(old)⟩ without the transport equals the transported inner product, and the
    /// trait's default computes the latter.
    #[test]
    fn polak_ribiere_inner_products_need_no_transport(kind in prop::sample::select(vec![0u8, 1, 2, 3, 4, 5, 6, 8]), n in 1usize..=24, t in 0.0f64..2.0, seed in 0u64..1000) {
        let mut rng = rng(seed);
        let m: Box<dyn Manifold> = if kind == 5 { Box::new(Defaults(Unitary::new(n))) } else { manifold_of(kind, n) };
        let x = m.random_point(&mut rng);
        let old = m.random_tangent(&x, &mut rng);
        let y = m.retract(&x, &m.random_tangent(&x, &mut rng), t);
        let xi = m.random_tangent(&y, &mut rng);
        let mut moved = CMat::zeros(n, n);
        m.transport_into(&y, &old, &mut moved);
        let want = m.inner(&y, &xi, &moved);
        prop_assert!((m.inner_transported(&y, &xi, &old) - want).abs() <= 1e-12 * (1.0 + want.abs()));
    }

    /// Where a curve offers the product R_x(tξ)·B (U(n) in both tangent conventions, the
    /// complex circle, the symmetric unitaries in both, a band's Cayley chart), it is the formed
    /// point times B (1e-12·n), and the formed point is the retraction's.
    #[test]
    fn curve_products_are_the_point_times_b(kind in prop::sample::select(vec![0u8, 2, 4, 6, 7, 8]), n in 1usize..=40, r in 1usize..=4, t in 0.0f64..10.0, seed in 0u64..1000) {
        let mut rng = rng(seed);
        let m = manifold_of(kind, n);
        let x = m.random_point(&mut rng);
        let xi = m.random_tangent(&x, &mut rng);
        let b = gaussian_matrix(&mut rng, n, r);
        let mut curve = m.curve(&x, &xi);
        prop_assert!(curve.prepare_product(&b));
        prop_assert!(!curve.prepare_product(&gaussian_matrix(&mut rng, n + 1, r)), "a B of another height is refused");
        prop_assert!(curve.prepare_product(&b));
        let at = curve.at(t);
        prop_assert!((&at - m.retract(&x, &xi, t)).norm() <= 1e-12 * n as f64);
        let want = at * &b;
        let got = curve.product_at(t).expect("prepared");
        prop_assert!((&got - &want).norm() <= 1e-12 * n as f64 * (1.0 + want.norm()));
    }

    /// The Armijo search through the factored cost never returns a higher cost, and the
    /// point it returns has the cost it reports.
    #[test]
    fn factored_armijo_never_increases_the_cost(kind in prop::sample::select(vec![0u8, 1, 2, 3, 4, 8]), n in 2usize..=16, t0 in 1e-6f64..100.0, seed in 0u64..1000) {
        let m = manifold_of(kind, n);
        let mut rng = rng(seed);
        let mut p = Factored::new(SingleUser::random(&mut rng, n));
        let x = m.random_point(&mut rng);
        let mut eg = CMat::zeros(n, n);
        let f0 = p.cost_and_gradient(&x, &mut eg);
        let d = -m.project(&x, &eg);
        let slope = m.inner(&x, &m.project(&x, &eg), &d);
        let start = SearchStart { x: &x, direction: &d, cost: f0, slope };
        let out = Armijo::default().search(m.as_ref(), &mut p, start, t0);
        prop_assert!(out.cost <= f0);
        prop_assert!((p.cost(&out.x) - out.cost).abs() <= 1e-12 * (1.0 + f0.abs()));
        prop_assert!(m.offmanifold(&out.x) <= 1e-12 * n as f64);
    }
}

/// CG through the factored paths reaches the single-user bound (a known answer) on every
/// manifold, in about as many iterations as the plain problem.
#[test]
fn factored_cg_reaches_the_known_optimum() {
    for (kind, n) in [(0u8, 32usize), (1, 16), (2, 32), (3, 32), (4, 32)] {
        let m = manifold_of(kind, n);
        let mut rng = rng(7);
        let plain = SingleUser::random(&mut rng, n);
        let bound = match kind {
            0 | 1 | 4 => plain.unitary_bound(),
            2 => plain.circle_bound(),
            _ => plain.block_bound(4),
        };
        let x0 = m.random_point(&mut rng);
        let settings = Settings::default().grad_tol(1e-9).max_iters(2000);
        let cg = ConjugateGradient::new(settings, BetaRule::PolakRibierePlus);
        let mut factored = Factored::new(plain);
        let fast = cg.solve(m.as_ref(), &mut factored, x0.clone()).unwrap();
        let slow = cg.solve(m.as_ref(), &mut factored.plain, x0).unwrap();
        assert!(
            (-fast.cost - bound).abs() <= 1e-8 * bound,
            "kind {kind}: {} vs {bound}",
            -fast.cost
        );
        assert!(
            (-slow.cost - bound).abs() <= 1e-8 * bound,
            "kind {kind}: {} vs {bound}",
            -slow.cost
        );
        assert!(
            fast.iterations <= 2 * slow.iterations + 10,
            "kind {kind}: {} vs {} iterations",
            fast.iterations,
            slow.iterations
        );
    }
}

/// U(n) in Lie coordinates, counting how often the solver forms a tangent vector from
/// its factor (once for the first gradient's norm, then only when a factored inner
/// product was too inexact).
struct CountingLie {
    inner: UnitaryLie,
    formed: std::cell::Cell<usize>,
}

impl Manifold for CountingLie {
    fn shape(&self) -> (usize, usize) {
        self.inner.shape()
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn project_into(&self, x: &CMat, z: &CMat, out: &mut CMat) {
        self.inner.project_into(x, z, out)
    }
    fn factored_rgrad_into(&self, x: &CMat, a: &CMat, b: &CMat, out: &mut CMat) {
        self.inner.factored_rgrad_into(x, a, b, out)
    }
    fn factored_tangents(&self) -> Option<&dyn FactoredTangents> {
        Some(self)
    }
    fn inner_transported(&self, x_new: &CMat, xi: &CMat, old: &CMat) -> f64 {
        self.inner.inner_transported(x_new, xi, old)
    }
    fn transport_into(&self, x_new: &CMat, xi: &CMat, out: &mut CMat) {
        self.inner.transport_into(x_new, xi, out)
    }
    fn retract(&self, x: &CMat, xi: &CMat, t: f64) -> CMat {
        self.inner.retract(x, xi, t)
    }
    fn curve<'a>(&'a self, x: &'a CMat, xi: &'a CMat) -> Box<dyn RetractionCurve + 'a> {
        self.inner.curve(x, xi)
    }
    fn nearest_point(&self, a: &CMat) -> CMat {
        self.inner.nearest_point(a)
    }
    fn random_point(&self, rng: &mut dyn rand::Rng) -> CMat {
        self.inner.random_point(rng)
    }
    fn offmanifold(&self, x: &CMat) -> f64 {
        self.inner.offmanifold(x)
    }
}

impl FactoredTangents for CountingLie {
    fn gradient_factor_into(&self, x: &CMat, a: &CMat, c: &mut CMat) {
        self.inner.gradient_factor_into(x, a, c)
    }
    fn inner_of_factors(&self, x: &CMat, p: &CMat, q: &CMat, b: &CMat) -> FactoredInner {
        FactoredTangents::inner_of_factors(&self.inner, x, p, q, b)
    }
    fn form_from_factor(&self, x: &CMat, p: &CMat, b: &CMat, out: &mut CMat) {
        self.formed.set(self.formed.get() + 1);
        self.inner.form_from_factor(x, p, b, out)
    }
    fn curve_from_factor<'a>(
        &'a self,
        x: &'a CMat,
        d: &CMat,
        b: &CMat,
    ) -> Option<Box<dyn RetractionCurve + 'a>> {
        FactoredTangents::curve_from_factor(&self.inner, x, d, b)
    }
}

/// Driven to the rounding floor of the cost (the Gram formula of the factored inner
/// products has cancelled to noise long before: it is trusted down to ‖grad‖ ≈ 1e-5
/// ‖C‖‖B‖), CG on U(n) in Lie coordinates forms its vectors and still converges to the
/// known optimum, as CG on the formed vectors does; before that it ran on factors only
/// (no vector formed in the first 3 iterations, far from the optimum).
#[test]
fn factored_cg_forms_its_vectors_near_the_optimum_and_converges() {
    for (n, seed) in [(16usize, 2u64), (48, 9)] {
        let mut rng = rng(seed);
        let mut p = Factored::new(SingleUser::random(&mut rng, n));
        let bound = p.plain.unitary_bound();
        let m = CountingLie {
            inner: UnitaryLie::new(n),
            formed: std::cell::Cell::new(0),
        };
        let x0 = m.random_point(&mut rng);
        let early = Settings::default()
            .max_iters(3)
            .rel_cost_tol(0.0)
            .grad_tol(0.0);
        let cg = ConjugateGradient::new(early, BetaRule::PolakRibierePlus);
        let r = cg.solve(&m, &mut p, x0.clone()).unwrap();
        assert_eq!(r.iterations, 3);
        assert_eq!(m.formed.get(), 1, "n = {n}: only the first gradient");
        m.formed.set(0);
        let tight = Settings::default()
            .grad_tol(1e-9)
            .rel_cost_tol(0.0)
            .max_iters(5000);
        let cg = ConjugateGradient::new(tight, BetaRule::PolakRibierePlus);
        let plain = cg
            .solve(&LieWithoutFactors(UnitaryLie::new(n)), &mut p, x0.clone())
            .unwrap();
        let r = cg.solve(&m, &mut p, x0).unwrap();
        assert!(m.formed.get() > 1, "n = {n}: never left the factors");
        // Both end at the cost's rounding floor (the line search finds no decrease at
        // a gradient of ~1e-6 here), at the optimum, the factored run no farther from
        // stationarity than the formed one.
        for run in [&plain, &r] {
            assert!(
                matches!(
                    run.stop_reason,
                    StopReason::GradientTolerance | StopReason::LineSearchFailed
                ),
                "n = {n}: {}",
                run.stop_reason
            );
        }
        assert!(r.grad_norm <= 10.0 * plain.grad_norm.max(1e-9), "n = {n}");
        assert!(
            (-r.cost - bound).abs() <= 1e-12 * bound,
            "n = {n}: {} vs {bound}",
            -r.cost
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The factored inner product equals ⟨skew(P Bᴴ), skew(Q Bᴴ)⟩ of the formed vectors
    /// to within its error bound, also where the formula cancels: P = B·H + ε·E with H
    /// Hermitian (skew(B H Bᴴ) = 0), where the value is O(ε²) and the error not. The
    /// bound is useful both ways: for generic factors it is far below the value (the
    /// solver's 1e-8 test passes, n ≥ 8), and at ε ≤ 1e-9 it is not (the test fails, the
    /// solver forms the vectors).
    #[test]
    fn factored_inner_products_are_within_their_bound(n in 1usize..=40, r in 1usize..=4, eps_exp in -14.0f64..-2.0, seed in 0u64..1000) {
        let m = UnitaryLie::new(n);
        let form = m.factored_tangents().expect("U(n) in Lie coordinates keeps factors");
        let mut rg = rng(seed);
        let x = m.random_point(&mut rg);
        let b = gaussian_matrix(&mut rg, n, r);
        let q = gaussian_matrix(&mut rg, n, r);
        let h = gaussian_matrix(&mut rg, r, r);
        let h = &h + h.adjoint();
        let e = gaussian_matrix(&mut rg, n, r);
        let near = &b * &h + e * C64::new(10f64.powf(eps_exp), 0.0);
        let far = gaussian_matrix(&mut rg, n, r);
        for p in [&far, &near] {
            for q in [&q, p] {
                let f = form.inner_of_factors(&x, p, q, &b);
                let (mut sp, mut sq) = (CMat::zeros(n, n), CMat::zeros(n, n));
                form.form_from_factor(&x, p, &b, &mut sp);
                form.form_from_factor(&x, q, &b, &mut sq);
                let exact = m.inner(&x, &sp, &sq);
                // The formed product has its own rounding (~n ε ‖ξ_P‖‖ξ_Q‖).
                let formed_err = 4.0 * n as f64 * f64::EPSILON * sp.norm() * sq.norm();
                prop_assert!((f.value - exact).abs() <= f.error_bound + formed_err,
                    "{} vs {exact}, bound {}", f.value, f.error_bound);
            }
        }
        let generic = form.inner_of_factors(&x, &far, &far, &b);
        if n >= 8 {
            prop_assert!(generic.error_bound <= 1e-8 * generic.value,
                "{} vs {}", generic.error_bound, generic.value);
        }
        let cancelling = form.inner_of_factors(&x, &near, &near, &b);
        if eps_exp <= -9.0 {
            prop_assert!(cancelling.error_bound > 1e-8 * cancelling.value.abs(),
                "{} vs {}", cancelling.error_bound, cancelling.value);
        }
    }
}
