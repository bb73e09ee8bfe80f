//! The `bdris` binary: exit codes, messages and instance round trips.

use std::process::Command;

fn bdris(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bdris"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn solve_default_succeeds_with_a_report() {
    let (code, out, err) = bdris(&["solve"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("sum-rate") && out.contains("feasible: true"),
        "{out}"
    );
}

#[test]
fn paper_preset_exits_2_with_an_infeasible_line() {
    let (code, out, _) = bdris(&["solve", "--preset", "paper"]);
    assert_eq!(code, 2);
    assert!(
        out.lines()
            .next()
            .unwrap()
            .starts_with("infeasible: energy harvesting: user"),
        "{out}"
    );
}

#[test]
fn bad_input_exits_1_naming_the_field() {
    let (code, _, err) = bdris(&["solve", "--set", "p_max_dbm=abc"]);
    assert_eq!(code, 1);
    assert!(err.contains("p_max_dbm"), "{err}");
    let (code, _, err) = bdris(&["solve", "--set", "csi_error_ratio=1.5"]);
    assert_eq!(code, 1);
    assert!(err.contains("csi_error_ratio"), "{err}");
    let (code, _, err) = bdris(&["solve", "--instance", "/nonexistent.json"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent.json"), "{err}");
    assert!(!err.contains("panicked"));
    let (code, _, err) = bdris(&["solve", "--scheme", "group:7"]);
    assert_eq!(code, 1);
    assert!(err.contains("group size 7"), "{err}");
    let (code, _, err) = bdris(&["solve", "--scheme", "b9"]);
    assert_eq!(code, 1);
    assert!(err.contains("scheme") && err.contains("unknown"), "{err}");
}

#[test]
fn instance_round_trip_gives_the_same_solution() {
    let dir = std::env::temp_dir().join(format!("bdris-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let inst = dir.join("inst.json");
    let sol1 = dir.join("sol1.json");
    let sol2 = dir.join("sol2.json");
    let (c1, _, e1) = bdris(&[
        "solve",
        "--seed",
        "3",
        "--instance-out",
        inst.to_str().unwrap(),
        "--out",
        sol1.to_str().unwrap(),
        "--max-outer",
        "3",
    ]);
    assert_eq!(c1, 0, "{e1}");
    let (c2, _, e2) = bdris(&[
        "solve",
        "--seed",
        "3",
        "--instance",
        inst.to_str().unwrap(),
        "--out",
        sol2.to_str().unwrap(),
        "--max-outer",
        "3",
    ]);
    assert_eq!(c2, 0, "{e2}");
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sol1).unwrap()).unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sol2).unwrap()).unwrap();
    // Same instance bits and same seed: the same design, bit for bit.
    for key in [
        "v0",
        "v",
        "beta",
        "theta",
        "sum_rate_bps_hz",
        "common_rates",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_scheme_solves_the_default_scenario() {
    for scheme in ["b1", "b2", "b3", "b4", "no-ris", "sdma", "group:5"] {
        let (code, out, err) = bdris(&["solve", "--scheme", scheme, "--max-outer", "2", "--json"]);
        assert_eq!(code, 0, "{scheme}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["scheme"], scheme);
    }
}

#[test]
fn json_report_parses() {
    let (code, out, _) = bdris(&["solve", "--json", "--max-outer", "2"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "solved");
    assert!(v["sum_rate_bps_hz"].as_f64().unwrap() > 0.0);
}

/// `--verify`: outage under both error models; the robust design has none under
/// covariance errors (Lemma 1), the non-robust one has some.
#[test]
fn verify_reports_outage_under_both_error_models() {
    let outage = |scheme: &str| {
        let (code, out, err) = bdris(&["solve", "--json", "--scheme", scheme, "--verify", "50"]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let r = v["robustness"].as_array().unwrap().clone();
        assert_eq!(r.len(), 2);
        assert_eq!(
            (r[0]["model"].as_str(), r[1]["model"].as_str()),
            (Some("Covariance"), Some("Vector"))
        );
        assert!(r.iter().all(|x| x["draws"] == 50));
        r
    };
    let robust = outage("proposed");
    assert_eq!(robust[0]["qos_outage"], 0.0);
    assert_eq!(robust[0]["eh_outage"], 0.0);
    let naive = outage("non-robust");
    assert!(naive[0]["eh_outage"].as_f64().unwrap() > 0.0);
    let (code, out, _) = bdris(&["solve", "--verify", "20"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("Vector errors (20 draws): QoS outage"),
        "{out}"
    );
}

#[test]
fn channel_summary_and_instance_out() {
    let path = std::env::temp_dir().join(format!("bdris-ch-{}.json", std::process::id()));
    let (code, out, err) = bdris(&[
        "channel",
        "--seed",
        "1",
        "--instance-out",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("RIS elements"));
    let inst = bdris_channel::Instance::load(&path).unwrap();
    assert_eq!(inst.l(), 30);
    std::fs::remove_file(&path).unwrap();
}

/// Usage errors exit 1 (clap's own code 2 is "infeasible" here); help and version exit 0.
#[test]
fn usage_errors_exit_1_and_help_exits_0() {
    for args in [
        &["solve", "--bogus"][..],
        &["solve", "--max-outer", "x"],
        &["nonsense"],
        &[],
    ] {
        let (code, _, err) = bdris(args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(!err.is_empty(), "{args:?}: a message on stderr");
    }
    let (code, out, _) = bdris(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("solve"));
    let (code, out, _) = bdris(&["--version"]);
    assert_eq!((code, out.trim()), (0, "bdris 0.1.0"));
}

/// `--json` on an infeasible instance: stdout is exactly one JSON document, the text line
/// goes to stderr, exit 2.
#[test]
fn json_infeasible_keeps_stdout_one_document() {
    let (code, out, err) = bdris(&["solve", "--preset", "paper", "--json"]);
    assert_eq!(code, 2);
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["infeasibility"]["constraint"], "eh");
    assert!(err.starts_with("infeasible: energy harvesting"), "{err}");
}
