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
    manifold.check_point(&x0, START_TOL * (1.0 + x0.nrows() as f64))?;
    let start = Instant::now();
    let (n, p) = manifold.shape();
    let zero = || CMat::zeros(n, p);
    // Every buffer of the loop, allocated once.
    let (mut egrad, mut grad, mut dir) = (zero(), zero(), zero());
    let (mut grad_old, mut dir_t) = (zero(), zero());
    // Only Hestenes–Stiefel needs the transported old gradient itself.
    let mut grad_old_t = match beta_rule {
        Some(BetaRule::HestenesStiefel) => zero(),
        _ => CMat::zeros(0, 0),
    };
    let mut grads = Gradients::new(problem, n, p);

    let mut x = x0;
    let mut cost = grads.at(manifold, problem, &x, &mut egrad, &mut grad);
    let (mut cost_evals, mut grad_evals, mut restarts) = (1, 1, 0);
    let mut gnorm2 = manifold.inner(&x, &grad, &grad);
    if !cost.is_finite() || !gnorm2.is_finite() {
        return Err(ManifoldError::NonFinite { iteration: 0 });
    }
    dir.copy_from(&grad);
    dir.neg_mut();
    // The direction's factor D (dir = skew(D Bᴴ)) where the manifold keeps that form.
    let mut dfac = grads.neg_factor();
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
        let mut slope = manifold.inner(&x, &grad, &dir);
        if slope >= 0.0 {
            dir.copy_from(&grad);
            dir.neg_mut();
            dfac = grads.neg_factor();
            slope = -gnorm2;
            restarts += 1;
        }
        let mut dir_norm = manifold.norm(&x, &dir);
        let t0 = initial_step(dir_norm, prev_step);
        let start = SearchStart {
            x: &x,
            direction: &dir,
            cost,
            slope,
        };
        let mut ls = search(
            settings,
            manifold,
            problem,
            start,
            t0,
            dfac.as_ref(),
            &grads,
        );
        cost_evals += ls.evaluations;
        if ls.step == 0.0 && beta_rule.is_some() && slope != -gnorm2 {
            // The CG direction failed: retry once along −grad before giving up.
            dir.copy_from(&grad);
            dir.neg_mut();
            dfac = grads.neg_factor();
            slope = -gnorm2;
            restarts += 1;
            dir_norm = manifold.norm(&x, &dir);
            let t0 = initial_step(gnorm2.sqrt(), prev_step);
            let start = SearchStart {
                x: &x,
                direction: &dir,
                cost,
                slope,
            };
            ls = search(
                settings,
                manifold,
                problem,
                start,
                t0,
                dfac.as_ref(),
                &grads,
            );
            cost_evals += ls.evaluations;
        }
        if ls.step == 0.0 {
            break StopReason::LineSearchFailed;
        }
        let step_len = ls.step * dir_norm;
        let first_trial_accepted = ls.evaluations == 1;
        let x_new = ls.x;
        // Keep the old gradient; transport the old direction before overwriting it.
        std::mem::swap(&mut grad, &mut grad_old);
        manifold.transport_into(&x_new, &dir, &mut dir_t);
        let cost_new = grads.at(manifold, problem, &x_new, &mut egrad, &mut grad);
        cost_evals += 1;
        grad_evals += 1;
        if !cost_new.is_finite() {
            return Err(ManifoldError::NonFinite {
                iteration: iterations + 1,
            });
        }
        let gnorm2_new = manifold.inner(&x_new, &grad, &grad);
        if !gnorm2_new.is_finite() {
            return Err(ManifoldError::NonFinite {
                iteration: iterations + 1,
            });
        }
        let beta = match beta_rule {
            None => 0.0,
            Some(BetaRule::FletcherReeves) => gnorm2_new / gnorm2,
            Some(BetaRule::PolakRibierePlus) => {
                let g1g0 = manifold.inner_transported(&x_new, &grad, &grad_old);
                ((gnorm2_new - g1g0) / gnorm2).max(0.0)
            }
            Some(BetaRule::HestenesStiefel) => {
                manifold.transport_into(&x_new, &grad_old, &mut grad_old_t);
                let g1g0 = manifold.inner(&x_new, &grad, &grad_old_t);
                let dg1 = manifold.inner(&x_new, &dir_t, &grad);
                let dg0 = manifold.inner(&x_new, &dir_t, &grad_old_t);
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
        dir.zip_zip_apply(&dir_t, &grad, |d, t, g| *d = t * beta - g);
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

    fn at<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &mut self,
        manifold: &M,
        problem: &mut P,
        x: &CMat,
        egrad: &mut CMat,
        grad: &mut CMat,
    ) -> f64 {
        self.has_c = false;
        if let Some((b, a)) = self.factors.as_mut() {
            if let Some(cost) = problem.cost_and_gradient_factor(x, a) {
                if manifold.rgrad_factor_into(x, a, &mut self.c) {
                    crate::linalg::skew_of_factors(&self.c, b, grad);
                    self.has_c = true;
                } else {
                    manifold.factored_rgrad_into(x, a, b, grad);
                }
                return cost;
            }
        }
        let cost = problem.cost_and_gradient(x, egrad);
        manifold.egrad_to_rgrad_into(x, egrad, grad);
        cost
    }
}

/// The line search from `start`: along the curve built from the direction's factor D
/// (dir = skew(D Bᴴ)) where the manifold offers one, else along [`Manifold::curve`].
fn search<M: Manifold + ?Sized, P: Problem + ?Sized>(
    settings: &Settings,
    manifold: &M,
    problem: &mut P,
    start: SearchStart<'_>,
    t0: f64,
    dfac: Option<&CMat>,
    grads: &Gradients,
) -> crate::linesearch::LineSearchOutcome {
    if let (Some(d), Some((b, _))) = (dfac, grads.factors.as_ref()) {
        if let Some(curve) = manifold.curve_from_factor(start.x, d, b) {
            return settings.line_search.search_curve(curve, problem, start, t0);
        }
    }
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
