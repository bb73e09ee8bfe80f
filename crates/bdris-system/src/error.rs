use thiserror::Error;

/// Errors of the system layer. An infeasible instance is not an error: see the solver's
/// outcome type.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SystemError {
    /// Bad input (dimension mismatch, non-finite values, out-of-range parameters).
    #[error("{field}: {reason}")]
    Invalid {
        /// The field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A channel or file error.
    #[error(transparent)]
    Channel(#[from] bdris_channel::ChannelError),
    /// A convex-solver error that the solver could not handle.
    #[error(transparent)]
    Convex(#[from] bdris_convex::ConvexError),
    /// A manifold-solver error that the solver could not handle.
    #[error(transparent)]
    Manifold(#[from] bdris_manifold::ManifoldError),
}

impl SystemError {
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        SystemError::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
