//! `bdris figures`: outputs, resume after a killed run, and shard + merge equality.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bdris() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bdris"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bdris-fig-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `bdris` expecting exit status 1 (an error); returns its stderr.
fn refused(args: &[&str]) -> String {
    let o = bdris().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "bdris {args:?}: {err}");
    err
}

fn run(args: &[&str]) {
    let out = bdris().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "bdris {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The CSV without the solve-time column (a measurement, not a result).
fn csv_results(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("fig6/fig6.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn records(dir: &Path) -> Vec<String> {
    // Records without their time field, sorted.
    let mut v: Vec<String> = std::fs::read_to_string(dir.join("fig6/results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut j: serde_json::Value = serde_json::from_str(l).unwrap();
            j.as_object_mut().unwrap().remove("time_s");
            j.to_string()
        })
        .collect();
    v.sort();
    v
}

#[test]
fn quick_fig6_shards_merge_and_resume() {
    let args = [
        "figures",
        "--quick",
        "--fig",
        "6",
        "--realizations",
        "1",
        "--threads",
        "2",
        "--out",
    ];
    // Unsplit run: CSV, SVG, PNG, sweep parameters.
    let full = tmp("full");
    run(&[&args[..], &[full.to_str().unwrap()]].concat());
    for f in [
        "fig6.csv",
        "fig6.svg",
        "fig6.png",
        "sweep.json",
        "results.jsonl",
    ] {
        assert!(full.join("fig6").join(f).exists(), "{f} missing");
    }
    let svg = std::fs::read_to_string(full.join("fig6/fig6.svg")).unwrap();
    assert!(
        svg.contains("transmit power budget") && svg.contains("Benchmark-1"),
        "axis label and legend"
    );
    let csv = std::fs::read_to_string(full.join("fig6/fig6.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2 * 3,
        "header + 2 series × 3 points"
    );
    // A second run without --resume refuses to overwrite.
    let out = bdris()
        .args([&args[..], &[full.to_str().unwrap()]].concat())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));

    // Two shards (one on one thread), merged: the same records and CSV as the unsplit run.
    let (a, b, merged) = (tmp("a"), tmp("b"), tmp("merged"));
    run(&[
        "figures",
        "--quick",
        "--fig",
        "6",
        "--realizations",
        "1",
        "--threads",
        "1",
        "--shard",
        "0/2",
        "--out",
        a.to_str().unwrap(),
    ]);
    run(&[
        "figures",
        "--quick",
        "--fig",
        "6",
        "--realizations",
        "1",
        "--shard",
        "1/2",
        "--out",
        b.to_str().unwrap(),
    ]);
    run(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert_eq!(records(&merged), records(&full));
    assert_eq!(csv_results(&merged), csv_results(&full));

    // A run killed after its second record, mid-write of the third (its results file cut
    // there), then resumed: nothing lost, same results. (The library's runner tests stop
    // a run by its `stop_after` hook.)
    let killed = tmp("killed");
    std::fs::create_dir_all(killed.join("fig6")).unwrap();
    for f in ["sweep.json", "results.jsonl"] {
        std::fs::copy(full.join("fig6").join(f), killed.join("fig6").join(f)).unwrap();
    }
    let results = killed.join("fig6/results.jsonl");
    let text = std::fs::read_to_string(&results).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(
        &results,
        format!(
            "{}\n{}\n{}",
            lines[0],
            lines[1],
            &lines[2][..lines[2].len() / 2]
        ),
    )
    .unwrap();
    run(&[&args[..], &[killed.to_str().unwrap(), "--resume"]].concat());
    assert_eq!(records(&killed), records(&full));
    assert_eq!(csv_results(&killed), csv_results(&full));

    // The BD-RIS starts from the Benchmark-1 design of the same point: the claim holds
    // by construction, so check-trends must say `held` and exit 0.
    let out = bdris()
        .args(["check-trends", full.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("held   fig 6: Opt.-BD-RIS ≥ Benchmark-1"),
        "{text}"
    );
    assert_eq!(out.status.code(), Some(0), "{text}");
    for d in [full, a, b, merged, killed] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_figure_options_are_errors() {
    for args in [
        vec!["figures", "--fig", "2"],
        vec!["figures", "--shard", "3/2"],
        vec!["figures", "--shard", "x"],
        vec!["figures", "--realizations", "0"],
    ] {
        let out = bdris()
            .args(&args)
            .args(["--out", "/tmp/bdris-never-written"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

/// The outage figures: six curves each; under covariance errors the covariance-robust
/// design has no outage at all (Lemma 1), under vector errors the vector-robust one, and
/// check-trends says so.
#[test]
fn quick_outage_figures() {
    let dir = tmp("outage");
    for fig in ["13", "14"] {
        run(&[
            "figures",
            "--quick",
            "--fig",
            fig,
            "--realizations",
            "1",
            "--threads",
            "2",
            "--out",
            dir.to_str().unwrap(),
        ]);
    }
    for fig in [13, 14] {
        let csv = std::fs::read_to_string(dir.join(format!("fig{fig}/fig{fig}.csv"))).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(header.contains("mean_outage"), "{header}");
        // 6 curves (QoS and EH of three designs) × 3 quick points.
        assert_eq!(csv.lines().count(), 1 + 18, "{csv}");
        for ext in ["svg", "png"] {
            assert!(dir.join(format!("fig{fig}/fig{fig}.{ext}")).exists());
        }
        for line in csv.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let outage: f64 = f[f.len() - 6].parse().unwrap();
            let feasible: f64 = f[f.len() - 4].parse().unwrap();
            assert!((0.0..=1.0).contains(&outage), "{line}");
            // Each robust design under the errors it was made for: only realizations
            // without a design (counted as full outage) may add.
            if fig == 13 && line.contains("covariance-robust (proposed)") {
                assert!(outage <= 1.0 - feasible + 1e-12, "Lemma 1 violated: {line}");
            }
            if fig == 14 && line.contains("vector-robust (proposed)") {
                assert!(
                    outage <= 1.0 - feasible + 1e-12,
                    "S-procedure design in outage: {line}"
                );
            }
        }
    }
    let out = bdris()
        .args(["check-trends", dir.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("held   fig 13: robust designs have no QoS outage under covariance errors"),
        "{text}"
    );
    assert!(
        text.contains("fig 14: non-robust EH outage ≥ robust"),
        "{text}"
    );
    for what in ["QoS", "EH"] {
        assert!(
            text.contains(&format!(
                "held   fig 14: vector-robust designs have no {what} outage under vector errors"
            )),
            "{text}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// `bdris` with SLURM's sharding variables cleared; (exit code, stderr).
fn status(args: &[&str]) -> (i32, String) {
    let out = bdris()
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Records of two sweep definitions are never mixed: a resume with other settings, and
/// merges of shards of different sweeps, of different splits, of an incomplete set, or of
/// a missing directory, all stop with a message (issue #13, class 2).
#[test]
fn resume_and_merge_refuse_records_of_another_sweep() {
    let d = tmp("mix");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = s(&d);
    let base = ["figures", "--fig", "6", "--quick", "--threads", "1"];
    // The fast effort unless the extra arguments choose one.
    let with = |extra: &[&str]| -> Vec<String> {
        let effort: &[&str] = if extra.contains(&"--effort") {
            &[]
        } else {
            &["--effort", "fast"]
        };
        base.iter()
            .chain(effort)
            .chain(extra)
            .map(|x| x.to_string())
            .collect()
    };
    let first = with(&["--realizations", "1", "--out", &out]);
    assert_eq!(status(&args(&first)).0, 0);
    for other in [
        with(&["--realizations", "2", "--resume", "--out", &out]),
        with(&[
            "--realizations",
            "1",
            "--seed",
            "9",
            "--resume",
            "--out",
            &out,
        ]),
        with(&[
            "--realizations",
            "1",
            "--effort",
            "default",
            "--resume",
            "--out",
            &out,
        ]),
    ] {
        let (code, err) = status(&args(&other));
        assert_eq!(code, 1, "{other:?}: {err}");
        assert!(err.contains("another sweep definition"), "{err}");
    }
    // The same sweep resumes fine: nothing left to run.
    let (code, err) = status(&args(&with(&[
        "--realizations",
        "1",
        "--resume",
        "--out",
        &out,
    ])));
    assert_eq!(code, 0, "{err}");

    // Shards: 0/2 and 1/2 of seed 1 merge; 0/2 with 1/3, 0/2 alone, seeds 1 and 2, or
    // a missing directory do not.
    let shard = |name: &str, spec: &str, seed: &str| {
        let dir = d.join(name);
        let v = with(&[
            "--realizations",
            "1",
            "--shard",
            spec,
            "--seed",
            seed,
            "--out",
            &s(&dir),
        ]);
        let (code, err) = status(&args(&v));
        assert_eq!(code, 0, "{err}");
        s(&dir)
    };
    let a = shard("a", "0/2", "1");
    let b = shard("b", "1/2", "1");
    let c = shard("c", "1/3", "1");
    let e = shard("e", "1/2", "2");
    let merged = s(&d.join("merged"));
    assert_eq!(status(&["merge", "--out", &merged, &a, &b]).0, 0);
    for (dirs, why) in [
        (vec![a.clone(), c.clone()], "different splits"),
        (vec![a.clone()], "missing"),
        (vec![a.clone(), e.clone()], "different sweeps"),
        (vec![a.clone(), s(&d.join("nowhere"))], "no such directory"),
    ] {
        let mut v = vec!["merge", "--out", &merged];
        v.extend(dirs.iter().map(String::as_str));
        let (code, err) = status(&v);
        assert_eq!(code, 1, "{dirs:?}: {err}");
        assert!(err.contains(why), "{dirs:?}: expected `{why}` in: {err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `--quick --realizations 3` runs 3 realizations (it ran 2), and a SLURM task id without
/// its count is an error (it ran every task).
#[test]
fn quick_honours_realizations_and_slurm_needs_both_variables() {
    let d = tmp("quick3");
    let out = d.to_str().unwrap();
    let (code, err) = status(&[
        "figures",
        "--fig",
        "6",
        "--quick",
        "--realizations",
        "3",
        "--effort",
        "fast",
        "--out",
        out,
    ]);
    assert_eq!(code, 0, "{err}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("fig6/sweep.json")).unwrap()).unwrap();
    assert_eq!(meta["realizations"], 3);
    let rs = std::fs::read_to_string(d.join("fig6/results.jsonl")).unwrap();
    assert!(
        rs.lines().any(|l| l.contains("\"r\":2")),
        "realization index 2 ran"
    );
    let o = bdris()
        .args(["figures", "--fig", "6", "--quick", "--out", out])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_COUNT"));
    std::fs::remove_dir_all(&d).ok();
}

/// Fig. 9 at the default effort, per realization and power (not only on average): each
/// curve grows with P_max, a smaller R_min is never below a larger one (its feasible set
/// contains the other's, and its solve starts from that design), and the BD-RIS is never
/// below Benchmark-1 (nested start). Tolerance 1e-9 relative: the guarantees are exact.
#[test]
fn chained_figure_is_monotone_per_realization() {
    let d = tmp("chain9");
    let (code, err) = status(&[
        "figures",
        "--fig",
        "9",
        "--quick",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut rate = std::collections::HashMap::new();
    for line in std::fs::read_to_string(d.join("fig9/results.jsonl"))
        .unwrap()
        .lines()
    {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let key = (
            v["series"].as_u64().unwrap(),
            v["x"].as_u64().unwrap(),
            v["r"].as_u64().unwrap(),
        );
        rate.insert(key, v["sum_rate_bps_hz"].as_f64().unwrap());
    }
    let at = |s: u64, x: u64, r: u64| rate[&(s, x, r)];
    let ge = |a: f64, b: f64, what: String| assert!(a >= b * (1.0 - 1e-9), "{what}: {a} < {b}");
    for r in 0..2 {
        for x in 0..3 {
            // Series: (proposed, b1) at R_min = 0.1, 1, 2 Mbit/s.
            for pair in [0, 2, 4] {
                ge(
                    at(pair, x, r),
                    at(pair + 1, x, r),
                    format!("proposed ≥ b1, series {pair} x {x} r {r}"),
                );
            }
            for s in [0, 1] {
                ge(
                    at(s, x, r),
                    at(s + 2, x, r),
                    format!("R_min 0.1 ≥ 1, series {s} x {x} r {r}"),
                );
                ge(
                    at(s + 2, x, r),
                    at(s + 4, x, r),
                    format!("R_min 1 ≥ 2, series {s} x {x} r {r}"),
                );
            }
            if x > 0 {
                for s in 0..6 {
                    ge(
                        at(s, x, r),
                        at(s, x - 1, r),
                        format!("P_max up, series {s} x {x} r {r}"),
                    );
                }
            }
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

/// check-trends on hand-written CSVs: a dominance that fails is reported BROKEN with exit
/// 1; a malformed line, a NaN mean, a header-only CSV and a missing point are errors or
/// broken claims, never a silently skipped figure (issue #13, class 12).
#[test]
fn check_trends_reports_broken_claims_and_refuses_bad_csvs() {
    let d = tmp("trends");
    let header = "series,label,scheme,x,mean_sum_rate_mbps,stderr_mbps,feasible_fraction,count,mean_ao_iterations,mean_solve_time_s\n";
    let write = |rows: &str| {
        std::fs::create_dir_all(d.join("fig6")).unwrap();
        std::fs::write(d.join("fig6/fig6.csv"), format!("{header}{rows}")).unwrap();
    };
    let trends = || {
        let o = bdris()
            .args(["check-trends", d.to_str().unwrap()])
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let row = |s: u32, label: &str, x: u32, mean: &str| {
        format!("{s},\"{label}\",x,{x},{mean},0.1,1,10,3,0.1\n")
    };
    let bd = "Opt.-BD-RIS";
    let b1 = "Benchmark-1 (single-connected)";
    write(
        &[
            row(0, bd, 20, "5.0"),
            row(0, bd, 30, "6.0"),
            row(1, b1, 20, "5.5"),
            row(1, b1, 30, "5.9"),
        ]
        .concat(),
    );
    let (code, out, _) = trends();
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("BROKEN fig 6: Opt.-BD-RIS ≥ Benchmark-1 (single-connected): margin -0.5000"),
        "{out}"
    );
    assert!(
        out.contains("held   fig 6: sum-rate grows with P_max (Opt.-BD-RIS)"),
        "{out}"
    );
    // A point missing from one curve breaks the comparison instead of misaligning it.
    write(
        &[
            row(0, bd, 20, "5.0"),
            row(0, bd, 30, "6.0"),
            row(1, b1, 30, "5.0"),
        ]
        .concat(),
    );
    let (code, out, _) = trends();
    assert_eq!(code, Some(1));
    assert!(
        out.contains("BROKEN fig 6: Opt.-BD-RIS ≥ Benchmark-1 (single-connected) (points differ"),
        "{out}"
    );
    for (rows, why) in [
        (row(0, bd, 20, "NaN"), "is not a finite number"),
        ("0,too few,x,20,5\n".to_string(), "fields"),
        (String::new(), "no data rows"),
    ] {
        write(&rows);
        let (code, out, err) = trends();
        assert_eq!(code, Some(1), "{why}: {out}");
        assert!(
            err.contains(why) && err.contains("fig6.csv"),
            "{why}: {err}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

/// A thread count far beyond the cores is capped with a word on stderr, not obeyed.
#[test]
fn threads_are_capped_at_a_multiple_of_the_cores() {
    let d = tmp("threads");
    let (code, err) = status(&[
        "figures",
        "--fig",
        "6",
        "--quick",
        "--realizations",
        "1",
        "--effort",
        "fast",
        "--threads",
        "100000",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("--threads 100000 capped at"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// Every figure sweep runs once in quick mode (issue #18): each writes its CSV with one
/// row per curve and point, its SVG and PNG, and records for every task.
#[test]
fn every_figure_runs_in_quick_mode() {
    let d = tmp("all");
    let (code, err) = status(&[
        "figures",
        "--quick",
        "--realizations",
        "1",
        "--effort",
        "fast",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for fig in 3..=19 {
        let dir = d.join(format!("fig{fig}"));
        for ext in ["csv", "svg", "png"] {
            assert!(
                dir.join(format!("fig{fig}.{ext}")).exists(),
                "fig {fig}: no .{ext}"
            );
        }
        let csv = std::fs::read_to_string(dir.join(format!("fig{fig}.csv"))).unwrap();
        let rows = csv.lines().count() - 1;
        assert!(rows >= 2, "fig {fig}: {rows} rows");
        let records = std::fs::read_to_string(dir.join("results.jsonl"))
            .unwrap()
            .lines()
            .count();
        assert!(records >= 2, "fig {fig}: {records} records");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The shipped sweep file of Fig. 6, run by `bdris sweep`, reproduces the records that
/// `figures --fig 6` made before the figures became files (tests/data/README.md).
#[test]
fn shipped_fig6_file_reproduces_the_records() {
    let dir = tmp("shipped6");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/fig6.toml");
    run(&[
        "sweep",
        file.to_str().unwrap(),
        "--quick",
        "--realizations",
        "2",
        "--threads",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let reference = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fig6-quick-r2.jsonl"),
    )
    .unwrap();
    let mut want: Vec<String> = reference
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l)
                .unwrap()
                .to_string()
        })
        .collect();
    want.sort();
    assert_eq!(records(&dir), want);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A user's own sweep end to end: a base scenario, a range on a dotted field, two series
/// with overrides; the CSV (means recomputed from the records), SVG and PNG; resume and
/// the error for a misspelt field before anything runs.
#[test]
fn user_defined_sweep_end_to_end() {
    let dir = tmp("user");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("exponent.toml");
    std::fs::write(
        &file,
        r#"title = "Sum-rate vs the RIS-user path-loss exponent"
kind = "sum-rate"
x_label = "RIS-user path-loss exponent"

[x]
key = "links.ris_user.exponent"
range = [2.0, 2.4, 0.2]

[base]
preset = "default"
set = { p_max_dbm = 35, ris_elements = 16 }

[[series]]
label = "BD-RIS"
scheme = "proposed"

[[series]]
label = "RIS, R_min = 0.5 Mbit/s"
scheme = "b1"
set = { r_min_mbps = 0.5 }
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "sweep",
        file.to_str().unwrap(),
        "--realizations",
        "2",
        "--effort",
        "fast",
        "--out",
        out.to_str().unwrap(),
    ];
    run(&args);
    let d = out.join("exponent");
    for f in [
        "exponent.csv",
        "exponent.svg",
        "exponent.png",
        "exponent.pdf",
        "exponent.tex",
        "sweep.json",
        "results.jsonl",
    ] {
        assert!(d.join(f).exists(), "{f} missing");
    }
    // The paper figure: a vector PDF with the serif font embedded, 3.5 in × 2.6 in
    // (252 × 187 pt), and a pgfplots picture with one \addplot and legend entry per curve.
    let pdf = std::fs::read(d.join("exponent.pdf")).unwrap();
    let text = String::from_utf8_lossy(&pdf);
    assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
    assert!(text.contains("DejaVuSerif"), "font not embedded");
    assert!(text.contains("/MediaBox [0 0 252 187]"), "not column width");
    let tex = std::fs::read_to_string(d.join("exponent.tex")).unwrap();
    assert!(
        tex.contains("width=3.5in") && tex.contains("font=\\footnotesize"),
        "{tex}"
    );
    assert_eq!(tex.matches("\\addplot").count(), 2, "{tex}");
    assert!(
        tex.contains("\\addlegendentry{RIS, $R_{\\min}$ = 0.5 Mbit/s}"),
        "{tex}"
    );
    assert!(!tex.contains("title="), "no title inside a paper figure");
    let csv = std::fs::read_to_string(d.join("exponent.csv")).unwrap();
    // 2 series × 3 points.
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    assert!(csv.contains("\"RIS, R_min = 0.5 Mbit/s\",b1,2.2,"), "{csv}");
    // The means are those of the records (bit/s/Hz × 1 MHz / 1e6 = Mbit/s).
    let recs: Vec<serde_json::Value> = std::fs::read_to_string(d.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(recs.len(), 12);
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let series: u64 = f[0].parse().unwrap();
        let n = f.len();
        // …, x, impedances, mean, stderr, feasible, count, iterations, time.
        let x: f64 = f[n - 8].parse().unwrap();
        let mean: f64 = f[n - 6].parse().unwrap();
        let xi = [2.0, 2.2, 2.4]
            .iter()
            .position(|v| (v - x).abs() < 1e-12)
            .unwrap() as u64;
        let vals: Vec<f64> = recs
            .iter()
            .filter(|r| r["series"] == series && r["x"] == xi)
            .map(|r| {
                if r["feasible"] == true {
                    r["sum_rate_bps_hz"].as_f64().unwrap()
                } else {
                    0.0
                }
            })
            .collect();
        assert_eq!(vals.len(), 2);
        let want = vals.iter().sum::<f64>() / 2.0;
        assert!(
            (mean - want).abs() <= 1e-12 * want.max(1.0),
            "{line}: {want}"
        );
    }
    // Running it again without --resume refuses; with --resume there is nothing to do.
    let again = bdris().args(args).output().unwrap();
    assert!(!again.status.success());
    let mut resume = args.to_vec();
    resume.push("--resume");
    run(&resume);
    // A misspelt field is an error naming it, before any solve.
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("r_min_mbps", "r_min_mbs"),
    )
    .unwrap();
    let bad = bdris().args(args).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("r_min_mbs") && err.contains("series 2"),
        "{err}"
    );
    // `bdris plot` draws a CSV again without its records (here: renamed, so the sweep
    // file must be given).
    let csv_copy = dir.join("copy.csv");
    std::fs::copy(d.join("exponent.csv"), &csv_copy).unwrap();
    let o = bdris()
        .args(["plot", csv_copy.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--sweep"));
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("r_min_mbs", "r_min_mbps"),
    )
    .unwrap();
    run(&[
        "plot",
        csv_copy.to_str().unwrap(),
        "--sweep",
        file.to_str().unwrap(),
    ]);
    for ext in ["png", "svg", "pdf", "tex"] {
        assert!(dir.join(format!("copy.{ext}")).exists(), "copy.{ext}");
    }
    let tex = std::fs::read_to_string(dir.join("copy.tex")).unwrap();
    assert_eq!(
        tex,
        std::fs::read_to_string(d.join("exponent.tex")).unwrap()
    );
    // A CSV holding a subset of the curves (series 1 only: indices not 0…n−1) draws that
    // curve with its data (issue #30, class 4: a legend entry without data, exit 0).
    let text = std::fs::read_to_string(&csv_copy).unwrap();
    let subset: Vec<&str> = text
        .lines()
        .enumerate()
        .filter(|(i, l)| *i == 0 || l.starts_with("1,"))
        .map(|(_, l)| l)
        .collect();
    assert!(subset.len() > 1, "{text}");
    let sub = dir.join("subset.csv");
    std::fs::write(&sub, subset.join("\n") + "\n").unwrap();
    run(&[
        "plot",
        sub.to_str().unwrap(),
        "--sweep",
        file.to_str().unwrap(),
    ]);
    let tex = std::fs::read_to_string(dir.join("subset.tex")).unwrap();
    assert_eq!(tex.matches("\\addplot").count(), 1, "{tex}");
    assert!(tex.contains("R_{\\min}"), "the series-1 label: {tex}");
    assert!(tex.contains("\n2.2 "), "the curve's points: {tex}");
    // A CSV named like one of its plots is refused, and stays as it was (issue #30,
    // class 5: `plot fig6.png` replaced its input).
    let misnamed = dir.join("copy2.png");
    std::fs::copy(&csv_copy, &misnamed).unwrap();
    let err = refused(&[
        "plot",
        misnamed.to_str().unwrap(),
        "--sweep",
        file.to_str().unwrap(),
    ]);
    assert!(err.contains("over its input"), "{err}");
    assert_eq!(
        std::fs::read(&misnamed).unwrap(),
        std::fs::read(&csv_copy).unwrap()
    );
    // The shipped files print as a starting point; --show-figure runs nothing, so the run
    // options are refused with it (issue #30: they were ignored).
    let shown = bdris()
        .args(["sweep", "--show-figure", "9"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&shown.stdout).contains("key = \"p_max_dbm\""));
    let err = refused(&[
        "sweep",
        "--show-figure",
        "6",
        "--realizations",
        "5",
        "--resume",
    ]);
    assert!(
        err.contains("--show-figure") && err.contains("--realizations"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A record names the `bdris solve` command of its point; on a sweep whose points are not
/// chained (an axis that changes K) it gives the record's sum-rate exactly. A series may
/// name its own Stage-1 engine (`stage1 = "sdr"`), which its records' commands carry.
#[test]
fn a_record_resolves_with_bdris_solve() {
    let dir = tmp("resolve");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("antennas.toml");
    std::fs::write(
        &file,
        "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"bs_antennas\"\nvalues = [2, 4]\n[base]\nset = { ris_elements = 12 }\n[[series]]\nlabel = \"RIS\"\nscheme = \"b1\"\nset = { r_min_mbps = 0.2 }\n[[series]]\nlabel = \"RIS, SDR\"\nscheme = \"b1\"\nset = { r_min_mbps = 0.2 }\nstage1 = \"sdr\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    run(&[
        "sweep",
        file.to_str().unwrap(),
        "--realizations",
        "1",
        "--seed",
        "5",
        "--effort",
        "fast",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(out.join("antennas/results.jsonl")).unwrap();
    let mut checked = 0;
    for line in text.lines() {
        let rec: serde_json::Value = serde_json::from_str(line).unwrap();
        let cmd = rec["resolve"].as_str().unwrap();
        assert!(cmd.starts_with("bdris solve --seed 5 --index "), "{cmd}");
        let args: Vec<&str> = cmd.split(' ').skip(1).collect();
        let o = bdris().args(&args).arg("--json").output().unwrap();
        assert!(
            o.status.success(),
            "{cmd}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["sum_rate_bps_hz"], rec["sum_rate_bps_hz"], "{cmd}");
        let engine = if rec["series"] == 1 { "sdr" } else { "socp" };
        assert!(cmd.ends_with(&format!("--stage1 {engine}")), "{cmd}");
        assert_eq!(v["stage1"], engine);
        checked += 1;
    }
    assert_eq!(checked, 4);
    // An unknown engine is an error naming the series, before any solve.
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("\"sdr\"", "\"cvx\"");
    std::fs::write(&file, text).unwrap();
    let err = refused(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("RIS, SDR") && err.contains("stage1"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without errors (ϱ = 0) the covariance- and vector-robust designs solve the same
/// problem: in a chained sweep the second series takes the first's outcome, so Fig. 15's
/// curves meet exactly at ϱ = 0 (before, each chain ended at its own local optimum and
/// check-trends' "covariance ≥ vector" broke there by a hair).
#[test]
fn fig15_series_meet_at_zero_error() {
    let dir = tmp("fig15-meet");
    run(&[
        "figures",
        "--fig",
        "15",
        "--quick",
        "--realizations",
        "2",
        "--threads",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let records: Vec<serde_json::Value> = std::fs::read_to_string(dir.join("fig15/results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for r in 0..2 {
        let rate = |series: u64| {
            records
                .iter()
                .find(|j| j["series"] == series && j["x"] == 0 && j["r"] == r)
                .map(|j| j["sum_rate_bps_hz"].as_f64().unwrap())
                .expect("the ϱ = 0 point of both series")
        };
        assert_eq!(rate(0).to_bits(), rate(1).to_bits(), "realization {r}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The CSV's Mbit/s use each point's own bandwidth: a series that sets `bandwidth_hz`,
/// and an x axis over `bandwidth_hz`, give records' bit/s/Hz × that bandwidth.
#[test]
fn csv_mbit_per_second_use_the_points_bandwidth() {
    let dir = tmp("bandwidth");
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "series",
            "[x]\nkey = \"p_max_dbm\"\nvalues = [30]\n[[series]]\nlabel = \"1 MHz\"\nscheme = \"b1\"\n[[series]]\nlabel = \"2 MHz\"\nscheme = \"b1\"\nset = { bandwidth_hz = 2e6 }\n",
        ),
        (
            "axis",
            "[x]\nkey = \"bandwidth_hz\"\nvalues = [1e6, 3e6]\n[[series]]\nlabel = \"RIS\"\nscheme = \"b1\"\n",
        ),
    ];
    for (name, body) in cases {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(
            &file,
            format!(
                "title = \"t\"\nkind = \"sum-rate\"\n[base]\nset = {{ ris_elements = 8 }}\n{body}"
            ),
        )
        .unwrap();
        let out = dir.join(format!("out-{name}"));
        run(&[
            "sweep",
            file.to_str().unwrap(),
            "--realizations",
            "2",
            "--effort",
            "fast",
            "--out",
            out.to_str().unwrap(),
        ]);
        let recs = std::fs::read_to_string(out.join(format!("{name}/results.jsonl"))).unwrap();
        let csv = std::fs::read_to_string(out.join(format!("{name}/{name}.csv"))).unwrap();
        let mut checked = 0;
        for row in csv.lines().skip(1) {
            let f: Vec<&str> = row.split(',').collect();
            let (series, x, mean): (u64, f64, f64) = (
                f[0].parse().unwrap(),
                f[3].parse().unwrap(),
                f[5].parse().unwrap(),
            );
            let xi = if name == "axis" {
                usize::from(x > 1.5e6)
            } else {
                0
            };
            let bw_mhz = match name {
                "axis" => x / 1e6,
                _ => 1.0 + series as f64,
            };
            let rates: Vec<f64> = recs
                .lines()
                .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
                .filter(|r| r["series"] == series && r["x"] == xi as u64)
                .map(|r| r["sum_rate_bps_hz"].as_f64().unwrap())
                .collect();
            assert_eq!(rates.len(), 2, "{name}: {row}");
            let want = rates.iter().sum::<f64>() / 2.0 * bw_mhz;
            assert!(
                (mean - want).abs() <= 1e-9 * want,
                "{name}: {row}: {mean} vs {want}"
            );
            checked += 1;
        }
        assert_eq!(checked, 2, "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A high-SNR sweep (the DoF regime, 30–120 dBm, EH on) is a normal study (issue #30,
/// class 1): every point is solved, and per realization the curve never falls as P_max
/// grows (each point also starts from the design of the point below, feasible there), so
/// a local optimum far below its neighbours (single solves at 115 dBm can end at 14
/// bit/s/Hz where 110 dBm gives 38) never reaches the curve.
#[test]
fn a_high_snr_sweep_is_monotone() {
    let dir = tmp("highsnr");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("highsnr.toml");
    std::fs::write(
        &file,
        r#"title = "High SNR"
kind = "sum-rate"
x_label = "P_max (dBm)"

[x]
key = "p_max_dbm"
range = [30.0, 120.0, 10.0]

[[series]]
label = "BD-RIS"
scheme = "proposed"
"#,
    )
    .unwrap();
    let out = dir.join("out");
    run(&[
        "sweep",
        file.to_str().unwrap(),
        "--realizations",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(out.join("highsnr/results.jsonl")).unwrap();
    let mut curves: std::collections::BTreeMap<u64, Vec<(u64, f64)>> = Default::default();
    for line in text.lines() {
        let j: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(j["feasible"], true, "{line}");
        curves.entry(j["r"].as_u64().unwrap()).or_default().push((
            j["x"].as_u64().unwrap(),
            j["sum_rate_bps_hz"].as_f64().unwrap(),
        ));
    }
    assert_eq!(curves.len(), 2);
    for (r, mut c) in curves {
        c.sort_by_key(|p| p.0);
        assert_eq!(c.len(), 10, "realization {r}: {c:?}");
        for w in c.windows(2) {
            assert!(w[1].1 >= w[0].1, "realization {r}: {c:?}");
        }
        // The DoF regime: at 120 dBm far above 30 dBm (K = 3 streams' worth of log2 P).
        assert!(c[9].1 > 2.5 * c[0].1, "realization {r}: {c:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A task recorded twice (issue #30: dropped without a word): with the same result it is
/// counted once and said so; with different results the directory mixes runs, an error.
#[test]
fn a_task_recorded_twice_is_said_or_refused() {
    let dir = tmp("twice");
    let d = dir.to_str().unwrap();
    let args = [
        "figures",
        "--fig",
        "6",
        "--quick",
        "--realizations",
        "1",
        "--out",
        d,
    ];
    run(&args);
    let results = dir.join("fig6/results.jsonl");
    let text = std::fs::read_to_string(&results).unwrap();
    let first = text.lines().next().unwrap().to_string();
    std::fs::write(&results, format!("{text}{first}\n")).unwrap();
    let mut resume = args.to_vec();
    resume.push("--resume");
    let o = bdris().args(&resume).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("recorded twice with the same result"), "{err}");
    let mut j: serde_json::Value = serde_json::from_str(&first).unwrap();
    j["sum_rate_bps_hz"] = (j["sum_rate_bps_hz"].as_f64().unwrap() + 1.0).into();
    std::fs::write(&results, format!("{text}{j}\n")).unwrap();
    let err = refused(&resume);
    assert!(err.contains("different results"), "{err}");
    // A line that is not a record anywhere but at the end is damage (issue #30: it read
    // as "incomplete, ignored").
    let mut lines: Vec<&str> = text.lines().collect();
    lines.insert(1, "garbage {");
    std::fs::write(&results, lines.join("\n") + "\n").unwrap();
    let err = refused(&resume);
    assert!(err.contains("line 2") && err.contains("damaged"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every point is checked before anything runs, and an error names the sweep, the series
/// and the x value (issue #30: `users = [2, 0, 3]` said only "users: must be ≥ 1", and
/// group:7 on L = 8 failed after the run started).
#[test]
fn a_bad_point_is_named_before_the_run() {
    let dir = tmp("badpoint");
    std::fs::create_dir_all(&dir).unwrap();
    for (values, scheme, want) in [
        ("[2, 0, 3]", "group:4", "series `g`, users = 0: users"),
        (
            "[2, 3]",
            "group:7",
            "series 1 (`g`): `group:7` at x = 2: architecture: group size 7",
        ),
    ] {
        let file = dir.join("bad.toml");
        std::fs::write(
            &file,
            format!(
                "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"users\"\nvalues = {values}\n[base]\nset = {{ ris_elements = 8 }}\n[[series]]\nlabel = \"g\"\nscheme = \"{scheme}\"\n"
            ),
        )
        .unwrap();
        let out = dir.join("out");
        let err = refused(&[
            "sweep",
            file.to_str().unwrap(),
            "--quick",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(err.contains(want) && err.contains("bad"), "{err}");
        assert!(!out.exists(), "nothing is written before the check");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
