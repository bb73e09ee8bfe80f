//! Armijo backtracking along a retraction curve.

use crate::CMat;
use crate::manifold::{Manifold, RetractionCurve};
use crate::problem::Problem;

/// Armijo backtracking: accept t when f(R_x(t d)) ≤ f(x) + c₁ t ⟨grad f, d⟩.
///
/// Failed trials shrink t to the minimizer of the quadratic through f(x), the slope and
/// the failed value, clamped to [0.1, `contraction`]·t (plain halving when the model is
/// not convex). After acceptance, if that quadratic model puts its minimizer elsewhere
/// (beyond ±10 %), one more evaluation there is kept when it is lower: a nearly exact
/// line search for one extra cost evaluation, which conjugate gradient needs to stay a
/// descent method. It never returns a point with a higher cost.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Armijo {
    /// Sufficient-decrease constant c₁ ∈ (0, 1). Default 1e-4.
    pub c1: f64,
    /// Step contraction factor ∈ (0, 1). Default 0.5.
    pub contraction: f64,
    /// Maximum trial steps per search. Default 30.
    pub max_trials: usize,
    /// Refine an accepted step by quadratic interpolation (one extra evaluation at most).
    /// Default true.
    pub refine: bool,
}

impl Default for Armijo {
    fn default() -> Self {
        Armijo {
            c1: 1e-4,
            contraction: 0.5,
            max_trials: 30,
            refine: true,
        }
    }
}

/// Where a line search starts: the point, the direction, f at the point and the slope
/// ⟨grad f(x), d⟩ (negative for a descent direction).
#[derive(Clone, Copy, Debug)]
pub struct SearchStart<'a> {
    /// The point x.
    pub x: &'a CMat,
    /// The tangent direction d.
    pub direction: &'a CMat,
    /// f(x).
    pub cost: f64,
    /// ⟨grad f(x), d⟩.
    pub slope: f64,
}

/// The result of one line search.
#[derive(Clone, Debug)]
pub struct LineSearchOutcome {
    /// Accepted step (0 if none was found).
    pub step: f64,
    /// New point (the old one if `step == 0`).
    pub x: CMat,
    /// Cost at `x`.
    pub cost: f64,
    /// Cost evaluations used.
    pub evaluations: usize,
    /// x·B at the new point (B the problem's [`ProductForm::right_factor`](crate::ProductForm::right_factor)) where the search
    /// evaluated its trials through that product, for the gradient to start from
    /// ([`ProductForm::cost_and_gradient_factor_from_product`](crate::ProductForm)); `None`
    /// otherwise.
    pub product: Option<CMat>,
}

impl Armijo {
    /// Searches along R_x(t d) from the trial step `t0`. A direction that is not a
    /// descent direction (slope ≥ 0) returns step 0 and the starting point.
    pub fn search<M: Manifold + ?Sized, P: Problem + ?Sized>(
        &self,
        manifold: &M,
        problem: &mut P,
        start: SearchStart<'_>,
        t0: f64,
    ) -> LineSearchOutcome {
        if start.slope < 0.0 && t0.is_finite() && t0 > 0.0 {
            let curve = manifold.curve(start.x, start.direction);
            return self.search_curve(curve, problem, start, t0);
        }
        no_step(start)
    }

