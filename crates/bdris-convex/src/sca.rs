//! Successive convex approximation: Taylor bounds of log2 and a generic loop.

use crate::CMat;
use crate::affine::Affine;
use crate::error::ConvexError;

/// First-order Taylor expansion of log2(u) at u₀ > 0:
/// log2(u) ≤ log2(u₀) + (u − u₀) / (u₀ ln 2), an upper bound since log2 is concave.
/// Subtracting it from a concave term gives the convex restriction used in the paper's
/// Δ₁, Δ₂ (eqs. 27, 30, 41, 49), with the linearization taken of log2 of the *whole*
/// interference-plus-noise sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Log2Taylor {
    /// u₀.
    pub at: f64,
    /// log2(u₀).
    pub value: f64,
    /// d log2(u)/du at u₀ = 1 / (u₀ ln 2).
    pub slope: f64,
}

impl Log2Taylor {
    /// The expansion at u₀; an error unless u₀ is finite and > 0.
    pub fn at(u0: f64) -> Result<Self, ConvexError> {
        if !(u0.is_finite() && u0 > 0.0) {
            return Err(ConvexError::InvalidInput {
                field: "u0",
                reason: format!("log2 is expanded at a finite positive point, got {u0}"),
            });
        }
        Ok(Log2Taylor {
            at: u0,
            value: u0.log2(),
            slope: 1.0 / (u0 * std::f64::consts::LN_2),
        })
    }

    /// The affine upper bound log2(u₀) + slope · (u − u₀) for an affine u.
    pub fn bound(&self, u: &Affine) -> Affine {
        u.clone() * self.slope + Affine::constant(self.value - self.slope * self.at)
    }

    /// Its value at a given u.
    pub fn eval(&self, u: f64) -> f64 {
        self.value + self.slope * (u - self.at)
    }

    /// The gradient of log2(Re tr(A X) + c) with respect to X at the expansion point, as a
    /// Hermitian matrix in the convention Df(X)(Ξ) = Re tr(Gᴴ Ξ): G = herm(A)ᴴ · slope.
    pub fn gradient(&self, a: &CMat) -> CMat {
        (a + a.adjoint()).adjoint() * crate::C64::new(0.5 * self.slope, 0.0)
    }
}

/// SCA stopping rules.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ScaSettings {
    /// Maximum convexified solves. Default 30.
    pub max_iters: usize,
    /// Stop when the objective improves by less than this · max(1, |objective|).
    /// Default 1e-4.
    pub rel_tol: f64,
}

impl Default for ScaSettings {
    fn default() -> Self {
        ScaSettings {
            max_iters: 30,
            rel_tol: 1e-4,
        }
    }
}

/// The result of [`sca_loop`].
#[derive(Clone, Debug)]
pub struct ScaReport<S> {
    /// The last accepted state.
    pub state: S,
    /// Objective after each solve.
    pub history: Vec<f64>,
    /// Number of solves.
    pub iterations: usize,
    /// True if it stopped on the tolerance rather than the iteration limit.
    pub converged: bool,
}

/// Runs SCA: `step(state, k)` builds and solves the problem convexified at `state` and
/// returns the new state with its objective. It stops when the objective improves by
/// less than the tolerance, or after `max_iters` solves. An error from `step` at the first
/// iteration is returned; a later one ends the loop with the last good state (the previous
/// convexification was solved, so its point is valid).
///
/// # Examples
/// Maximize log2(2 + x) − log2(1 + x) over 0 ≤ x ≤ 4, a difference of concave terms: the
/// subtracted one is replaced by its tangent at the current point (an upper bound), so
/// every convexified optimum is feasible and no worse; SCA climbs to x = 0, value 1.
/// ```
/// use bdris_convex::{Affine, ConvexError, Log2Taylor, Model, ScaSettings, SolverSettings, sca_loop};
///
/// let report = sca_loop(&ScaSettings::default(), 4.0_f64, |&x0, _| {
///     let mut m = Model::new();
///     let (t, x) = (m.scalar(), m.scalar());
///     m.constrain_ge(x, 0.0)?;
///     m.constrain_le(x, 4.0)?;
///     m.constrain_log2(t, Affine::from(x) + 2.0)?; // t ≤ log2(2 + x)
///     let tangent = Log2Taylor::at(1.0 + x0)?.bound(&(Affine::from(x) + 1.0));
///     m.maximize(Affine::from(t) - tangent)?;
///     let sol = m.solve(&SolverSettings::default())?;
///     Ok::<_, ConvexError>((sol.value(x), sol.objective))
/// })
/// .unwrap();
/// assert!(report.state < 1e-6, "x = {}", report.state);
/// assert!((report.history.last().unwrap() - 1.0).abs() < 1e-6);
/// // Each solve is no worse than the last (up to the solver's tolerance).
/// assert!(report.history.windows(2).all(|w| w[1] >= w[0] - 1e-7));
/// ```
pub fn sca_loop<S, E, F>(settings: &ScaSettings, init: S, step: F) -> Result<ScaReport<S>, E>
where
    F: FnMut(&S, usize) -> Result<(S, f64), E>,
{
    sca_loop_from(settings, init, None, step)
}

