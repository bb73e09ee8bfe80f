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
            (Some("covariance"), Some("vector"))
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

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("bdris-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// With `--instance`, `--set` applies to the instance's parameters, and every option
/// that only chooses how a channel is drawn is refused, never ignored.
#[test]
fn instance_options_are_applied_or_refused() {
    let d = tmp("inst-opts");
    let inst = d.join("i.json");
    let (code, _, err) = bdris(&[
        "channel",
        "--seed",
        "2",
        "--instance-out",
        inst.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let i = inst.to_str().unwrap();
    let (code, out, err) = bdris(&[
        "solve",
        "--instance",
        i,
        "--set",
        "p_max_dbm=40",
        "--json",
        "--effort",
        "fast",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (code, out30, _) = bdris(&["solve", "--instance", i, "--json", "--effort", "fast"]);
    assert_eq!(code, 0);
    let v30: serde_json::Value = serde_json::from_str(&out30).unwrap();
    assert!(
        v["sum_rate_bps_hz"].as_f64().unwrap() > v30["sum_rate_bps_hz"].as_f64().unwrap(),
        "40 dBm must beat 30 dBm on the same channel"
    );
    for bad in [
        &["--set", "links.bs_ris.exponent=2.2"][..],
        &["--set", "nonsense=1"],
        &["--set", "p_max_dbm=abc"],
        &["--set", "p_max_dbm=40\nusers=9"],
        &["--preset", "paper"],
        &["--config", "/missing.toml"],
        &["--index", "5"],
        &["--starts", "0"],
        // A count no study can wait for (issue #30: it aborted on a 618 GB allocation,
        // or overflowed).
        &["--starts", "4294967296"],
        &["--starts", "18446744073709551615"],
    ] {
        let mut args = vec!["solve", "--instance", i];
        args.extend_from_slice(bad);
        let (code, _, err) = bdris(&args);
        assert_eq!(code, 1, "{bad:?} must be refused: {err}");
        assert!(
            err.starts_with("error: --"),
            "{bad:?}: the message names the option: {err}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The files a run writes evaluate to its report (no-RIS writes the instance without the
/// surface it was designed on); no output overwrites the input; a bad scheme writes
/// nothing; no two outputs share a file; an infeasible run leaves no older `--out` or
/// `--export` behind.
#[test]
fn written_files_match_the_report_and_never_clobber() {
    let d = tmp("files");
    let (inst, sol) = (d.join("i.json"), d.join("s.json"));
    let (i, s) = (inst.to_str().unwrap(), sol.to_str().unwrap());
    let (code, out, err) = bdris(&[
        "solve",
        "--scheme",
        "no-ris",
        "--json",
        "--out",
        s,
        "--instance-out",
        i,
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let instance = bdris_channel::Instance::load(&inst).unwrap();
    assert!(
        instance.h_r().iter().all(|h| h.norm() == 0.0),
        "no-RIS: the surface is removed"
    );
    let design = bdris_system::Design::load(&sol, &instance).unwrap();
    let ev = bdris_system::evaluate(&instance, &design).unwrap();
    assert!(ev.feasible, "{:?}", ev.checks);
    assert_eq!(
        ev.sum_rate_bps_hz.to_bits(),
        report["sum_rate_bps_hz"].as_f64().unwrap().to_bits()
    );

    let (code, _, err) = bdris(&["solve", "--instance", i, "--out", i]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("input file"), "{err}");
    // Two outputs on one file (issue #30, class 5), however the path is written.
    let npz = d.join("a.npz");
    let dotted = d.join(".").join("a.npz");
    for pair in [
        ["--instance-out", "--export"],
        ["--out", "--export"],
        ["--export", "--export"],
    ] {
        let (code, _, err) = bdris(&[
            "solve",
            pair[0],
            npz.to_str().unwrap(),
            pair[1],
            dotted.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{pair:?}: {err}");
        assert!(err.contains("same file"), "{pair:?}: {err}");
        assert!(!npz.exists(), "{pair:?}: nothing is written");
    }
    let other = d.join("other.json");
    let (code, _, _) = bdris(&[
        "solve",
        "--scheme",
        "b9",
        "--instance-out",
        other.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        !other.exists(),
        "an invalid scheme must not write --instance-out"
    );
    // An infeasible run leaves none of an older run's outputs (class 6: the exports
    // survived).
    let (mat, npz2) = (d.join("s.mat"), d.join("s.npz"));
    for f in [&sol, &mat, &npz2] {
        std::fs::write(f, "an older result").unwrap();
    }
    let (code, _, _) = bdris(&[
        "solve",
        "--preset",
        "paper",
        "--out",
        s,
        "--export",
        mat.to_str().unwrap(),
        "--export",
        npz2.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    for f in [&sol, &mat, &npz2] {
        assert!(
            !f.exists(),
            "an infeasible run must not leave an older {f:?}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Messages echo what was typed, clipped: a 100 000-character key, value, scheme,
/// path or option reads as its ends and the count left out, not a 200 kB message.
#[test]
fn runaway_inputs_are_clipped_in_messages() {
    let long = "x".repeat(100_000);
    let cases: [Vec<String>; 5] = [
        vec!["solve".into(), "--set".into(), format!("{long}=1")],
        vec!["solve".into(), "--set".into(), format!("users={long}")],
        vec!["solve".into(), "--scheme".into(), long.clone()],
        vec![
            "solve".into(),
            "--instance".into(),
            format!("/nonexistent/{long}"),
        ],
        vec!["solve".into(), format!("--{long}")],
    ];
    for args in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = bdris(&args);
        assert_eq!(code, 1, "{}", &err[..err.len().min(500)]);
        assert!(
            err.len() < 1000 && err.contains("characters left out"),
            "{} bytes: {}",
            err.len(),
            &err[..err.len().min(500)]
        );
    }
}

/// A run whose outputs cannot all be written writes none of them and keeps the older
/// files: an export into a directory that does not exist, and a file-size limit
/// (`ulimit -f`, whose signal killed the process mid-write and left a temporary file).
#[test]
fn outputs_are_written_together_or_not_at_all() {
    let d = tmp("staged");
    let (sol, npz) = (d.join("s.json"), d.join("s.npz"));
    for f in [&sol, &npz] {
        std::fs::write(f, "an older result").unwrap();
    }
    let missing = d.join("missing").join("s.mat");
    let (code, _, err) = bdris(&[
        "solve",
        "--out",
        sol.to_str().unwrap(),
        "--export",
        npz.to_str().unwrap(),
        "--export",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("missing/s.mat"), "{err}");
    let listing = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        listing(&d),
        ["s.json", "s.npz"],
        "no temporary file is left"
    );
    for f in [&sol, &npz] {
        assert_eq!(std::fs::read_to_string(f).unwrap(), "an older result");
    }
    #[cfg(unix)]
    {
        // 4 blocks of 512 bytes: the instance (tens of kB) cannot be written.
        let out = Command::new("sh")
            .arg("-c")
            .arg("ulimit -f 4 && exec \"$0\" solve --out s.json --instance-out i.json")
            .arg(env!("CARGO_BIN_EXE_bdris"))
            .current_dir(&d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("i.json") && err.contains("too large"), "{err}");
        assert_eq!(
            listing(&d),
            ["s.json", "s.npz"],
            "no temporary file is left"
        );
        assert_eq!(std::fs::read_to_string(&sol).unwrap(), "an older result");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// A reader that closes the pipe early (`bdris solve --json | head -1`) is no crash.
/// Racy by nature: if the child writes before the pipe closes, the write succeeds and the
/// test passes whatever the code does; it can only fail when the bug is there. The
/// deterministic check of the same code path is `full_stdout_is_a_reported_error`.
#[test]
fn closed_stdout_is_not_a_panic() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_bdris"))
        .args(["channel", "--seed", "3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(out.status.code(), Some(101), "{err}");
}

/// A full disk on stdout is a reported write error (exit 1, naming stdout), not a panic.
#[test]
fn full_stdout_is_a_reported_error() {
    use std::process::{Command, Stdio};
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("no /dev/full on this system");
        return;
    };
    let out = Command::new(env!("CARGO_BIN_EXE_bdris"))
        .args(["channel", "--seed", "3"])
        .stdout(Stdio::from(full))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("stdout") && !err.contains("panicked"), "{err}");
    // Every command's output and message, and --help (issue #30: check-trends and an error
    // message to a full stderr panicked with 101; --help exited 0 having written nothing).
    let dev_full = || {
        Stdio::from(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
    };
    let dir = std::env::temp_dir().join(format!("bdris-full-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let quick = Command::new(env!("CARGO_BIN_EXE_bdris"))
        .args([
            "figures",
            "--fig",
            "6",
            "--quick",
            "--realizations",
            "1",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(quick.status.success());
    for (args, to_stderr) in [
        (vec!["check-trends", dir.to_str().unwrap()], false),
        (vec!["--help"], false),
        (vec!["solve", "--set", "bogus=1"], true),
    ] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_bdris"));
        cmd.args(&args);
        let out = if to_stderr {
            cmd.stderr(dev_full()).output().unwrap()
        } else {
            cmd.stdout(dev_full()).output().unwrap()
        };
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Sizes that cannot fit are refused up front with the field named (L = 100 000 asked
/// for a 160 GB allocation; a wrapping ris_shape product was accepted).
#[test]
fn impossible_sizes_are_refused_with_the_field() {
    for (set, field) in [
        ("ris_elements=100000", "ris_elements"),
        ("ris_shape=[4611686018427387905, 4]", "ris_shape"),
        ("users=100000", "users"),
    ] {
        let (code, _, err) = bdris(&["channel", "--set", set]);
        assert_eq!(code, 1, "{set}: {err}");
        assert!(
            err.contains(field) && !err.contains("panicked"),
            "{set}: {err}"
        );
    }
    let (code, _, err) = bdris(&[
        "figures",
        "--realizations",
        "18446744073709551615",
        "--out",
        "/tmp/bdris-never",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("--realizations"), "{err}");
}

/// A dBm value that is no power in W (under- or overflow) names the dBm field and says so.
#[test]
fn dbm_values_that_are_no_power_name_the_field() {
    for (set, field) in [
        ("noise_dbm=-1e300", "noise_dbm"),
        ("p_max_dbm=1e300", "p_max_dbm"),
    ] {
        let (code, _, err) = bdris(&["channel", "--set", set]);
        assert_eq!(code, 1, "{set}");
        assert!(
            err.contains(&format!("{field}: ")) && err.contains("dBm is"),
            "{set}: {err}"
        );
        assert!(err.len() < 200, "no 300-digit numbers: {err}");
    }
}

/// `--error-model vector` makes the design robust to the stated vector error: the report
/// says so, the instance file carries it, `--instance` re-solves it to the same bits, and
/// `--verify` finds no vector-error outage; a wrong name exits 1 naming the field.
#[test]
fn error_model_vector_end_to_end() {
    let inst = std::env::temp_dir().join(format!("bdris-vec-{}.json", std::process::id()));
    let base = [
        "solve",
        "--json",
        "--effort",
        "fast",
        "--seed",
        "2",
        "--set",
        "csi_error_ratio=0.05",
        "--verify",
        "200",
    ];
    let mut args = base.to_vec();
    args.extend([
        "--error-model",
        "vector",
        "--instance-out",
        inst.to_str().unwrap(),
    ]);
    let (code, out, err) = bdris(&args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["error_model"], "vector");
    let rob = v["robustness"].as_array().unwrap();
    assert_eq!(rob[1]["model"], "vector");
    assert_eq!(
        (rob[1]["qos_outage"].as_f64(), rob[1]["eh_outage"].as_f64()),
        (Some(0.0), Some(0.0))
    );
    let file = std::fs::read_to_string(&inst).unwrap();
    assert!(
        file.contains("\"error_model\": \"vector\"") || file.contains("\"error_model\":\"vector\""),
        "{file}"
    );
    // The instance file alone (no flag) gives the same design.
    let (code, again, err) = bdris(&[
        "solve",
        "--json",
        "--effort",
        "fast",
        "--seed",
        "2",
        "--instance",
        inst.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let w: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(w["sum_rate_bps_hz"], v["sum_rate_bps_hz"]);
    assert_eq!(w["error_model"], "vector");
    // The covariance design of the same instance is another (larger worst-case) design.
    let (code, cov, err) = bdris(&base);
    assert_eq!(code, 0, "{err}");
    let c: serde_json::Value = serde_json::from_str(&cov).unwrap();
    assert_eq!(c["error_model"], "covariance");
    assert!(c["sum_rate_bps_hz"].as_f64() > v["sum_rate_bps_hz"].as_f64());
    let (code, _, err) = bdris(&["solve", "--error-model", "vectr"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("design.error_model") && err.contains("vectr"),
        "{err}"
    );
    let _ = std::fs::remove_file(&inst);
}

/// `bdris config` prints a commented template that `--config` reads back as the preset;
/// a partial file patches the default preset, an unknown field is an error naming it.
#[test]
fn config_template_and_partial_files() {
    let dir = std::env::temp_dir().join(format!("bdris-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let full = dir.join("full.toml");
    let (code, _, err) = bdris(&[
        "config",
        "--preset",
        "paper",
        "--out",
        full.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&full).unwrap();
    assert!(
        text.contains("# harvested DC target ϑ per user, dBm\nthreshold_dbm = -28.0"),
        "{text}"
    );
    let solve_json = |args: &[&str]| {
        let mut a = vec!["solve", "--json", "--effort", "fast"];
        a.extend(args);
        let (code, out, err) = bdris(&a);
        (code, out, err)
    };
    // The paper template behaves as --preset paper (infeasible, exit 2).
    let (code, _, _) = solve_json(&["--config", full.to_str().unwrap()]);
    assert_eq!(code, 2);
    // A two-line file: the default preset with P_max = 40 dBm, as --set would give.
    let part = dir.join("part.toml");
    std::fs::write(&part, "p_max_dbm = 40\n[links.bs_user]\nexponent = 3.5\n").unwrap();
    let (code, a, err) = solve_json(&["--config", part.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, b, err) = solve_json(&[
        "--set",
        "p_max_dbm=40",
        "--set",
        "links.bs_user.exponent=3.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let (va, vb): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
    );
    assert_eq!(va["sum_rate_bps_hz"], vb["sum_rate_bps_hz"]);
    std::fs::write(&part, "p_max_dbm = 40\n[eh]\nthreshold = -20\n").unwrap();
    let (code, _, err) = solve_json(&["--config", part.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("threshold"), "{err}");
    let (code, _, err) = bdris(&["config", "--preset", "nope"]);
    assert_eq!(code, 1);
    assert!(err.contains("preset"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A solution file carries what made it (the instance solved, every solver option, the
/// version and commit): `solve --from FILE` re-solves it to the same design bit for bit,
/// for a scenario draw, another scheme and the vector error model alike.
#[test]
fn from_a_solution_file_reproduces_the_design() {
    let dir = std::env::temp_dir().join(format!("bdris-from-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [&[&str]; 4] = [
        &["--seed", "4", "--set", "p_max_dbm=35"],
        &["--seed", "5", "--effort", "fast", "--stage1", "sdr"],
        &["--seed", "2", "--scheme", "no-ris", "--effort", "fast"],
        &[
            "--seed",
            "3",
            "--effort",
            "fast",
            "--set",
            "csi_error_ratio=0.02",
            "--error-model",
            "vector",
            "--max-outer",
            "3",
        ],
    ];
    for (i, args) in cases.iter().enumerate() {
        let file = dir.join(format!("sol{i}.json"));
        let mut a = vec!["solve", "--out", file.to_str().unwrap()];
        a.extend(*args);
        let (code, _, err) = bdris(&a);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let prov = &v["provenance"];
        assert!(prov["git_commit"].is_string() && prov["solved_instance"]["params"].is_object());
        let (code, out, err) = bdris(&[
            "solve",
            "--json",
            "--with-design",
            "--from",
            file.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let r: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(r["reproduces"]["same_design"], true, "case {i}: {args:?}");
        assert_eq!(r["sum_rate_bps_hz"], v["sum_rate_bps_hz"]);
        assert_eq!(r["design"]["theta"], v["theta"], "case {i}");
    }
    // The engine is in the provenance; a file written before there were two engines has
    // none and was made by the SDR engine, which --from then uses.
    let engine_of = |i: usize| {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("sol{i}.json"))).unwrap(),
        )
        .unwrap();
        v["provenance"]["solver"]["stage1"].clone()
    };
    assert_eq!((engine_of(0), engine_of(1)), ("socp".into(), "sdr".into()));
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sol1.json")).unwrap()).unwrap();
    old["provenance"]["solver"]
        .as_object_mut()
        .unwrap()
        .remove("stage1");
    // (A file that old has no integrity hashes either.)
    old["provenance"]
        .as_object_mut()
        .unwrap()
        .remove("integrity");
    let old_file = dir.join("old.json");
    std::fs::write(&old_file, old.to_string()).unwrap();
    let (code, out, err) = bdris(&["solve", "--json", "--from", old_file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(r["reproduces"]["same_design"], true, "{out}");
    assert_eq!(r["stage1"], "sdr");
    // An unknown engine is a usage error naming the option.
    let (code, _, err) = bdris(&["solve", "--stage1", "cvx"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("--stage1") && err.contains("socp or sdr"),
        "{err}"
    );
    // --from takes the place of the instance and solver options.
    let file = dir.join("sol0.json");
    for (flag, value) in [("--scheme", "b1"), ("--seed", "99")] {
        let (code, _, err) = bdris(&["solve", "--from", file.to_str().unwrap(), flag, value]);
        assert_eq!(code, 1, "{flag}");
        assert!(err.contains(flag) && err.contains("--from"), "{err}");
    }
    // A file without the provenance says what it lacks.
    let plain = dir.join("plain.json");
    std::fs::write(&plain, r#"{"theta": 1}"#).unwrap();
    let (code, _, err) = bdris(&["solve", "--from", plain.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("provenance"), "{err}");
    // An edited file is named, not re-solved as bdris's own (issue #30, class 7): the
    // instance, the solver options, the design, the reported result.
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit, &str); 8] = [
        (
            "p_max_w",
            |v| v["provenance"]["solved_instance"]["params"]["p_max_w"] = 2.0.into(),
            "solved_instance",
        ),
        (
            "csi_error_ratio",
            |v| v["provenance"]["solved_instance"]["params"]["csi_error_ratio"] = 0.05.into(),
            "solved_instance",
        ),
        (
            "an entry of G",
            |v| v["provenance"]["solved_instance"]["G"]["re"][0][0] = 0.5.into(),
            "solved_instance",
        ),
        (
            "the scheme",
            |v| v["provenance"]["solver"]["scheme"] = "b1".into(),
            "provenance.solver",
        ),
        (
            "the sum-rate",
            |v| v["sum_rate_bps_hz"] = 99.0.into(),
            "reported result",
        ),
        (
            "feasible",
            |v| v["evaluation"]["feasible"] = false.into(),
            "reported result",
        ),
        (
            "the status",
            |v| v["status"] = "infeasible".into(),
            "reported result",
        ),
        ("beta", |v| v["beta"][0] = 0.5.into(), "design"),
    ];
    for (what, edit, named) in edits {
        let mut v = original.clone();
        edit(&mut v);
        let edited = dir.join("edited.json");
        std::fs::write(&edited, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        let (code, out, err) = bdris(&["solve", "--from", edited.to_str().unwrap()]);
        assert_eq!(code, 1, "{what}: {out}{err}");
        assert!(
            err.contains(named) && !out.contains("bit for bit"),
            "{what}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--export` writes .npz and .mat (read by numpy and scipy in crates/bdris-py/tests);
/// any other extension is refused before solving.
#[test]
fn export_formats_are_checked_first() {
    let dir = std::env::temp_dir().join(format!("bdris-exp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("sol.csv");
    let (code, _, err) = bdris(&["solve", "--export", bad.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("--export") && err.contains(".npz"), "{err}");
    assert!(!bad.exists());
    let (npz, mat) = (dir.join("s.npz"), dir.join("s.MAT"));
    let (code, _, err) = bdris(&[
        "solve",
        "--effort",
        "fast",
        "--export",
        npz.to_str().unwrap(),
        "--export",
        mat.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let z = std::fs::read(&npz).unwrap();
    assert_eq!(&z[..4], b"PK\x03\x04");
    let m = std::fs::read(&mat).unwrap();
    assert!(m.starts_with(b"MATLAB 5.0 MAT-file") && &m[126..128] == b"IM");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reciprocal surface: `--json` reports its circuit complexity L(L + 1)/2 (the
/// fully-connected L², the single-connected L) and `--with-design` a Θ symmetric to the
/// bit.
#[test]
fn reciprocal_designs_are_symmetric_and_report_their_impedances() {
    let l = 30;
    for (scheme, count) in [
        ("reciprocal", l * (l + 1) / 2),
        ("proposed", l * l),
        ("b1", l),
    ] {
        let (code, out, err) = bdris(&["solve", "--scheme", scheme, "--json", "--with-design"]);
        assert_eq!(code, 0, "{scheme}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["tunable_impedances"], count, "{scheme}");
        if scheme == "reciprocal" {
            let part = |p: &str| v["design"]["theta"][p].clone();
            for p in ["re", "im"] {
                let m: Vec<Vec<f64>> = serde_json::from_value(part(p)).unwrap();
                for (i, row) in m.iter().enumerate() {
                    for (j, x) in row.iter().enumerate() {
                        assert_eq!(x.to_bits(), m[j][i].to_bits(), "{p}[{i}][{j}]");
                    }
                }
            }
        }
    }
}