    /// [`Armijo::search`] along a curve the caller built for `start`'s point and
    /// direction (the CG solver builds it from the direction's factors where the
    /// manifold can).
    pub(crate) fn search_curve<P: Problem + ?Sized>(
        &self,
        mut curve: Box<dyn RetractionCurve + '_>,
        problem: &mut P,
        start: SearchStart<'_>,
        t0: f64,
    ) -> LineSearchOutcome {
        let SearchStart {
            cost: f0, slope, ..
        } = start;
        let mut t = t0;
        let mut evaluations = 0;
        if slope < 0.0 && t0.is_finite() && t0 > 0.0 {
            let factored = problem
                .product_form()
                .map(|f| f.right_factor().clone())
                .is_some_and(|b| curve.prepare_product(&b));
            let curve = &*curve;
            // The best strict decrease seen, in case Armijo is never met (at the roundoff
            // floor the sufficient-decrease test can fail for tiny steps).
            let mut best: Option<(f64, Trial, f64)> = None;
            for _ in 0..self.max_trials {
                let (fy, y) = trial(curve, factored, problem, t);
                evaluations += 1;
                let curvature = fy - f0 - slope * t; // model: f0 + slope t + curvature (t/t)²
                let t_model = (curvature > 0.0).then(|| -slope * t * t / (2.0 * curvature));
                if fy.is_finite() && fy <= f0 + self.c1 * t * slope {
                    let mut chosen = (fy, y, t);
                    if let Some(tq) = t_model.filter(|tq| self.refine && (tq / t - 1.0).abs() > 0.1)
                    {
                        let tq = tq.clamp(0.1 * t, 4.0 * t);
                        let (fq, yq) = trial(curve, factored, problem, tq);
                        evaluations += 1;
                        if fq.is_finite() && fq < chosen.0 {
                            chosen = (fq, yq, tq);
                        }
                    }
                    let (cost, y, step) = chosen;
                    return accepted(curve, step, cost, y, evaluations);
                }
                if fy.is_finite() && fy < f0 && best.as_ref().is_none_or(|b| fy < b.0) {
                    best = Some((fy, y, t));
                }
                t = match t_model {
                    Some(tq) if fy.is_finite() => tq.clamp(0.1 * t, self.contraction * t),
                    _ => t * self.contraction,
                };
            }
            if let Some((cost, y, step)) = best {
                return accepted(curve, step, cost, y, evaluations);
            }
        }
        LineSearchOutcome {
            evaluations,
            ..no_step(start)
        }
    }
}

/// The outcome of a search that found no step: the starting point.
fn no_step(start: SearchStart<'_>) -> LineSearchOutcome {
    LineSearchOutcome {
        step: 0.0,
        x: start.x.clone(),
        cost: start.cost,
        evaluations: 0,
        product: None,
    }
}

/// f at step t of the curve, and the point when it had to be formed: through the
/// problem's right factor ([`ProductForm::right_factor`](crate::ProductForm::right_factor)) when both the curve and the problem
/// support it, so a trial that is not accepted never forms an n × n point.
/// What a trial evaluated: the point on the curve, or only its product x·B.
enum Trial {
    Point(CMat),
    Product(CMat),
}

fn trial<P: Problem + ?Sized>(
    curve: &dyn RetractionCurve,
    factored: bool,
    problem: &mut P,
    t: f64,
) -> (f64, Trial) {
    if factored {
        if let Some(xb) = curve.product_at(t) {
            if let Some(form) = problem.product_form() {
                return (form.cost_of_product(&xb), Trial::Product(xb));
            }
        }
    }
    let y = curve.at(t);
    (problem.cost(&y), Trial::Point(y))
}

/// The outcome of an accepted trial: its point (formed now if the trial had only the
/// product) and product.
fn accepted(
    curve: &dyn RetractionCurve,
    step: f64,
    cost: f64,
    trial: Trial,
    evaluations: usize,
) -> LineSearchOutcome {
    let (x, product) = match trial {
        Trial::Point(y) => (y, None),
        Trial::Product(xb) => (curve.at(step), Some(xb)),
    };
    LineSearchOutcome {
        step,
        x,
        cost,
        evaluations,
        product,
    }
}

#[cfg(test)]
mod tests {
    //! Known traces of the search on the line x(t) = t (a 1 × 1 "manifold"), where every
    //! trial step follows from the rules in closed form.
    use super::*;
    use crate::C64;
    use crate::problem::FnProblem;

    struct Line;

    impl RetractionCurve for Line {
        fn at(&self, t: f64) -> CMat {
            CMat::from_element(1, 1, C64::new(t, 0.0))
        }
    }

    /// The search from t = 0 along +1 with f(0) = `f0` and slope `slope`, f given on the
    /// line; the steps it tried, in order, and its outcome.
    fn run(
        armijo: &Armijo,
        f0: f64,
        slope: f64,
        t0: f64,
        f: impl Fn(f64) -> f64,
    ) -> (Vec<f64>, LineSearchOutcome) {
        let mut tried = Vec::new();
        let mut problem = FnProblem::new(|x: &CMat, _: Option<&mut CMat>| {
            tried.push(x[(0, 0)].re);
            f(x[(0, 0)].re)
        });
        let (x, d) = (Line.at(0.0), Line.at(1.0));
        let start = SearchStart {
            x: &x,
            direction: &d,
            cost: f0,
            slope,
        };
        let out = armijo.search_curve(Box::new(Line), &mut problem, start, t0);
        (tried, out)
    }

