//! `bdris check-trends`: the paper's qualitative claims on a results directory.

use crate::error::CliError;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct CheckArgs {
    /// Results directory.
    pub dir: PathBuf,
}

/// Runs `bdris check-trends`: an error if any claim is broken.
pub fn run(a: &CheckArgs) -> Result<(), CliError> {
    let (broken, report) =
        bdris_study::trends::check(&a.dir).map_err(|e| CliError::Failed(e.to_string()))?;
    crate::output::print(&report)?;
    match broken {
        0 => Ok(()),
        n => Err(CliError::ClaimsBroken(n)),
    }
}
