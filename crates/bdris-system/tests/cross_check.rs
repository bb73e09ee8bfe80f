//! Our evaluator against the independent implementation's evaluations in
//! the workspace's `tests/data` (instances, solutions, evaluation-N.json; provenance in
//! its README). A missing file fails the test: the data are part of the repository.

use bdris_system::{Design, Instance, evaluate};
use serde_json::Value;
use std::path::PathBuf;

fn testdata() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    assert!(
        d.join("instance-201.json").exists(),
        "cross-check vectors missing from {}",
        d.display()
    );
    d
}

/// Relative agreement to 1e-9 (absolute 1e-12 for numbers near zero, e.g. slacks of a
/// tight constraint, whose value is pure roundoff in both implementations).
fn close(ours: f64, theirs: f64, what: &str) {
    let tol = 1e-9 * theirs.abs().max(ours.abs());
    assert!(
        (ours - theirs).abs() <= tol.max(1e-12),
        "{what}: ours {ours:e}, theirs {theirs:e}"
    );
}

/// Relative agreement to 1e-9 with no absolute floor: for the watt-scale fields (Ψ, RF
/// input, harvested RF share, δ², ‖h‖²: 1e-11 to 1e-9 W), where a 1e-12 floor would let
/// a 10 % error through.
fn close_relative(ours: f64, theirs: f64, what: &str) {
    let tol = 1e-9 * theirs.abs().max(ours.abs());
    assert!(
        (ours - theirs).abs() <= tol,
        "{what}: ours {ours:e}, theirs {theirs:e}"
    );
}

/// The fields of a user's evaluation in watts (or W-scale channel gains).
const WATT_SCALE: [&str; 5] = ["delta2", "gain_h2", "rf_in_w", "eh_rf_w", "psi_w"];

/// The cross-check instances: 201–203 with the independent implementation's solutions,
/// where EH barely binds (ϑ = −160 dBm, Ψ ≈ 1.7e-11 W, β ≈ 0.98); 204 with a bdris
/// design, where it binds hard (the paper's harvester and ϑ = −28 dBm: Ψ = 2.2e-3 W,
/// β from 0.05 to 0.77, every user harvesting exactly Ψ).
const CROSS_CHECKS: [u32; 4] = [201, 202, 203, 204];

#[test]
fn evaluator_matches_the_independent_implementation() {
    let dir = testdata();
    for n in CROSS_CHECKS {
        let inst = Instance::load(dir.join(format!("instance-{n}.json"))).unwrap();
        let design = Design::load(dir.join(format!("solution-{n}.json")), &inst).unwrap();
        let ev = evaluate(&inst, &design).unwrap();
        let theirs: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("evaluation-{n}.json"))).unwrap(),
        )
        .unwrap();
        close(
            ev.sum_rate_bps_hz,
            theirs["sum_rate_bps_hz"].as_f64().unwrap(),
            "sum_rate",
        );
        close(
            ev.split_margin_bps_hz,
            theirs["split_margin_bps_hz"].as_f64().unwrap(),
            "split margin",
        );
        assert_eq!(ev.feasible, theirs["feasible"].as_bool().unwrap());
        let ours = serde_json::to_value(&ev).unwrap();
        for (u, tu) in theirs["users"].as_array().unwrap().iter().enumerate() {
            for (key, val) in tu.as_object().unwrap() {
                let mine = &ours["users"][u][key];
                match val {
                    Value::Bool(b) => {
                        assert_eq!(mine.as_bool(), Some(*b), "instance {n} user {u} {key}")
                    }
                    Value::Number(x) if WATT_SCALE.contains(&key.as_str()) => close_relative(
                        mine.as_f64().unwrap(),
                        x.as_f64().unwrap(),
                        &format!("instance {n} user {u} {key}"),
                    ),
                    Value::Number(x) => close(
                        mine.as_f64().unwrap(),
                        x.as_f64().unwrap(),
                        &format!("instance {n} user {u} {key}"),
                    ),
                    _ => {}
                }
            }
        }
        for key in ["qos", "common_rate"] {
            for (i, x) in theirs["slack"][key].as_array().unwrap().iter().enumerate() {
                let mine = ours["slack"][key][i].as_f64().unwrap();
                // Slacks of tight constraints are differences of O(1) numbers.
                assert!(
                    (mine - x.as_f64().unwrap()).abs() < 1e-9,
                    "instance {n} slack {key}[{i}]"
                );
            }
        }
        // The EH slacks relative to Ψ: where EH binds they are rounding in both.
        for (i, x) in theirs["slack"]["eh_rel"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let mine = ours["slack"]["eh_rel"][i].as_f64().unwrap();
            assert!(
                (mine - x.as_f64().unwrap()).abs() < 1e-9,
                "instance {n} slack eh_rel[{i}]: ours {mine:e}, theirs {x}"
            );
        }
        for (key, val) in theirs["checks"].as_object().unwrap() {
            assert_eq!(
                ours["checks"][key].as_bool(),
                val.as_bool(),
                "instance {n} check {key}"
            );
        }
    }
}
