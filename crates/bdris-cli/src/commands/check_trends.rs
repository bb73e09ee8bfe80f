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
    match trends::check(&a.dir) {
        Ok(0) => Ok(()),
        Ok(n) => Err(CliError::ClaimsBroken(n)),
        Err(e) => Err(CliError::Failed(e)),
    }
}
