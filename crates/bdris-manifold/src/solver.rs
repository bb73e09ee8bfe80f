//! Steepest descent and nonlinear conjugate gradient on a manifold.

use crate::error::ManifoldError;
use crate::linesearch::{Armijo, SearchStart};
use crate::manifold::{Manifold, check_shape};
use crate::problem::Problem;
use crate::{C64, CMat};
use rand::Rng;
use std::time::{Duration, Instant};

/// The CG coefficient β_k. Inner products are real (⟨A, B⟩ = Re tr(Aᴴ B)): a complex
/// inner product here is the classic bug (Manopt.jl #201).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum BetaRule {
    /// Polak–Ribière+ (the paper's choice): max(0, ⟨g₁, g₁ − T g₀⟩ / ⟨g₀, g₀⟩).
    #[default]
    PolakRibierePlus,
    /// Fletcher–Reeves: ⟨g₁, g₁⟩ / ⟨g₀, g₀⟩.
    FletcherReeves,
    /// Hestenes–Stiefel+: max(0, ⟨g₁, y⟩ / ⟨T d₀, y⟩) with y = g₁ − T g₀.
    HestenesStiefel,
}

/// Why a solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopReason {
    /// ‖grad f‖ ≤ `grad_tol`.
    GradientTolerance,
    /// |f_k − f_{k−1}| ≤ `rel_cost_tol` · max(1, |f_k|).
    CostStagnation,
    /// `max_iters` reached.
    MaxIterations,
    /// `max_time` reached.
    MaxTime,
    /// The line search found no decrease even along −grad f.
    LineSearchFailed,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.text())
    }
}

impl StopReason {
    /// A readable description (also its `Display`).
    pub fn text(&self) -> &'static str {
        match self {
            StopReason::GradientTolerance => "gradient norm below tolerance",
            StopReason::CostStagnation => "relative cost change below tolerance",
            StopReason::MaxIterations => "maximum number of iterations reached",
            StopReason::MaxTime => "time limit reached",
            StopReason::LineSearchFailed => {
                "line search found no decrease along the negative gradient"
            }
        }
    }
}

/// Stopping criteria and line search, shared by both solvers.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Settings {
    /// Stop when the Riemannian gradient norm is ≤ this. Default 1e-6.
    pub grad_tol: f64,
    /// Stop when |f_k − f_{k−1}| ≤ this · max(1, |f_k|). Default 1e-14; 0 disables.
    pub rel_cost_tol: f64,
    /// Maximum iterations. Default 1000.
    pub max_iters: usize,
    /// Wall-clock limit. Default none.
    pub max_time: Option<Duration>,
    /// The line search.
    pub line_search: Armijo,
    /// Record the cost and gradient-norm history. Default true.
    pub record_history: bool,
    /// Check that the starting point is on the manifold (to 1e-8·(1 + n); an error if
    /// not) before the first iteration. Default true. The check costs O(n³) on U(n): a
    /// caller that has just checked its point itself (an alternating optimization whose Θ
    /// was evaluated) may skip it.
    pub check_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            grad_tol: 1e-6,
            rel_cost_tol: 1e-14,
            max_iters: 1000,
            max_time: None,
            line_search: Armijo::default(),
            record_history: true,
            check_start: true,
        }
    }
}

