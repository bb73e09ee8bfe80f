//! `bdris sweep FILE.toml`: a user-defined sweep (format: `bdris_study::sweep_file`, docs/figures.md)
//! run by the engine of `figures` (resume, shards, merge, progress, common channels).

use super::figures::{RunArgs, run_sweeps};
use crate::error::CliError;
use crate::output;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bdris sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The sweep file (TOML): a base scenario, the x axis (any scenario field by its
    /// dotted path, a list or a range), the series (schemes and overrides) and labels.
    #[arg(value_name = "FILE", required_unless_present = "show_figure")]
    pub file: Option<PathBuf>,
    /// Print the shipped sweep file of paper figure N (3–19) instead, as a starting point
    /// for your own study (it runs nothing, so the run options are refused with it).
    #[arg(long, value_name = "N", conflicts_with_all = ["file", "realizations", "quick", "out", "threads", "resume", "shard", "seed", "effort", "stage1"])]
    pub show_figure: Option<u32>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Runs `bdris sweep`.
pub fn run(a: &SweepArgs) -> Result<(), CliError> {
    super::require_plots("sweep")?;
    if let Some(n) = a.show_figure {
        let s = bdris_study::shipped::figure(n, false)
            .map_err(|e| CliError::usage(format!("--show-figure: {e}")))?;
        return output::print(&bdris_study::sweep_file::render(&s));
    }
    let path = a
        .file
        .as_ref()
        .expect("clap requires FILE without --show-figure");
    let s = bdris_study::sweep_file::load(path)?;
    let s = if a.run.quick {
        bdris_study::sweep::quick(s)
    } else {
        s
    };
    run_sweeps(vec![s], &a.run)
}
