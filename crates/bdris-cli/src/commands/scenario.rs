//! The scenario options every command that draws a channel shares.

use crate::error::CliError;
use bdris_channel::{Preset, Scenario, ScenarioConfig};
use clap::Args;
use std::path::PathBuf;

/// Where the scenario comes from (shared by every command that builds one).
#[derive(Args)]
pub struct ScenarioArgs {
    /// Base preset: `default` (feasible) or `paper` (the paper's EH target, infeasible).
    #[arg(long, default_value = "default")]
    pub preset: String,
    /// Scenario file (TOML or JSON); replaces the preset.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one field, e.g. `--set p_max_dbm=40 --set links.bs_ris.exponent=2.2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Seed of the channel realization (`solve` also seeds its randomization with it).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Realization index within the seed.
    #[arg(long, default_value_t = 0)]
    pub index: u64,
}

/// The validated scenario the options describe.
pub fn build_scenario(a: &ScenarioArgs) -> Result<Scenario, CliError> {
    let mut cfg = match &a.config {
        Some(path) => ScenarioConfig::load(path).map_err(CliError::from)?,
        None => ScenarioConfig::preset(a.preset.parse::<Preset>().map_err(CliError::from)?),
    };
    for kv in &a.overrides {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("--set {kv}: expected KEY=VALUE")))?;
        cfg.set(k.trim(), v.trim())
            .map_err(|e| CliError::usage(format!("--set {e}")))?;
    }
    cfg.validate().map_err(CliError::from)
}