/// Chainable setters, as argmin's and Pymanopt's solvers take their options:
/// `Settings::default().max_iters(500).grad_tol(1e-9)`. The solvers validate the settings
/// once per solve (and [`Settings::validate`] on demand), with an error naming the field.
/// A chainable setter `fn field(self, value) -> Self` for each listed field.
macro_rules! setters {
    ($($(#[$doc:meta])* $field:ident: $ty:ty => $value:expr;)*) => {
        $(
            $(#[$doc])*
            pub fn $field(mut self, value: $ty) -> Self {
                self.$field = $value(value);
                self
            }
        )*
    };
}

impl Settings {
    setters! {
        /// Sets [`Settings::grad_tol`].
        grad_tol: f64 => std::convert::identity;
        /// Sets [`Settings::rel_cost_tol`] (0 disables the test).
        rel_cost_tol: f64 => std::convert::identity;
        /// Sets [`Settings::max_iters`].
        max_iters: usize => std::convert::identity;
        /// Sets [`Settings::max_time`].
        max_time: Duration => Some;
        /// Sets [`Settings::line_search`].
        line_search: Armijo => std::convert::identity;
        /// Sets [`Settings::record_history`].
        record_history: bool => std::convert::identity;
        /// Sets [`Settings::check_start`].
        check_start: bool => std::convert::identity;
    }

    /// Checks every field: tolerances ≥ 0 and not NaN, line-search constants in (0, 1).
    pub fn validate(&self) -> Result<(), ManifoldError> {
        let bad =
            |field: &'static str, reason: String| Err(ManifoldError::Invalid { field, reason });
        if self.grad_tol.is_nan() || self.grad_tol < 0.0 {
            return bad("grad_tol", format!("must be ≥ 0, got {}", self.grad_tol));
        }
        if self.rel_cost_tol.is_nan() || self.rel_cost_tol < 0.0 {
            return bad(
                "rel_cost_tol",
                format!("must be ≥ 0, got {}", self.rel_cost_tol),
            );
        }
        let ls = &self.line_search;
        if !(ls.c1 > 0.0 && ls.c1 < 1.0) {
            return bad(
                "line_search.c1",
                format!("must lie in (0, 1), got {}", ls.c1),
            );
        }
        if !(ls.contraction > 0.0 && ls.contraction < 1.0) {
            return bad(
                "line_search.contraction",
                format!("must lie in (0, 1), got {}", ls.contraction),
            );
        }
        Ok(())
    }
}

/// What a solver returns.
#[derive(Clone, Debug)]
pub struct Report {
    /// Final point.
    pub x: CMat,
    /// Cost at `x`.
    pub cost: f64,
    /// Riemannian gradient norm at `x`.
    pub grad_norm: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Cost before the first iteration and after each one.
    pub cost_history: Vec<f64>,
    /// Gradient norm before the first iteration and after each one.
    pub grad_norm_history: Vec<f64>,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Cost evaluations (including those inside gradient evaluations).
    pub cost_evaluations: usize,
    /// Gradient evaluations.
    pub gradient_evaluations: usize,
    /// Times the CG direction was reset to −grad f.
    pub restarts: usize,
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// Riemannian steepest descent.
#[derive(Clone, Debug, Default)]
pub struct SteepestDescent {
    /// Stopping criteria and line search.
    pub settings: Settings,
}

/// Riemannian nonlinear conjugate gradient (paper eqs. 65–68) with a chosen β rule and a
/// restart whenever the new direction is not a descent direction.
#[derive(Clone, Debug, Default)]
pub struct ConjugateGradient {
    /// Stopping criteria and line search.
    pub settings: Settings,
    /// The β rule.
    pub beta: BetaRule,
}

impl SteepestDescent {
    /// Steepest descent with the given settings.
    pub fn new(settings: Settings) -> Self {
        SteepestDescent { settings }
    }

    /// Minimizes `problem` on `manifold` from `x0` (which must lie on it, within 1e-8).
    pub fn solve<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &self,
        manifold: &M,
        problem: &mut P,
        x0: CMat,
    ) -> Result<Report, ManifoldError> {
        run(manifold, problem, x0, &self.settings, None)
    }

    /// Minimizes `problem` from a random point of `manifold` drawn with `rng`.
    pub fn solve_from_random<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &self,
        manifold: &M,
        problem: &mut P,
        rng: &mut dyn Rng,
    ) -> Result<Report, ManifoldError> {
        let x0 = manifold.random_point(rng);
        self.solve(manifold, problem, x0)
    }
}

impl ConjugateGradient {
    /// CG with the given settings and β rule.
    pub fn new(settings: Settings, beta: BetaRule) -> Self {
        ConjugateGradient { settings, beta }
    }

    /// CG with the given β rule and default settings.
    pub fn with_beta(beta: BetaRule) -> Self {
        ConjugateGradient {
            settings: Settings::default(),
            beta,
        }
    }

    /// Minimizes `problem` on `manifold` from `x0` (which must lie on it, within 1e-8).
    pub fn solve<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &self,
        manifold: &M,
        problem: &mut P,
        x0: CMat,
    ) -> Result<Report, ManifoldError> {
        run(manifold, problem, x0, &self.settings, Some(self.beta))
    }

    /// Minimizes `problem` from a random point of `manifold` drawn with `rng` (Manopt's
    /// and Pymanopt's default start).
    ///
    /// ```
    /// use bdris_manifold::{ComplexCircle, ConjugateGradient, FnProblem, Settings, CMat, C64};
    /// use rand::SeedableRng;
    ///
    /// // Single-connected RIS alignment: maximize |a + Σ_l b_l θ_l|² over unit-modulus θ;
    /// // the optimum (|a| + Σ_l |b_l|)² aligns every phase with a's.
    /// let (a, b) = (C64::new(0.5, -0.2), [C64::new(1.0, 2.0), C64::new(-0.3, 0.4)]);
    /// let mut p = FnProblem::new(|x: &CMat, grad: Option<&mut CMat>| {
    ///     let s = a + b[0] * x[(0, 0)] + b[1] * x[(1, 1)];
    ///     if let Some(g) = grad {
    ///         g.fill(C64::new(0.0, 0.0));
    ///         for l in 0..2 {
    ///             g[(l, l)] = -2.0 * s * b[l].conj();
    ///         }
    ///     }
    ///     -s.norm_sqr()
    /// });
    /// let cg = ConjugateGradient::default().settings(Settings::default().grad_tol(1e-10));
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    /// let r = cg.solve_from_random(&ComplexCircle::new(2), &mut p, &mut rng).unwrap();
    /// let best = (a.norm() + b[0].norm() + b[1].norm()).powi(2);
    /// assert!((-r.cost - best).abs() < 1e-9 * best, "{}: {}", r.stop_reason, r.cost);
    /// ```
    pub fn solve_from_random<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &self,
        manifold: &M,
        problem: &mut P,
        rng: &mut dyn Rng,
    ) -> Result<Report, ManifoldError> {
        let x0 = manifold.random_point(rng);
        self.solve(manifold, problem, x0)
    }

    /// The same solver with other settings (chainable).
    pub fn settings(mut self, settings: Settings) -> Self {
        self.settings = settings;
        self
    }

    /// The same solver with another β rule (chainable).
    pub fn beta(mut self, beta: BetaRule) -> Self {
        self.beta = beta;
        self
    }
}

