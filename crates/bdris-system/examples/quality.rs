//! The quality study of docs/quality.md: per start strategy, over seeds 1..=N of the
//! default preset at P_max = 20, 30 and 40 dBm, the mean worst-case sum-rate of the
//! fully-connected design, the share of instances where it is at least the
//! single-connected design of the same effort, and the solve times (one thread).
//! `cargo run --release -p bdris-system --example quality -- 60`

mod common;

use bdris_manifold::{Manifold, Unitary};
use bdris_system::ao::initial_design;
use bdris_system::starts::{aligned_start, per_user_start};
use bdris_system::{AoSettings, Architecture, Effort, Instance, Outcome, solve};
use rand::SeedableRng;
use std::time::Instant;

/// Sum-rate (0 when infeasible) and time in ms.
fn timed(inst: &Instance, st: &AoSettings) -> (f64, f64, Option<bdris_system::Design>) {
    let t0 = Instant::now();
    let out = solve(inst, st).expect("a valid instance");
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    match out {
        Outcome::Solved(s) => (s.evaluation.sum_rate_bps_hz, ms, Some(s.design)),
        Outcome::Infeasible(_) => (0.0, ms, None),
    }
}

fn single(st: &AoSettings) -> AoSettings {
    let mut b = st.clone();
    b.architecture = Architecture::SingleConnected;
    b
}

fn main() {
    let n: u64 = common::arg(1, 60);
    // One thread: the times are per solve, as a figure run's worker pays them.
    common::one_thread();
    let names = [
        "fast (Θ = I, implicit β)",
        "Θ = I alone, fixed β",
        "single-connected design alone, fixed β",
        "random Θ alone, fixed β",
        "per-user best Θ alone (weakest user's gain picks the user), fixed β",
        "channel-aligned Θ alone, fixed β",
        "both starts run in full (no screening)",
        "default (Θ = I + single-connected design, screened)",
        "thorough (default + 3 random)",
    ];
    println!(
        "| P_max | strategy | mean sum-rate (bit/s/Hz) | vs fast | proposed ≥ b1 | mean / median / p90 time (ms) |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for p in [20.0, 30.0, 40.0] {
        let mut rate = vec![Vec::new(); names.len()];
        let mut time = vec![Vec::new(); names.len()];
        let mut nested = vec![0usize; names.len()];
        for seed in 1..=n {
            let inst = common::default_scenario_at(p).realize(seed, 0).instance;
            let with = |e: Effort| {
                let mut s = AoSettings::with_effort(e);
                s.seed = seed;
                s
            };
            let mut alone = with(Effort::Default);
            alone.nest = false;
            let (b1_fast, ..) = timed(&inst, &single(&with(Effort::Fast)));
            let (b1_fixed, b1_ms, b1_design) = timed(&inst, &single(&alone));
            let mut from_b1 = alone.clone();
            from_b1.initial = b1_design;
            let mut from_random = alone.clone();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            from_random.initial = Some(initial_design(
                &inst,
                Unitary::new(inst.l()).random_point(&mut rng),
            ));
            let mut from_user = alone.clone();
            from_user.initial = Some(initial_design(
                &inst,
                per_user_start(&inst, Architecture::FullyConnected).expect("valid L"),
            ));
            let mut from_aligned = alone.clone();
            from_aligned.initial = Some(initial_design(
                &inst,
                aligned_start(&inst, Architecture::FullyConnected).expect("valid L"),
            ));
            let mut full_starts = with(Effort::Default);
            full_starts.screen_iterations = None;
            let (b1_thorough, ..) = timed(&inst, &single(&with(Effort::Thorough)));
            // (run, the single-connected design it is compared with, extra time).
            let runs = [
                (timed(&inst, &with(Effort::Fast)), b1_fast, 0.0),
                (timed(&inst, &alone), b1_fixed, 0.0),
                (timed(&inst, &from_b1), b1_fixed, b1_ms),
                (timed(&inst, &from_random), b1_fixed, 0.0),
                (timed(&inst, &from_user), b1_fixed, 0.0),
                (timed(&inst, &from_aligned), b1_fixed, 0.0),
                (timed(&inst, &full_starts), b1_fixed, 0.0),
                (timed(&inst, &with(Effort::Default)), b1_fixed, 0.0),
                (timed(&inst, &with(Effort::Thorough)), b1_thorough, 0.0),
            ];
            for (i, ((r, ms, _), b1, extra)) in runs.into_iter().enumerate() {
                rate[i].push(r);
                time[i].push(ms + extra);
                if r >= b1 * (1.0 - 1e-9) {
                    nested[i] += 1;
                }
            }
        }
        let base: f64 = rate[0].iter().sum::<f64>() / n as f64;
        for i in 0..names.len() {
            let mean = rate[i].iter().sum::<f64>() / n as f64;
            let mut t = time[i].clone();
            t.sort_by(f64::total_cmp);
            let tm = t.iter().sum::<f64>() / t.len() as f64;
            println!(
                "| {p} dBm | {} | {mean:.4} | {:+.2} % | {}/{n} | {tm:.0} / {:.0} / {:.0} |",
                names[i],
                100.0 * (mean / base - 1.0),
                nested[i],
                t[t.len() / 2],
                t[(t.len() * 9) / 10]
            );
        }
    }
}
