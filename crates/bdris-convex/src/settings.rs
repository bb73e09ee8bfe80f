//! The solver's settings: a subset of Clarabel's, with its defaults unless stated.

use std::time::Duration;

/// Solver settings (a subset of Clarabel's, with its defaults unless stated).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct SolverSettings {
    /// Maximum interior-point iterations. Default 200.
    pub max_iter: u32,
    /// Absolute duality-gap tolerance. Default 1e-8.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance. Default 1e-8.
    pub tol_gap_rel: f64,
    /// Feasibility tolerance. Default 1e-8.
    pub tol_feas: f64,
    /// Time limit. Default none.
    pub time_limit: Option<Duration>,
    /// Clarabel's own progress output. Default off (quiet); note that Clarabel's verbose
    /// printing panics on a closed pipe.
    pub verbose: bool,
    /// Accept Clarabel's `AlmostSolved` (reduced accuracy) as a solution, flagged in
    /// [`Solution::status`](crate::Solution::status). Default true.
    pub accept_almost_solved: bool,
    /// Clarabel's chordal decomposition of sparse PSD constraints. Default true
    /// (Clarabel's). Models whose PSD blocks are dense gain nothing from it but its
    /// analysis on every setup, and a decomposed problem cannot be updated in place by a
    /// [`Resolver`](crate::Resolver).
    pub chordal_decomposition: bool,
    /// Clarabel's iterative refinement of every KKT solve (up to 10 refinement steps to a
    /// 1e-13 relative residual). Default true (Clarabel's). Off, each interior-point
    /// iteration is cheaper and the solve less accurate in its last digits: worth it where
    /// the solution is only a candidate that is judged afterwards (an SCA step).
    pub iterative_refinement: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            max_iter: 200,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            time_limit: None,
            verbose: false,
            accept_almost_solved: true,
            chordal_decomposition: true,
            iterative_refinement: true,
        }
    }
}
