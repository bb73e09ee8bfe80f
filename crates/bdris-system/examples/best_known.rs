//! The best-known reference of docs/quality.md: for every instance of a set, the best
//! worst-case sum-rate that a deliberately expensive search of this solver finds, as CSV
//! on stdout (tests/data/best_known.csv).
//!
//! The search, per instance (fully-connected surface, the instance's seed for every
//! randomization), each start run in full (no screening, at most 50 AO iterations,
//! relative tolerance 1e-5), in blocks:
//! - `socp`: SOCP engine, fixed β: Θ = I, 48 seeded random Θ and the single-connected
//!   design; `aligned`: the channel-aligned Θ; `per-user`: the per-user best Θ;
//! - `implicit`: SOCP engine, implicit β: Θ = I, 16 random Θ and the single-connected design;
//! - `sdr`: SDR engine, fixed β: Θ = I, 16 random Θ and the single-connected design;
//! - `socp5`: SOCP engine with 5 SCA steps per call and Clarabel at 1e-5, fixed β: Θ = I,
//!   32 random Θ, the single-connected design and the strongest-user start.
//!
//! The other blocks run 20 SCA steps per call on both engines with Clarabel at 1e-6,
//! whatever the defaults are.
//!
//! `cargo run --release -p bdris-system --example best_known -- SET [SEEDS [BLOCKS]]` with
//! SET `default` (the default preset at 20, 30 and 40 dBm, seeds 1..=SEEDS, default 60) or
//! `l64` (the default preset with K = 4, M = 3, L = 64 at 30 dBm, default 20 seeds), BLOCKS
//! a comma-separated list (default: all). `best_known -- merge A B` prints, of two such
//! files, each instance's better row (how the stored reference takes in what a later run
//! found). Instances run in parallel (rayon); each search's result does not depend on the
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

/// The blocks of the search, by name, in order.
const BLOCKS: [&str; 6] = ["socp", "aligned", "per-user", "implicit", "sdr", "socp5"];

/// The best of the search's `blocks` on one instance, and which run found it.
fn search(inst: &Instance, seed: u64, blocks: &[String]) -> (f64, String) {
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
        // The search's own Stage-1 settings, fixed here so that it does not move with the
        // defaults: 20 SCA steps per call on both engines, Clarabel at 1e-6.
        st.stage1.socp_sca.max_iters = 20;
        let sv = &mut st.stage1.socp_solver;
        (sv.tol_gap_abs, sv.tol_gap_rel, sv.tol_feas) = (1e-6, 1e-6, 1e-6);
        st.rescue_starts = 5;
        st.strongest_user = false;
        st
    };
    let block = |name: &str| -> AoSettings {
        match name {
            "socp" => base(Stage1Engine::Socp, BetaMode::Fixed, 49, true),
            "aligned" | "per-user" => {
                let mut st = base(Stage1Engine::Socp, BetaMode::Fixed, 1, false);
                let theta = if name == "aligned" {
                    aligned_start(inst, Architecture::FullyConnected)
                } else {
                    per_user_start(inst, Architecture::FullyConnected)
                };
                st.initial = Some(initial_design(inst, theta.expect("valid L")));
                st
            }
            "implicit" => base(Stage1Engine::Socp, BetaMode::Implicit, 17, true),
            "sdr" => base(Stage1Engine::Sdr, BetaMode::Fixed, 17, true),
            // Short SCA calls (5 steps, Clarabel at 1e-5) with the strongest-user start.
            "socp5" => {
                let mut st = base(Stage1Engine::Socp, BetaMode::Fixed, 33, true);
                st.stage1.socp_sca.max_iters = 5;
                let sv = &mut st.stage1.socp_solver;
                (sv.tol_gap_abs, sv.tol_gap_rel, sv.tol_feas) = (1e-5, 1e-5, 1e-5);
                st.strongest_user = true;
                st
            }
            other => panic!("unknown block `{other}` (one of {BLOCKS:?})"),
        }
    };
    blocks
        .iter()
        .map(|b| run(inst, &block(b), b))
        .reduce(|a, b| if b.0 > a.0 { b } else { a })
        .expect("at least one block")
}

/// `merge A B`: the rows of two such CSV files (the same instances), each instance's
/// better row, as CSV on stdout: how the stored reference takes in a better design that
/// another run found.
fn merge(a: &str, b: &str) {
    let read = |f: &str| -> Vec<Vec<String>> {
        std::fs::read_to_string(f)
            .unwrap_or_else(|e| panic!("{f}: {e}"))
            .lines()
            .skip(1)
            .map(|l| l.splitn(5, ',').map(str::to_string).collect())
            .collect()
    };
    let (ra, rb) = (read(a), read(b));
    let rate = |r: &[String]| r[3].parse::<f64>().unwrap_or(f64::NEG_INFINITY);
    println!("set,p_max_dbm,seed,best_sum_rate_bps_hz,found_by");
    for r in &ra {
        let other = rb.iter().find(|o| o[..3] == r[..3]);
        let best = match other {
            Some(o) if rate(o) > rate(r) => o,
            _ => r,
        };
        println!("{}", best.join(","));
    }
}

fn main() {
    let name: String = common::arg(1, "default".to_string());
    if name == "merge" {
        let (a, b): (String, String) =
            (common::arg(2, String::new()), common::arg(3, String::new()));
        return merge(&a, &b);
    }
    let seeds: Option<u64> = std::env::args().nth(2).and_then(|s| s.parse().ok());
    let blocks: Vec<String> = std::env::args().nth(3).map_or_else(
        || BLOCKS.iter().map(|b| b.to_string()).collect(),
        |a| a.split(',').map(str::to_string).collect(),
    );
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
            let (rate, by) = search(&inst, seed, &blocks);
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