/// [`sca_loop`] from a state whose objective is known: with `init_objective` the loop
/// can stop after the first solve, when it improves on the start by less than the
/// tolerance, instead of needing two solves to see convergence. The value must be the
/// convexified problem's objective at `init` (for a Taylor-based restriction, the true
/// objective there, where the bounds are tight).
///
/// ```
/// use bdris_convex::{ScaSettings, sca_loop, sca_loop_from};
///
/// // A "solve" that cannot improve on its start: one solve with the start's value known,
/// // two without.
/// let step = |&x: &f64, _| Ok::<_, ()>((x, 1.0));
/// let s = ScaSettings::default();
/// assert_eq!(sca_loop_from(&s, 0.0, Some(1.0), step).unwrap().iterations, 1);
/// assert_eq!(sca_loop(&s, 0.0, step).unwrap().iterations, 2);
/// ```
pub fn sca_loop_from<S, E, F>(
    settings: &ScaSettings,
    init: S,
    init_objective: Option<f64>,
    mut step: F,
) -> Result<ScaReport<S>, E>
where
    F: FnMut(&S, usize) -> Result<(S, f64), E>,
{
    let mut state = init;
    let mut history: Vec<f64> = Vec::new();
    let mut last = init_objective.filter(|v| v.is_finite());
    let mut converged = false;
    for k in 0..settings.max_iters {
        let (next, obj) = match step(&state, k) {
            Ok(r) => r,
            Err(e) if k == 0 => return Err(e),
            Err(_) => break,
        };
        state = next;
        let done =
            last.is_some_and(|prev| (obj - prev).abs() <= settings.rel_tol * obj.abs().max(1.0));
        history.push(obj);
        last = Some(obj);
        if done {
            converged = true;
            break;
        }
    }
    Ok(ScaReport {
        iterations: history.len(),
        state,
        history,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Model;
    use std::f64::consts::LN_2;

    /// The bound of an affine u is log2(u₀) + (u − u₀)/(u₀ ln 2), evaluated at several
    /// points of u = 2x + 3 against that formula (1e-14): tight at u₀ and above log2
    /// elsewhere (concavity), and the same as `eval` of the value.
    #[test]
    fn the_bound_is_the_tangent_of_log2() {
        let mut m = Model::new();
        let x = m.scalar();
        let u = Affine::term(x, 2.0) + 3.0;
        let taylor = Log2Taylor::at(5.0).unwrap();
        assert_eq!(taylor.value, 5f64.log2());
        for xv in [0.0, 1.0, 4.5, 100.0] {
            let uv = 2.0 * xv + 3.0;
            let want = 5f64.log2() + (uv - 5.0) / (5.0 * LN_2);
            // Every variable at xv: the bound reads only x's.
            let got = taylor.bound(&u).eval(&[xv; 4]);
            assert!((got - want).abs() <= 1e-14, "x = {xv}: {got} vs {want}");
            assert!((taylor.eval(uv) - want).abs() <= 1e-14);
            assert!(got >= uv.log2() - 1e-15);
        }
        assert!((taylor.bound(&u).eval(&[1.0; 4]) - 5f64.log2()).abs() <= 1e-15);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Log2Taylor::at(bad).is_err(), "u0 = {bad}");
        }
    }

    /// The stopping rule is relative above |objective| = 1: a change of 0.005 at 100 is
    /// within 1e-4 · 100 (stop after the second solve), the same change at 0.5 is not
    /// within 1e-4 · 1 (the loop runs to its limit).
    #[test]
    fn the_tolerance_scales_with_the_objective_above_one() {
        let settings = ScaSettings {
            max_iters: 5,
            ..ScaSettings::default()
        };
        for (base, iterations, converged) in [(100.0, 2, true), (0.5, 5, false)] {
            let report = sca_loop(&settings, 0usize, |&k, _| {
                Ok::<_, ()>((k + 1, base + 0.005 * (k as f64 + 1.0)))
            })
            .unwrap();
            assert_eq!(report.iterations, iterations, "objective ~{base}");
            assert_eq!(report.converged, converged, "objective ~{base}");
            assert_eq!(report.state, iterations);
        }
    }
}
