//! The resumable and shardable runner of sweeps.
//!
//! A task is one (series, point, realization) of a sweep ([`TaskId`]; for convergence
//! sweeps one (series, realization)). Its channel realization is
//! `(seed, stream_id([fig, point, r]))`, the same for every series of a point (paired
//! comparisons), and the solver's seed is the same stream id, so a task's record depends
//! on nothing but its identity: results are identical for any thread count, order or
//! split into shards. Each finished task is appended to `OUT/NAME/results*.jsonl` at once.

use crate::aggregate::publish;
use crate::chain::{chained, run_chain};
use crate::error::{Msg, StudyError};
use crate::point::TaskSettings;
use crate::records::{Record, check_records, definition_hash, read_records};
use crate::report::{Reporter, Stderr};
use crate::solve::run_task;
use crate::sweep::{Kind, Sweep, format_value};
use crate::task::{RESULTS_FILE, Shard, TaskId, points_per_series, tasks};
use bdris_system::Effort;
use bdris_system::schemes::Scheme;
use bdris_system::stage1::Stage1Engine;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How a run goes: realizations, output directory, threads, resume, shard, seed and how
/// every point is solved, and who hears about it.
///
/// ```
/// use bdris_study::{RunOptions, report::Quiet};
/// let opts = RunOptions {
///     realizations: 2,
///     out: std::env::temp_dir().join("my-study"),
///     reporter: std::sync::Arc::new(Quiet),
///     ..RunOptions::default()
/// };
/// assert_eq!(opts.seed, 1);
/// ```
pub struct RunOptions {
    /// Realizations per point (default 100).
    pub realizations: usize,
    /// A quick run: fewer AO iterations and Stage-3 steps per solve, fewer outage draws
    /// (the sweeps themselves are made quick by [`crate::sweep::quick`]).
    pub quick: bool,
    /// Output directory: each sweep writes `out/NAME/` (default `results`).
    pub out: PathBuf,
    /// Worker threads; `None`: all cores. Results do not depend on it.
    pub threads: Option<usize>,
    /// Continue the results already in the output directory (the same sweep only);
    /// without it, a directory that holds results is an error.
    pub resume: bool,
    /// Run only this share of the tasks (merge the shards with [`crate::merge`]).
    pub shard: Option<Shard>,
    /// Base seed of the channel realizations (default 1).
    pub seed: u64,
    /// Search effort of every solve.
    pub effort: Effort,
    /// Stage-1 engine of every solve (a series may name its own).
    pub stage1: Stage1Engine,
    /// Who hears the run's notes and progress (default [`Stderr`]).
    pub reporter: Arc<dyn Reporter>,
    /// Stop with an error after this many records are written, as a kill would (for
    /// tests of resume).
    pub stop_after: Option<usize>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            realizations: 100,
            quick: false,
            out: PathBuf::from("results"),
            threads: None,
            resume: false,
            shard: None,
            seed: 1,
            effort: Effort::default(),
            stage1: Stage1Engine::default(),
            reporter: Arc::new(Stderr::default()),
            stop_after: None,
        }
    }
}

impl RunOptions {
    fn task_settings(&self) -> TaskSettings {
        TaskSettings {
            seed: self.seed,
            quick: self.quick,
            effort: self.effort,
            stage1: self.stage1,
        }
    }
}

/// The sweep as written to `sweep.json` beside the results.
#[derive(Serialize)]
struct SweepFile<'a> {
    sweep: &'a Sweep,
    realizations: usize,
    quick: bool,
    seed: u64,
    base_preset: &'a str,
    effort: Effort,
    stage1: Stage1Engine,
}

