//! Merging the shards of a run (`--shard i/n` in several directories or on several
//! machines) into one results directory.

use crate::aggregate::publish;
use crate::error::{Msg, StudyError};
use crate::records::{Record, check_records, definition_hash, read_records, results_files};
use crate::report::Reporter;
use crate::sweep::Sweep;
use crate::task::{Shard, TaskId, tasks};
use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::path::{Path, PathBuf};

/// Merges shard results of the given directories into `out` and aggregates them. Every
/// directory must exist; per figure, every shard must come from the same sweep
/// definition (one `sweep.json` text, and every record carries its hash), the shards must
/// be one complete set `0/n … (n−1)/n`, and together they must hold every task.
pub fn merge(out: &Path, dirs: &[PathBuf], report: &dyn Reporter) -> Result<(), StudyError> {
    for fig in sweep_dirs(dirs).map_err(StudyError::Failed)? {
        if let Some(s) = merge_one(out, dirs, &fig, report).map_err(StudyError::Failed)? {
            publish(&out.join(&fig), &s, report)?;
        }
    }
    Ok(())
}

/// The names of every sweep directory (one with a `sweep.json`) in any of `dirs`; an
/// error if a directory does not exist or none holds a sweep.
fn sweep_dirs(dirs: &[PathBuf]) -> Msg<BTreeSet<String>> {
    for d in dirs {
        if !d.is_dir() {
            return Err(format!("{}: no such directory", d.display()));
        }
    }
    // Every sweep directory (one with a sweep.json) of any of the directories.
    let mut names = BTreeSet::new();
    for d in dirs {
        for e in std::fs::read_dir(d).map_err(|e| format!("{}: {e}", d.display()))? {
            let p = e.map_err(|e| format!("{}: {e}", d.display()))?.path();
            if p.join("sweep.json").is_file() {
                if let Some(n) = p.file_name().and_then(|n| n.to_str()) {
                    names.insert(n.to_string());
                }
            }
        }
    }
    if names.is_empty() {
        return Err(format!(
            "no figure results (figN/sweep.json and results files) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(names)
}

/// Merges the shards of sweep directory `fig` of `dirs` into `out/fig` (its `sweep.json`
/// and one `results.jsonl`); returns the sweep as it was run, or `None` if no directory
/// holds it.
fn merge_one(out: &Path, dirs: &[PathBuf], fig: &str, report: &dyn Reporter) -> Msg<Option<Sweep>> {
    let mut records: BTreeMap<TaskId, Record> = BTreeMap::new();
    let mut definition: Option<(PathBuf, String)> = None;
    let mut shards: Vec<(Shard, PathBuf)> = Vec::new();
    let mut files: Vec<PathBuf> = Vec::new();
    for d in dirs {
        let fd = d.join(fig);
        if !fd.exists() {
            continue;
        }
        let sp = fd.join("sweep.json");
        let text = std::fs::read_to_string(&sp).map_err(|e| format!("{}: {e}", sp.display()))?;
        match &definition {
            None => definition = Some((sp, text)),
            Some((first, t0)) if *t0 != text => {
                return Err(format!(
                    "{fig}: {} and {} are different sweeps (seed, realizations, --quick, --effort, --stage1 or points differ): shards of one sweep only",
                    first.display(),
                    sp.display()
                ));
            }
            Some(_) => {}
        }
        for p in results_files(&fd) {
            let whole = Shard::new(0, 1).expect("0 < 1");
            shards.push((Shard::of_file(&p).unwrap_or(whole), p.clone()));
            files.push(p);
        }
    }
    let Some((sweep_json, text)) = definition else {
        return Ok(None);
    };
    let ns: BTreeSet<usize> = shards.iter().map(|s| s.0.count).collect();
    if ns.len() > 1 {
        return Err(format!(
            "{fig}: shards of different splits ({}): merge the shards of one --shard i/n set",
            shards
                .iter()
                .map(|(sh, _)| sh.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if let Some(&n) = ns.iter().next() {
        for i in 0..n {
            let count = shards.iter().filter(|s| s.0.index == i).count();
            if count != 1 {
                return Err(format!(
                    "{fig}: shard {i}/{n} {} (the set must be complete, each shard once)",
                    if count == 0 {
                        "is missing"
                    } else {
                        "appears twice"
                    }
                ));
            }
        }
    }
    let hash = definition_hash(&text);
    let meta: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", sweep_json.display()))?;
    let realizations = meta["realizations"].as_u64().unwrap_or(0) as usize;
    // The sweep as it was run (quick or full, shipped or a user's file).
    let s: Sweep = serde_json::from_value(meta["sweep"].clone())
        .map_err(|e| format!("{}: sweep: {e}", sweep_json.display()))?;
    let task_set: HashSet<_> = tasks(&s, realizations).into_iter().collect();
    for p in &files {
        let rs = read_records(p, report)?;
        check_records(p, &rs, &hash, |r| task_set.contains(&r.task()))?;
        for r in rs {
            records.entry(r.task()).or_insert(r);
        }
    }
    if records.len() < task_set.len() {
        return Err(format!(
            "{fig}: the shards hold {} of the sweep's {} tasks: finish them (--resume) before merging",
            records.len(),
            task_set.len()
        ));
    }
    let od = out.join(fig);
    std::fs::create_dir_all(&od).map_err(|e| format!("{}: {e}", od.display()))?;
    if sweep_json != od.join("sweep.json") {
        crate::files::write_atomic(&od.join("sweep.json"), text.as_bytes())?;
    }
    let mut out_text = String::new();
    for r in records.values() {
        out_text.push_str(&serde_json::to_string(r).expect("serializable"));
        out_text.push('\n');
    }
    // The merged file replaces the shard files in `out`: it is in place before any of
    // them is removed, so a failed write loses nothing (and a failed removal leaves
    // records the merged file repeats, which agree).
    let merged = od.join("results.jsonl");
    let shards = results_files(&od);
    crate::files::write_atomic(&merged, out_text.as_bytes())?;
    for p in shards.into_iter().filter(|p| *p != merged) {
        std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    report.note(&format!("{fig}: merged {} records", records.len()));
    Ok(Some(s))
}
