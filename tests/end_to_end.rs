//! The workspace's end-to-end test through the built `bdris` binary, the way a researcher
//! runs a study: scenario → instance file → solve → solution file → evaluate (in the
//! library, independently of the binary's report) → `--verify` → a quick figure →
//! check-trends. It belongs to `bdris-cli` (Cargo.toml) so that it sees the binary.

use bdris_channel::Instance;
use bdris_system::{Design, evaluate};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bdris(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_bdris"))
        .args(args)
        // A figure run inside a SLURM job would shard itself.
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bdris-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn scenario_to_instance_to_solution_to_verified_design() {
    let dir = temp_dir("solve");
    let inst_path = dir.join("inst.json");
    let sol_path = dir.join("sol.json");
    let (code, _, err) = bdris(&[
        "channel",
        "--seed",
        "3",
        "--set",
        "csi_error_ratio=0.02",
        "--instance-out",
        s(&inst_path),
    ]);
    assert_eq!(code, 0, "{err}");
    let inst = Instance::load(&inst_path).unwrap();
    assert_eq!(
        inst.params().csi_error_ratio,
        0.02,
        "--set reached the file"
    );

    let (code, out, err) = bdris(&[
        "solve",
        "--instance",
        s(&inst_path),
        "--out",
        s(&sol_path),
        "--json",
        "--verify",
        "200",
    ]);
    assert_eq!(code, 0, "{err}");
    let report: Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    assert_eq!(report["status"], "solved");

    // The solution file, evaluated by the library on the instance file, gives the
    // reported numbers: the pair is self-consistent whoever evaluates it.
    let design = Design::load(&sol_path, &inst).unwrap();
    let ev = evaluate(&inst, &design).unwrap();
    assert!(ev.feasible, "{:?}", ev.checks);
    let reported = report["sum_rate_bps_hz"].as_f64().unwrap();
    assert_eq!(ev.sum_rate_bps_hz.to_bits(), reported.to_bits());
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&sol_path).unwrap()).unwrap();
    for (c, u) in file["common_rates"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&ev.users)
    {
        assert_eq!(c.as_f64().unwrap().to_bits(), u.common_rate.to_bits());
    }

    // The solution file says what made it: version, scheme, effort, every setting, and
    // the instance file by its hash.
    let prov = &file["provenance"];
    assert_eq!(prov["scheme"], "proposed");
    assert_eq!(prov["effort"], "default");
    assert_eq!(prov["settings"]["stage3"]["beta_mode"], "fixed");
    assert_eq!(prov["settings"]["seed"], 1);
    assert_eq!(prov["instance"]["fnv1a"].as_str().map(str::len), Some(16));
    assert!(prov["bdris_version"].is_string());

    // --verify: no outage under the covariance errors the design is robust to.
    let rob = report["robustness"].as_array().unwrap();
    let cov = rob.iter().find(|r| r["model"] == "covariance").unwrap();
    assert_eq!(cov["draws"], 200);
    assert_eq!(cov["qos_outage"].as_f64(), Some(0.0), "{cov}");
    assert_eq!(cov["eh_outage"].as_f64(), Some(0.0), "{cov}");
    assert!(cov["sum_rate_min"].as_f64().unwrap() >= reported * (1.0 - 1e-9));
    assert!(rob.iter().any(|r| r["model"] == "vector"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn quick_figure_then_check_trends() {
    let dir = temp_dir("fig");
    let (code, _, err) = bdris(&["figures", "--fig", "6", "--quick", "--out", s(&dir)]);
    assert_eq!(code, 0, "{err}");
    let fig = dir.join("fig6");
    for f in [
        "fig6.csv",
        "fig6.svg",
        "fig6.png",
        "results.jsonl",
        "sweep.json",
    ] {
        assert!(fig.join(f).exists(), "{f} missing");
    }
    // Every CSV mean is the mean of its records in results.jsonl (feasible ones count
    // their rate, infeasible ones 0; the default bandwidth is 1 MHz so Mbit/s = bit/s/Hz).
    let records: Vec<Value> = std::fs::read_to_string(fig.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let csv = std::fs::read_to_string(fig.join("fig6.csv")).unwrap();
    let mut rows = 0;
    // Rows come series by series, x in sweep order: the i-th row of a series is x index i.
    let mut seen: std::collections::BTreeMap<u64, u64> = Default::default();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (mean_col, count_col, imp_col) =
        (col("mean_sum_rate_mbps"), col("count"), col("impedances"));
    for line in csv.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let (series, mean, count): (u64, f64, usize) = (
            cols[0].parse().unwrap(),
            cols[mean_col].parse().unwrap(),
            cols[count_col].parse().unwrap(),
        );
        // L = 30: the fully-connected surface has L², the single-connected L impedances.
        let want = if cols[2] == "proposed" { "900" } else { "30" };
        assert_eq!(cols[imp_col], want, "{line}");
        let slot = seen.entry(series).or_insert(0);
        let x = *slot;
        *slot += 1;
        let mine: Vec<f64> = records
            .iter()
            .filter(|r| r["series"] == series && r["x"] == x)
            .map(|r| {
                if r["feasible"] == true {
                    r["sum_rate_bps_hz"].as_f64().unwrap()
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(mine.len(), count, "{line}");
        let m = mine.iter().sum::<f64>() / count as f64;
        assert!(
            (m - mean).abs() <= 1e-12 * mean.abs().max(1.0),
            "{line}: {m}"
        );
        rows += 1;
    }
    assert!(rows > 0, "no data rows in fig6.csv");

    let (code, out, err) = bdris(&["check-trends", s(&dir)]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("0 broken"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}