/// Point-on-manifold tolerance for starting points: loose enough for points stored in
/// text files with 15+ digits, tight enough to catch a non-unitary start.
const START_TOL: f64 = 1e-8;

fn run<M: Manifold + ?Sized, P: Problem + ?Sized>(
    manifold: &M,
    problem: &mut P,
    x0: CMat,
    settings: &Settings,
    beta_rule: Option<BetaRule>,
) -> Result<Report, ManifoldError> {
    settings.validate()?;
    check_shape(manifold.shape(), &x0, "x0")?;
    if settings.check_start {
        manifold.check_point(&x0, START_TOL * (1.0 + x0.nrows() as f64))?;
    }
    let start = Instant::now();
    let (n, p) = manifold.shape();
    let zero = || CMat::zeros(n, p);
    // Every buffer of the loop, allocated once.
    let (mut grad, mut dir) = (zero(), zero());
    let (mut grad_old, mut dir_t) = (zero(), zero());
    // Only Hestenes–Stiefel needs the transported old gradient itself.
    let mut grad_old_t = match beta_rule {
        Some(BetaRule::HestenesStiefel) => zero(),
        _ => CMat::zeros(0, 0),
    };
    let mut grads = Gradients::new(problem, n, p);

    let mut x = x0;
    let mut cost = grads.at(manifold, problem, &x, None, &mut grad, true);
    let (mut cost_evals, mut grad_evals, mut restarts) = (1, 1, 0);
    let mut gnorm2 = manifold.inner(&x, &grad, &grad);
    if !cost.is_finite() || !gnorm2.is_finite() {
        return Err(ManifoldError::NonFinite { iteration: 0 });
    }
    dir.copy_from(&grad);
    dir.neg_mut();
    // The direction's factor D (dir = skew(D Bᴴ)) where the manifold keeps that form.
    let mut dfac = grads.neg_factor();
    // Where the manifold also gives inner products of factors, the loop keeps only the
    // factors (C of the gradient, D of the direction) and forms no n × n tangent vector:
    // `factored` until an inner product's error bound is too large for its value (near a
    // critical point), then the vectors are formed and the loop goes on with them.
    let mut factored = grads
        .factored_inner(manifold, &x, &grads.c, &grads.c)
        .is_some()
        && grads.factors.as_ref().is_some_and(|(b, _)| {
            // `grad` is skew(C Bᴴ) already: this only checks that the manifold forms it.
            manifold.tangent_from_factor_into(&x, &grads.c, b, &mut grad)
        });
    let mut c_old = grads.c.clone();
    let mut dnorm2 = gnorm2;
    let mut cost_history = Vec::new();
    let mut grad_history = Vec::new();
    if settings.record_history {
        cost_history.push(cost);
        grad_history.push(gnorm2.sqrt());
    }
    // Length ‖t d‖ of the last accepted step, and whether its first trial was accepted.
    let mut prev_step: Option<(f64, bool)> = None;
    let mut iterations = 0;
    let stop_reason = loop {
        if gnorm2.sqrt() <= settings.grad_tol {
            break StopReason::GradientTolerance;
        }
        if iterations >= settings.max_iters {
            break StopReason::MaxIterations;
        }
        if settings.max_time.is_some_and(|t| start.elapsed() >= t) {
            break StopReason::MaxTime;
        }
        let mut slope = f64::NAN;
        if factored {
            let d = dfac.as_ref().expect("a factored direction");
            match grads.self_inner(manifold, &x, d).and_then(|dd| {
                let s = grads.cross_inner(manifold, &x, &grads.c, d, (gnorm2 * dd).sqrt())?;
                Some((dd, s))
            }) {
                Some((dd, s)) => (dnorm2, slope) = (dd, s),
                None => {
                    grads.form(manifold, &x, &grads.c, &mut grad);
                    grads.form(manifold, &x, d, &mut dir);
                    factored = false;
                }
            }
        }
        if !factored {
            slope = manifold.inner(&x, &grad, &dir);
        }
        if slope >= 0.0 {
            dfac = steepest(factored, &grad, &mut dir, &grads);
            (slope, dnorm2) = (-gnorm2, gnorm2);
            restarts += 1;
        }
        let norm_of = |dir: &CMat, dnorm2: f64| {
            if factored {
                dnorm2.sqrt()
            } else {
                manifold.norm(&x, dir)
            }
        };
        let mut dir_norm = norm_of(&dir, dnorm2);
        let t0 = initial_step(dir_norm, prev_step);
        let mut search_along = |dir: &mut CMat, slope: f64, t0: f64, dfac: Option<&CMat>| {
            let along = Along {
                x: &x,
                cost,
                slope,
                dir,
                formed: !factored,
            };
            search(settings, manifold, problem, along, t0, dfac, &grads)
        };
        let mut ls = search_along(&mut dir, slope, t0, dfac.as_ref());
        cost_evals += ls.evaluations;
        if ls.step == 0.0 && beta_rule.is_some() && slope != -gnorm2 {
            // The CG direction failed: retry once along −grad before giving up.
            dfac = steepest(factored, &grad, &mut dir, &grads);
            (slope, dnorm2) = (-gnorm2, gnorm2);
            restarts += 1;
            dir_norm = norm_of(&dir, dnorm2);
            let t0 = initial_step(gnorm2.sqrt(), prev_step);
            ls = search_along(&mut dir, slope, t0, dfac.as_ref());
            cost_evals += ls.evaluations;
        }
        if ls.step == 0.0 {
            break StopReason::LineSearchFailed;
        }
        let step_len = ls.step * dir_norm;
        let first_trial_accepted = ls.evaluations == 1;
        let x_new = std::mem::take(&mut ls.x);
        // Keep the old gradient; transport the old direction before overwriting it.
        if factored {
            // The transport is the identity on factors.
            std::mem::swap(&mut grads.c, &mut c_old);
        } else {
            std::mem::swap(&mut grad, &mut grad_old);
            manifold.transport_into(&x_new, &dir, &mut dir_t);
        }
        // The accepted trial's x·B, where the search has it, spares the gradient a product.
        let cost_new = grads.at(
            manifold,
            problem,
            &x_new,
            ls.product.as_ref(),
            &mut grad,
            !factored,
        );
        cost_evals += 1;
        grad_evals += 1;
        if !cost_new.is_finite() {
            return Err(ManifoldError::NonFinite {
                iteration: iterations + 1,
            });
        }
        // The factored quantities of this step, or None: then form the vectors (the
        // new gradient, the old one, the transported direction) and use them.
        let inners = factored
            .then(|| {
                let (c, d) = (grads.factor()?, dfac.as_ref()?);
                let g1 = grads.self_inner(manifold, &x_new, c)?;
                let (s10, s01) = ((g1 * gnorm2).sqrt(), (dnorm2 * g1).sqrt());
                let g1g0 = grads.cross_inner(manifold, &x_new, c, &c_old, s10)?;
                let hs = match beta_rule {
                    Some(BetaRule::HestenesStiefel) => {
                        let dg1 = grads.cross_inner(manifold, &x_new, d, c, s01)?;
                        let s00 = (dnorm2 * gnorm2).sqrt();
                        let dg0 = grads.cross_inner(manifold, &x_new, d, &c_old, s00)?;
                        Some((dg1, dg0))
                    }
                    _ => None,
                };
                Some((g1, g1g0, hs))
            })
            .flatten();
        if factored && inners.is_none() {
            if grads.factor().is_some() {
                grads.form(manifold, &x_new, &grads.c, &mut grad);
            }
            grads.form(manifold, &x_new, &c_old, &mut grad_old);
            let d = dfac.as_ref().expect("a factored direction");
            grads.form(manifold, &x_new, d, &mut dir_t);
            factored = false;
        }
        let gnorm2_new = match inners {
            Some((g1, ..)) => g1,
            None => manifold.inner(&x_new, &grad, &grad),
        };
        if !gnorm2_new.is_finite() {
            return Err(ManifoldError::NonFinite {
                iteration: iterations + 1,
            });
        }
        let beta = match (beta_rule, inners) {
            (None, _) => 0.0,
            (Some(BetaRule::FletcherReeves), _) => gnorm2_new / gnorm2,
            (Some(BetaRule::PolakRibierePlus), Some((_, g1g0, _))) => {
                ((gnorm2_new - g1g0) / gnorm2).max(0.0)
            }
            (Some(BetaRule::PolakRibierePlus), None) => {
                let g1g0 = manifold.inner_transported(&x_new, &grad, &grad_old);
                ((gnorm2_new - g1g0) / gnorm2).max(0.0)
            }
            (Some(BetaRule::HestenesStiefel), inners) => {
                let (g1g0, dg1, dg0) = match inners {
                    Some((_, g1g0, Some((dg1, dg0)))) => (g1g0, dg1, dg0),
                    _ => {
                        manifold.transport_into(&x_new, &grad_old, &mut grad_old_t);
                        (
                            manifold.inner(&x_new, &grad, &grad_old_t),
                            manifold.inner(&x_new, &dir_t, &grad),
                            manifold.inner(&x_new, &dir_t, &grad_old_t),
                        )
                    }
                };
                let denom = dg1 - dg0;
                if denom.abs() > 0.0 {
                    ((gnorm2_new - g1g0) / denom).max(0.0)
                } else {
                    0.0
                }
            }
        };
        // d ← −g + β T(d), in one pass (the same arithmetic as (T(d)·β) − g).
        let beta = C64::new(beta, 0.0);
        if !factored {
            dir.zip_zip_apply(&dir_t, &grad, |d, t, g| *d = t * beta - g);
        }
        dfac = match (dfac, grads.factor()) {
            (Some(mut d), Some(c)) => {
                d.zip_apply(c, |d, c| *d = *d * beta - c);
                Some(d)
            }
            _ => None,
        };
        prev_step = Some((step_len, first_trial_accepted));
        let change = (cost - cost_new).abs();
        x = x_new;
        cost = cost_new;
        gnorm2 = gnorm2_new;
        iterations += 1;
        if settings.record_history {
            cost_history.push(cost);
            grad_history.push(gnorm2.sqrt());
        }
        if settings.rel_cost_tol > 0.0 && change <= settings.rel_cost_tol * cost.abs().max(1.0) {
            break StopReason::CostStagnation;
        }
    };
    Ok(Report {
        x,
        cost,
        grad_norm: gnorm2.sqrt(),
        iterations,
        cost_history,
        grad_norm_history: grad_history,
        stop_reason,
        cost_evaluations: cost_evals,
        gradient_evaluations: grad_evals,
        restarts,
        elapsed: start.elapsed(),
    })
}

