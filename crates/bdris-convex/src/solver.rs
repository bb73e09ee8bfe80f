//! Solving a model with Clarabel, once or as a sequence of models of one structure.

use crate::error::ConvexError;
use crate::model::{Assembled, Model};
use crate::settings::SolverSettings;
use crate::solution::{Solution, Status};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::time::{Duration, Instant};

/// Solves a sequence of models that share their structure — the same variables, the same
/// cones and the same nonzero pattern, only coefficients and constants changing, as in the
/// iterations of an SCA loop — keeping Clarabel's setup (equilibration, KKT ordering and
/// symbolic factorization) from the first and overwriting its data in place for the next
/// (Clarabel's data updating). A model of another structure, or one Clarabel cannot update
/// (its presolve or chordal decomposition changed the problem), gets a fresh setup, so
/// [`Resolver::solve`] is always correct; [`Resolver::setups`] tells how often that
/// happened.
///
/// Each solve starts the interior-point method afresh (Clarabel has no warm start); the
/// saving is the setup. The equilibration of the first model is kept for the later ones,
/// so results can differ from a fresh solve in the last digits, reproducibly, and so can
/// the iteration count: near tight (1e-8) gaps a re-solve sometimes needs a few more
/// iterations (docs/benchmarks.md). With a time limit set, every solve sets up afresh.
///
/// ```
/// use bdris_convex::{Affine, Model, Resolver, SolverSettings};
///
/// // max t s.t. t ≤ log(x), x ≤ c for c = 1, 2, 3: one setup, three solves.
/// let mut r = Resolver::new(SolverSettings::default());
/// for c in [1.0, 2.0, 3.0] {
///     let mut m = Model::new();
///     let (t, x) = (m.scalar(), m.scalar());
///     m.constrain_log(t, x).unwrap();
///     m.constrain_le(x, c).unwrap();
///     m.maximize(t).unwrap();
///     let sol = r.solve(&m).unwrap();
///     assert!((sol.value(t) - f64::ln(c)).abs() < 1e-6);
/// }
/// assert_eq!((r.setups(), r.solves()), (1, 3));
/// ```
pub struct Resolver {
    settings: SolverSettings,
    kept: Option<Kept>,
    setups: usize,
    solves: usize,
}

/// A set-up Clarabel solver and the structure it was set up for.
struct Kept {
    solver: DefaultSolver<f64>,
    a_shape: (usize, usize),
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Kept {
    fn fits(&self, a: &CscMatrix<f64>, cones: &[SupportedConeT<f64>]) -> bool {
        self.a_shape == (a.m, a.n)
            && self.colptr == a.colptr
            && self.rowval == a.rowval
            && self.cones == cones
            && self.solver.is_data_update_allowed()
    }
}

impl std::fmt::Debug for Resolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Resolver")
            .field("settings", &self.settings)
            .field("setups", &self.setups)
            .field("solves", &self.solves)
            .finish_non_exhaustive()
    }
}

impl Resolver {
    /// A resolver with these settings; nothing is set up until the first solve.
    pub fn new(settings: SolverSettings) -> Self {
        Resolver {
            settings,
            kept: None,
            setups: 0,
            solves: 0,
        }
    }

    /// Solves `model`, reusing the previous setup when the structure is the same. Errors
    /// as [`Model::solve`]. After an error the next solve sets up afresh.
    pub fn solve(&mut self, model: &Model) -> Result<Solution, ConvexError> {
        single_threaded_blas();
        let Assembled {
            q,
            a,
            b,
            cones,
            objective,
        } = model.assemble()?;
        self.solves += 1;
        let reused = match self.kept.as_mut() {
            // Clarabel's clock keeps running across re-solves (Clarabel.rs issue #233), so
            // a time limit would fire early on a kept setup: with one, always set up anew.
            Some(k) if self.settings.time_limit.is_none() && k.fits(&a, &cones) => {
                // P is zero and keeps its (empty) pattern.
                k.solver
                    .update_q(&q)
                    .and_then(|_| k.solver.update_A(&a))
                    .and_then(|_| k.solver.update_b(&b))
                    .is_ok()
            }
            _ => false,
        };
        if !reused {
            self.kept = None;
            let p = CscMatrix::zeros((a.n, a.n));
            let solver =
                DefaultSolver::new(&p, &q, &a, &b, &cones, clarabel_settings(&self.settings)?)
                    .map_err(|e| ConvexError::Setup(e.to_string()))?;
            self.setups += 1;
            self.kept = Some(Kept {
                solver,
                a_shape: (a.m, a.n),
                colptr: a.colptr,
                rowval: a.rowval,
                cones,
            });
        }
        let kept = self.kept.as_mut().expect("set up above");
        let t0 = Instant::now();
        kept.solver.solve();
        let result = extract(&kept.solver, &self.settings, &objective, t0.elapsed());
        if result.is_err() {
            // A failed solve may leave the solver's scaling in a poor state for the next.
            self.kept = None;
        }
        result
    }

