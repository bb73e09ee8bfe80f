//! The default design against the best-known reference (docs/quality.md): on a fixed
//! subset of the workspace's tests/data/best_known.csv (the `default` set's first four
//! seeds at each power), the default effort's worst-case sum-rate, per instance and on
//! average, relative to the best design known there.

use bdris_channel::{Preset, ScenarioConfig};
use bdris_system::{AoSettings, Effort, Outcome, solve};
use std::path::PathBuf;

/// The reference's sum-rate of the `default` set at P_max `p` dBm and `seed`.
fn best_known(p: f64, seed: u64) -> f64 {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/best_known.csv");
    let text = std::fs::read_to_string(&file).expect("tests/data/best_known.csv");
    text.lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[0] == "default" && f[1].parse::<f64>() == Ok(p) && f[2] == seed.to_string())
        .unwrap_or_else(|| panic!("no row for {p} dBm, seed {seed}"))[3]
        .parse()
        .expect("a sum-rate")
}

/// Ratios of an effort's design to the best known, over the set.
fn ratios(effort: Effort) -> Vec<(f64, u64, f64)> {
    let mut out = Vec::new();
    for p in [20.0, 30.0, 40.0] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.set("p_max_dbm", &format!("{p}")).unwrap();
        let scenario = cfg.validate().unwrap();
        for seed in 1..=4 {
            let inst = scenario.realize(seed, 0).instance;
            let mut st = AoSettings::with_effort(effort);
            st.seed = seed;
            let rate = match solve(&inst, &st).unwrap() {
                Outcome::Solved(s) => {
                    assert!(s.evaluation.feasible, "{p} dBm seed {seed}");
                    s.evaluation.sum_rate_bps_hz
                }
                Outcome::Infeasible(why) => panic!("{p} dBm seed {seed}: {}", why.message),
            };
            out.push((p, seed, rate / best_known(p, seed)));
        }
    }
    out
}

/// Above the reference means a better design is known now: the file must take it in
/// (`best_known merge`), or it is no longer the best known. Below: the floors (a mean of
/// 0.95, 0.85 per instance) sit under the default's values on this set (docs/quality.md)
/// by more than a change of rounding alone moves them, and above those of the default
/// before the 5-step SCA calls and the strongest-user start, so losing either fails here.
#[test]
fn the_default_design_is_near_the_best_known_and_never_above_it() {
    let r = ratios(Effort::Default);
    for &(p, seed, q) in &r {
        assert!(
            q <= 1.0 + 1e-9,
            "{p} dBm seed {seed}: {q} of the best known; update tests/data/best_known.csv"
        );
        assert!(q >= 0.85, "{p} dBm seed {seed}: only {q} of the best known");
    }
    let mean = r.iter().map(|x| x.2).sum::<f64>() / r.len() as f64;
    assert!(mean >= 0.95, "mean ratio {mean} to the best known: {r:?}");
}