/// The cost and Riemannian gradient at a point: from the factors of the Euclidean
/// gradient when the problem declares a right factor ([`Problem::right_factor`]) and
/// computes them, else from the full Euclidean gradient.
struct Gradients {
    /// The problem's right factor B and the buffer of the gradient's left factor A.
    factors: Option<(CMat, CMat)>,
    /// The Riemannian gradient's factor C (grad = skew(C Bᴴ)) of the last point, where
    /// the manifold keeps that form ([`Manifold::rgrad_factor_into`]).
    c: CMat,
    has_c: bool,
    /// The Euclidean gradient's buffer, where the problem gives no factors.
    egrad: CMat,
}

impl Gradients {
    fn new<P: Problem + ?Sized>(problem: &P, n: usize, p: usize) -> Self {
        let factors = problem
            .right_factor()
            .filter(|b| b.nrows() == p)
            .map(|b| (b.clone(), CMat::zeros(n, b.ncols())));
        let r = factors.as_ref().map_or(0, |(b, _)| b.ncols());
        Gradients {
            factors,
            c: CMat::zeros(n, r),
            has_c: false,
            egrad: CMat::zeros(n, p),
        }
    }

    /// C of the last point, if the manifold gave one.
    fn factor(&self) -> Option<&CMat> {
        self.has_c.then_some(&self.c)
    }

