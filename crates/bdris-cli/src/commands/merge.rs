//! `bdris merge`: combine the shard directories of one sweep.

use crate::error::CliError;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct MergeArgs {
    /// Where the merged results, CSVs and plots go.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Shard output directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
}

/// Runs `bdris merge`.
pub fn run(a: &MergeArgs) -> Result<(), CliError> {
    super::require_plots("merge")?;
    Ok(bdris_study::merge(
        &a.out,
        &a.dirs,
        &crate::progress::Terminal::new(),
    )?)
}
