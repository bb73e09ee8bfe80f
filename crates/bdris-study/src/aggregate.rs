//! Aggregation of a figure's records into points of its curves (mean, standard error,
//! feasible fraction per x and series) and the figure's CSV.

use crate::curve::CurvePoint;
use crate::error::{Msg, StudyError};
use crate::gain::{GainPoint, gain_point};
use crate::records::{Record, check_records, definition_hash, read_records, results_files};
use crate::report::Reporter;
use crate::sweep::{Kind, Sweep};
use crate::task::TaskId;
use std::collections::BTreeMap;
use std::path::Path;

/// Aggregates a sweep directory's records into `NAME.csv` and draws its plots
/// (`NAME.png`, `.svg`, `.pdf`, `.tex`; [`crate::plot::draw`]).
pub fn publish(dir: &Path, s: &Sweep, report: &dyn Reporter) -> Result<(), StudyError> {
    let (points, gains) = aggregate_msg(dir, s, report).map_err(StudyError::Failed)?;
    let stem = dir.join(s.dir_name());
    crate::plot::draw(&stem, s, &points)?;
    if !gains.is_empty() {
        crate::plot::draw_gains(&gain_stem(dir, s), s, &gains)?;
    }
    Ok(())
}

/// Where a sweep's gain panel goes: `NAME-gain` (`.csv`, `.png`, `.svg`, `.pdf`, `.tex`).
pub fn gain_stem(dir: &Path, s: &Sweep) -> std::path::PathBuf {
    dir.join(format!("{}-gain", s.dir_name()))
}

/// Reads a sweep directory's records and writes its CSV (`NAME.csv`, [`crate::figure_csv`]);
/// returns the points to plot. Every record must belong to the directory's `sweep.json`;
/// a task recorded twice counts once if both records agree (the solve time aside).
/// With paired series it also writes `NAME-gain.csv` ([`crate::gain`]).
pub fn aggregate(
    dir: &Path,
    s: &Sweep,
    report: &dyn Reporter,
) -> Result<Vec<CurvePoint>, StudyError> {
    aggregate_msg(dir, s, report)
        .map(|(points, _)| points)
        .map_err(StudyError::Failed)
}