    /// −C: the factor of the direction −grad.
    fn neg_factor(&self) -> Option<CMat> {
        self.factor().map(|c| -c)
    }

    /// The cost at `x` and its Riemannian gradient: C (where the manifold gives it) and,
    /// unless `form` is false and C was given, the gradient itself in `grad`.
    fn at<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &mut self,
        manifold: &M,
        problem: &mut P,
        x: &CMat,
        product: Option<&CMat>,
        grad: &mut CMat,
        form: bool,
    ) -> f64 {
        self.has_c = false;
        if let Some((b, a)) = self.factors.as_mut() {
            let cost = match product {
                Some(xb) => problem.cost_and_gradient_factor_from_product(x, xb, a),
                None => problem.cost_and_gradient_factor(x, a),
            };
            if let Some(cost) = cost {
                if manifold.rgrad_factor_into(x, a, &mut self.c) {
                    if form {
                        crate::linalg::skew_of_factors(&self.c, b, grad);
                    }
                    self.has_c = true;
                } else {
                    manifold.factored_rgrad_into(x, a, b, grad);
                }
                return cost;
            }
        }
        let cost = problem.cost_and_gradient(x, &mut self.egrad);
        manifold.egrad_to_rgrad_into(x, &self.egrad, grad);
        cost
    }

    /// The manifold's factored inner product of P and Q (factors of tangent vectors at
    /// `x`), if it has one for this problem's B.
    fn factored_inner<M: Manifold + ?Sized>(
        &self,
        manifold: &M,
        x: &CMat,
        p: &CMat,
        q: &CMat,
    ) -> Option<crate::FactoredInner> {
        let (b, _) = self.factors.as_ref()?;
        self.has_c.then_some(())?;
        manifold.factored_inner(x, p, q, b)
    }

    /// ‖ξ_P‖², if its factored value is accurate to [`GRAM_REL_TOL`] relative.
    fn self_inner<M: Manifold + ?Sized>(&self, manifold: &M, x: &CMat, p: &CMat) -> Option<f64> {
        let f = self.factored_inner(manifold, x, p, p)?;
        (f.value > 0.0 && f.error_bound <= GRAM_REL_TOL * f.value).then_some(f.value)
    }

    /// ⟨ξ_P, ξ_Q⟩, if its factored value is accurate to [`GRAM_REL_TOL`] of `scale`
    /// (‖ξ_P‖‖ξ_Q‖, the size of what it is compared with).
    fn cross_inner<M: Manifold + ?Sized>(
        &self,
        manifold: &M,
        x: &CMat,
        p: &CMat,
        q: &CMat,
        scale: f64,
    ) -> Option<f64> {
        let f = self.factored_inner(manifold, x, p, q)?;
        (f.error_bound <= GRAM_REL_TOL * scale).then_some(f.value)
    }

    /// Forms the tangent vector of the factor `p` into `out`.
    fn form<M: Manifold + ?Sized>(&self, manifold: &M, x: &CMat, p: &CMat, out: &mut CMat) {
        let (b, _) = self.factors.as_ref().expect("factors of a factored run");
        let formed = manifold.tangent_from_factor_into(x, p, b, out);
        debug_assert!(formed, "checked when the run went factored");
    }
}

