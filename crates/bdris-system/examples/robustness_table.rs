//! Outage of the robust and non-robust designs under both error models, over seeds
//! 1..=N of the default preset at a given ϱ:
//! `cargo run --release -p bdris-system --example robustness_table -- 20 0.05`.

mod common;

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::robustness::{ErrorModel, verify};
use bdris_system::schemes::Scheme;
use bdris_system::{AoSettings, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 20);
    let rho: f64 = common::arg(2, 0.05);
    let mut cfg = ScenarioConfig::preset(Preset::Default);
    cfg.csi_error_ratio = rho;
    let s = cfg.validate().unwrap();
    println!("ϱ = {rho}, {n} seeds, 1000 draws each");
    println!(
        "| design | error model | seeds with QoS outage | mean QoS outage | seeds with EH outage | mean EH outage | mean true sum-rate | mean worst-case sum-rate |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for robust in [true, false] {
        for model in [ErrorModel::Covariance, ErrorModel::Vector] {
            let (mut sq, mut mq, mut se, mut me, mut tr, mut wc, mut cnt) =
                (0, 0.0, 0, 0.0, 0.0, 0.0, 0);
            for seed in 1..=n {
                let inst = s.realize(seed, 0).instance;
                let scheme = if robust {
                    Scheme::Proposed
                } else {
                    Scheme::NonRobust
                };
                let design_inst = scheme.design_instance(&inst).unwrap();
                let Outcome::Solved(sol) = solve(&design_inst, &AoSettings::default()).unwrap()
                else {
                    continue;
                };
                let r = verify(&inst, &design_inst, &sol.design, model, 1000, seed).unwrap();
                cnt += 1;
                sq += usize::from(r.qos_outage > 0.0);
                se += usize::from(r.eh_outage > 0.0);
                mq += r.qos_outage;
                me += r.eh_outage;
                tr += r.sum_rate_mean;
                wc += r.worst_case_sum_rate;
            }
            let c = cnt as f64;
            println!(
                "| {} | {:?} | {sq}/{cnt} | {:.3} | {se}/{cnt} | {:.3} | {:.3} | {:.3} |",
                if robust {
                    "robust (proposed)"
                } else {
                    "non-robust (ϱ = 0)"
                },
                model,
                mq / c,
                me / c,
                tr / c,
                wc / c
            );
        }
    }
}
