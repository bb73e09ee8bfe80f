//! Solve time against sum-rate for the AO's inexactness knobs (Stage 1's SCA iteration
//! cap, the AO's stopping tolerance, Stage 3's CG cap) at the default effort over seeds
//! 1..=N of the default preset, one thread: the study behind the speed defaults of
//! docs/benchmarks.md. `cargo run --release -p bdris-system --example speed_study -- 60 30`
//! (seeds, P_max in dBm).

mod common;

use bdris_system::{AoSettings, Effort, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 20);
    let p: f64 = common::arg(2, 30.0);
    common::one_thread();
    let s = common::default_scenario_at(p);
    let instances: Vec<_> = (1..=n).map(|seed| s.realize(seed, 0).instance).collect();
    println!(
        "| SCA cap | AO rel. tol | CG cap | mean sum-rate | mean SDPs | median / p90 / max time (ms) |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    let configs: Vec<(usize, f64, usize)> = match std::env::var("CONFIGS") {
        Ok(c) => c
            .split(';')
            .map(|t| {
                let f: Vec<&str> = t.split(',').collect();
                (
                    f[0].parse().unwrap(),
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                )
            })
            .collect(),
        Err(_) => vec![
            (20, 1e-4, 200),
            (3, 1e-4, 200),
            (2, 1e-4, 200),
            (3, 1e-3, 200),
            (2, 1e-3, 100),
        ],
    };
    for (sca_cap, ao_tol, cg_cap) in configs {
        let mut sum = 0.0;
        let mut sdps = 0usize;
        let mut times = Vec::new();
        for (i, inst) in instances.iter().enumerate() {
            let mut st = AoSettings::with_effort(Effort::Default);
            st.seed = i as u64 + 1;
            st.stage1.socp_sca.max_iters = sca_cap;
            st.rel_tol = ao_tol;
            st.stage3.max_iters = cg_cap;
            let t0 = std::time::Instant::now();
            let out = solve(inst, &st).expect("valid");
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            if let Outcome::Solved(x) = out {
                sum += x.evaluation.sum_rate_bps_hz;
                sdps += x.sdp_solves_all_starts;
            }
        }
        times.sort_by(f64::total_cmp);
        let q =
            |f: f64| times[((times.len() as f64 * f).ceil() as usize).clamp(1, times.len()) - 1];
        println!(
            "| {sca_cap} | {ao_tol:.0e} | {cg_cap} | {:.4} | {:.1} | {:.0} / {:.0} / {:.0} |",
            sum / n as f64,
            sdps as f64 / n as f64,
            q(0.5),
            q(0.9),
            times[times.len() - 1]
        );
    }
}
