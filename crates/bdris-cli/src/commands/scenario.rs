//! The scenario options every command that draws a channel shares.

use crate::error::CliError;
use bdris_channel::{Preset, Scenario, ScenarioConfig};
use clap::Args;
use std::path::PathBuf;

/// Where the scenario comes from (shared by every command that builds one).
#[derive(Args)]
pub struct ScenarioArgs {
    /// Base preset: `default` (feasible; the default) or `paper` (the paper's EH target,
    /// infeasible).
    #[arg(long)]
    pub preset: Option<String>,
    /// Scenario file (TOML or JSON): a patch on a preset (its `preset` key, `default`
    /// when absent); fields left out keep the preset's values. `bdris config` prints a
    /// complete, commented one.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one field, e.g. `--set p_max_dbm=40 --set links.bs_ris.exponent=2.2`.
    /// With `solve --instance`, only the instance's parameters (powers, noises, R_min, ϱ,
    /// eh.*) can be set.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Seed of the channel realization (`solve` also seeds its randomization with it).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Realization index within the seed (default 0).
    #[arg(long)]
    pub index: Option<u64>,
}

impl ScenarioArgs {
    /// The realization index (0 unless given).
    pub fn index(&self) -> u64 {
        self.index.unwrap_or(0)
    }

    /// The `--set` pairs, each split at its first `=`; a value that holds a line break
    /// (it could smuggle a second key into the TOML parser) is refused.
    pub fn pairs(&self) -> Result<Vec<(&str, &str)>, CliError> {
        self.overrides
            .iter()
            .map(|kv| {
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| CliError::usage(format!("--set {kv}: expected KEY=VALUE")))?;
                if kv.chars().any(char::is_control) {
                    return Err(CliError::usage(format!(
                        "--set {}: control characters (line breaks) are not allowed in a key or value",
                        k.trim()
                    )));
                }
                Ok((k.trim(), v.trim()))
            })
            .collect()
    }
}

/// The validated scenario the options describe.
pub fn build_scenario(a: &ScenarioArgs) -> Result<Scenario, CliError> {
    let mut cfg = match &a.config {
        Some(path) => {
            if a.preset.is_some() {
                return Err(CliError::usage(
                    "--preset and --config both choose the base scenario: give one",
                ));
            }
            ScenarioConfig::load(path)?
        }
        None => {
            let name = a.preset.as_deref().unwrap_or("default");
            ScenarioConfig::preset(name.parse::<Preset>()?)
        }
    };
    for (k, v) in a.pairs()? {
        cfg.set(k, v)
            .map_err(|e| CliError::usage(format!("--set {e}")))?;
    }
    Ok(cfg.validate()?)
}