/// Every point of a sweep, checked before anything runs: its scenario validates and its
/// scheme exists on its surface (group:7 on L = 8 would fail mid-run). An error names the
/// sweep, the series and the x value.
fn check_points(s: &Sweep) -> Msg<()> {
    for (si, series) in s.series.iter().enumerate() {
        for xi in 0..points_per_series(s) {
            let at = || {
                let x = match &s.x_key {
                    Some(k) if s.kind != Kind::Convergence => {
                        format!(", {k} = {}", format_value(k, s.x[xi]))
                    }
                    _ => String::new(),
                };
                format!("{}: series `{}`{x}", s.dir_name(), series.label)
            };
            let cfg = s.config_at(si, xi).map_err(|e| format!("{}: {e}", at()))?;
            let scenario = cfg.validate().map_err(|e| format!("{}: {e}", at()))?;
            let scheme: Scheme = s
                .scheme_name_at(si, xi)
                .parse()
                .map_err(|e: bdris_system::SystemError| format!("{}: {e}", at()))?;
            if let Some(arch) = scheme.architecture() {
                arch.manifold(scenario.config().ris_elements)
                    .map_err(|e| format!("{}: {e}", at()))?;
            }
        }
    }
    Ok(())
}

/// Runs `sweeps` one after the other into `opts.out`, each into its directory: the
/// definition (`sweep.json`), the records (`results.jsonl`, or the shard's file), and
/// unless sharded the CSV and plots ([`publish`]). Every point is checked first, so a bad
/// point is an error before hours of solving; an infeasible point is a record.
///
/// ```no_run
/// let s = bdris_study::shipped::figure(6, true)?;
/// let opts = bdris_study::RunOptions { realizations: 2, quick: true, ..Default::default() };
/// bdris_study::run(&[s], &opts)?; // results/fig6/fig6.csv, .png, .pdf, .tex
/// # Ok::<(), bdris_study::StudyError>(())
/// ```
pub fn run(sweeps: &[Sweep], opts: &RunOptions) -> Result<(), StudyError> {
    if opts.realizations == 0 {
        return Err(StudyError::invalid("realizations: must be ≥ 1"));
    }
    for s in sweeps {
        check_points(s).map_err(StudyError::Invalid)?;
    }
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = opts.threads {
            b = b.num_threads(n);
        }
        b.build()
            .map_err(|e| StudyError::invalid(format!("threads: {e}")))?
    };
    for s in sweeps {
        run_one(s, opts, &pool).map_err(StudyError::Failed)?;
        if opts.shard.is_none() {
            publish(&opts.out.join(s.dir_name()), s, opts.reporter.as_ref())?;
        }
    }
    Ok(())
}

/// The definition text of a run of `s` (`sweep.json`): every setting that changes a
/// record is in it, so its hash identifies the records of this run.
fn definition(s: &Sweep, opts: &RunOptions) -> String {
    let sweep_file = SweepFile {
        sweep: s,
        realizations: opts.realizations,
        quick: opts.quick,
        seed: opts.seed,
        // The paper's figures: "default", so that their sweep.json and record hashes
        // stay those of every earlier run; a user sweep: its own base.
        base_preset: s.base.as_ref().map_or("default", |b| b.preset.as_str()),
        effort: opts.effort,
        stage1: opts.stage1,
    };
    serde_json::to_string_pretty(&sweep_file).expect("serializable")
}

/// Cuts a results file after its last complete line (a run killed mid-write leaves a
/// partial line; the appended records must start on a line of their own). Returns
/// whether anything was cut.
pub(crate) fn cut_partial_line(path: &Path) -> Msg<bool> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if keep < bytes.len() {
        crate::files::write_atomic(path, &bytes[..keep])?;
    }
    Ok(keep < bytes.len())
}

/// The tasks already recorded in `path` (none if it does not exist): only with
/// `resume`, only records of this definition (`hash`) and inside its task set.
fn finished(
    path: &Path,
    resume: bool,
    hash: &str,
    task_set: &HashSet<TaskId>,
    report: &dyn Reporter,
) -> Msg<HashSet<TaskId>> {
    if !path.exists() {
        return Ok(HashSet::new());
    }
    if !resume {
        return Err(format!(
            "{} already holds results: rerun with --resume to continue it, or remove it",
            path.display()
        ));
    }
    cut_partial_line(path)?;
    let records = read_records(path, report)?;
    check_records(path, &records, hash, |r| task_set.contains(&r.task()))?;
    Ok(records.iter().map(Record::task).collect())
}

