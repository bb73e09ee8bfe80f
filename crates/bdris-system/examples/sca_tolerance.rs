//! How Stage 1's SCA stopping tolerance and Clarabel's tolerances trade solve time for
//! sum-rate over seeds 1..=N of the default preset (the study behind the defaults in
//! `Stage1Settings` and docs/benchmarks.md), and one Clarabel setup per Stage 1 call
//! (`reuse_setup`, the default) against one per SDP:
//! `cargo run --release -p bdris-system --example sca_tolerance -- 20`.

mod common;

use bdris_system::{AoSettings, Outcome, solve};

fn main() {
    let n: u64 = common::arg(1, 20);
    let s = common::default_scenario();
    let instances: Vec<_> = (1..=n).map(|seed| s.realize(seed, 0).instance).collect();
    let mut configs = vec![(1e-4, 1e-6, false)];
    for sca_tol in [1e-4, 3e-4, 1e-3, 3e-3] {
        for sdp_tol in [1e-6, 1e-5] {
            configs.push((sca_tol, sdp_tol, true));
        }
    }
    println!(
        "sca_rel_tol  sdp_tol  reuse  mean_sum_rate  mean_sdp_solves  mean_ao_iters  mean_ms  median_ms"
    );
    for (sca_tol, sdp_tol, reuse) in configs {
        let mut st = AoSettings::default();
        st.stage1.reuse_setup = reuse;
        st.stage1.sca.rel_tol = sca_tol;
        st.stage1.solver.tol_gap_abs = sdp_tol;
        st.stage1.solver.tol_gap_rel = sdp_tol;
        st.stage1.solver.tol_feas = sdp_tol;
        let (mut sum, mut sdp, mut outer) = (0.0, 0usize, 0usize);
        let mut times = Vec::new();
        for inst in &instances {
            match solve(inst, &st).expect("default-preset instances are valid") {
                Outcome::Solved(x) => {
                    sum += x.evaluation.sum_rate_bps_hz;
                    sdp += x.sdp_solves;
                    outer += x.trace.len();
                    times.push(x.elapsed.as_secs_f64() * 1e3);
                }
                Outcome::Infeasible(i) => println!("  infeasible: {}", i.message),
            }
        }
        let k = times.len().max(1) as f64;
        let mean_ms = times.iter().sum::<f64>() / k;
        times.sort_by(f64::total_cmp);
        let median_ms = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "{sca_tol:>11.0e}  {sdp_tol:>7.0e}  {reuse:>5}  {:>13.4}  {:>15.1}  {:>13.2}  {mean_ms:>7.1}  {median_ms:>9.1}",
            sum / n as f64,
            sdp as f64 / k,
            outer as f64 / k,
        );
    }
}
