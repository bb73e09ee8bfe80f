//! The best-known reference of docs/quality.md: for every instance of a set, the best
//! worst-case sum-rate that a deliberately expensive search of this solver finds, as CSV
//! on stdout (tests/data/best_known.csv).
//!
//! The search, per instance (fully-connected surface, the instance's seed for every
//! randomization), each start run in full (no screening, at most 50 AO iterations,
//! relative tolerance 1e-5):
//! - SOCP engine, fixed β: Θ = I, 48 seeded random Θ and the single-connected design;
//!   the channel-aligned Θ; the per-user best Θ;
//! - SOCP engine, implicit β: Θ = I, 16 random Θ and the single-connected design;
//! - SDR engine, fixed β: Θ = I, 16 random Θ and the single-connected design.
//!
//! `cargo run --release -p bdris-system --example best_known -- SET [SEEDS]` with SET
//! `default` (the default preset at 20, 30 and 40 dBm, seeds 1..=SEEDS, default 60) or
//! `l64` (the default preset with K = 4, M = 3, L = 64 at 30 dBm, default 20 seeds).
//! Instances run in parallel (rayon); each search's result does not depend on the
//! thread count.

mod common;

use bdris_channel::Scenario;
use bdris_system::ao::initial_design;
use bdris_system::stage1::Stage1Engine;
use bdris_system::stage3::BetaMode;
use bdris_system::starts::{aligned_start, per_user_start};
use bdris_system::{AoSettings, Architecture, Effort, Instance, Outcome, solve};
use rayon::prelude::*;

/// The set's scenarios (P_max in dBm, scenario) and its number of seeds.
fn set(name: &str, seeds: Option<u64>) -> (Vec<(f64, Scenario)>, u64) {
    match name {
        "default" => (
            [20.0, 30.0, 40.0]
                .into_iter()
                .map(|p| (p, common::default_scenario_at(p)))
                .collect(),
            seeds.unwrap_or(60),
        ),
        "l64" => (vec![(30.0, common::l64_scenario())], seeds.unwrap_or(20)),
        other => panic!("unknown set `{other}` (default or l64)"),
    }
}

/// One search run: its label, the sum-rate it reached (None: infeasible) and the start
/// its design came from.
fn run(inst: &Instance, st: &AoSettings, label: &str) -> (f64, String) {
    match solve(inst, st).expect("a valid instance") {
        Outcome::Solved(s) => (
            s.evaluation.sum_rate_bps_hz,
            format!("{label}: {}", s.start),
        ),
        Outcome::Infeasible(_) => (f64::NEG_INFINITY, format!("{label}: infeasible")),
    }
}

/// The best of the search on one instance, and which run found it.
fn search(inst: &Instance, seed: u64) -> (f64, String) {
    let base = |engine: Stage1Engine, beta: BetaMode, starts: usize, nest: bool| {
        let mut st = AoSettings::with_effort(Effort::Thorough);
        st.stage1.engine = engine;
        st.stage3.beta_mode = beta;
        st.starts = starts;
        st.nest = nest;
        st.screen_iterations = None;
        st.max_outer = 50;
        st.rel_tol = 1e-5;
        st.seed = seed;
        st
    };
    let socp = base(Stage1Engine::Socp, BetaMode::Fixed, 49, true);
    let mut aligned = base(Stage1Engine::Socp, BetaMode::Fixed, 1, false);
    aligned.initial = Some(initial_design(
        inst,
        aligned_start(inst, Architecture::FullyConnected).expect("valid L"),
    ));
    let mut per_user = aligned.clone();
    per_user.initial = Some(initial_design(
        inst,
        per_user_start(inst, Architecture::FullyConnected).expect("valid L"),
    ));
    let implicit = base(Stage1Engine::Socp, BetaMode::Implicit, 17, true);
    let sdr = base(Stage1Engine::Sdr, BetaMode::Fixed, 17, true);
    [
        run(inst, &socp, "socp fixed"),
        run(inst, &aligned, "socp fixed aligned"),
        run(inst, &per_user, "socp fixed per-user"),
        run(inst, &implicit, "socp implicit"),
        run(inst, &sdr, "sdr fixed"),
    ]
    .into_iter()
    .reduce(|a, b| if b.0 > a.0 { b } else { a })
    .expect("five runs")
}

fn main() {
    let name: String = common::arg(1, "default".to_string());
    let seeds: Option<u64> = std::env::args().nth(2).and_then(|s| s.parse().ok());
    let (scenarios, n) = set(&name, seeds);
    let tasks: Vec<(f64, u64)> = scenarios
        .iter()
        .flat_map(|(p, _)| (1..=n).map(move |seed| (*p, seed)))
        .collect();
    let rows: Vec<String> = tasks
        .par_iter()
        .map(|&(p, seed)| {
            let s = &scenarios
                .iter()
                .find(|(q, _)| *q == p)
                .expect("a scenario")
                .1;
            let inst = s.realize(seed, 0).instance;
            let (rate, by) = search(&inst, seed);
            let rate = if rate.is_finite() {
                format!("{rate:.10}")
            } else {
                "infeasible".to_string()
            };
            eprintln!("{name} {p} dBm seed {seed}: {rate} ({by})");
            format!("{name},{p},{seed},{rate},{by}")
        })
        .collect();
    println!("set,p_max_dbm,seed,best_sum_rate_bps_hz,found_by");
    for r in rows {
        println!("{r}");
    }
}