    /// Clarabel setups so far (one per structure change; 1 for a whole SCA run).
    pub fn setups(&self) -> usize {
        self.setups
    }

    /// Solves so far.
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// The settings.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }
}

fn clarabel_settings(settings: &SolverSettings) -> Result<DefaultSettings<f64>, ConvexError> {
    let mut builder = DefaultSettingsBuilder::default();
    builder
        .verbose(settings.verbose)
        .max_iter(settings.max_iter)
        .tol_gap_abs(settings.tol_gap_abs)
        .tol_gap_rel(settings.tol_gap_rel)
        .tol_feas(settings.tol_feas)
        .chordal_decomposition_enable(settings.chordal_decomposition)
        .iterative_refinement_enable(settings.iterative_refinement);
    if let Some(t) = settings.time_limit {
        builder.time_limit(t.as_secs_f64());
    }
    builder
        .build()
        .map_err(|e| ConvexError::Setup(e.to_string()))
}

/// The solution of a solved Clarabel problem, or the typed error of its status.
fn extract(
    solver: &DefaultSolver<f64>,
    settings: &SolverSettings,
    objective: &crate::Affine,
    solve_time: Duration,
) -> Result<Solution, ConvexError> {
    let sol = &solver.solution;
    let status = match sol.status {
        SolverStatus::Solved => Status::Solved,
        SolverStatus::AlmostSolved if settings.accept_almost_solved => Status::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(ConvexError::Infeasible {
                status: format!("{:?}", sol.status),
            });
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            return Err(ConvexError::Unbounded {
                status: format!("{:?}", sol.status),
            });
        }
        other => {
            return Err(ConvexError::NotSolved {
                status: format!("{other:?}"),
                iterations: sol.iterations,
            });
        }
    };
    let x = sol.x.clone();
    if x.iter().any(|v| !v.is_finite()) {
        return Err(ConvexError::NotSolved {
            status: "non-finite solution".into(),
            iterations: sol.iterations,
        });
    }
    let value = objective.eval(&x);
    Ok(Solution::new(x, value, status, sol.iterations, solve_time))
}

#[cfg(not(target_os = "macos"))]
unsafe extern "C" {
    // Exported by every OpenBLAS build (the library Clarabel's SDP cones link here).
    fn openblas_set_num_threads(num_threads: std::ffi::c_int);
    // Stops OpenBLAS's worker threads. They are started when the library loads and, idle,
    // spin on sched_yield for the life of the process even with one thread set, taking a
    // core from the caller's own threads (docs/benchmarks.md). Single-threaded calls
    // never restart them.
    fn blas_thread_shutdown_() -> std::ffi::c_int;
}

/// Pins OpenBLAS to one thread, once per process. Clarabel's dense blocks here are tiny
/// (6×6 to 16×16): threads only add overhead, fight the callers' own parallelism (a
/// parallel figure sweep slows down many times over), and make the floating-point results
/// depend on the core count. With one thread a solve gives the same
/// bits on every run and whatever the caller's thread count.
pub fn single_threaded_blas() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        #[cfg(not(target_os = "macos"))]
        // SAFETY: a plain setter of OpenBLAS's global thread count and the shutdown of its
        // idle pool, called once before any BLAS work of this process that goes through
        // Clarabel (other callers wait on the `Once`).
        unsafe {
            openblas_set_num_threads(1);
            blas_thread_shutdown_();
        };
    });
}

impl Model {
    /// Solves with Clarabel. Infeasible, unbounded and unsolved outcomes are errors that
    /// carry Clarabel's status; nothing panics.
    ///
    /// The first call pins OpenBLAS to one thread (see [`single_threaded_blas`]). To solve
    /// a sequence of models of one structure (SCA), [`Resolver`](crate::Resolver) keeps
    /// Clarabel's setup between them.
    pub fn solve(&self, settings: &SolverSettings) -> Result<Solution, ConvexError> {
        Resolver::new(settings.clone()).solve(self)
    }
}
