//! Figure sweeps: tasks, the resumable and shardable runner, merging and aggregation.
//!
//! A task is one (series, point, realization) of a figure (for convergence figures, one
//! (series, realization)). Its channel realization is `(seed, stream_id([fig, point, r]))`,
//! the same for every series of a point (paired comparisons), and the solver's seed is
//! the same stream id, so a task's record depends on nothing but its identity: results
//! are identical for any thread count, order or split into shards. Each finished task is
//! appended to `DIR/figN/results*.jsonl` at once.

use crate::aggregate::aggregate;
use crate::plot;
use crate::records::{
    OutageRecord, Record, check_records, definition_hash, read_records, results_files,
};
use crate::sweeps::{self, CONVERGENCE_ITERS, Kind, OUTAGE_DRAWS, Sweep, format_value};
use bdris_channel::ScenarioConfig;
use bdris_channel::rng::stream_id;
use bdris_system::robustness::verify;
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::stage1::Stage1Engine;
use bdris_system::{AoSettings, Effort, Outcome};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Options of `bdris figures` and `bdris sweep`.
pub struct RunOptions {
    /// Sweeps to run (full or quick already).
    pub sweeps: Vec<Sweep>,
    /// Realizations per point.
    pub realizations: usize,
    /// Few points (first, middle, last).
    pub quick: bool,
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (rayon); `None`: all cores.
    pub threads: Option<usize>,
    /// Skip tasks already in the results file.
    pub resume: bool,
    /// Run only tasks with index ≡ i (mod n).
    pub shard: Option<(usize, usize)>,
    /// Base seed.
    pub seed: u64,
    /// Search effort of every solve.
    pub effort: Effort,
    /// Stage-1 engine of every solve.
    pub stage1: Stage1Engine,
}

/// How every point of a run is solved: the search effort and the Stage-1 engine.
#[derive(Clone, Copy, Debug)]
struct Solver {
    effort: Effort,
    stage1: Stage1Engine,
}