/// The tasks a run still has to solve, and for a chained sweep the realizations it
/// solves again. Chained sweeps run one task per realization (sharded by realization);
/// a realization with any record missing is solved again, whole (the records are
/// deterministic), and only the missing records are written. Other sweeps run one task
/// per point, sharded by task index.
fn pending(
    s: &Sweep,
    all: &[TaskId],
    done: &HashSet<TaskId>,
    realizations: usize,
    shard: Option<Shard>,
) -> (Vec<TaskId>, Vec<usize>) {
    let in_shard = |i: usize| shard.is_none_or(|sh| sh.holds(i));
    let chains: Vec<usize> = if chained(s) {
        (0..realizations)
            .filter(|&r| in_shard(r))
            .filter(|&r| all.iter().any(|t| t.realization == r && !done.contains(t)))
            .collect()
    } else {
        Vec::new()
    };
    let tasks: Vec<TaskId> = all
        .iter()
        .enumerate()
        .filter(|&(i, t)| {
            !done.contains(t)
                && if chained(s) {
                    chains.contains(&t.realization)
                } else {
                    in_shard(i)
                }
        })
        .map(|(_, t)| *t)
        .collect();
    (tasks, chains)
}

/// Runs the tasks of one sweep into its directory (not its CSV and plots).
fn run_one(s: &Sweep, opts: &RunOptions, pool: &rayon::ThreadPool) -> Msg<()> {
    let report = opts.reporter.as_ref();
    let fig = s.dir_name();
    let dir = opts.out.join(&fig);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join(opts.shard.map_or(RESULTS_FILE.into(), |sh| sh.file_name()));
    let definition = definition(s, opts);
    let hash = definition_hash(&definition);
    let all = tasks(s, opts.realizations);
    let task_set: HashSet<TaskId> = all.iter().copied().collect();
    let done = finished(&path, opts.resume, &hash, &task_set, report)?;
    let sweep_path = dir.join("sweep.json");
    if opts.resume && sweep_path.exists() {
        let old = std::fs::read_to_string(&sweep_path)
            .map_err(|e| format!("{}: {e}", sweep_path.display()))?;
        if old != definition {
            return Err(format!(
                "{}: another sweep definition was run here (seed, realizations, --quick, --effort, --stage1 or the figure's points differ); --resume continues only the same sweep: use another --out",
                sweep_path.display()
            ));
        }
    }
    crate::files::write_atomic(&sweep_path, definition.as_bytes())?;
    let (pending, chains) = pending(s, &all, &done, opts.realizations, opts.shard);
    report.note(&format!(
        "{fig}: {} — {} series × {} points × {} realizations; {} tasks to run{}",
        s.title,
        s.series.len(),
        points_per_series(s),
        opts.realizations,
        pending.len(),
        if done.is_empty() {
            String::new()
        } else {
            format!(" ({} already done)", done.len())
        }
    ));
    report.note(&format!(
        "  x = {} ({}); series: {}",
        s.x.iter()
            .map(|&x| crate::sweep::number_text(x))
            .collect::<Vec<_>>()
            .join(", "),
        s.x_label,
        s.series
            .iter()
            .map(|x| format!("{} [{}]", x.label, x.scheme))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let writer = Mutex::new(file);
    report.start(&fig, pending.len() as u64);
    let written = AtomicUsize::new(0);
    let run = opts.task_settings();
    let write = |mut rec: Record| -> Msg<()> {
        if done.contains(&rec.task()) {
            return Ok(());
        }
        rec.sweep = Some(hash.clone());
        // A quick run caps Stage 3's CG too, which `bdris solve` has no option for.
        if !opts.quick {
            rec.resolve = Some(crate::point::resolve_command(s, rec.task(), run)?);
        }
        let line = serde_json::to_string(&rec).expect("serializable");
        let mut f = writer.lock().expect("writer lock");
        writeln!(f, "{line}")
            .and_then(|()| f.flush())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        drop(f);
        report.task_done();
        let n = written.fetch_add(1, Ordering::SeqCst) + 1;
        if opts.stop_after.is_some_and(|k| n >= k) {
            return Err(format!("stopped after {n} records (stop_after)"));
        }
        if report.cancelled() {
            return Err(format!(
                "{fig}: interrupted after {n} records; they are kept in {} (resume continues)",
                path.display()
            ));
        }
        Ok(())
    };
    let result: Msg<()> = pool.install(|| {
        if chained(s) {
            chains
                .par_iter()
                .try_for_each(|&r| run_chain(s, r, run, &write))
        } else {
            pending
                .par_iter()
                .try_for_each(|&t| write(run_task(s, t, run)?))
        }
    });
    report.finish();
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("bdris-study-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_partial_last_line_is_cut_and_complete_files_are_kept() {
        let d = tmp("cut");
        let p = d.join("results.jsonl");
        std::fs::write(&p, "{\"a\":1}\n{\"b\":").unwrap();
        assert!(cut_partial_line(&p).unwrap());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "{\"a\":1}\n");
        assert!(!cut_partial_line(&p).unwrap());
        std::fs::write(&p, "no line break at all").unwrap();
        assert!(cut_partial_line(&p).unwrap());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "");
        std::fs::remove_dir_all(&d).ok();
    }

    /// Shards split the work without overlap and together cover it; a chained sweep is
    /// split by realization, whole, and resumes every realization with a missing record.
    #[test]
    fn shards_and_resume_pick_the_right_tasks() {
        let s = crate::shipped::figure(6, true).unwrap();
        assert!(chained(&s));
        let all = tasks(&s, 5);
        let none = HashSet::new();
        let mut seen = HashSet::new();
        for i in 0..3 {
            let (t, chains) = pending(&s, &all, &none, 5, Shard::new(i, 3));
            assert!(chains.iter().all(|r| r % 3 == i));
            assert!(t.iter().all(|t| chains.contains(&t.realization)));
            for x in t {
                assert!(seen.insert(x), "{x} in two shards");
            }
        }
        assert_eq!(seen.len(), all.len());
        // One record of realization 2 missing: realization 2 reruns, its other records
        // are not pending.
        let missing = TaskId::new(1, 0, 2);
        let done: HashSet<TaskId> = all.iter().copied().filter(|&t| t != missing).collect();
        let (t, chains) = pending(&s, &all, &done, 5, None);
        assert_eq!((t, chains), (vec![missing], vec![2]));
        // A sweep that is not chained is sharded by task index.
        let c = crate::shipped::figure(5, true).unwrap();
        assert!(!chained(&c));
        let all = tasks(&c, 2);
        let (t, chains) = pending(&c, &all, &none, 2, Shard::new(1, 2));
        assert!(chains.is_empty());
        let want: Vec<TaskId> = all.iter().copied().skip(1).step_by(2).collect();
        assert_eq!(t, want);
    }

    #[test]
    fn results_are_refused_without_resume_and_foreign_records_with_it() {
        let d = tmp("finished");
        let p = d.join("results.jsonl");
        let s = crate::shipped::figure(6, true).unwrap();
        let set: HashSet<TaskId> = tasks(&s, 2).into_iter().collect();
        let q = crate::report::Quiet;
        assert!(finished(&p, false, "h", &set, &q).unwrap().is_empty());
        let rec = |sweep: &str, r: usize| {
            serde_json::to_string(&Record {
                series: 0,
                x: 0,
                r,
                feasible: true,
                sum_rate_bps_hz: 1.0,
                ao_iterations: 1,
                time_s: 0.1,
                trace: None,
                outage: None,
                sweep: Some(sweep.into()),
                resolve: None,
            })
            .unwrap()
        };
        std::fs::write(&p, format!("{}\n{}", rec("h", 0), &rec("h", 1)[..20])).unwrap();
        let e = finished(&p, false, "h", &set, &q).unwrap_err();
        assert!(e.contains("--resume"), "{e}");
        let done = finished(&p, true, "h", &set, &q).unwrap();
        assert_eq!(done, HashSet::from([TaskId::new(0, 0, 0)]));
        let e = finished(&p, true, "other", &set, &q).unwrap_err();
        assert!(e.contains("another sweep definition"), "{e}");
        std::fs::write(&p, format!("{}\n", rec("h", 7))).unwrap();
        let e = finished(&p, true, "h", &set, &q).unwrap_err();
        assert!(e.contains("outside this sweep"), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}
