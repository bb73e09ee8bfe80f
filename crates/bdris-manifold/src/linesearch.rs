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
