//! The study library's typed error.

use thiserror::Error;

/// Why a study step did not succeed. Every message names what it is about: the sweep
/// file and field, the series and x value, or the results file and line. An infeasible
/// point is not an error: it is a record (`feasible = false`).
#[derive(Debug, Error)]
pub enum StudyError {
    /// A sweep definition or run option that cannot run: a malformed sweep file, an
    /// unknown figure, a point whose scenario or scheme is invalid, bad run options.
    #[error("{0}")]
    Invalid(String),
    /// A results directory or file that cannot be read, written or trusted (records of
    /// another run, a damaged line, an incomplete shard set), or a solve that failed.
    #[error("{0}")]
    Failed(String),
}

impl StudyError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        StudyError::Invalid(message.into())
    }
}

/// Results inside the crate: errors are messages until they reach the public API.
pub(crate) type Msg<T> = Result<T, String>;

/// A [`StudyError`] inside the crate's message plumbing keeps its text.
impl From<StudyError> for String {
    fn from(e: StudyError) -> String {
        e.to_string()
    }
}
