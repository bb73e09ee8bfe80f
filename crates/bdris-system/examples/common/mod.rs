//! What the study examples share: their command-line numbers and the default scenario.
#![allow(dead_code)]

use bdris_channel::{Preset, Scenario, ScenarioConfig};

/// Positional argument `i` (1-based) parsed as `T`, or `default` if absent or unparsable.
pub fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The `default` preset, validated.
pub fn default_scenario() -> Scenario {
    ScenarioConfig::preset(Preset::Default)
        .validate()
        .expect("the default preset is valid")
}
