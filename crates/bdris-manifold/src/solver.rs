//! Steepest descent and nonlinear conjugate gradient on a manifold.

use crate::CMat;
use crate::error::ManifoldError;
use crate::linesearch::Armijo;
use crate::manifold::{Manifold, check_shape};
use crate::problem::Problem;
use crate::tangent::{Tangent, TangentSpace};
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
    // How tangent vectors are carried (formed, or by their factors until an inner
    // product from factors is too inexact) is the tangent space's business.
    let mut space = TangentSpace::new(manifold, &mut *problem);
    // Every tangent of the loop, allocated once.
    let (mut grad, mut dir) = (space.zero(), space.zero());
    let (mut grad_old, mut dir_t) = (space.zero(), space.zero());
    // Only Hestenes–Stiefel needs the transported old gradient itself.
    let mut grad_old_t = (beta_rule == Some(BetaRule::HestenesStiefel)).then(|| space.zero());

    let mut x = x0;
    let mut cost = space.gradient(problem, &x, None, &mut grad);
    space.start(&grad);
    // The first gradient norm is that of the formed vector, on every run.
    if space.factored() {
        space.form(&x, &mut grad);
    }
    let (mut cost_evals, mut grad_evals, mut restarts) = (1, 1, 0);
    let mut gnorm2 = space.inner(&x, &grad, &grad);
    if !cost.is_finite() || !gnorm2.is_finite() {
        return Err(ManifoldError::NonFinite { iteration: 0 });
    }
    space.set_negative(&mut dir, &grad);
    // ‖dir‖², kept where the run is factored (a formed run takes the vector's norm).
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
        // The slope ⟨grad, dir⟩ (and ‖dir‖²), from the factors where they are accurate.
        let mut slope = f64::NAN;
        if space.factored() {
            let from_factors = space.factored_inner(&x, &dir, &dir, None).and_then(|dd| {
                let s = space.factored_inner(&x, &grad, &dir, Some((gnorm2 * dd).sqrt()))?;
                Some((dd, s))
            });
            match from_factors {
                Some((dd, s)) => (dnorm2, slope) = (dd, s),
                None => space.fall_back(&x, &mut [&mut grad, &mut dir]),
            }
        }
        if !space.factored() {
            slope = space.inner(&x, &grad, &dir);
        }
        if slope >= 0.0 {
            space.set_negative(&mut dir, &grad);
            (slope, dnorm2) = (-gnorm2, gnorm2);
            restarts += 1;
        }
        let search = |problem: &mut P, dir: &mut Tangent, slope: f64, t0: f64| {
            space.search(&settings.line_search, problem, &x, (cost, slope), dir, t0)
        };
        let mut dir_norm = space.norm_of(&x, &dir, dnorm2);
        let t0 = initial_step(dir_norm, prev_step);
        let mut ls = search(problem, &mut dir, slope, t0);
        cost_evals += ls.evaluations;
        if ls.step == 0.0 && beta_rule.is_some() && slope != -gnorm2 {
            // The CG direction failed: retry once along −grad before giving up.
            space.set_negative(&mut dir, &grad);
            (slope, dnorm2) = (-gnorm2, gnorm2);
            restarts += 1;
            dir_norm = space.norm_of(&x, &dir, dnorm2);
            let t0 = initial_step(gnorm2.sqrt(), prev_step);
            ls = search(problem, &mut dir, slope, t0);
            cost_evals += ls.evaluations;
        }
        if ls.step == 0.0 {
            break StopReason::LineSearchFailed;
        }
        let step_len = ls.step * dir_norm;
        let first_trial_accepted = ls.evaluations == 1;
        let x_new = std::mem::take(&mut ls.x);
        // Keep the old gradient; transport the old direction before overwriting it.
        std::mem::swap(&mut grad, &mut grad_old);
        space.transport(&x_new, &dir, &mut dir_t);
        // The accepted trial's x·B, where the search has it, spares the gradient a product.
        let cost_new = space.gradient(problem, &x_new, ls.product.as_ref(), &mut grad);
        cost_evals += 1;
        grad_evals += 1;
        if !cost_new.is_finite() {
            return Err(ManifoldError::NonFinite {
                iteration: iterations + 1,
            });
        }
        // The inner products of this step from the factors, or None: then the vectors
        // (the new gradient, the old one, the transported direction) are formed and used.
        let inners = if space.factored() {
            let at = |a: &Tangent, b: &Tangent, scale| space.factored_inner(&x_new, a, b, scale);
            (|| {
                let g1 = at(&grad, &grad, None)?;
                let (s10, s01) = ((g1 * gnorm2).sqrt(), (dnorm2 * g1).sqrt());
                let g1g0 = at(&grad, &grad_old, Some(s10))?;
                let hs = match beta_rule {
                    Some(BetaRule::HestenesStiefel) => {
                        let dg1 = at(&dir_t, &grad, Some(s01))?;
                        let dg0 = at(&dir_t, &grad_old, Some((dnorm2 * gnorm2).sqrt()))?;
                        Some((dg1, dg0))
                    }
                    _ => None,
                };
                Some((g1, g1g0, hs))
            })()
        } else {
            None
        };
        if space.factored() && inners.is_none() {
            space.fall_back(&x_new, &mut [&mut grad, &mut grad_old, &mut dir_t]);
        }
        let gnorm2_new = match inners {
            Some((g1, ..)) => g1,
            None => space.inner(&x_new, &grad, &grad),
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
                let g1g0 = space.inner_transported(&x_new, &grad, &grad_old);
                ((gnorm2_new - g1g0) / gnorm2).max(0.0)
            }
            (Some(BetaRule::HestenesStiefel), inners) => {
                let (g1g0, dg1, dg0) = match inners {
                    Some((_, g1g0, Some((dg1, dg0)))) => (g1g0, dg1, dg0),
                    _ => {
                        let t = grad_old_t.as_mut().expect("allocated for Hestenes–Stiefel");
                        space.transport(&x_new, &grad_old, t);
                        (
                            space.inner(&x_new, &grad, t),
                            space.inner(&x_new, &dir_t, &grad),
                            space.inner(&x_new, &dir_t, t),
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
        // d ← −g + β T(d).
        space.combine(beta, &mut dir, &dir_t, &grad);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linesearch::SearchStart;
    use crate::{C64, FnProblem, Unitary};

    /// f(X) = −Re tr(Aᴴ X) on U(n), minimized at the polar factor of A.
    fn procrustes(a: CMat) -> impl FnMut(&CMat, Option<&mut CMat>) -> f64 {
        move |x: &CMat, g: Option<&mut CMat>| {
            if let Some(g) = g {
                g.copy_from(&(-&a));
            }
            -(a.adjoint() * x).trace().re
        }
    }

    fn field(r: Result<(), ManifoldError>) -> &'static str {
        match r {
            Err(ManifoldError::Invalid { field, .. }) => field,
            Ok(()) => "none",
            Err(_) => "other",
        }
    }

    /// f(X) = Σᵢ |(X b)ᵢ|⁴ + Re tr(Cᴴ X): many iterations, restarts and backtracking.
    fn quartic(n: usize) -> impl FnMut(&CMat, Option<&mut CMat>) -> f64 {
        let b = CMat::from_fn(n, 1, |i, _| C64::new(1.0 + i as f64, 0.5 - i as f64));
        let c = CMat::from_fn(n, n, |i, j| {
            C64::new((i * j) as f64 * 0.3 - 1.0, i as f64 - j as f64)
        });
        move |x: &CMat, g: Option<&mut CMat>| {
            let y = x * &b;
            if let Some(g) = g {
                let w = y.map(|z| z * (4.0 * z.norm_sqr()));
                g.copy_from(&(w * b.adjoint() + &c));
            }
            y.iter().map(|z| z.norm_sqr().powi(2)).sum::<f64>() + (c.adjoint() * x).trace().re
        }
    }

    struct Trace {
        costs: Vec<f64>,
        restarts: usize,
        cost_evaluations: usize,
        gradient_evaluations: usize,
        stop: StopReason,
    }

    /// The algorithm as documented, on formed tangent vectors and the manifold's own
    /// operations: paper eqs. 65–68 with a restart along −grad whenever the direction is
    /// not a descent one, one retry along −grad when a CG direction's search fails, the
    /// Manopt-style initial step, and the stopping rules of [`Settings`].
    fn reference<M: Manifold, P: Problem>(
        m: &M,
        p: &mut P,
        x0: CMat,
        s: &Settings,
        rule: Option<BetaRule>,
    ) -> Trace {
        let inner = |x: &CMat, a: &CMat, b: &CMat| m.inner(x, a, b);
        let transport = |x: &CMat, xi: &CMat| {
            let mut out = CMat::zeros(xi.nrows(), xi.ncols());
            m.transport_into(x, xi, &mut out);
            out
        };
        let grad_at = |p: &mut P, x: &CMat| {
            let mut e = CMat::zeros(x.nrows(), x.ncols());
            let f = p.cost_and_gradient(x, &mut e);
            let mut g = CMat::zeros(x.nrows(), x.ncols());
            m.egrad_to_rgrad_into(x, &e, &mut g);
            (f, g)
        };
        let first = |norm: f64, prev: Option<(f64, bool)>| match prev {
            Some((len, true)) => 2.0 * len / norm,
            Some((len, false)) => len / norm,
            None => 1.0 / norm,
        };
        let mut x = x0;
        let (mut cost, mut grad) = grad_at(p, &x);
        let mut g2 = inner(&x, &grad, &grad);
        let mut dir = -&grad;
        let (mut restarts, mut evals, mut gevals) = (0, 1, 1);
        let mut prev = None;
        let mut costs = vec![cost];
        let stop = loop {
            if g2.sqrt() <= s.grad_tol {
                break StopReason::GradientTolerance;
            }
            if costs.len() > s.max_iters {
                break StopReason::MaxIterations;
            }
            let mut slope = inner(&x, &grad, &dir);
            if slope >= 0.0 {
                (dir, slope) = (-&grad, -g2);
                restarts += 1;
            }
            let search = |p: &mut P, dir: &CMat, slope: f64, t0: f64| {
                let start = SearchStart {
                    x: &x,
                    direction: dir,
                    cost,
                    slope,
                };
                s.line_search.search(m, p, start, t0)
            };
            let mut norm = inner(&x, &dir, &dir).sqrt();
            let mut ls = search(p, &dir, slope, first(norm, prev));
            evals += ls.evaluations;
            if ls.step == 0.0 && rule.is_some() && slope != -g2 {
                (dir, slope) = (-&grad, -g2);
                restarts += 1;
                norm = g2.sqrt();
                ls = search(p, &dir, slope, first(norm, prev));
                evals += ls.evaluations;
            }
            if ls.step == 0.0 {
                break StopReason::LineSearchFailed;
            }
            prev = Some((ls.step * norm, ls.evaluations == 1));
            let x_new = ls.x;
            let dir_t = transport(&x_new, &dir);
            let (cost_new, grad_new) = grad_at(p, &x_new);
            (evals, gevals) = (evals + 1, gevals + 1);
            let g2_new = inner(&x_new, &grad_new, &grad_new);
            let beta = match rule {
                None => 0.0,
                Some(BetaRule::FletcherReeves) => g2_new / g2,
                Some(BetaRule::PolakRibierePlus) => {
                    let g1g0 = m.inner_transported(&x_new, &grad_new, &grad);
                    ((g2_new - g1g0) / g2).max(0.0)
                }
                Some(BetaRule::HestenesStiefel) => {
                    let g0_t = transport(&x_new, &grad);
                    let y_g = g2_new - inner(&x_new, &grad_new, &g0_t);
                    let y_d = inner(&x_new, &dir_t, &grad_new) - inner(&x_new, &dir_t, &g0_t);
                    if y_d != 0.0 {
                        (y_g / y_d).max(0.0)
                    } else {
                        0.0
                    }
                }
            };
            dir = &dir_t * C64::new(beta, 0.0) - &grad_new;
            let change = (cost - cost_new).abs();
            (x, cost, grad, g2) = (x_new, cost_new, grad_new, g2_new);
            costs.push(cost);
            if s.rel_cost_tol > 0.0 && change <= s.rel_cost_tol * cost.abs().max(1.0) {
                break StopReason::CostStagnation;
            }
        };
        Trace {
            costs,
            restarts,
            cost_evaluations: evals,
            gradient_evaluations: gevals,
            stop,
        }
    }

    /// The solver against the reference on formed vectors: the same cost after every
    /// iteration (1e-12 relative: the two differ only in the order of a few floating-point
    /// operations), the same restarts, evaluations and stop, for every rule and for
    /// steepest descent, stopped by each criterion.
    #[test]
    fn the_solver_follows_the_documented_algorithm_step_by_step() {
        let n = 5;
        let m = Unitary::new(n);
        let x0 = m.nearest_point(&CMat::from_fn(n, n, |i, j| {
            C64::new(
                ((3 * i + 7 * j) % 5) as f64 - 2.0,
                (i as f64 - j as f64) * 0.7,
            )
        }));
        let runs = [
            Settings::default()
                .max_iters(60)
                .rel_cost_tol(0.0)
                .grad_tol(0.0),
            Settings::default().grad_tol(1e-3),
            Settings::default().rel_cost_tol(1e-6),
            // Inexact searches: CG directions that are not descent ones, restarts.
            Settings::default()
                .max_iters(60)
                .rel_cost_tol(0.0)
                .grad_tol(0.0)
                .line_search(Armijo {
                    refine: false,
                    contraction: 0.9,
                    ..Armijo::default()
                }),
            // To the rounding floor, where the searches fail (and CG retries along −grad).
            Settings::default()
                .max_iters(5000)
                .rel_cost_tol(0.0)
                .grad_tol(0.0),
        ];
        let rules = [
            Some(BetaRule::PolakRibierePlus),
            Some(BetaRule::FletcherReeves),
            Some(BetaRule::HestenesStiefel),
            None,
        ];
        let mut restarted = 0;
        for settings in &runs {
            for rule in rules {
                let mut p = FnProblem::new(quartic(n));
                let want = reference(&m, &mut p, x0.clone(), settings, rule);
                let got = match rule {
                    Some(beta) => {
                        ConjugateGradient::new(settings.clone(), beta).solve(&m, &mut p, x0.clone())
                    }
                    None => SteepestDescent::new(settings.clone()).solve(&m, &mut p, x0.clone()),
                }
                .unwrap();
                let what = format!("{rule:?}, {:?}", got.stop_reason);
                assert_eq!(got.stop_reason, want.stop, "{what}");
                assert_eq!(got.cost_history.len(), want.costs.len(), "{what}");
                assert_eq!(got.iterations + 1, want.costs.len(), "{what}");
                for (k, (a, b)) in got.cost_history.iter().zip(&want.costs).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                        "{what}: iteration {k}: {a} vs {b}"
                    );
                }
                assert_eq!(got.restarts, want.restarts, "{what}");
                assert_eq!(got.cost_evaluations, want.cost_evaluations, "{what}");
                assert_eq!(
                    got.gradient_evaluations, want.gradient_evaluations,
                    "{what}"
                );
                restarted += want.restarts;
            }
        }
        // The runs exercise the restart rules, not only plain CG steps.
        assert!(restarted > 0);
    }

    /// A cost that turns non-finite at the first accepted point (through its value, or
    /// only through its gradient) is an error naming iteration 1.
    #[test]
    fn a_non_finite_gradient_evaluation_names_its_iteration() {
        let n = 3;
        let m = Unitary::new(n);
        for value in [true, false] {
            let mut f = quartic(n);
            let mut calls = 0;
            let mut q = FnProblem::new(|x: &CMat, g: Option<&mut CMat>| match g {
                Some(g) => {
                    let c = f(x, Some(&mut *g));
                    calls += 1;
                    match (calls, value) {
                        (2, true) => f64::NAN,
                        (2, false) => {
                            g[(0, 0)] = C64::new(f64::INFINITY, 0.0);
                            c
                        }
                        _ => c,
                    }
                }
                None => f(x, None),
            });
            let e = ConjugateGradient::default()
                .solve(&m, &mut q, CMat::identity(n, n))
                .unwrap_err();
            assert!(
                matches!(e, ManifoldError::NonFinite { iteration: 1 }),
                "value {value}: {e}"
            );
        }
    }

    #[test]
    fn the_initial_step_reuses_the_last_step_length() {
        // First iteration: one unit of tangent norm.
        assert_eq!(initial_step(4.0, None), 0.25);
        // The last accepted length, doubled when its first trial was accepted.
        assert_eq!(initial_step(4.0, Some((2.0, false))), 0.5);
        assert_eq!(initial_step(4.0, Some((2.0, true))), 1.0);
        // A length that is no length (zero, negative, infinite, NaN) is not reused.
        for len in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert_eq!(initial_step(4.0, Some((len, true))), 0.25, "len = {len}");
        }
        // A direction without a norm: step 1, whatever came before.
        for norm in [0.0, -1.0, f64::NAN] {
            assert_eq!(initial_step(norm, Some((2.0, true))), 1.0, "norm = {norm}");
            assert_eq!(initial_step(norm, None), 1.0, "norm = {norm}");
        }
    }

    #[test]
    fn settings_are_validated_at_their_boundaries() {
        let s = Settings::default;
        assert_eq!(field(s().validate()), "none");
        assert_eq!(field(s().grad_tol(0.0).validate()), "none");
        assert_eq!(field(s().grad_tol(f64::NAN).validate()), "grad_tol");
        assert_eq!(field(s().rel_cost_tol(0.0).validate()), "none");
        assert_eq!(field(s().rel_cost_tol(-1e-300).validate()), "rel_cost_tol");
        assert_eq!(field(s().rel_cost_tol(f64::NAN).validate()), "rel_cost_tol");
        let ls = |c1: f64, contraction: f64| {
            s().line_search(Armijo {
                c1,
                contraction,
                ..Armijo::default()
            })
            .validate()
        };
        assert_eq!(field(ls(0.5, 0.5)), "none");
        for bad in [0.0, 1.0, -0.1, 1.1, f64::NAN] {
            assert_eq!(field(ls(bad, 0.5)), "line_search.c1", "c1 = {bad}");
            assert_eq!(
                field(ls(0.5, bad)),
                "line_search.contraction",
                "contraction = {bad}"
            );
        }
    }

    #[test]
    fn the_beta_rule_is_kept_by_every_constructor() {
        for rule in [
            BetaRule::PolakRibierePlus,
            BetaRule::FletcherReeves,
            BetaRule::HestenesStiefel,
        ] {
            assert_eq!(ConjugateGradient::with_beta(rule).beta, rule);
            assert_eq!(ConjugateGradient::default().beta(rule).beta, rule);
            assert_eq!(ConjugateGradient::new(Settings::default(), rule).beta, rule);
        }
    }

    #[test]
    fn the_start_tolerance_grows_with_the_size() {
        let n = 4;
        let m = Unitary::new(n);
        let mut p = FnProblem::new(procrustes(CMat::identity(n, n)));
        let off = CMat::identity(n, n) * C64::new(1.0 + 1e-6, 0.0);
        match ConjugateGradient::default().solve(&m, &mut p, off) {
            Err(ManifoldError::NotOnManifold { tolerance, .. }) => {
                assert_eq!(tolerance, 1e-8 * (1.0 + n as f64));
            }
            other => panic!("expected NotOnManifold, got {other:?}"),
        }
    }

    #[test]
    fn the_time_limit_stops_only_when_reached() {
        let n = 4;
        let m = Unitary::new(n);
        let a = CMat::from_fn(n, n, |i, j| C64::new((i + 2 * j) as f64, 1.0 - j as f64));
        let mut p = FnProblem::new(procrustes(a));
        let x0 = CMat::identity(n, n);
        let roomy = Settings::default().max_time(Duration::from_secs(3600));
        let r = ConjugateGradient::default()
            .settings(roomy)
            .solve(&m, &mut p, x0.clone())
            .unwrap();
        assert_ne!(r.stop_reason, StopReason::MaxTime);
        assert!(r.iterations > 0);
        let none = Settings::default().max_time(Duration::ZERO);
        let r = ConjugateGradient::default()
            .settings(none)
            .solve(&m, &mut p, x0)
            .unwrap();
        assert_eq!((r.stop_reason, r.iterations), (StopReason::MaxTime, 0));
    }
}