/// Turns the search direction into −grad (the vector unless the run is `factored`) and
/// returns its factor, where the manifold keeps one.
fn steepest(factored: bool, grad: &CMat, dir: &mut CMat, grads: &Gradients) -> Option<CMat> {
    if !factored {
        dir.copy_from(grad);
        dir.neg_mut();
    }
    grads.neg_factor()
}

/// How accurate an inner product from factors must be (relative to the size of what it
/// is compared with) for CG to use it: far below what moves a CG decision (β, the
/// slope's sign, Armijo's test), far above the error of the formed vectors' product.
const GRAM_REL_TOL: f64 = 1e-8;

/// A search direction: the point, its cost and slope, and the direction's vector, which
/// a factored run has not `formed` (the search forms it if it needs it).
struct Along<'a> {
    x: &'a CMat,
    cost: f64,
    slope: f64,
    dir: &'a mut CMat,
    formed: bool,
}

/// The line search along `along`: along the curve built from the direction's factor D
/// (dir = skew(D Bᴴ)) where the manifold offers one, else along [`Manifold::curve`].
fn search<M: Manifold + ?Sized, P: Problem + ?Sized>(
    settings: &Settings,
    manifold: &M,
    problem: &mut P,
    along: Along<'_>,
    t0: f64,
    dfac: Option<&CMat>,
    grads: &Gradients,
) -> crate::linesearch::LineSearchOutcome {
    let Along {
        x,
        cost,
        slope,
        dir,
        formed,
    } = along;
    if let (Some(d), Some((b, _))) = (dfac, grads.factors.as_ref()) {
        if let Some(curve) = manifold.curve_from_factor(x, d, b) {
            // The curve needs only the factor: an unformed `dir` is not read.
            let start = SearchStart {
                x,
                direction: dir,
                cost,
                slope,
            };
            return settings.line_search.search_curve(curve, problem, start, t0);
        }
    }
    if !formed {
        grads.form(manifold, x, dfac.expect("a factored direction"), dir);
    }
    let start = SearchStart {
        x,
        direction: dir,
        cost,
        slope,
    };
    settings.line_search.search(manifold, problem, start, t0)
}

/// Initial trial step, adaptive as Manopt's `linesearch_adaptive`: reuse the length of the
/// last accepted step (doubled if its first trial was accepted), so a run of short steps
/// cannot shrink the next guesses for ever; on the first iteration move 1 unit in the
/// tangent norm.
fn initial_step(dir_norm: f64, prev: Option<(f64, bool)>) -> f64 {
    if dir_norm.is_nan() || dir_norm <= 0.0 {
        return 1.0;
    }
    match prev {
        Some((len, first_accepted)) if len > 0.0 && len.is_finite() => {
            (if first_accepted { 2.0 * len } else { len }) / dir_norm
        }
        _ => 1.0 / dir_norm,
    }
}
