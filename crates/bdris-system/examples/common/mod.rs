//! What the study examples share: their command-line numbers and the default scenario.
#![allow(dead_code)]

use bdris_channel::{Preset, Scenario, ScenarioConfig};
use bdris_system::schemes::Scheme;

/// Positional argument `i` (1-based) parsed as `T`, or `default` if absent or unparsable.
pub fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// One rayon thread for the whole process: the studies time single solves as a figure
/// run's worker pays them.
pub fn one_thread() {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
        .expect("the first global pool");
}

/// The `default` preset at another P_max (dBm), validated.
pub fn default_scenario_at(p_max_dbm: f64) -> Scenario {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.set("p_max_dbm", &format!("{p_max_dbm}"))
        .expect("p_max_dbm is a field");
    cfg.validate()
        .expect("the default preset is valid at any power")
}

/// The `default` preset, validated.
pub fn default_scenario() -> Scenario {
    ScenarioConfig::preset(Preset::Default)
        .validate()
        .expect("the default preset is valid")
}

/// Every scheme of the scheme table (docs/schemes.md), in its order.
pub const SCHEMES: [Scheme; 9] = [
    Scheme::Proposed,
    Scheme::Group(5),
    Scheme::B1,
    Scheme::B2,
    Scheme::B3,
    Scheme::B4,
    Scheme::NoRis,
    Scheme::Sdma,
    Scheme::NonRobust,
];

/// The `default` preset with K = 4 antennas, M = 3 users and L = 64 elements at 30 dBm,
/// validated: the larger instance of docs/quality.md's best-known reference.
pub fn l64_scenario() -> Scenario {
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    for (k, v) in [
        ("bs_antennas", "4"),
        ("users", "3"),
        ("ris_elements", "64"),
        ("p_max_dbm", "30"),
    ] {
        cfg.set(k, v).expect("a field of the scenario");
    }
    cfg.validate().expect("a valid scenario")
}