impl RunOptions {
    fn solver(&self) -> Solver {
        Solver {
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

fn figure_dir(out: &Path, s: &Sweep) -> PathBuf {
    out.join(s.dir_name())
}

/// The sweep of a figure number, quick or full.
pub fn sweep_of(fig: u32, quick: bool) -> Result<Sweep, String> {
    let s = sweeps::all()
        .into_iter()
        .find(|s| s.fig == fig)
        .ok_or_else(|| {
            format!(
                "--fig: no figure {fig} (the paper's figures are 3–11; 12 is the group-size sweep, 13 and 14 outage vs ϱ, 15 the price of robustness)"
            )
        })?;
    Ok(if quick { sweeps::quick(s) } else { s })
}

fn tasks(s: &Sweep, realizations: usize) -> Vec<(usize, usize, usize)> {
    let points = if s.kind == Kind::Convergence {
        1
    } else {
        s.x.len()
    };
    let mut t = Vec::new();
    for si in 0..s.series.len() {
        for xi in 0..points {
            for r in 0..realizations {
                t.push((si, xi, r));
            }
        }
    }
    t
}

/// Runs one task.
/// Whether the sweep's x-axis changes the dimensions of the channel (L or K), so that its
/// points cannot share one channel realization.
fn dimension_axis(s: &Sweep) -> bool {
    matches!(
        s.x_key.as_deref(),
        Some("ris_elements" | "bs_antennas" | "users" | "ris_shape")
    )
}

/// One point of a sweep, ready to solve: its scenario (after the series' overrides and
/// the swept value), instance, scheme, settings and stream id.
struct Point {
    cfg: ScenarioConfig,
    inst: bdris_channel::Instance,
    scheme: Scheme,
    st: AoSettings,
    id: u64,
}

fn point(
    s: &Sweep,
    (si, xi, r): (usize, usize, usize),
    seed: u64,
    quick: bool,
    solver: Solver,
) -> Result<Point, String> {
    let series = &s.series[si];
    let cfg = s.config_at(si, xi)?;
    let mut scheme_name = series.scheme.clone();
    if s.x_key.as_deref() == Some(sweeps::GROUP_SIZE) {
        scheme_name = format!("group:{}", s.x[xi].round() as usize);
    }
    let scenario = cfg.validate().map_err(|e| e.to_string())?;
    // Common random numbers: every series and x-point of realization r sees the same
    // channel (and the same solver seed), so curves are paired comparisons, except where
    // the x-axis changes the system's dimensions (L, K): there each point draws its own.
    let id = if dimension_axis(s) {
        stream_id(&[s.fig as u64, xi as u64, r as u64])
    } else {
        stream_id(&[s.fig as u64, r as u64])
    };
    let inst = scenario.realize(seed, id).instance;
    let scheme: Scheme = scheme_name
        .parse()
        .map_err(|e: bdris_system::SystemError| e.to_string())?;
    let mut st = AoSettings::with_effort(solver.effort);
    st.stage1.engine = series.stage1.unwrap_or(solver.stage1);
    st.seed = id;
    if s.kind == Kind::Convergence {
        st.max_outer = CONVERGENCE_ITERS;
    } else if quick {
        // A smoke run: fewer AO iterations (the curves' shape, not their last digit).
        st.max_outer = 4;
        st.stage3.max_iters = 40;
    }
    Ok(Point {
        cfg,
        inst,
        scheme,
        st,
        id,
    })
}

fn run_task(
    s: &Sweep,
    (si, xi, r): (usize, usize, usize),
    seed: u64,
    quick: bool,
    solver: Solver,
) -> Result<Record, String> {
    let Point {
        inst,
        scheme,
        st,
        id,
        ..
    } = point(s, (si, xi, r), seed, quick, solver)?;
    let t0 = Instant::now();
    let out = solve_scheme(&inst, scheme, &st).map_err(|e| e.to_string())?;
    let time_s = t0.elapsed().as_secs_f64();
    if let Kind::Outage(model) = s.kind {
        return outage_record(&inst, scheme, &out, model, (si, xi, r), id, quick, time_s);
    }
    Ok(point_record(s, (si, xi, r), &out, time_s))
}

/// The record of a solved point of a sum-rate or convergence figure.
fn point_record(
    s: &Sweep,
    (si, xi, r): (usize, usize, usize),
    out: &Outcome,
    time_s: f64,
) -> Record {
    match out {
        Outcome::Solved(x) if x.evaluation.feasible => {
            let trace = (s.kind == Kind::Convergence).then(|| {
                let mut t: Vec<f64> = x.trace.iter().map(|r| r.sum_rate_bps_hz).collect();
                let last = *t.last().unwrap_or(&0.0);
                t.resize(CONVERGENCE_ITERS + 1, last);
                t
            });
            Record {
                series: si,
                x: xi,
                r,
                feasible: true,
                sum_rate_bps_hz: x.evaluation.sum_rate_bps_hz,
                ao_iterations: x.trace.len().saturating_sub(1),
                time_s,
                trace,
                outage: None,
                sweep: None,
                resolve: None,
            }
        }
        _ => Record {
            series: si,
            x: xi,
            r,
            feasible: false,
            sum_rate_bps_hz: 0.0,
            ao_iterations: 0,
            time_s,
            trace: (s.kind == Kind::Convergence).then(|| vec![0.0; CONVERGENCE_ITERS + 1]),
            outage: None,
            sweep: None,
            resolve: None,
        },
    }
}

/// Whether a sweep runs one task per realization, solving its points in an order where
/// each can start from the designs of the points it contains (docs/figures.md): sum-rate
/// figures whose points share one channel.
fn chained(s: &Sweep) -> bool {
    s.kind == Kind::SumRate && !dimension_axis(s)
}

/// The coordinates of a point in the inclusion order of feasible sets: a larger P_max, a
/// smaller R_min and a smaller ϱ only enlarge the feasible set; and the rest of the
/// scenario, which must be equal for two points to be comparable.
fn order_key(cfg: &ScenarioConfig) -> ((f64, f64, f64), serde_json::Value) {
    let mut rest = cfg.clone();
    rest.p_max_dbm = 0.0;
    rest.r_min_mbps = 0.0;
    rest.csi_error_ratio = 0.0;
    if cfg.csi_error_ratio == 0.0 {
        // Without errors both error models are the same problem (the worst case is the
        // nominal channel): one point, solved once.
        rest.design.error_model = Default::default();
    }
    (
        (cfg.p_max_dbm, cfg.r_min_mbps, cfg.csi_error_ratio),
        serde_json::to_value(rest).expect("serializable"),
    )
}

/// Schemes whose design may seed another point's solve (the random benchmarks and the
/// non-robust design are single runs of their own definition).
fn warm_startable(s: Scheme) -> bool {
    matches!(
        s,
        Scheme::Proposed | Scheme::B1 | Scheme::Group(_) | Scheme::Sdma
    )
}

/// A solved point of a chain: what identifies its problem (scheme, inclusion
/// coordinates, rest of the scenario), its outcome and its solve time in s.
struct ChainPoint {
    scheme: Scheme,
    /// The Stage-1 engine: points of two engines are two curves, never each other's start.
    engine: Stage1Engine,
    key: (f64, f64, f64),
    rest: serde_json::Value,
    outcome: Outcome,
    time_s: f64,
}

impl ChainPoint {
    /// Sum-rate and design, when the point has a feasible design to start others from.
    fn feasible(&self) -> Option<(f64, &bdris_system::Design)> {
        match &self.outcome {
            Outcome::Solved(x) if x.evaluation.feasible => {
                Some((x.evaluation.sum_rate_bps_hz, &x.design))
            }
            _ => None,
        }
    }
}

/// The best feasible design among `points` that pass `keep`.
fn best_design(
    points: &[ChainPoint],
    keep: impl Fn(&ChainPoint) -> bool,
) -> Option<bdris_system::Design> {
    points
        .iter()
        .filter(|c| keep(c))
        .filter_map(ChainPoint::feasible)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, d)| d.clone())
}

/// Every point of realization `r` of a chained sweep. Points are solved in a linear
/// extension of the inclusion order (P_max up, R_min and ϱ down; at each point the
/// surfaces from the smallest architecture up), and each starts also from the best design
/// of the same scheme at a point whose feasible set lies inside its own, so the curves
/// are monotone in those parameters per realization; a fully- or group-connected point
/// nests the best design of the architectures it contains at the same point, so
/// proposed ≥ group:G ≥ Benchmark-1 per realization. A point that is the same problem as
/// one already solved (two series meeting at ϱ = 0) takes its outcome, so the curves meet
/// there exactly instead of at two local optima.
fn run_chain(
    s: &Sweep,
    r: usize,
    (seed, quick, solver): (u64, bool, Solver),
    emit: &(dyn Fn(Record) -> Result<(), String> + Sync),
) -> Result<(), String> {
    let points_per_series = s.x.len();
    let mut jobs = Vec::new();
    for si in 0..s.series.len() {
        for xi in 0..points_per_series {
            let p = point(s, (si, xi, r), seed, quick, solver)?;
            let (key, rest) = order_key(&p.cfg);
            jobs.push((si, xi, key, rest, p));
        }
    }
    // Group size orders the surfaces of a point (the other schemes last).
    let rank = |p: &Point| {
        p.scheme
            .architecture()
            .map_or(usize::MAX, |a| a.group_size(p.inst.l()))
    };
    jobs.sort_by(|a, b| {
        (a.2.0)
            .total_cmp(&b.2.0)
            .then((b.2.1).total_cmp(&a.2.1))
            .then((b.2.2).total_cmp(&a.2.2))
            .then(rank(&a.4).cmp(&rank(&b.4)))
            .then((a.0, a.1).cmp(&(b.0, b.1)))
    });
    let mut done: Vec<ChainPoint> = Vec::new();
    for (si, xi, key, rest, p) in jobs {
        if let Some(same) = done.iter().find(|c| {
            c.scheme == p.scheme && c.engine == p.st.stage1.engine && c.key == key && c.rest == rest
        }) {
            emit(point_record(s, (si, xi, r), &same.outcome, same.time_s))?;
            continue;
        }
        let engine = p.st.stage1.engine;
        let mut st = p.st;
        if warm_startable(p.scheme) {
            let inside = |k: &(f64, f64, f64)| k.0 <= key.0 && k.1 >= key.1 && k.2 >= key.2;
            st.warm_start = best_design(&done, |c| {
                c.scheme == p.scheme && c.engine == engine && c.rest == rest && inside(&c.key)
            });
            if let Some(arch) = p.scheme.architecture() {
                let l = p.inst.l();
                st.nest_design = best_design(&done, |c| {
                    c.key == key
                        && c.engine == engine
                        && c.rest == rest
                        && c.scheme.architecture().is_some_and(|a| {
                            a.group_size(l) < arch.group_size(l) && arch.contains(a, l)
                        })
                });
            }
        }
        let t0 = Instant::now();
        let outcome = solve_scheme(&p.inst, p.scheme, &st).map_err(|e| e.to_string())?;
        let time_s = t0.elapsed().as_secs_f64();
        emit(point_record(s, (si, xi, r), &outcome, time_s))?;
        done.push(ChainPoint {
            scheme: p.scheme,
            engine,
            key,
            rest,
            outcome,
            time_s,
        });
    }
    Ok(())
}

/// The record of an outage-figure task: the design checked against sampled errors (the
/// draws seeded by the task's stream id, so every series of a point sees the same
/// errors). `feasible` says a design was found (for the non-robust scheme: at ϱ = 0); a
/// realization without one counts as full outage.
#[allow(clippy::too_many_arguments)]
fn outage_record(
    inst: &bdris_channel::Instance,
    scheme: Scheme,
    out: &Outcome,
    model: bdris_system::robustness::ErrorModel,
    (si, xi, r): (usize, usize, usize),
    id: u64,
    quick: bool,
    time_s: f64,
) -> Result<Record, String> {
    let draws = if quick {
        OUTAGE_DRAWS / 4
    } else {
        OUTAGE_DRAWS
    };
    let (feasible, sum_rate, iters, outage) = match out {
        Outcome::Solved(x) => {
            let designed_for = scheme.design_instance(inst).map_err(|e| e.to_string())?;
            let rep = verify(inst, &designed_for, &x.design, model, draws, id)
                .map_err(|e| e.to_string())?;
            (
                true,
                x.evaluation.sum_rate_bps_hz,
                x.trace.len().saturating_sub(1),
                OutageRecord {
                    draws,
                    qos: rep.qos_outage,
                    eh: rep.eh_outage,
                    true_sum_rate_bps_hz: rep.sum_rate_mean,
                },
            )
        }
        Outcome::Infeasible(_) => (
            false,
            0.0,
            0,
            OutageRecord {
                draws,
                qos: 1.0,
                eh: 1.0,
                true_sum_rate_bps_hz: 0.0,
            },
        ),
    };
    Ok(Record {
        series: si,
        x: xi,
        r,
        feasible,
        sum_rate_bps_hz: sum_rate,
        ao_iterations: iters,
        time_s,
        trace: None,
        outage: Some(outage),
        sweep: None,
        resolve: None,
    })
}

/// Runs the figure sweeps.
/// Every point of a sweep, checked before anything runs: its scenario validates and its
/// scheme exists on its surface (group:7 on L = 8 failed mid-run). An error names the
/// sweep, the series and the x value.
fn check_points(s: &Sweep) -> Result<(), String> {
    for (si, series) in s.series.iter().enumerate() {
        let points = if s.kind == Kind::Convergence {
            1
        } else {
            s.x.len()
        };
        for xi in 0..points {
            let at = || {
                let x = match &s.x_key {
                    Some(k) if s.kind != Kind::Convergence => {
                        format!(", {k} = {}", sweeps::format_value(k, s.x[xi]))
                    }
                    _ => String::new(),
                };
                format!("{}: series `{}`{x}", s.dir_name(), series.label)
            };
            let cfg = s.config_at(si, xi).map_err(|e| format!("{}: {e}", at()))?;
            let scenario = cfg.validate().map_err(|e| format!("{}: {e}", at()))?;
            let mut scheme_name = series.scheme.clone();
            if s.x_key.as_deref() == Some(sweeps::GROUP_SIZE) {
                scheme_name = format!("group:{}", s.x[xi].round() as usize);
            }
            let scheme: Scheme = scheme_name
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

pub fn run(opts: &RunOptions) -> Result<(), String> {
    for s in &opts.sweeps {
        check_points(s)?;
    }
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = opts.threads {
            b = b.num_threads(n);
        }
        b.build().map_err(|e| format!("--threads: {e}"))?
    };
    for s in &opts.sweeps {
        let fig = s.dir_name();
        let dir = figure_dir(&opts.out, s);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let file_name = match opts.shard {
            Some((i, n)) => format!("results.shard-{i}-of-{n}.jsonl"),
            None => "results.jsonl".into(),
        };
        let path = dir.join(&file_name);
        let sweep_file = SweepFile {
            sweep: s,
            realizations: opts.realizations,
            quick: opts.quick,
            seed: opts.seed,
            // The paper's figures: "default" (as before sweep files, so their sweep.json
            // and record hashes are unchanged); a user sweep: its own base.
            base_preset: s.base.as_ref().map_or("default", |b| b.preset.as_str()),
            effort: opts.effort,
            stage1: opts.stage1,
        };
        let definition = serde_json::to_string_pretty(&sweep_file).expect("serializable");
        let hash = definition_hash(&definition);
        let all = tasks(s, opts.realizations);
        let task_set: HashSet<_> = all.iter().copied().collect();
        let mut done = HashSet::new();
        if path.exists() {
            if !opts.resume {
                return Err(format!(
                    "{} already holds results: rerun with --resume to continue it, or remove it",
                    path.display()
                ));
            }
            // A run killed mid-write can leave a partial last line: cut it off so the
            // appended records start on a line of their own.
            let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            if keep < bytes.len() {
                std::fs::write(&path, &bytes[..keep])
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
            let records = read_records(&path)?;
            check_records(&path, &records, &hash, |r| {
                task_set.contains(&(r.series, r.x, r.r))
            })?;
            done.extend(records.iter().map(|r| (r.series, r.x, r.r)));
        }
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
        std::fs::write(&sweep_path, &definition).map_err(|e| format!("{}: {e}", dir.display()))?;
        let in_shard = |i: usize| opts.shard.is_none_or(|(k, n)| i % n == k);
        // Chained sweeps run one task per realization (sharded by realization); a
        // realization with any record missing is solved again, whole (the records are
        // deterministic) and only the missing records are written. Other sweeps run one
        // task per point, sharded by task index.
        let chains: Vec<usize> = if chained(s) {
            (0..opts.realizations)
                .filter(|&r| in_shard(r))
                .filter(|&r| all.iter().any(|t| t.2 == r && !done.contains(t)))
                .collect()
        } else {
            Vec::new()
        };
        let pending: Vec<_> = all
            .iter()
            .enumerate()
            .filter(|&(i, t)| {
                !done.contains(t)
                    && if chained(s) {
                        chains.contains(&t.2)
                    } else {
                        in_shard(i)
                    }
            })
            .map(|(_, t)| *t)
            .collect();
        crate::output::note!(
            "{fig}: {} — {} series × {} points × {} realizations; {} tasks to run{}",
            s.title,
            s.series.len(),
            if s.kind == Kind::Convergence {
                1
            } else {
                s.x.len()
            },
            opts.realizations,
            pending.len(),
            if done.is_empty() {
                String::new()
            } else {
                format!(" ({} already done)", done.len())
            }
        );
        crate::output::note!(
            "  x = {} ({}); series: {}",
            s.x.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            s.x_label,
            s.series
                .iter()
                .map(|x| format!("{} [{}]", x.label, x.scheme))
                .collect::<Vec<_>>()
                .join("; ")
        );
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let writer = Mutex::new(file);
        let progress = crate::progress::Progress::new(pending.len() as u64, &fig);
        // Testing hook: stop (as a kill would) after this many records of the run.
        let fail_after: Option<usize> = std::env::var("BDRIS_FAIL_AFTER_RECORDS")
            .ok()
            .and_then(|v| v.parse().ok());
        let written = std::sync::atomic::AtomicUsize::new(0);
        let write = |mut rec: Record| -> Result<(), String> {
            if done.contains(&(rec.series, rec.x, rec.r)) {
                return Ok(());
            }
            rec.sweep = Some(hash.clone());
            // A quick run caps Stage 3's CG too, which `bdris solve` has no option for.
            if !opts.quick {
                rec.resolve = Some(resolve_command(s, (rec.series, rec.x, rec.r), opts)?);
            }
            let line = serde_json::to_string(&rec).expect("serializable");
            let mut f = writer.lock().expect("writer lock");
            writeln!(f, "{line}")
                .and_then(|()| f.flush())
                .map_err(|e| format!("{}: {e}", path.display()))?;
            drop(f);
            progress.inc();
            let n = written.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            if fail_after.is_some_and(|k| n >= k) {
                return Err(format!(
                    "stopped after {n} records (BDRIS_FAIL_AFTER_RECORDS)"
                ));
            }
            Ok(())
        };
        let result: Result<(), String> = pool.install(|| {
            if chained(s) {
                chains.par_iter().try_for_each(|&r| {
                    run_chain(s, r, (opts.seed, opts.quick, opts.solver()), &write)
                })
            } else {
                pending
                    .par_iter()
                    .try_for_each(|&t| write(run_task(s, t, opts.seed, opts.quick, opts.solver())?))
            }
        });
        progress.finish();
        result?;
        if opts.shard.is_none() {
            aggregate_and_plot(&dir, s)?;
        }
    }
    Ok(())
}

/// `bdris solve` arguments that solve one task's instance alone: the base preset, every
/// override and the swept value as `--set`, the channel seed and realization index, the
/// solver seed, the scheme and the effort (and the AO cap of quick and convergence runs).
fn resolve_command(
    s: &Sweep,
    task: (usize, usize, usize),
    opts: &RunOptions,
) -> Result<String, String> {
    let p = point(s, task, opts.seed, opts.quick, opts.solver())?;
    let quote = |v: &str| {
        if v.chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-+:=".contains(c))
        {
            v.to_string()
        } else {
            format!("'{}'", v.replace('\'', "'\\''"))
        }
    };
    let mut cmd = format!(
        "bdris solve --seed {} --index {} --solver-seed {}",
        opts.seed, p.id, p.st.seed
    );
    if let Some(b) = &s.base {
        cmd.push_str(&format!(" --preset {}", quote(&b.preset)));
        for (k, v) in &b.set {
            cmd.push_str(&format!(" --set {}", quote(&format!("{k}={v}"))));
        }
    }
    for (k, v) in &s.series[task.0].set {
        cmd.push_str(&format!(" --set {}", quote(&format!("{k}={v}"))));
    }
    match s.x_key.as_deref() {
        Some(sweeps::GROUP_SIZE) | None => {}
        Some(key) => cmd.push_str(&format!(
            " --set {}",
            quote(&format!("{key}={}", format_value(key, s.x[task.1])))
        )),
    }
    cmd.push_str(&format!(
        " --scheme {} --effort {} --stage1 {}",
        quote(&p.scheme.name()),
        format!("{:?}", opts.effort).to_lowercase(),
        p.st.stage1.engine
    ));
    if p.st.max_outer != AoSettings::default().max_outer {
        cmd.push_str(&format!(" --max-outer {}", p.st.max_outer));
    }
    Ok(cmd)
}

/// The shard `(i, n)` of a results file name (`results.shard-i-of-n.jsonl`), `None` for an
/// unsharded `results.jsonl`.
fn shard_of(path: &Path) -> Option<(usize, usize)> {
    let name = path.file_name()?.to_str()?;
    let rest = name
        .strip_prefix("results.shard-")?
        .strip_suffix(".jsonl")?;
    let (i, n) = rest.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// Merges shard results of the given directories into `out` and aggregates them. Every
/// directory must exist; per figure, every shard must come from the same sweep
/// definition (one `sweep.json` text, and every record carries its hash), the shards must
/// be one complete set `0/n … (n−1)/n`, and together they must hold every task.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<(), String> {
    for d in dirs {
        if !d.is_dir() {
            return Err(format!("{}: no such directory", d.display()));
        }
    }
    let mut merged_any = false;
    // Every sweep directory (one with a sweep.json) of any of the directories.
    let mut names: std::collections::BTreeSet<String> = std::collections::BTreeSet::new();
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
    for fig in names {
        let mut records: BTreeMap<(usize, usize, usize), Record> = BTreeMap::new();
        let mut definition: Option<(PathBuf, String)> = None;
        let mut shards: Vec<(usize, usize, PathBuf)> = Vec::new();
        let mut files: Vec<PathBuf> = Vec::new();
        for d in dirs {
            let fd = d.join(&fig);
            if !fd.exists() {
                continue;
            }
            let sp = fd.join("sweep.json");
            let text =
                std::fs::read_to_string(&sp).map_err(|e| format!("{}: {e}", sp.display()))?;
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
                match shard_of(&p) {
                    Some((i, n)) => shards.push((i, n, p.clone())),
                    None => shards.push((0, 1, p.clone())),
                }
                files.push(p);
            }
        }
        let Some((sweep_json, text)) = definition else {
            continue;
        };
        let ns: std::collections::BTreeSet<usize> = shards.iter().map(|s| s.1).collect();
        if ns.len() > 1 {
            return Err(format!(
                "{fig}: shards of different splits ({}): merge the shards of one --shard i/n set",
                shards
                    .iter()
                    .map(|(i, n, _)| format!("{i}/{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if let Some(&n) = ns.iter().next() {
            for i in 0..n {
                let count = shards.iter().filter(|s| s.0 == i).count();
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
            let rs = read_records(p)?;
            check_records(p, &rs, &hash, |r| task_set.contains(&(r.series, r.x, r.r)))?;
            for r in rs {
                records.entry((r.series, r.x, r.r)).or_insert(r);
            }
        }
        if records.len() < task_set.len() {
            return Err(format!(
                "{fig}: the shards hold {} of the sweep's {} tasks: finish them (--resume) before merging",
                records.len(),
                task_set.len()
            ));
        }
        let od = out.join(&fig);
        std::fs::create_dir_all(&od).map_err(|e| format!("{}: {e}", od.display()))?;
        if sweep_json != od.join("sweep.json") {
            std::fs::write(od.join("sweep.json"), &text)
                .map_err(|e| format!("{}: {e}", od.display()))?;
        }
        let mut out_text = String::new();
        for r in records.values() {
            out_text.push_str(&serde_json::to_string(r).expect("serializable"));
            out_text.push('\n');
        }
        // The merged file replaces the shard files in `out`.
        for p in results_files(&od) {
            std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        std::fs::write(od.join("results.jsonl"), out_text)
            .map_err(|e| format!("{}: {e}", od.display()))?;
        crate::output::note!("{fig}: merged {} records", records.len());
        aggregate_and_plot(&od, &s)?;
        merged_any = true;
    }
    if !merged_any {
        return Err(format!(
            "no figure results (figN/sweep.json and results files) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(())
}

/// `figN.csv` from the records of a figure directory, then its SVG and PNG.
fn aggregate_and_plot(dir: &Path, s: &Sweep) -> Result<(), String> {
    let points = aggregate(dir, s)?;
    plot::draw(&dir.join(s.dir_name()), s, &points)
}
