//! The gap to the best-known reference (docs/quality.md): per strategy, over the instances
//! of tests/data/best_known.csv, the mean sum-rate, the ratio to the best known
//! (mean, median, p10 and worst per instance), how often it is below the single-connected
//! design of the same effort, and the solve times (one thread).
//!
//! `cargo run --release -p bdris-system --example gap -- SET [SEEDS] [STRATEGIES]`:
//! SET as in the `best_known` example (`default`, `l64`), SEEDS the first seeds of each
//! power (default: all in the file), STRATEGIES a comma-separated list of the names below
//! (default: fast,default,thorough), and optionally POWERS (comma-separated dBm) to
//! run only those.

mod common;

use bdris_system::{AoSettings, Architecture, Effort, Outcome, solve};
use std::collections::BTreeMap;
use std::time::Instant;

/// A strategy by name: an effort (`fast`, `default`, `thorough`) and `+`-separated
/// changes to it: `scaN` (the SOCP engine's SCA cap per Stage-1 call), `sdrscaN` (the SDR
/// engine's), `sdr` (the SDR engine), `startsN` (Θ = I and N − 1 random), `full` (no
/// screening), `screenN` (screening iterations), `outerN` (AO cap), `cgN` (Stage-3 CG
/// cap), `rescueN` (rescue starts), `nostrong` (no strongest-user start), `tolX` (AO
/// relative tolerance), `stolX` (the SOCP solver's gap and feasibility tolerances).
/// E.g. `default+starts2+screen3`.
fn strategy(name: &str, seed: u64) -> AoSettings {
    let mut parts = name.split('+');
    let mut st = match parts.next().expect("an effort") {
        "fast" => AoSettings::with_effort(Effort::Fast),
        "thorough" => AoSettings::with_effort(Effort::Thorough),
        "default" => AoSettings::with_effort(Effort::Default),
        other => panic!("unknown effort `{other}`"),
    };
    st.seed = seed;
    for p in parts {
        let split = p
            .find(|c: char| c.is_ascii_digit() || c == '.')
            .unwrap_or(p.len());
        let (key, val) = p.split_at(split);
        let n = || val.parse::<usize>().expect("a count");
        match key {
            "sca" => st.stage1.socp_sca.max_iters = n(),
            "sdrsca" => st.stage1.sca.max_iters = n(),
            "starts" => st.starts = n(),
            "full" => st.screen_iterations = None,
            "sdr" => st.stage1.engine = bdris_system::stage1::Stage1Engine::Sdr,
            "screen" => st.screen_iterations = Some(n()),
            "outer" => st.max_outer = n(),
            "cg" => st.stage3.max_iters = n(),
            "rescue" => st.rescue_starts = n(),
            "nostrong" => st.strongest_user = false,
            "stol" => {
                let t: f64 = val.parse().expect("a tolerance");
                let sv = &mut st.stage1.socp_solver;
                (sv.tol_gap_abs, sv.tol_gap_rel, sv.tol_feas) = (t, t, t);
            }
            "tol" => st.rel_tol = val.parse().expect("a tolerance"),
            other => panic!("unknown change `{other}`"),
        }
    }
    st
}

fn quantile(sorted: &[f64], f: f64) -> f64 {
    sorted[((sorted.len() as f64 * f).ceil() as usize).clamp(1, sorted.len()) - 1]
}

fn main() {
    let set: String = common::arg(1, "default".to_string());
    let seeds: u64 = common::arg(2, u64::MAX);
    let names: String = common::arg(3, "fast,default,thorough".to_string());
    common::one_thread();
    let file = std::env::var("BEST_KNOWN").unwrap_or_else(|_| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/data/best_known.csv"
        )
        .to_string()
    });
    let text = std::fs::read_to_string(&file).expect("the best-known CSV");
    // (P_max, seed) → best known, for this set.
    let mut best: BTreeMap<(i64, u64), f64> = BTreeMap::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[0] != set {
            continue;
        }
        let seed: u64 = f[2].parse().expect("seed");
        if seed > seeds {
            continue;
        }
        if let Ok(r) = f[3].parse::<f64>() {
            best.insert((f[1].parse::<f64>().expect("p") as i64, seed), r);
        }
    }
    let scenarios: BTreeMap<i64, bdris_channel::Scenario> = best
        .keys()
        .map(|&(p, _)| {
            let s = if set == "l64" {
                common::l64_scenario()
            } else {
                common::default_scenario_at(p as f64)
            };
            (p, s)
        })
        .collect();
    println!(
        "| P_max | strategy | mean sum-rate | mean / median / p10 / worst of best-known ratio | above best-known | below b1 | cone programs | median / p90 / max time (ms) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let powers: Option<Vec<i64>> = std::env::args()
        .nth(4)
        .map(|a| a.split(',').map(|x| x.parse().expect("a power")).collect());
    for (&p, scenario) in &scenarios {
        if powers.as_ref().is_some_and(|ps| !ps.contains(&p)) {
            continue;
        }
        for name in names.split(',') {
            let (mut rates, mut ratios, mut times, mut below, mut cones) =
                (vec![], vec![], vec![], 0, 0usize);
            for (&(_, seed), &b) in best.range((p, 0)..(p, u64::MAX)) {
                let inst = scenario.realize(seed, 0).instance;
                let st = strategy(name, seed);
                let t0 = Instant::now();
                let out = solve(&inst, &st).expect("a valid instance");
                times.push(t0.elapsed().as_secs_f64() * 1e3);
                let r = match out {
                    Outcome::Solved(s) => {
                        cones += s.socp_solves_all_starts + s.sdp_solves_all_starts;
                        s.evaluation.sum_rate_bps_hz
                    }
                    Outcome::Infeasible(_) => 0.0,
                };
                let mut single = st.clone();
                single.architecture = Architecture::SingleConnected;
                if let Outcome::Solved(s) = solve(&inst, &single).expect("valid") {
                    if r < s.evaluation.sum_rate_bps_hz * (1.0 - 1e-9) {
                        below += 1;
                    }
                }
                // IMPROVED=FILE: instances where this strategy beat the reference, as rows
                // of the reference's CSV (for `best_known merge`).
                if r > b * (1.0 + 1e-9) {
                    if let Ok(f) = std::env::var("IMPROVED") {
                        use std::io::Write;
                        let mut out = std::fs::OpenOptions::new()
                            .create(true)
                            .append(true)
                            .open(f)
                            .expect("IMPROVED: a writable file");
                        writeln!(out, "{set},{p},{seed},{r:.10},gap: {name}").expect("written");
                    }
                }
                if std::env::var("VERBOSE").is_ok() {
                    eprintln!("{p} dBm seed {seed} {name}: {r:.4} / {b:.4} = {:.4}", r / b);
                }
                rates.push(r);
                ratios.push(r / b);
            }
            let n = rates.len() as f64;
            let mean_ratio = ratios.iter().sum::<f64>() / n;
            let above = ratios.iter().filter(|&&q| q > 1.0 + 1e-9).count();
            ratios.sort_by(f64::total_cmp);
            times.sort_by(f64::total_cmp);
            println!(
                "| {p} dBm | {name} | {:.4} | {:.4} / {:.4} / {:.4} / {:.4} | {above} | {below}/{} | {:.0} | {:.0} / {:.0} / {:.0} |",
                rates.iter().sum::<f64>() / n,
                mean_ratio,
                quantile(&ratios, 0.5),
                quantile(&ratios, 0.1),
                ratios[0],
                rates.len(),
                cones as f64 / n,
                quantile(&times, 0.5),
                quantile(&times, 0.9),
                times[times.len() - 1],
            );
        }
    }
}
