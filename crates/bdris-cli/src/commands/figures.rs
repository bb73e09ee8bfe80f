//! `bdris figures`: run the figure sweeps, resumable and shardable.

use crate::error::CliError;
use bdris_study::{RunOptions, Shard, Sweep};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct FiguresArgs {
    /// Figure number 3–11 (the paper's), 12 (sum-rate vs group size), 13 or 14 (QoS/EH
    /// outage vs ϱ under covariance / vector errors), 15 (sum-rate vs ϱ of the
    /// covariance- and vector-robust designs), 16 (reciprocal vs non-reciprocal groups),
    /// 17 (every architecture with its tunable impedances), 18 and 19 (sum-rate against
    /// tunable impedances, every family sized, at L = 32 and 64), or `all`.
    #[arg(long, default_value = "all")]
    pub fig: String,
    #[command(flatten)]
    pub run: RunArgs,
}

/// The options of a sweep run, shared by `figures` and `sweep`.
#[derive(Args)]
pub struct RunArgs {
    /// Channel realizations per point (default 100; with --quick 2).
    #[arg(long)]
    pub realizations: Option<usize>,
    /// Few points and, unless --realizations says otherwise, 2 realizations (a smoke run
    /// of every figure).
    #[arg(long)]
    pub quick: bool,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue an interrupted run, skipping finished tasks.
    #[arg(long)]
    pub resume: bool,
    /// Run a deterministic share `i/n` of the tasks (0 ≤ i < n); SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT are used when set and this is not.
    #[arg(long)]
    pub shard: Option<String>,
    /// Base seed of the channel realizations.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Search effort of every solve: fast, default or thorough (see `bdris solve --help`).
    #[arg(long, default_value = "default")]
    pub effort: String,
    /// Stage-1 engine of every solve: socp (the default) or sdr (the paper's, the
    /// reference); see `bdris solve --help`.
    #[arg(long, default_value = "socp", value_name = "ENGINE")]
    pub stage1: String,
}

fn parse_shard(a: &RunArgs) -> Result<Option<Shard>, String> {
    let parse = |i: &str, n: &str, what: &str| -> Result<Shard, String> {
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{i}` is not an index"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{n}` is not a count"))?;
        Shard::new(i, n).ok_or_else(|| format!("{what}: need 0 ≤ i < n, got {i}/{n}"))
    };
    if let Some(s) = &a.shard {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard: expected i/n, got `{s}`"))?;
        return parse(i, n, "--shard").map(Some);
    }
    match (
        std::env::var("SLURM_ARRAY_TASK_ID"),
        std::env::var("SLURM_ARRAY_TASK_COUNT"),
    ) {
        (Ok(i), Ok(n)) => parse(&i, &n, "SLURM_ARRAY_TASK_ID/COUNT").map(Some),
        (Ok(_), Err(_)) | (Err(_), Ok(_)) => Err(
            "SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT must be set together (or give --shard i/n)"
                .into(),
        ),
        _ => Ok(None),
    }
}

/// The most realizations per point a figure run accepts.
const MAX_REALIZATIONS: usize = 1_000_000;

/// Runs `bdris figures`.
pub fn run(args: &FiguresArgs) -> Result<(), CliError> {
    super::require_plots("figures")?;
    let quick = args.run.quick;
    let sweeps: Vec<Sweep> = if args.fig == "all" {
        bdris_study::shipped::all()
            .into_iter()
            .map(|s| {
                if quick {
                    bdris_study::sweep::quick(s)
                } else {
                    s
                }
            })
            .collect()
    } else {
        let f: u32 = args.fig.parse().map_err(|_| {
            CliError::usage(format!("--fig: expected 3–19 or all, got `{}`", args.fig))
        })?;
        vec![
            bdris_study::shipped::figure(f, quick)
                .map_err(|e| CliError::usage(format!("--fig: {e}")))?,
        ]
    };
    run_sweeps(sweeps, &args.run)
}

/// Runs sweeps with the shared options (`figures` and `sweep`).
pub fn run_sweeps(sweeps: Vec<Sweep>, a: &RunArgs) -> Result<(), CliError> {
    let realizations = a.realizations.unwrap_or(if a.quick { 2 } else { 100 });
    if realizations == 0 {
        return Err(CliError::usage("--realizations: must be ≥ 1"));
    }
    // The task list is built up front: bound it (1e6 realizations of a 100-solve point
    // is already years of computing).
    if realizations > MAX_REALIZATIONS {
        return Err(CliError::usage(format!(
            "--realizations: {realizations} is beyond the supported {MAX_REALIZATIONS}"
        )));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = a.threads.map(|t| {
        let cap = 4 * cores;
        if t > cap {
            crate::output::note!(
                "bdris figures: --threads {t} capped at {cap} (4 × the {cores} cores)"
            );
        }
        t.clamp(1, cap)
    });
    let opts = RunOptions {
        realizations,
        quick: a.quick,
        out: a.out.clone(),
        threads,
        resume: a.resume,
        shard: parse_shard(a).map_err(CliError::Usage)?,
        seed: a.seed,
        effort: a
            .effort
            .parse()
            .map_err(|e: bdris_system::SystemError| CliError::usage(format!("--{e}")))?,
        stage1: a
            .stage1
            .parse()
            .map_err(|e: bdris_system::SystemError| CliError::usage(format!("--{e}")))?,
        reporter: std::sync::Arc::new(crate::progress::Terminal::new()),
        stop_after: None,
    };
    Ok(bdris_study::run(&sweeps, &opts)?)
}