fn aggregate_msg(
    dir: &Path,
    s: &Sweep,
    report: &dyn Reporter,
) -> Msg<(Vec<CurvePoint>, Vec<GainPoint>)> {
    let mut records: BTreeMap<TaskId, Record> = BTreeMap::new();
    // Every record must belong to the sweep this directory's sweep.json defines: no
    // mean is ever taken over records of two runs.
    let sp = dir.join("sweep.json");
    let hash = std::fs::read_to_string(&sp)
        .map(|text| definition_hash(&text))
        .map_err(|e| format!("{}: {e}", sp.display()))?;
    let mut repeated = 0;
    for p in results_files(dir) {
        let rs = read_records(&p, report)?;
        check_records(&p, &rs, &hash, |_| true)?;
        for r in rs {
            let task = r.task();
            match records.get(&task) {
                None => {
                    records.insert(task, r);
                }
                // The same task twice (an overlapping merge): one result, if they agree
                // on it (the solve time aside, a measurement).
                Some(old) => {
                    let same = Record {
                        time_s: old.time_s,
                        ..r.clone()
                    } == *old;
                    if !same {
                        return Err(format!(
                            "{}: task ({task}) is recorded twice with different results: the directory mixes runs",
                            p.display(),
                        ));
                    }
                    repeated += 1;
                }
            }
        }
    }
    if repeated > 0 {
        report.note(&format!(
            "{}: {repeated} task(s) recorded twice with the same result, counted once",
            dir.display()
        ));
    }
    let mut points = Vec::new();
    // Sum-rate and convergence figures with paired series: every series' value per
    // realization, by point, for the gains.
    let mut by_realization: BTreeMap<(usize, usize), BTreeMap<usize, f64>> = BTreeMap::new();
    let paired = s.series.iter().any(|x| x.paired.is_some());
    for ci in 0..s.curves().len() {
        let si = s.series_of_curve(ci);
        for (xi, &xv) in s.x.iter().enumerate() {
            // Mbit/s = bit/s/Hz × the bandwidth of this series at this point (its
            // overrides and the swept value included) / 1e6.
            let at = if s.kind == Kind::Convergence { 0 } else { xi };
            let cfg = s.config_at(si, at)?;
            let bw = cfg.bandwidth_hz / 1e6;
            let impedances = s
                .scheme_name_at(si, at)
                .parse::<bdris_system::schemes::Scheme>()
                .map_err(|e| e.to_string())?
                .tunable_impedances(cfg.ris_elements);
            let vals: Vec<(&Record, f64)> = records
                .values()
                .filter(|r| {
                    r.series == si
                        && if s.kind == Kind::Convergence {
                            r.x == 0
                        } else {
                            r.x == xi
                        }
                })
                .filter_map(|r| {
                    Some(match (&r.trace, &r.outage, s.kind) {
                        (Some(t), _, Kind::Convergence) => (r, t[xi] * bw),
                        // Outage fractions are plotted as they are; curve 2i is QoS.
                        (_, Some(o), Kind::Outage(_)) => {
                            (r, if ci % 2 == 0 { o.qos } else { o.eh })
                        }
                        (_, None, Kind::Outage(_)) => return None,
                        _ => (r, r.sum_rate_bps_hz * bw),
                    })
                })
                .collect();
            if vals.is_empty() {
                continue;
            }
            if paired && !matches!(s.kind, Kind::Outage(_)) {
                by_realization.insert((si, xi), vals.iter().map(|v| (v.0.r, v.1)).collect());
            }
            let n = vals.len() as f64;
            let mean = vals.iter().map(|v| v.1).sum::<f64>() / n;
            let var = if vals.len() > 1 {
                vals.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (n - 1.0)
            } else {
                0.0
            };
            points.push(CurvePoint {
                series: ci,
                x: xv,
                impedances,
                mean,
                stderr: (var / n).sqrt(),
                feasible: vals.iter().filter(|v| v.0.feasible).count() as f64 / n,
                count: vals.len(),
                ao_iterations: vals.iter().map(|v| v.0.ao_iterations as f64).sum::<f64>() / n,
                time_s: vals.iter().map(|v| v.0.time_s).sum::<f64>() / n,
            });
        }
    }
    // Outage figures: the mean and standard error are of the outage fraction.
    let (mean_col, stderr_col) = match s.kind {
        Kind::Outage(_) => ("mean_outage", "stderr_outage"),
        _ => ("mean_sum_rate_mbps", "stderr_mbps"),
    };
    let curves = s.curves();
    let rows: Vec<crate::figure_csv::Row> = points
        .iter()
        .map(|p| crate::figure_csv::Row {
            label: curves[p.series].clone(),
            scheme: s.series[s.series_of_curve(p.series)].scheme.clone(),
            point: p.clone(),
        })
        .collect();
    let stem = dir.join(s.dir_name());
    crate::figure_csv::write(&stem.with_extension("csv"), mean_col, stderr_col, &rows)?;
    let gains = paired_gains(s, &by_realization);
    if !gains.is_empty() {
        let csv = gain_stem(dir, s).with_extension("csv");
        crate::figure_csv::write_gains(&csv, s, &gains)?;
    }
    Ok((points, gains))
}

