//! Mean sum-rate, feasible fraction and run time of every scheme over seeds 1..=N of the
//! default preset (infeasible counts as 0 in the mean):
//! `cargo run --release -p bdris-system --example schemes_table -- 20`.

mod common;

use bdris_system::schemes::solve_scheme;
use bdris_system::{AoSettings, Outcome};
use std::time::Instant;

fn main() {
    let n: u64 = common::arg(1, 20);
    let s = common::default_scenario();
    let schemes = common::SCHEMES;
    println!("| scheme | mean sum-rate (bit/s/Hz) | feasible | mean time |");
    println!("| --- | --- | --- | --- |");
    for scheme in schemes {
        let (mut sum, mut feasible, t0) = (0.0, 0, Instant::now());
        for seed in 1..=n {
            let inst = s.realize(seed, 0).instance;
            let mut st = AoSettings::default();
            st.seed = seed;
            if let Outcome::Solved(x) = solve_scheme(&inst, scheme, &st).unwrap().outcome {
                if x.evaluation.feasible {
                    sum += x.evaluation.sum_rate_bps_hz;
                    feasible += 1;
                }
            }
        }
        println!(
            "| {} | {:.3} | {feasible}/{n} | {:.0} ms |",
            scheme.name(),
            sum / n as f64,
            t0.elapsed().as_secs_f64() * 1e3 / n as f64
        );
    }
}
