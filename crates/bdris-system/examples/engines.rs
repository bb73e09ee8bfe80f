//! The Stage-1 engines in one run: the default effort with `Stage1Engine::Socp` (at one
//! or more SCA caps per call) against `Stage1Engine::Sdr` over seeds 1..=N of the default
//! preset at each P_max, one thread. Prints, per power and configuration, the mean
//! worst-case sum-rate, the median / p90 / max solve time, the conic solves per solve,
//! the median / p90 time of one Stage-1 call (the winning start's AO iterations), and
//! the per-instance comparison with the SDR engine.
//! `cargo run --release -p bdris-system --example engines -- 60 20,30,40 [vector] [2,20]`
//! (seeds, powers in dBm, the error model, the SOCP engine's SCA caps; `SOCP_TOL=1e-5`
//! sets Clarabel's tolerances on the SOCP engine).

mod common;

use bdris_system::stage1::Stage1Engine;
use bdris_system::{AoSettings, Effort, Outcome, solve};

fn quantile(v: &[f64], f: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() as f64 * f).ceil() as usize).clamp(1, s.len()) - 1]
}

fn main() {
    let n: u64 = common::arg(1, 20);
    let powers: String = common::arg(2, "30".to_string());
    let vector = std::env::args().nth(3).is_some_and(|a| a == "vector");
    let caps: String = common::arg(4, String::new());
    let mut configs: Vec<(Stage1Engine, Option<usize>)> = vec![(Stage1Engine::Sdr, None)];
    if caps.is_empty() {
        configs.push((Stage1Engine::Socp, None));
    } else {
        configs.extend(
            caps.split(',')
                .map(|c| (Stage1Engine::Socp, Some(c.parse().expect("a cap")))),
        );
    }
    common::one_thread();
    println!(
        "| P_max | engine | mean sum-rate | solve time median / p90 / max (ms) | SDPs / SOCPs per solve | Stage-1 call median / p90 (ms) | vs SDR: min / median / max | below SDR by > 1 % | infeasible |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for p in powers
        .split(',')
        .map(|x| x.parse::<f64>().expect("a power in dBm"))
    {
        let mut cfg = bdris_channel::ScenarioConfig::preset(bdris_channel::Preset::Default);
        cfg.set("p_max_dbm", &format!("{p}")).unwrap();
        if vector {
            cfg.set("design.error_model", "vector").unwrap();
        }
        let s = cfg.validate().unwrap();
        let instances: Vec<_> = (1..=n).map(|seed| s.realize(seed, 0).instance).collect();
        let mut reference: Vec<f64> = Vec::new();
        for &(engine, cap) in &configs {
            let (mut times, mut calls, mut sdps, mut socps, mut infeasible) =
                (Vec::new(), Vec::new(), 0, 0, 0);
            let mut rates = Vec::new();
            for (i, inst) in instances.iter().enumerate() {
                let mut st = AoSettings::with_effort(Effort::Default);
                st.seed = i as u64 + 1;
                st.stage1.engine = engine;
                if let Some(c) = cap {
                    st.stage1.socp_sca.max_iters = c;
                }
                // SOCP_TOL: Clarabel's gap and feasibility tolerances on the SOCP engine.
                if let Some(t) = std::env::var("SOCP_TOL").ok().and_then(|t| t.parse().ok()) {
                    let s = &mut st.stage1.socp_solver;
                    (s.tol_gap_abs, s.tol_gap_rel, s.tol_feas) = (t, t, t);
                }
                // SOCP_IR=0: the SOCP engine without Clarabel's iterative refinement.
                if std::env::var("SOCP_IR").is_ok_and(|v| v == "0") {
                    st.stage1.socp_solver.iterative_refinement = false;
                }
                let t0 = std::time::Instant::now();
                let out = solve(inst, &st).expect("valid");
                times.push(t0.elapsed().as_secs_f64() * 1e3);
                match out {
                    Outcome::Solved(x) => {
                        rates.push(x.evaluation.sum_rate_bps_hz);
                        sdps += x.sdp_solves_all_starts;
                        socps += x.socp_solves_all_starts;
                        calls.extend(
                            x.trace
                                .iter()
                                .filter(|r| r.sdp_solves + r.socp_solves > 0)
                                .map(|r| r.stage1_s * 1e3),
                        );
                    }
                    Outcome::Infeasible(_) => {
                        rates.push(f64::NAN);
                        infeasible += 1;
                    }
                }
            }
            if reference.is_empty() {
                reference = rates.clone();
            }
            let rel: Vec<f64> = rates
                .iter()
                .zip(&reference)
                .map(|(a, b)| a / b - 1.0)
                .filter(|r| r.is_finite())
                .collect();
            let ok: Vec<f64> = rates.iter().copied().filter(|r| r.is_finite()).collect();
            let name = match cap {
                Some(c) => format!("{engine} (cap {c})"),
                None => engine.to_string(),
            };
            println!(
                "| {p} dBm | {name} | {:.4} | {:.0} / {:.0} / {:.0} | {:.1} / {:.1} | {:.2} / {:.2} | {:+.2} / {:+.2} / {:+.2} % | {} of {} | {infeasible} |",
                ok.iter().sum::<f64>() / ok.len().max(1) as f64,
                quantile(&times, 0.5),
                quantile(&times, 0.9),
                quantile(&times, 1.0),
                sdps as f64 / n as f64,
                socps as f64 / n as f64,
                quantile(&calls, 0.5),
                quantile(&calls, 0.9),
                100.0 * quantile(&rel, 0.0),
                100.0 * quantile(&rel, 0.5),
                100.0 * quantile(&rel, 1.0),
                rel.iter().filter(|&&r| r < -0.01).count(),
                rel.len(),
            );
        }
    }
}
