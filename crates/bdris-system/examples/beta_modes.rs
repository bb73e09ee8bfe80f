//! Mean worst-case sum-rate of the fixed-β (paper) and implicit-β Stage 3 over seeds
//! 1..=N of the default preset: `cargo run --release -p bdris-system --example beta_modes -- 20`.

mod common;

use bdris_system::stage3::BetaMode;
use bdris_system::{AoSettings, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 20);
    let s = common::default_scenario();
    for mode in [BetaMode::Fixed, BetaMode::Implicit] {
        let mut st = AoSettings::default();
        st.stage3.beta_mode = mode;
        let (mut sum, mut feasible, mut accepted, mut time) = (0.0, 0, 0usize, 0.0);
        for seed in 1..=n {
            if let Outcome::Solved(x) = solve(&s.realize(seed, 0).instance, &st).unwrap() {
                sum += x.evaluation.sum_rate_bps_hz;
                feasible += 1;
                accepted += x.trace.iter().filter(|r| r.stage3_accepted).count();
                time += x.elapsed.as_secs_f64();
            }
        }
        println!(
            "{mode:?}: mean sum-rate {:.4} bit/s/Hz over {n} seeds ({feasible} feasible), Stage 3 accepted {accepted} times, mean time {:.0} ms",
            sum / n as f64,
            1e3 * time / n as f64
        );
    }
}
