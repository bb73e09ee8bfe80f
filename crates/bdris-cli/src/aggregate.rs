//! Aggregation of a figure's records into points of its curves (mean, standard error,
//! feasible fraction per x and series) and the figure's CSV.

use crate::records::{Record, check_records, definition_hash, read_records, results_files};
use crate::sweeps::{Kind, Sweep};
use std::collections::BTreeMap;
use std::path::Path;

/// One aggregated point of a curve.
#[derive(Clone, Debug)]
pub struct Point {
    /// Curve index ([`Sweep::curves`]: the series, or two curves a series in outage
    /// figures).
    pub series: usize,
    /// x value.
    pub x: f64,
    /// Mean sum-rate, Mbit/s (infeasible counts as 0), or mean outage fraction (no design
    /// counts as 1).
    pub mean: f64,
    /// Standard error of the mean, in the unit of `mean`.
    pub stderr: f64,
    /// Feasible fraction.
    pub feasible: f64,
    /// Realizations.
    pub count: usize,
    /// Mean AO iterations.
    pub ao_iterations: f64,
    /// Mean solve time, s.
    pub time_s: f64,
}

/// Reads a figure directory's records and writes `figN.csv`; returns the points to plot.
pub fn aggregate(dir: &Path, s: &Sweep) -> Result<Vec<Point>, String> {
    let mut records: BTreeMap<(usize, usize, usize), Record> = BTreeMap::new();
    // Every record must belong to the sweep this directory's sweep.json defines: no
    // mean is ever taken over records of two runs.
    let sp = dir.join("sweep.json");
    let hash = std::fs::read_to_string(&sp)
        .map(|text| definition_hash(&text))
        .map_err(|e| format!("{}: {e}", sp.display()))?;
    let mut repeated = 0;
    for p in results_files(dir) {
        let rs = read_records(&p)?;
        check_records(&p, &rs, &hash, |_| true)?;
        for r in rs {
            let task = (r.series, r.x, r.r);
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
                            "{}: task (series {}, x {}, realization {}) is recorded twice with different results: the directory mixes runs",
                            p.display(),
                            r.series,
                            r.x,
                            r.r
                        ));
                    }
                    repeated += 1;
                }
            }
        }
    }
    if repeated > 0 {
        crate::output::note!(
            "{}: {repeated} task(s) recorded twice with the same result, counted once",
            dir.display()
        );
    }
    let mut points = Vec::new();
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
            let n = vals.len() as f64;
            let mean = vals.iter().map(|v| v.1).sum::<f64>() / n;
            let var = if vals.len() > 1 {
                vals.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (n - 1.0)
            } else {
                0.0
            };
            points.push(Point {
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
    Ok(points)
}