    /// (t − 1)² up to `limit`, `beyond` past it.
    fn bowl_until(limit: f64, beyond: f64) -> impl Fn(f64) -> f64 {
        move |t| {
            if t > limit {
                beyond
            } else {
                (t - 1.0) * (t - 1.0)
            }
        }
    }

    /// The default search without refinement.
    fn plain() -> Armijo {
        Armijo {
            refine: false,
            ..Armijo::default()
        }
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1e-300))
    }

    #[test]
    fn a_failed_trial_moves_to_the_quadratic_models_minimizer() {
        // f = (t − 1)², from t₀ = 4: f = 9 fails; the quadratic through f(0) = 1, slope −2
        // and f(4) = 9 is f itself, minimized at 1 (inside [0.4, 2]), where f = 0 passes
        // and the model agrees (no refinement).
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 4.0, |t| {
            (t - 1.0) * (t - 1.0)
        });
        assert!(close(&tried, &[4.0, 1.0]), "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (1.0, 0.0, 2));
        assert_eq!(out.x[(0, 0)].re, 1.0);
        // The model's minimizer is clamped to [0.1 t, contraction t]: f = (t − 0.01)²
        // from t₀ = 1 tries 1, then 0.1 (not 0.01), then 0.01.
        let f = |t: f64| (t - 0.01) * (t - 0.01);
        let (tried, out) = run(&Armijo::default(), 1e-4, -0.02, 1.0, f);
        assert!(close(&tried, &[1.0, 0.1, 0.01]), "{tried:?}");
        assert!((out.step - 0.01).abs() <= 1e-15 && out.evaluations == 3);
        // And from above by the contraction: f = (t − 3)² / 9 from t₀ = 4 with c₁ = 0.9
        // (so f = 1/9 fails) and contraction 0.6: the model's minimizer 3 is clamped to
        // 2.4.
        let armijo = Armijo {
            c1: 0.9,
            contraction: 0.6,
            ..plain()
        };
        let (tried, _) = run(&armijo, 1.0, -2.0 / 3.0, 4.0, |t| {
            (t - 3.0) * (t - 3.0) / 9.0
        });
        assert!(close(&tried[..2], &[4.0, 2.4]), "{tried:?}");
    }

    #[test]
    fn an_accepted_step_is_refined_where_the_model_points_elsewhere() {
        let f = |t: f64| (t - 1.0) * (t - 1.0);
        // t₀ = 0.25 passes; the model's minimizer 1 is 4 t₀ away and lower: taken.
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 0.25, f);
        assert!(close(&tried, &[0.25, 1.0]), "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (1.0, 0.0, 2));
        // t₀ = 0.1: the minimizer 1 is clamped to 4 t₀ = 0.4.
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 0.1, f);
        assert!(close(&tried, &[0.1, 0.4]), "{tried:?}");
        assert!((out.step - 0.4).abs() <= 1e-15 && (out.cost - 0.36).abs() <= 1e-15);
        // t₀ = 0.95: the minimizer is within 10 % of the step, no extra evaluation.
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 0.95, f);
        assert!(close(&tried, &[0.95]) && out.step == 0.95, "{tried:?}");
        // Without refinement, the first passing step stands.
        let (tried, out) = run(&plain(), 1.0, -2.0, 0.25, f);
        assert!(close(&tried, &[0.25]) && out.step == 0.25 && out.evaluations == 1);
        // A refined trial that is higher is dropped: f = (t − 1)² up to 0.5, then 10.
        let kinked = bowl_until(0.5, 10.0);
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 0.25, kinked);
        assert!(close(&tried, &[0.25, 1.0]), "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (0.25, 0.5625, 2));
    }

    #[test]
    fn a_non_finite_trial_halves_the_step() {
        // f is NaN beyond 1: 3 and 1.5 fail, 0.75 passes, the model through f(0.75)
        // points at 1 (a third away), where f = 0.
        let f = bowl_until(1.0, f64::NAN);
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 3.0, f);
        assert!(close(&tried, &[3.0, 1.5, 0.75, 1.0]), "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (1.0, 0.0, 4));
        // So does an infinite one (whose model would put the minimizer at 0).
        let inf = bowl_until(1.0, f64::INFINITY);
        let (tried, _) = run(&Armijo::default(), 1.0, -2.0, 3.0, inf);
        assert!(close(&tried, &[3.0, 1.5, 0.75, 1.0]), "{tried:?}");
        // A refined trial that is not finite is dropped.
        for beyond in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let g = bowl_until(0.5, beyond);
            let (_, out) = run(&Armijo::default(), 1.0, -2.0, 0.25, g);
            assert_eq!((out.step, out.evaluations), (0.25, 2), "{beyond}");
        }
    }

    #[test]
    fn a_linear_model_is_not_refined() {
        // f = 1 − 2t is its own linear model (zero curvature, exactly): no minimizer to
        // refine towards, the first passing step stands.
        let (tried, out) = run(&Armijo::default(), 1.0, -2.0, 0.25, |t| 1.0 - 2.0 * t);
        assert!(close(&tried, &[0.25]), "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (0.25, 0.5, 1));
    }

    #[test]
    fn the_sufficient_decrease_test_is_inclusive() {
        // f on the Armijo line at t₀ exactly (the same float operations): accepted.
        let line = |t: f64| 1.0 + 1e-4 * t * -2.0;
        let (tried, out) = run(&plain(), 1.0, -2.0, 0.5, line);
        assert!(close(&tried, &[0.5]) && out.step == 0.5, "{tried:?}");
    }

    #[test]
    fn without_sufficient_decrease_the_best_strict_decrease_is_kept() {
        // f = 1 − 10⁻¹² t never meets Armijo (c₁ |slope| t = 10⁻⁴ t); of the three
        // trials (1, then the model's 0.5, then 0.25) the first is lowest.
        let armijo = Armijo {
            max_trials: 3,
            ..Armijo::default()
        };
        let (tried, out) = run(&armijo, 1.0, -1.0, 1.0, |t| 1.0 - 1e-12 * t);
        assert_eq!(tried.len(), 3, "{tried:?}");
        assert_eq!((out.step, out.cost, out.evaluations), (1.0, 1.0 - 1e-12, 3));
        // Increasing from the start of the line: no step, the start kept, every trial
        // counted. A trial as high as f(0) is no decrease either.
        let (tried, out) = run(&armijo, 1.0, -1.0, 1.0, |t| 1.0 + t);
        assert_eq!(tried.len(), 3);
        assert_eq!((out.step, out.cost, out.evaluations), (0.0, 1.0, 3));
        assert_eq!(out.x[(0, 0)].re, 0.0);
        let (_, out) = run(&armijo, 1.0, -1.0, 1.0, |_| 1.0);
        assert_eq!((out.step, out.evaluations), (0.0, 3));
        // Of equal decreases the first (longest) step is kept.
        let (_, out) = run(&armijo, 1.0, -1.0, 1.0, |_| 1.0 - 1e-12);
        assert_eq!((out.step, out.cost), (1.0, 1.0 - 1e-12));
        // A lower trial after a higher one replaces it; a higher one after does not.
        let dip = |t: f64| {
            if (t - 0.25).abs() < 1e-9 {
                1.0 - 1e-11
            } else {
                1.0 - 1e-12 * t
            }
        };
        let (_, out) = run(&armijo, 1.0, -1.0, 1.0, dip);
        assert_eq!((out.step, out.cost), (0.25, 1.0 - 1e-11));
    }

    #[test]
    fn no_search_along_an_ascent_direction_or_from_a_bad_step() {
        let f = |t: f64| (t - 1.0) * (t - 1.0);
        for (slope, t0) in [
            (0.0, 1.0),
            (2.0, 1.0),
            (-2.0, 0.0),
            (-2.0, -1.0),
            (-2.0, f64::INFINITY),
            (-2.0, f64::NAN),
        ] {
            let (tried, out) = run(&Armijo::default(), 1.0, slope, t0, f);
            assert!(tried.is_empty(), "slope {slope}, t0 {t0}");
            assert_eq!((out.step, out.cost, out.evaluations), (0.0, 1.0, 0));
            assert!(out.product.is_none());
        }
    }
}
