//! End-to-end through the `bdris` facade, as a library user writes a study: scenario →
//! instance → solve → files → evaluate → verify, with the workspace's cross-check data.

use bdris::prelude::*;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    assert!(p.exists(), "test data missing: {}", p.display());
    p
}

/// The code block after `marker` in `text`, with `//! ` prefixes removed.
fn code_after(text: &str, marker: &str) -> String {
    let start = text.find(marker).expect("marker") + marker.len();
    let end = start + text[start..].find("```").expect("closing fence");
    text[start..end]
        .lines()
        .map(|l| {
            l.strip_prefix("//! ")
                .or_else(|| l.strip_prefix("//!"))
                .unwrap_or(l)
        })
        .collect::<Vec<_>>()
        .join("\n")
        .trim()
        .to_string()
}

#[test]
fn the_readme_example_is_the_crate_doc_example() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let ours = code_after(&readme, "```rust\n");
    let doc = code_after(&lib, "//! ```\n");
    assert!(ours.contains("use bdris::prelude::*;"), "{ours}");
    assert_eq!(
        ours, doc,
        "README's library example and the crate doctest differ"
    );
}

/// A solved design written to JSON and read back evaluates to the same numbers, to the
/// bit (the files carry f64 round-trip precision).
#[test]
fn solve_write_read_evaluate_verify() {
    let scenario = ScenarioConfig::preset(Preset::Default).validate().unwrap();
    let inst = scenario.realize(2, 0).instance;
    let dir = std::env::temp_dir().join(format!("bdris-facade-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let inst_path = dir.join("inst.json");
    inst.save(&inst_path).unwrap();
    let inst_back = Instance::load(&inst_path).unwrap();
    assert_eq!(inst_back, inst, "instance round trip");

    let mut settings = AoSettings::default();
    settings.seed = 2;
    let Outcome::Solved(s) = solve_scheme(&inst, Scheme::Proposed, &settings)
        .unwrap()
        .outcome
    else {
        panic!("seed 2 of the default preset is feasible")
    };
    assert!(s.evaluation.feasible);
    // The trace never goes down (every stage accepts only a better feasible design).
    for w in s.trace.windows(2) {
        assert!(
            w[1].sum_rate_bps_hz >= w[0].sum_rate_bps_hz,
            "{:?}",
            s.trace
        );
    }
    let sol_path = dir.join("sol.json");
    let json = s
        .design
        .to_json_value(None, Some(s.evaluation.sum_rate_bps_hz));
    std::fs::write(&sol_path, serde_json::to_string(&json).unwrap()).unwrap();
    let back = Design::load(&sol_path, &inst_back).unwrap();
    assert_eq!(back, s.design, "design round trip");
    let ev = evaluate(&inst_back, &back).unwrap();
    assert_eq!(
        ev.sum_rate_bps_hz.to_bits(),
        s.evaluation.sum_rate_bps_hz.to_bits()
    );

    // Robust by construction to the covariance errors of Lemma 1; the sampled true
    // sum-rate is never below the worst case.
    let cov = verify(&inst, &inst, &back, ErrorModel::Covariance, 300, 11).unwrap();
    assert_eq!((cov.qos_outage, cov.eh_outage), (0.0, 0.0), "{cov:?}");
    assert!(
        cov.sum_rate_min >= ev.sum_rate_bps_hz * (1.0 - 1e-9),
        "{cov:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Through the facade's modules: the cross-check instance and the independent
/// implementation's solution evaluate to its sum-rate, and our solver is feasible there.
#[test]
fn cross_check_instance_through_the_facade() {
    let inst = bdris::channel::Instance::load(data("instance-202.json")).unwrap();
    let theirs = bdris::system::Design::load(data("solution-202.json"), &inst).unwrap();
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("evaluation-202.json")).unwrap())
            .unwrap();
    let ev = bdris::system::evaluate(&inst, &theirs).unwrap();
    let want = reference["sum_rate_bps_hz"].as_f64().unwrap();
    assert!(
        (ev.sum_rate_bps_hz - want).abs() <= 1e-9 * want,
        "{} vs {want}",
        ev.sum_rate_bps_hz
    );
    match bdris::system::solve(&inst, &AoSettings::default()).unwrap() {
        Outcome::Solved(s) => assert!(s.evaluation.feasible),
        Outcome::Infeasible(why) => panic!("{}", why.message),
    }
}

/// A user's sweep through the facade: a sweep file's text, run at one realization, read
/// back from its CSV; the BD-RIS curve is never below Benchmark 1 (the fully-connected
/// point nests the single-connected design of the same channel).
#[test]
fn a_sweep_through_the_facade() {
    use bdris::study::{RunOptions, report::Quiet};
    let text = r#"
title = "BD-RIS vs single-connected"
kind = "sum-rate"
[x]
key = "p_max_dbm"
values = [20, 30]
[[series]]
label = "BD-RIS"
scheme = "proposed"
[[series]]
label = "single-connected"
scheme = "b1"
"#;
    let sweep = bdris::study::sweep_file::parse(text, "mem", "facade-sweep").unwrap();
    let out = std::env::temp_dir().join(format!("bdris-facade-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = RunOptions {
        realizations: 1,
        quick: true,
        out: out.clone(),
        threads: Some(2),
        reporter: std::sync::Arc::new(Quiet),
        ..RunOptions::default()
    };
    bdris::study::run(&[sweep], &opts).unwrap();
    let rows = bdris::study::figure_csv::read(&out.join("facade-sweep/facade-sweep.csv")).unwrap();
    assert_eq!(rows.len(), 4, "2 series × 2 points");
    for x in [20.0, 30.0] {
        let at = |label: &str| {
            rows.iter()
                .find(|r| r.label == label && r.point.x == x)
                .map(|r| r.point.mean)
                .unwrap()
        };
        assert!(at("BD-RIS") >= at("single-connected"), "x = {x}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
