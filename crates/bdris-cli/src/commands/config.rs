//! `bdris config`: a complete, commented scenario file to start from.

use crate::error::CliError;
use crate::output;
use bdris_channel::{Preset, ScenarioConfig};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bdris config`.
#[derive(Args)]
pub struct ConfigArgs {
    /// The preset whose values the template shows: `default` or `paper`.
    #[arg(long, default_value = "default")]
    pub preset: String,
    /// Write the template to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Runs `bdris config`.
pub fn run(a: &ConfigArgs) -> Result<(), CliError> {
    let preset: Preset = a
        .preset
        .parse()
        .map_err(|e| CliError::usage(format!("--{e}")))?;
    let text = ScenarioConfig::preset(preset).to_commented_toml(&a.preset);
    match &a.out {
        Some(path) => output::write_atomic(path, text.as_bytes()),
        None => output::print(&text),
    }
}
