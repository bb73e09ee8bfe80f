//! Solves one instance and prints the trace: `cargo run --release -p bdris-system
//! --example solve_one -- [seed | path/to/instance.json]`.

use bdris_channel::{Instance, Preset, ScenarioConfig};
use bdris_system::{AoSettings, Outcome, solve};

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "1".into());
    let inst = match arg.parse::<u64>() {
        Ok(seed) => {
            ScenarioConfig::preset(Preset::Default)
                .validate()
                .unwrap()
                .realize(seed, 0)
                .instance
        }
        Err(_) => Instance::load(&arg).unwrap(),
    };
    let mut settings = AoSettings::default();
    if let Some(n) = std::env::args().nth(2) {
        settings.stage3.max_iters = n.parse().unwrap();
    }
    if let Some(n) = std::env::args().nth(3) {
        settings.stage1.randomizations = n.parse().unwrap();
    }
    if let Some(n) = std::env::args().nth(4) {
        settings.starts = n.parse().unwrap();
    }
    match solve(&inst, &settings).unwrap() {
        Outcome::Solved(s) => {
            for r in &s.trace {
                println!(
                    "it {:2}: {:.6} bit/s/Hz  t = ({:.1} ms, {:.2} ms, {:.1} ms) sdp {} s1 {} s3 {} ({} it)",
                    r.iteration,
                    r.sum_rate_bps_hz,
                    r.stage1_s * 1e3,
                    r.stage2_s * 1e3,
                    r.stage3_s * 1e3,
                    r.sdp_solves,
                    r.stage1_improved,
                    r.stage3_accepted,
                    r.stage3_iterations
                );
            }
            println!(
                "sum-rate {:.6}, feasible {}, {} SDPs, {:?}",
                s.evaluation.sum_rate_bps_hz, s.evaluation.feasible, s.sdp_solves, s.elapsed
            );
        }
        Outcome::Infeasible(i) => println!("infeasible: {}", i.message),
    }
}
