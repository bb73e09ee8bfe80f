//! `bdris check-trends`: the paper's qualitative claims on a results directory.

use crate::error::CliError;
use crate::trends;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct CheckArgs {
    /// Results directory.
    pub dir: PathBuf,
}

/// Runs `bdris check-trends`: an error if any claim is broken.
pub fn run(a: &CheckArgs) -> Result<(), CliError> {
    let (broken, report) = trends::check(&a.dir).map_err(CliError::Failed)?;
    crate::output::print(&report)?;
    match broken {
        0 => Ok(()),
        n => Err(CliError::ClaimsBroken(n)),
    }
}
