//! The price of real robustness (docs/robustness.md): over seeds 1..=N of the default
//! preset and each ϱ, the non-robust design (made for ϱ = 0), the paper's
//! covariance-robust design and the vector-robust (S-procedure) design, each checked
//! against 1000 sampled errors of both error models. One start (the fast effort) for
//! every design, so that the S-procedure solves stay affordable:
//! `cargo run --release -p bdris-system --example robustness_table -- 20 0,0.01,0.02,0.05,0.1`.

mod common;

use bdris_channel::{ErrorModel, Preset, ScenarioConfig};
use bdris_system::robustness::verify;
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::{AoSettings, Effort, Outcome};
use rayon::prelude::*;

const DRAWS: usize = 1000;

fn main() {
    let n: u64 = common::arg(1, 20);
    let rhos: Vec<f64> = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "0,0.01,0.02,0.05,0.1".into())
        .split(',')
        .map(|x| x.parse().expect("a list of ϱ values"))
        .collect();
    println!("{n} seeds, {DRAWS} draws per seed and error model; fast effort");
    println!(
        "| ϱ | design | mean worst-case sum-rate | sampled errors | mean true sum-rate | mean QoS outage | mean EH outage | seeds with any outage | mean solve time |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let designs = [
        (
            "non-robust (ϱ = 0)",
            Scheme::NonRobust,
            ErrorModel::Covariance,
        ),
        (
            "covariance-robust (paper)",
            Scheme::Proposed,
            ErrorModel::Covariance,
        ),
        (
            "vector-robust (S-procedure)",
            Scheme::Proposed,
            ErrorModel::Vector,
        ),
    ];
    for &rho in &rhos {
        for (name, scheme, design_model) in designs {
            // Per seed: worst-case sum-rate, solve time, and per sampled model
            // (true sum-rate, QoS outage, EH outage).
            type Row = (f64, f64, [(f64, f64, f64); 2]);
            let rows: Vec<Row> = (1..=n)
                .into_par_iter()
                .filter_map(|seed| {
                    let mut cfg = ScenarioConfig::preset(Preset::Default);
                    cfg.csi_error_ratio = rho;
                    cfg.design.error_model = design_model;
                    let inst = cfg.validate().unwrap().realize(seed, 0).instance;
                    let mut st = AoSettings::with_effort(Effort::Fast);
                    st.seed = seed;
                    let t0 = std::time::Instant::now();
                    let Outcome::Solved(sol) = solve_scheme(&inst, scheme, &st).unwrap().outcome
                    else {
                        return None;
                    };
                    let ms = t0.elapsed().as_secs_f64() * 1e3;
                    let designed_for = scheme.design_instance(&inst).unwrap();
                    let sampled = [ErrorModel::Covariance, ErrorModel::Vector].map(|m| {
                        let r = verify(&inst, &designed_for, &sol.design, m, DRAWS, seed).unwrap();
                        (r.sum_rate_mean, r.qos_outage, r.eh_outage)
                    });
                    Some((sol.evaluation.sum_rate_bps_hz, ms, sampled))
                })
                .collect();
            let c = rows.len() as f64;
            let wc = rows.iter().map(|r| r.0).sum::<f64>() / c;
            let ms = rows.iter().map(|r| r.1).sum::<f64>() / c;
            for (k, model) in ["covariance", "vector"].iter().enumerate() {
                let tr = rows.iter().map(|r| r.2[k].0).sum::<f64>() / c;
                let q = rows.iter().map(|r| r.2[k].1).sum::<f64>() / c;
                let e = rows.iter().map(|r| r.2[k].2).sum::<f64>() / c;
                let any = rows.iter().filter(|r| r.2[k].1 + r.2[k].2 > 0.0).count();
                println!(
                    "| {rho} | {name} | {wc:.3} | {model} | {tr:.3} | {q:.3} | {e:.3} | {any}/{} | {ms:.0} ms |",
                    rows.len()
                );
            }
        }
    }
}
