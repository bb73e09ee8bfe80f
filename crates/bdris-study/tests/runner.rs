//! The runner through the library, without the binary: a quick Fig. 6 run, the same run
//! in two shards merged, and a run stopped after two records and resumed, give the same
//! records (solve times aside) and the same CSV.

use bdris_study::report::Quiet;
use bdris_study::{RunOptions, Shard, StudyError, Sweep};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bdris-study-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(out: &Path) -> RunOptions {
    RunOptions {
        realizations: 2,
        quick: true,
        out: out.to_path_buf(),
        threads: Some(2),
        reporter: Arc::new(Quiet),
        ..RunOptions::default()
    }
}

/// The records of a run, sorted, without their solve times (a measurement).
fn records(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = bdris_study::records::results_files(&dir.join("fig6"))
        .iter()
        .flat_map(|p| bdris_study::records::read_records(p, &Quiet).unwrap())
        .map(|mut r| {
            r.time_s = 0.0;
            serde_json::to_string(&r).unwrap()
        })
        .collect();
    v.sort();
    v
}

/// The CSV without its mean-solve-time column.
fn csv(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("fig6/fig6.csv")).unwrap();
    text.lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn fig6() -> Sweep {
    bdris_study::shipped::figure(6, true).unwrap()
}

#[test]
fn shards_merged_and_a_resumed_run_equal_the_whole_run() {
    let full = tmp("full");
    bdris_study::run(&[fig6()], &opts(&full)).unwrap();
    let want = records(&full);
    assert_eq!(
        want.len(),
        2 * 3 * 2,
        "2 series × 3 points × 2 realizations"
    );
    for f in [
        "fig6.csv",
        "fig6.png",
        "fig6.svg",
        "fig6.pdf",
        "fig6.tex",
        "sweep.json",
    ] {
        assert!(full.join("fig6").join(f).exists(), "{f}");
    }
    // The gain panel: per realization BD-RIS − Benchmark-1 in Mbit/s (the same channel),
    // its mean and 95 % interval, as bdris_study::gain::gain_point computes them.
    let gains = bdris_study::figure_csv::read_gains(&full.join("fig6/fig6-gain.csv")).unwrap();
    let s = fig6();
    assert_eq!(gains.len(), s.x.len());
    let recs: Vec<bdris_study::records::Record> =
        bdris_study::records::read_records(&full.join("fig6/results.jsonl"), &Quiet).unwrap();
    let bw = s.base_config().unwrap().bandwidth_hz / 1e6;
    for (xi, row) in gains.iter().enumerate() {
        let rate = |series: usize, r: usize| {
            recs.iter()
                .find(|x| x.series == series && x.x == xi && x.r == r)
                .map(|x| x.sum_rate_bps_hz * bw)
                .unwrap()
        };
        let diffs: Vec<f64> = (0..2).map(|r| rate(0, r) - rate(1, r)).collect();
        let want = bdris_study::gain::gain_point(0, 1, s.x[xi], &diffs);
        assert_eq!(row.label, "Opt.-BD-RIS");
        assert_eq!(row.reference, "Benchmark-1 (single-connected)");
        assert_eq!(
            row.gain.mean.to_bits(),
            want.mean.to_bits(),
            "x = {}",
            s.x[xi]
        );
        let (lo, hi) = row.gain.ci95.unwrap();
        let (wlo, whi) = want.ci95.unwrap();
        assert_eq!((lo.to_bits(), hi.to_bits()), (wlo.to_bits(), whi.to_bits()));
        // The fully-connected point nests the single-connected design: no loss.
        assert!(diffs.iter().all(|d| *d >= 0.0), "{diffs:?}");
    }
    for f in [
        "fig6-gain.png",
        "fig6-gain.svg",
        "fig6-gain.pdf",
        "fig6-gain.tex",
    ] {
        assert!(full.join("fig6").join(f).exists(), "{f}");
    }
    // The CSV's means and standard errors are the records' (Mbit/s): the sample mean and
    // the sample standard deviation (n − 1) over √n, per series and point.
    let rows = bdris_study::figure_csv::read(&full.join("fig6/fig6.csv")).unwrap();
    assert_eq!(rows.len(), s.series.len() * s.x.len());
    for row in &rows {
        let p = &row.point;
        let xi = s.x.iter().position(|&x| x == p.x).unwrap();
        let v: Vec<f64> = recs
            .iter()
            .filter(|r| r.series == p.series && r.x == xi)
            .map(|r| r.sum_rate_bps_hz * bw)
            .collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert_eq!(p.count, v.len());
        assert!(
            (p.mean - mean).abs() <= 1e-12 * mean.abs(),
            "{} vs {mean}",
            p.mean
        );
        assert!(
            (p.stderr - sd / n.sqrt()).abs() <= 1e-12 * (sd / n.sqrt()),
            "stderr {} vs {}",
            p.stderr,
            sd / n.sqrt()
        );
    }
    // Again without resume: refused, nothing touched.
    let e = bdris_study::run(&[fig6()], &opts(&full)).unwrap_err();
    assert!(
        matches!(e, StudyError::Failed(_)) && e.to_string().contains("--resume"),
        "{e}"
    );

    let (a, b, merged) = (tmp("a"), tmp("b"), tmp("merged"));
    for (dir, i, threads) in [(&a, 0, 1), (&b, 1, 2)] {
        let o = RunOptions {
            shard: Shard::new(i, 2),
            threads: Some(threads),
            ..opts(dir)
        };
        bdris_study::run(&[fig6()], &o).unwrap();
        assert!(
            !dir.join("fig6/fig6.csv").exists(),
            "a shard is not aggregated"
        );
    }
    // One shard alone is an incomplete set.
    let e = bdris_study::merge(&merged, std::slice::from_ref(&a), &Quiet).unwrap_err();
    assert!(e.to_string().contains("shard 1/2 is missing"), "{e}");
    bdris_study::merge(&merged, &[a.clone(), b.clone()], &Quiet).unwrap();
    assert_eq!(records(&merged), want);
    assert_eq!(csv(&merged), csv(&full));

    let stopped = tmp("stopped");
    // On one thread the stop is exact (on two, the other chain may write one more
    // record before the error reaches it).
    let o = RunOptions {
        stop_after: Some(2),
        threads: Some(1),
        ..opts(&stopped)
    };
    let e = bdris_study::run(&[fig6()], &o).unwrap_err();
    assert!(e.to_string().contains("stopped after 2 records"), "{e}");
    assert_eq!(records(&stopped).len(), 2);
    let o = RunOptions {
        resume: true,
        ..opts(&stopped)
    };
    bdris_study::run(&[fig6()], &o).unwrap();
    assert_eq!(records(&stopped), want);
    assert_eq!(csv(&stopped), csv(&full));
    // Resuming with another seed is another sweep: refused.
    let o = RunOptions {
        resume: true,
        seed: 2,
        ..opts(&stopped)
    };
    let e = bdris_study::run(&[fig6()], &o).unwrap_err();
    assert!(e.to_string().contains("another sweep definition"), "{e}");
    for d in [full, a, b, merged, stopped] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_options_and_points_are_invalid_before_anything_runs() {
    let out = tmp("invalid");
    let o = RunOptions {
        realizations: 0,
        ..opts(&out)
    };
    assert!(matches!(
        bdris_study::run(&[fig6()], &o),
        Err(StudyError::Invalid(_))
    ));
    let mut s = fig6();
    s.series[0].scheme = "group:7".into();
    let e = bdris_study::run(&[s], &opts(&out)).unwrap_err();
    assert!(matches!(e, StudyError::Invalid(_)), "{e}");
    assert!(!out.exists(), "nothing written");
}