/// Every paired series' gain over its reference at every x where both have records,
/// over the realizations both have.
fn paired_gains(
    s: &Sweep,
    values: &BTreeMap<(usize, usize), BTreeMap<usize, f64>>,
) -> Vec<GainPoint> {
    let mut gains = Vec::new();
    for (si, series) in s.series.iter().enumerate() {
        let Some(reference) = &series.paired else {
            continue;
        };
        let Some(ri) = s.series.iter().position(|o| &o.label == reference) else {
            continue;
        };
        for (xi, &x) in s.x.iter().enumerate() {
            let (Some(a), Some(b)) = (values.get(&(si, xi)), values.get(&(ri, xi))) else {
                continue;
            };
            let diffs: Vec<f64> = a
                .iter()
                .filter_map(|(r, va)| b.get(r).map(|vb| va - vb))
                .collect();
            if !diffs.is_empty() {
                gains.push(gain_point(si, ri, x, &diffs));
            }
        }
    }
    gains
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::{OutageRecord, definition_hash};
    use crate::report::Quiet;
    use std::sync::Mutex;

    /// A reporter that keeps its notes.
    #[derive(Default)]
    struct Notes(Mutex<Vec<String>>);

    impl Reporter for Notes {
        fn note(&self, line: &str) {
            self.0.lock().unwrap().push(line.to_string());
        }
    }

    /// A fresh sweep directory holding `sweep.json` and the records as `results.jsonl`
    /// (each stamped with that definition's hash).
    fn dir_with(name: &str, s: &Sweep, records: &[Record]) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("bdris-aggregate-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let def = crate::sweep_file::render(s);
        std::fs::write(d.join("sweep.json"), &def).unwrap();
        let hash = definition_hash(&def);
        let lines: Vec<String> = records
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.sweep = Some(hash.clone());
                serde_json::to_string(&r).unwrap()
            })
            .collect();
        std::fs::write(d.join("results.jsonl"), lines.join("\n") + "\n").unwrap();
        d
    }

    fn record(series: usize, x: usize, r: usize, rate: f64) -> Record {
        Record {
            series,
            x,
            r,
            feasible: rate > 0.0,
            sum_rate_bps_hz: rate,
            ao_iterations: 2 + r,
            time_s: 0.5,
            trace: None,
            outage: None,
            sweep: None,
            resolve: None,
        }
    }

    fn sweep(text: &str) -> Sweep {
        crate::sweep_file::parse(text, "test", "t").unwrap()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    /// Each point's bandwidth is its own (Mbit/s = bit/s/Hz × the bandwidth at that x,
    /// here the swept field), the mean and standard error are the sample's, the feasible
    /// fraction and the AO iterations the records' means (a single record: no spread);
    /// `aggregate` returns what the CSV holds.
    #[test]
    fn a_point_is_its_records_at_its_own_bandwidth() {
        let s = sweep(
            "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"bandwidth_hz\"\nvalues = [1e6, 3e6, 2e6]\n[[series]]\nlabel = \"a\"\n",
        );
        let rates = [[2.0, 4.0, 0.0], [1.0, 1.5, 5.0]];
        let mut recs: Vec<Record> = (0..2)
            .flat_map(|x| (0..3).map(move |r| record(0, x, r, rates[x][r])))
            .collect();
        recs.push(record(0, 2, 0, 1.25));
        let d = dir_with("bandwidth", &s, &recs);
        let points = aggregate(&d, &s, &Quiet).unwrap();
        assert_eq!(points.len(), 3);
        let single = &points[2];
        assert!(close(single.mean, 2.5) && single.stderr == 0.0 && single.count == 1);
        for (xi, p) in points.iter().take(2).enumerate() {
            let bw = [1.0, 3.0][xi];
            let v: Vec<f64> = rates[xi].iter().map(|r| r * bw).collect();
            let mean = v.iter().sum::<f64>() / 3.0;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
            assert!(close(p.mean, mean), "x {xi}: {} vs {mean}", p.mean);
            assert!(close(p.stderr, sd / 3f64.sqrt()), "x {xi}");
            assert_eq!(p.count, 3);
            let feasible = rates[xi].iter().filter(|r| **r > 0.0).count() as f64 / 3.0;
            assert!(close(p.feasible, feasible), "x {xi}");
            assert!(close(p.ao_iterations, 3.0) && close(p.time_s, 0.5));
        }
        let rows = crate::figure_csv::read(&d.join("t.csv")).unwrap();
        assert_eq!(rows.len(), 3);
        assert!(close(rows[1].point.mean, points[1].mean));
        let _ = std::fs::remove_dir_all(d);
    }

    /// Every point carries its surface's tunable impedances at its L: on a group-size
    /// axis each x's own scheme (band:1 is the tree, 2L − 1; band:3 has 4L − 6), and a
    /// fixed scheme's at every x (b1: L).
    #[test]
    fn points_carry_their_tunable_impedances() {
        let s = sweep(
            "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"group_size\"\nvalues = [1, 3]\n[[series]]\nlabel = \"a\"\nscheme = \"band\"\n[[series]]\nlabel = \"b\"\nscheme = \"group\"\n",
        );
        let recs: Vec<Record> = (0..2)
            .flat_map(|series| (0..2).map(move |x| record(series, x, 0, 1.0)))
            .collect();
        let d = dir_with("impedances", &s, &recs);
        let points = aggregate(&d, &s, &Quiet).unwrap();
        let l = 30;
        let got: Vec<(usize, f64, usize)> = points
            .iter()
            .map(|p| (p.series, p.x, p.impedances))
            .collect();
        assert_eq!(
            got,
            vec![
                (0, 1.0, 2 * l - 1),
                (0, 3.0, 4 * l - 6),
                (1, 1.0, l),
                (1, 3.0, 3 * l)
            ]
        );
        let rows = crate::figure_csv::read(&d.join("t.csv")).unwrap();
        assert_eq!(rows[1].point.impedances, 4 * l - 6);
        let _ = std::fs::remove_dir_all(d);
        let fixed = sweep(
            "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"ris_elements\"\nvalues = [16, 20]\n[[series]]\nlabel = \"a\"\nscheme = \"b1\"\n",
        );
        let d = dir_with(
            "impedances-l",
            &fixed,
            &[record(0, 0, 0, 1.0), record(0, 1, 0, 1.0)],
        );
        let points = aggregate(&d, &fixed, &Quiet).unwrap();
        assert_eq!(
            points.iter().map(|p| p.impedances).collect::<Vec<_>>(),
            vec![16, 20]
        );
        let _ = std::fs::remove_dir_all(d);
    }

    /// A convergence figure's point at iteration i is the mean of the traces' i-th
    /// values, from the records at x = 0 (its only point), per series.
    #[test]
    fn convergence_points_are_the_traces_means() {
        let s = sweep(
            "title = \"t\"\nkind = \"convergence\"\n[base]\nset = { bandwidth_hz = 2e6 }\n[[series]]\nlabel = \"a\"\n[[series]]\nlabel = \"b\"\nscheme = \"b1\"\n",
        );
        let iters = s.x.len();
        let trace = |series: usize, r: usize| -> Vec<f64> {
            (0..iters)
                .map(|i| (1 + series) as f64 + 0.1 * i as f64 + r as f64)
                .collect()
        };
        let recs: Vec<Record> = (0..2)
            .flat_map(|series| {
                (0..2).map(move |r| Record {
                    trace: Some(trace(series, r)),
                    ..record(series, 0, r, 1.0)
                })
            })
            .collect();
        let d = dir_with("convergence", &s, &recs);
        let points = aggregate(&d, &s, &Quiet).unwrap();
        assert_eq!(points.len(), 2 * iters);
        let bw = s.base_config().unwrap().bandwidth_hz / 1e6;
        assert_eq!(bw, 2.0);
        for p in &points {
            let i = s.x.iter().position(|&x| x == p.x).unwrap();
            let want = (trace(p.series, 0)[i] + trace(p.series, 1)[i]) / 2.0 * bw;
            assert!(
                close(p.mean, want),
                "series {} x {}: {} vs {want}",
                p.series,
                p.x,
                p.mean
            );
            assert_eq!(p.count, 2);
        }
        let _ = std::fs::remove_dir_all(d);
    }

    /// An outage figure has a QoS curve (2i) and an EH curve (2i + 1) per series, each
    /// the mean outage fraction of its records; a record without an outage is not
    /// counted.
    #[test]
    fn outage_curves_are_the_qos_and_eh_fractions() {
        let s = sweep(
            "title = \"t\"\nkind = \"outage-covariance\"\n[x]\nkey = \"csi_error_ratio\"\nvalues = [0.05]\n[[series]]\nlabel = \"a\"\n",
        );
        let outage = |qos: f64, eh: f64| {
            Some(OutageRecord {
                draws: 10,
                qos,
                eh,
                true_sum_rate_bps_hz: 1.0,
            })
        };
        let recs = vec![
            Record {
                outage: outage(0.1, 0.4),
                ..record(0, 0, 0, 1.0)
            },
            Record {
                outage: outage(0.3, 0.0),
                ..record(0, 0, 1, 1.0)
            },
            record(0, 0, 2, 1.0),
        ];
        let d = dir_with("outage", &s, &recs);
        let points = aggregate(&d, &s, &Quiet).unwrap();
        assert_eq!(points.len(), 2);
        assert_eq!((points[0].series, points[1].series), (0, 1));
        assert!(close(points[0].mean, 0.2) && close(points[1].mean, 0.2));
        assert!(close(points[0].stderr, (0.02f64).sqrt() / 2f64.sqrt()));
        assert!(close(points[1].stderr, (0.08f64).sqrt() / 2f64.sqrt()));
        assert!(points.iter().all(|p| p.count == 2));
        let csv = std::fs::read_to_string(d.join("t.csv")).unwrap();
        assert!(
            csv.lines()
                .next()
                .unwrap()
                .contains(",mean_outage,stderr_outage,"),
            "{csv}"
        );
        let _ = std::fs::remove_dir_all(d);
    }

    /// A task recorded twice counts once when both records agree but for the solve time
    /// (with a note giving the count), and is an error when they differ; without a
    /// repeat there is no note.
    #[test]
    fn a_task_recorded_twice_counts_once_or_is_refused() {
        let s = sweep(
            "title = \"t\"\nkind = \"sum-rate\"\n[x]\nkey = \"p_max_dbm\"\nvalues = [30]\n[[series]]\nlabel = \"a\"\n",
        );
        let once = [record(0, 0, 0, 2.0), record(0, 0, 1, 4.0)];
        let notes = Notes::default();
        let d = dir_with("once", &s, &once);
        aggregate(&d, &s, &notes).unwrap();
        assert!(
            notes.0.lock().unwrap().is_empty(),
            "{:?}",
            notes.0.lock().unwrap()
        );
        let _ = std::fs::remove_dir_all(d);

        let mut twice = once.to_vec();
        twice.push(Record {
            time_s: 9.0,
            ..record(0, 0, 1, 4.0)
        });
        let notes = Notes::default();
        let d = dir_with("twice", &s, &twice);
        let points = aggregate(&d, &s, &notes).unwrap();
        assert_eq!(points[0].count, 2);
        assert!(close(
            points[0].mean,
            3.0 * s.base_config().unwrap().bandwidth_hz / 1e6
        ));
        let said = notes.0.lock().unwrap().clone();
        assert_eq!(said.len(), 1, "{said:?}");
        assert!(said[0].contains(": 1 task(s) recorded twice"), "{said:?}");
        let _ = std::fs::remove_dir_all(d);

        twice.push(record(0, 0, 0, 2.5));
        let d = dir_with("differ", &s, &twice);
        let e = aggregate(&d, &s, &Quiet).unwrap_err().to_string();
        assert!(e.contains("recorded twice with different results"), "{e}");
        let _ = std::fs::remove_dir_all(d);
    }
}
