use thiserror::Error;

/// Errors of the convex layer. Infeasibility is an ordinary outcome, reported here with
/// Clarabel's certificate status, never a panic.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ConvexError {
    /// The model is malformed (wrong coefficient size, non-finite data, no objective…).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// Clarabel found a certificate of primal infeasibility.
    #[error("the problem is infeasible (solver status {status})")]
    Infeasible {
        /// Clarabel's status (`PrimalInfeasible` or `AlmostPrimalInfeasible`).
        status: String,
    },
    /// Clarabel found a certificate of dual infeasibility: the objective is unbounded.
    #[error("the problem is unbounded (solver status {status})")]
    Unbounded {
        /// Clarabel's status.
        status: String,
    },
    /// The solver stopped without a solution (iteration or time limit, numerical trouble).
    #[error("the solver stopped without a solution: {status} after {iterations} iterations")]
    NotSolved {
        /// Clarabel's status.
        status: String,
        /// Iterations done.
        iterations: u32,
    },
    /// Clarabel rejected the data or settings at construction.
    #[error("solver setup failed: {0}")]
    Setup(String),
    /// Bad input to an SCA or SDR helper.
    #[error("{field}: {reason}")]
    InvalidInput {
        /// The argument.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
}
