//! The result records of a figure run (`results*.jsonl`, one line per finished task) and
//! reading them back.

use crate::error::Msg;
use crate::report::Reporter;
use crate::task::TaskId;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One finished task.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Record {
    /// Series index.
    pub series: usize,
    /// Point index (0 for convergence figures).
    pub x: usize,
    /// Realization.
    pub r: usize,
    /// A feasible design was found.
    pub feasible: bool,
    /// Worst-case sum-rate, bit/s/Hz (0 when infeasible).
    pub sum_rate_bps_hz: f64,
    /// AO iterations.
    pub ao_iterations: usize,
    /// Solve time, s (not part of the bit-exact comparison).
    pub time_s: f64,
    /// Convergence figures: sum-rate after each AO iteration, padded with the last value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace: Option<Vec<f64>>,
    /// Outage figures: the design's outage under sampled errors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outage: Option<OutageRecord>,
    /// The hash of the sweep definition (`sweep.json`) the record belongs to, so a resume
    /// or a merge can refuse records of another run ([`definition_hash`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
    /// The `bdris solve` command that solves this point's instance alone (the same
    /// channel, scheme and solver seed; a chained sweep's point may be higher than that
    /// cold solve, since it also starts from its neighbours' designs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolve: Option<String>,
}

impl Record {
    /// The task this record is the result of.
    pub fn task(&self) -> TaskId {
        TaskId::new(self.series, self.x, self.r)
    }
}

/// FNV-1a (64 bits, hex) of a sweep definition's text as written to `sweep.json`: every
/// setting that changes a record (the figure's points and series, realizations, quick,
/// seed, effort) is in that text.
pub fn definition_hash(sweep_json: &str) -> String {
    fnv1a(sweep_json.as_bytes())
}

/// FNV-1a (64 bits) of some bytes, as 16 hex digits (the solution file's hash).
pub use bdris_system::solution_file::fnv1a;

/// Checks that every record belongs to the sweep of hash `hash` and lies inside its task
/// set (`in_range`); the error names the file and what differs.
pub(crate) fn check_records(
    path: &Path,
    records: &[Record],
    hash: &str,
    in_range: impl Fn(&Record) -> bool,
) -> Msg<()> {
    if let Some(r) = records.iter().find(|r| r.sweep.as_deref() != Some(hash)) {
        return Err(format!(
            "{}: holds results of another sweep definition (record series {} x {} realization {} has sweep {}, this run is {hash}: the seed, realizations, --quick, --effort, --stage1 or the figure's points differ); use another --out, or remove the file",
            path.display(),
            r.series,
            r.x,
            r.r,
            r.sweep.as_deref().unwrap_or("none (an older bdris)")
        ));
    }
    if let Some(r) = records.iter().find(|r| !in_range(r)) {
        return Err(format!(
            "{}: record series {} x {} realization {} is outside this sweep's tasks",
            path.display(),
            r.series,
            r.x,
            r.r
        ));
    }
    Ok(())
}

/// Outage of one realization's design (fractions of the error draws with at least one
/// user in outage; 1 when no design was found).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct OutageRecord {
    /// Error draws.
    pub draws: usize,
    /// QoS outage fraction.
    pub qos: f64,
    /// EH outage fraction.
    pub eh: f64,
    /// Mean true sum-rate over the draws, bit/s/Hz (0 when no design).
    pub true_sum_rate_bps_hz: f64,
}

/// The records of a results file, in file order. A last line without its line break
/// (a run stopped mid-write) is ignored with a note; any other line that is not a record
/// is an error naming the file and line.
pub fn read_records(path: &Path, report: &dyn Reporter) -> Msg<Vec<Record>> {
    let text = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let text = String::from_utf8_lossy(&text);
    let lines: Vec<&str> = text.split('\n').collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Record>(line) {
            Ok(r) => out.push(r),
            // A run killed mid-write leaves a truncated last line, without its line
            // break: skip it (the task reruns).
            Err(_) if i + 1 == lines.len() => report.note(&format!(
                "{}: line {} is incomplete (a run stopped mid-write), ignored",
                path.display(),
                i + 1
            )),
            // Anywhere else a line that is not a record is damage, not an interruption.
            Err(e) => {
                return Err(format!(
                    "{}: line {}: not a record ({e}); the file is damaged",
                    path.display(),
                    i + 1
                ));
            }
        }
    }
    Ok(out)
}

/// The results files of a sweep directory (`results.jsonl`, `results.shard-i-of-n.jsonl`),
/// sorted by name.
pub fn results_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("results") && n.ends_with(".jsonl"))
        })
        .collect();
    v.sort();
    v
}
