use thiserror::Error;

/// Errors of the manifold crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ManifoldError {
    /// A matrix has the wrong shape for the manifold.
    #[error("{what}: expected a {expected_rows}×{expected_cols} matrix, got {rows}×{cols}")]
    Shape {
        /// Which argument.
        what: &'static str,
        /// Expected rows.
        expected_rows: usize,
        /// Expected columns.
        expected_cols: usize,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
    },
    /// A point is farther from the manifold than the tolerance.
    #[error("{what}: not on the manifold (deviation {deviation:.3e} > tolerance {tolerance:.1e})")]
    NotOnManifold {
        /// Which argument.
        what: &'static str,
        /// The manifold's deviation measure (e.g. ‖XᴴX − I‖_F).
        deviation: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The cost or gradient returned NaN or infinity.
    #[error("the cost or its gradient is not finite at iteration {iteration}")]
    NonFinite {
        /// Iteration at which it happened.
        iteration: usize,
    },
    /// Invalid settings or manifold parameters.
    #[error("{field}: {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
}
