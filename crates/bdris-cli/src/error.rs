//! The command line's typed error, which carries its exit status.

use bdris_channel::ChannelError;
use bdris_system::{Infeasibility, SystemError};
use thiserror::Error;

/// Why a command did not succeed. Exit status ([`CliError::exit_code`]): 2 for an
/// infeasible instance (a normal outcome with its reason), 1 for everything else.
#[derive(Debug, Error)]
pub enum CliError {
    /// A bad flag, value or combination, named in the message.
    #[error("{0}")]
    Usage(String),
    /// Bad scenario or instance input (the message names the field or file).
    #[error(transparent)]
    Channel(#[from] ChannelError),
    /// Bad design input or a solver failure.
    #[error(transparent)]
    System(#[from] SystemError),
    /// The instance has no feasible design; `json`: the JSON report is already on stdout,
    /// so the text line goes to stderr.
    #[error("{}", .why.message)]
    Infeasible {
        /// The reason, with the constraint, the user and the numbers.
        why: Box<Infeasibility>,
        /// Whether stdout carries the JSON report.
        json: bool,
    },
    /// check-trends found broken claims.
    #[error("{0} claims broken")]
    ClaimsBroken(usize),
    /// Any other failure (I/O with its path, a figure run).
    #[error("{0}")]
    Failed(String),
}

/// A sweep that cannot run is a usage error; a run that fails, a failure.
impl From<bdris_study::StudyError> for CliError {
    fn from(e: bdris_study::StudyError) -> Self {
        match e {
            bdris_study::StudyError::Invalid(m) => CliError::Usage(m),
            bdris_study::StudyError::Failed(m) => CliError::Failed(m),
        }
    }
}

impl CliError {
    /// A usage error.
    pub fn usage(message: impl Into<String>) -> Self {
        CliError::Usage(message.into())
    }

    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Infeasible { .. } => 2,
            _ => 1,
        }
    }
}
