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
            let bw = s.config_at(si, at)?.bandwidth_hz / 1e6;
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
