//! Where a solve's SDPs and time go, per AO iteration, over seeds 1..=N of the default
//! preset (one thread): `cargo run --release -p bdris-system --example trace_study -- 20 fast`.

mod common;

use bdris_system::{AoSettings, Effort, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 10);
    let effort: Effort = std::env::args()
        .nth(2)
        .map_or(Effort::Fast, |e| e.parse().expect("fast|default|thorough"));
    common::one_thread();
    let s = common::default_scenario();
    for seed in 1..=n {
        let inst = s.realize(seed, 0).instance;
        let mut st = AoSettings::with_effort(effort);
        st.seed = seed;
        let out = solve(&inst, &st).expect("valid");
        if let Outcome::Solved(x) = out {
            let rows: Vec<String> = x
                .trace
                .iter()
                .map(|r| {
                    format!(
                        "{}:{:.4}/{}sdp{}socp/{:.1}+{:.1}ms/{}cg",
                        r.iteration,
                        r.sum_rate_bps_hz,
                        r.sdp_solves,
                        r.socp_solves,
                        r.stage1_s * 1e3,
                        r.stage3_s * 1e3,
                        r.stage3_iterations
                    )
                })
                .collect();
            println!(
                "seed {seed}: {:.0} ms, {} sdp: {}",
                x.elapsed.as_secs_f64() * 1e3,
                x.sdp_solves,
                rows.join(" ")
            );
        }
    }
}
