//! One line per run: the mean worst-case sum-rate, mean SDPs (all starts), mean AO
//! iterations and the median / p90 / max solve time of one effort over seeds 1..=N of the
//! default preset at one P_max, one thread: the harness of docs/benchmarks.md's
//! before/after table. Knobs from the environment, to try a strategy without editing
//! code: `SCREEN` (screening iterations, `none` for none), `STARTS`, `SCA_TOL`, `SCA_CAP`.
//! `cargo run --release -p bdris-system --example effort_study -- 60 30 default`
//! (seeds, P_max in dBm, effort).

mod common;

use bdris_system::{AoSettings, Effort, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 20);
    let p: f64 = common::arg(2, 30.0);
    let effort: Effort = std::env::args().nth(3).map_or(Effort::Default, |e| {
        e.parse().expect("fast, default or thorough")
    });
    let env = |k: &str| std::env::var(k).ok();
    common::one_thread();
    let s = common::default_scenario_at(p);
    let (mut sum, mut sdps, mut ao) = (0.0, 0usize, 0usize);
    let mut times = Vec::new();
    for seed in 1..=n {
        let inst = s.realize(seed, 0).instance;
        let mut st = AoSettings::with_effort(effort);
        st.seed = seed;
        if let Some(v) = env("SCREEN") {
            st.screen_iterations = v.parse().ok();
        }
        if let Some(v) = env("STARTS") {
            st.starts = v.parse().expect("STARTS: a count");
        }
        // SCA_TOL, SCA_CAP: the SCA of the engine that runs (the SOCP one by default).
        let sca = match st.stage1.engine {
            bdris_system::stage1::Stage1Engine::Socp => &mut st.stage1.socp_sca,
            bdris_system::stage1::Stage1Engine::Sdr => &mut st.stage1.sca,
        };
        if let Some(v) = env("SCA_TOL") {
            sca.rel_tol = v.parse().expect("SCA_TOL: a number");
        }
        if let Some(v) = env("SCA_CAP") {
            sca.max_iters = v.parse().expect("SCA_CAP: a count");
        }
        let t0 = std::time::Instant::now();
        let out = solve(&inst, &st).expect("a valid instance");
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        if let Outcome::Solved(x) = out {
            sum += x.evaluation.sum_rate_bps_hz;
            sdps += x.sdp_solves_all_starts;
            ao += x.trace.len() - 1;
        }
    }
    times.sort_by(f64::total_cmp);
    let q = |f: f64| times[((times.len() as f64 * f).ceil() as usize).clamp(1, times.len()) - 1];
    println!(
        "{p} dBm, {effort:?}: mean {:.4} sdp {:.1} ao {:.1} time median {:.0} p90 {:.0} max {:.0} ms",
        sum / n as f64,
        sdps as f64 / n as f64,
        ao as f64 / n as f64,
        q(0.5),
        q(0.9),
        times[times.len() - 1]
    );
}
