//! The `bdris` command line: `solve` designs one instance by Algorithm 1 and reports it;
//! `channel` draws and summarizes one realization (and can write it as an instance file).
//!
//! `figures` runs the paper's figure sweeps, `merge` combines shards, `check-trends`
//! checks the paper's qualitative claims on the results.
//!
//! Exit status: 0 solved, 2 infeasible (first line `infeasible: …`), 1 any other error.

mod figures;
mod plot;
mod progress;
mod sweeps;
mod trends;

use bdris_channel::geometry::distance;
use bdris_channel::units::{bps_hz_to_mbps, w_to_dbm};
use bdris_channel::{Instance, Preset, Scenario, ScenarioConfig};
use bdris_system::robustness::{ErrorModel, verify};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::stage3::BetaMode;
use bdris_system::{AoSettings, Outcome};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "bdris",
    version,
    about = "BD-RIS assisted RSMA-SWIPT designs under imperfect CSI"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one instance (default: the `default` preset, seed 1) and print a report.
    Solve(SolveArgs),
    /// Draw one channel realization of a scenario and print a summary.
    Channel(ChannelArgs),
    /// Run the figure sweeps: the paper's Section IV (Figs. 3–11) and ours (12: group size,
    /// 13–14: outage vs ϱ).
    Figures(FiguresArgs),
    /// Merge shard results (`figures --shard i/n`) of several directories.
    Merge(MergeArgs),
    /// Check the paper's qualitative claims on a results directory.
    CheckTrends(CheckArgs),
}

#[derive(Args)]
struct FiguresArgs {
    /// Figure number 3–11 (the paper's), 12 (sum-rate vs group size), 13 or 14 (QoS/EH
    /// outage vs ϱ under covariance / vector errors), or `all`.
    #[arg(long, default_value = "all")]
    fig: String,
    /// Channel realizations per point.
    #[arg(long, default_value_t = 100)]
    realizations: usize,
    /// Few points and 2 realizations (a smoke run of every figure in about a minute).
    #[arg(long)]
    quick: bool,
    /// Output directory.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Continue an interrupted run, skipping finished tasks.
    #[arg(long)]
    resume: bool,
    /// Run a deterministic share `i/n` of the tasks (0 ≤ i < n); SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT are used when set and this is not.
    #[arg(long)]
    shard: Option<String>,
    /// Base seed of the channel realizations.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct MergeArgs {
    /// Where the merged results, CSVs and plots go.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Shard output directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
}

#[derive(Args)]
struct CheckArgs {
    /// Results directory.
    dir: PathBuf,
}

fn parse_shard(a: &FiguresArgs) -> Result<Option<(usize, usize)>, String> {
    let parse = |i: &str, n: &str, what: &str| -> Result<(usize, usize), String> {
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{i}` is not an index"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{n}` is not a count"))?;
        if n == 0 || i >= n {
            return Err(format!("{what}: need 0 ≤ i < n, got {i}/{n}"));
        }
        Ok((i, n))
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
        _ => Ok(None),
    }
}

fn figures_cmd(a: &FiguresArgs) -> Result<(), String> {
    let figs: Vec<u32> = if a.fig == "all" {
        crate::sweeps::all().iter().map(|s| s.fig).collect()
    } else {
        let f: u32 = a
            .fig
            .parse()
            .map_err(|_| format!("--fig: expected 3–14 or all, got `{}`", a.fig))?;
        figures::sweep_of(f, false)?;
        vec![f]
    };
    if a.realizations == 0 {
        return Err("--realizations: must be ≥ 1".into());
    }
    let opts = figures::RunOptions {
        figs,
        realizations: if a.quick {
            a.realizations.min(2)
        } else {
            a.realizations
        },
        quick: a.quick,
        out: a.out.clone(),
        threads: a.threads,
        resume: a.resume,
        shard: parse_shard(a)?,
        seed: a.seed,
    };
    figures::run(&opts)
}

#[derive(Args)]
struct SolveArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Solve this instance file (JSON schema of model.md) instead of drawing one.
    #[arg(long, value_name = "FILE")]
    instance: Option<PathBuf>,
    /// Write the instance that was solved.
    #[arg(long, value_name = "FILE")]
    instance_out: Option<PathBuf>,
    /// Write the solution (design, common rates, evaluation, trace) as JSON.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print the machine-readable report (JSON) on stdout instead of the text report.
    #[arg(long)]
    json: bool,
    /// Design scheme: proposed (fully-connected BD-RIS), b1 (single-connected RIS),
    /// b2, b3, b4 (the paper's random benchmarks), no-ris, sdma, non-robust, group:G.
    #[arg(long, default_value = "proposed")]
    scheme: String,
    /// How β enters Stage 3: `implicit` (β = β*(Θ), default) or `fixed` (the paper's).
    #[arg(long, default_value = "implicit")]
    beta_mode: String,
    /// Maximum AO iterations.
    #[arg(long, default_value_t = 20)]
    max_outer: usize,
    /// Starting points (the first Θ = I, then seeded random Θ); the best is kept.
    #[arg(long, default_value_t = 1)]
    starts: usize,
    /// Check the design against this many sampled CSI errors under each error model
    /// (covariance, as Lemma 1 bounds; vector, as the paper states) and report the QoS
    /// and EH outage. 0: no check.
    #[arg(long, default_value_t = 0, value_name = "DRAWS")]
    verify: usize,
}

/// Where the scenario comes from (shared by every command that builds one).
#[derive(Args)]
struct ScenarioArgs {
    /// Base preset: `default` (feasible) or `paper` (the paper's EH target, infeasible).
    #[arg(long, default_value = "default")]
    preset: String,
    /// Scenario file (TOML or JSON); replaces the preset.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Override one field, e.g. `--set p_max_dbm=40 --set links.bs_ris.exponent=2.2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Seed of the channel realization (`solve` also seeds its randomization with it).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Realization index within the seed.
    #[arg(long, default_value_t = 0)]
    index: u64,
}

#[derive(Args)]
struct ChannelArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Write the drawn instance as JSON (schema of model.md).
    #[arg(long, value_name = "FILE")]
    instance_out: Option<PathBuf>,
}

fn build_scenario(a: &ScenarioArgs) -> Result<Scenario, String> {
    let mut cfg = match &a.config {
        Some(path) => ScenarioConfig::load(path).map_err(|e| e.to_string())?,
        None => ScenarioConfig::preset(a.preset.parse::<Preset>().map_err(|e| e.to_string())?),
    };
    for kv in &a.overrides {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| format!("--set {kv}: expected KEY=VALUE"))?;
        cfg.set(k.trim(), v.trim())
            .map_err(|e| format!("--set {e}"))?;
    }
    cfg.validate().map_err(|e| e.to_string())
}

fn channel(a: &ChannelArgs) -> Result<(), String> {
    let s = build_scenario(&a.scenario)?;
    let r = s.realize(a.scenario.seed, a.scenario.index);
    let inst = &r.instance;
    let c = s.config();
    let p = s.params();
    println!(
        "bdris channel: seed {} realization {}",
        a.scenario.seed, a.scenario.index
    );
    println!(
        "  K = {} BS antennas (ULA), L = {} RIS elements (URA {} × {}), M = {} users",
        inst.k(),
        inst.l(),
        s.ris_array().n_y,
        s.ris_array().n_z,
        inst.m()
    );
    println!(
        "  P_max = {:.1} dBm, noise = {:.1} dBm, EH target = {}, ϱ = {}",
        w_to_dbm(p.p_max_w),
        w_to_dbm(p.noise_w),
        if p.eh.threshold_w > 0.0 {
            format!("{:.1} dBm", w_to_dbm(p.eh.threshold_w))
        } else {
            "off".into()
        },
        p.csi_error_ratio
    );
    let d_br = distance(&c.geometry.bs, &c.geometry.ris);
    let sv = inst.g().singular_values();
    println!(
        "  G: BS–RIS {:.1} m, path loss {:.1} dB, ‖G‖_F² = {:.3e}, σ₁(G) = {:.3e}",
        d_br,
        10.0 * c.links.bs_ris.path_loss(d_br).log10(),
        inst.g().norm_squared(),
        sv.max()
    );
    println!(
        "  {:>4} {:>16} {:>9} {:>9} {:>12} {:>12} {:>14}",
        "user", "position (m)", "RIS (m)", "BS (m)", "‖h_r‖² (dB)", "‖f‖² (dB)", "best gain (dB)"
    );
    for (m, u) in r.users.iter().enumerate() {
        let hr = inst.h_r()[m].norm_squared();
        let f = inst.f()[m].norm_squared();
        // Upper bound on ‖f + Gᴴ Θ h_r‖² over unitary Θ: (‖f‖ + σ₁(G) ‖h_r‖)².
        let best = (f.sqrt() + sv.max() * hr.sqrt()).powi(2);
        println!(
            "  {:>4} {:>16} {:>9.1} {:>9.1} {:>12.1} {:>12.1} {:>14.1}",
            m + 1,
            format!("({:.1}, {:.1})", u[0], u[1]),
            distance(&c.geometry.ris, u),
            distance(&c.geometry.bs, u),
            10.0 * hr.log10(),
            10.0 * f.log10(),
            10.0 * best.log10()
        );
    }
    if let Some(path) = &a.instance_out {
        inst.save(path).map_err(|e| e.to_string())?;
        println!("  instance written to {}", path.display());
    }
    Ok(())
}

/// A command's failure: infeasible (exit 2) or an error (exit 1).
enum Failure {
    Infeasible(String),
    Error(String),
}

impl From<String> for Failure {
    fn from(s: String) -> Self {
        Failure::Error(s)
    }
}

fn solve_cmd(a: &SolveArgs) -> Result<(), Failure> {
    let inst = match &a.instance {
        Some(path) => Instance::load(path).map_err(|e| e.to_string())?,
        None => {
            build_scenario(&a.scenario)?
                .realize(a.scenario.seed, a.scenario.index)
                .instance
        }
    };
    if let Some(path) = &a.instance_out {
        inst.save(path).map_err(|e| e.to_string())?;
    }
    let mut st = AoSettings::default();
    let scheme: Scheme = a
        .scheme
        .parse()
        .map_err(|e: bdris_system::SystemError| format!("--{e}"))?;
    st.stage3.beta_mode = match a.beta_mode.as_str() {
        "implicit" => BetaMode::Implicit,
        "fixed" => BetaMode::Fixed,
        other => {
            return Err(
                format!("--beta-mode: unknown `{other}` (expected implicit or fixed)").into(),
            );
        }
    };
    st.max_outer = a.max_outer;
    st.starts = a.starts;
    st.seed = a.scenario.seed;
    let outcome = solve_scheme(&inst, scheme, &st).map_err(|e| e.to_string())?;
    let s = match outcome {
        Outcome::Solved(s) => s,
        Outcome::Infeasible(i) => {
            if a.json {
                println!(
                    "{}",
                    serde_json::json!({"status": "infeasible", "infeasibility": i})
                );
            }
            return Err(Failure::Infeasible(i.message));
        }
    };
    let ev = &s.evaluation;
    let p = inst.params();
    let robustness = if a.verify > 0 {
        let designed_for = scheme.design_instance(&inst).map_err(|e| e.to_string())?;
        [ErrorModel::Covariance, ErrorModel::Vector]
            .into_iter()
            .map(|m| {
                verify(
                    &inst,
                    &designed_for,
                    &s.design,
                    m,
                    a.verify,
                    a.scenario.seed,
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?
    } else {
        Vec::new()
    };
    let mut report = serde_json::json!({
        "status": "solved",
        "scheme": scheme.name(),
        "sum_rate_bps_hz": ev.sum_rate_bps_hz,
        "sum_rate_mbps": ev.sum_rate_mbps,
        "ao_iterations": s.trace.len() - 1,
        "sdp_solves": s.sdp_solves,
        "elapsed_s": s.elapsed.as_secs_f64(),
        "evaluation": ev,
        "trace": s.trace,
    });
    if !robustness.is_empty() {
        report["robustness"] = serde_json::json!(robustness);
    }
    if let Some(path) = &a.out {
        let mut v = s.design.to_json_value(
            Some(ev.users.iter().map(|u| u.common_rate).collect()),
            Some(ev.sum_rate_bps_hz),
        );
        let obj = v.as_object_mut().expect("a design serializes to an object");
        for (k, val) in report.as_object().expect("object") {
            obj.insert(k.clone(), val.clone());
        }
        std::fs::write(
            path,
            serde_json::to_string_pretty(&v).expect("serializable"),
        )
        .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("serializable")
        );
        return Ok(());
    }
    let mbps = |r: f64| bps_hz_to_mbps(r, p.bandwidth_hz);
    println!(
        "bdris solve: K = {}, L = {}, M = {}, P_max = {:.1} dBm, ϱ = {}, scheme {}, β {:?}",
        inst.k(),
        inst.l(),
        inst.m(),
        w_to_dbm(p.p_max_w),
        p.csi_error_ratio,
        scheme.name(),
        st.stage3.beta_mode
    );
    println!(
        "  {:>4} {:>12} {:>13} {:>12} {:>8} {:>14}",
        "user", "common Mb/s", "private Mb/s", "total Mb/s", "β", "EH margin (dB)"
    );
    for (m, u) in ev.users.iter().enumerate() {
        println!(
            "  {:>4} {:>12.4} {:>13.4} {:>12.4} {:>8.4} {:>14.2}",
            m + 1,
            mbps(u.common_rate),
            mbps(u.r_private),
            mbps(u.rate),
            u.beta,
            if u.psi_w > 0.0 {
                10.0 * (u.eh_rf_w / u.psi_w).log10()
            } else {
                f64::INFINITY
            }
        );
    }
    let t = |f: fn(&bdris_system::TraceRow) -> f64| s.trace.iter().map(f).sum::<f64>() * 1e3;
    println!(
        "  sum-rate {:.4} Mbit/s ({:.4} bit/s/Hz), {} AO iterations, {} SDP solves",
        ev.sum_rate_mbps,
        ev.sum_rate_bps_hz,
        s.trace.len() - 1,
        s.sdp_solves
    );
    println!(
        "  time {:.1} ms (stage 1 {:.1} ms, stage 2 {:.2} ms, stage 3 {:.1} ms)",
        s.elapsed.as_secs_f64() * 1e3,
        t(|r| r.stage1_s),
        t(|r| r.stage2_s),
        t(|r| r.stage3_s)
    );
    println!(
        "  feasible: {} (QoS {}, common rate {}, power {}, EH {}, ‖ΘΘᴴ − I‖_F = {:.1e})",
        ev.feasible,
        ev.checks.qos,
        ev.checks.common_rate,
        ev.checks.power,
        ev.checks.eh,
        ev.slack.unitarity_err_fro
    );
    for r in &robustness {
        println!(
            "  {:?} errors ({} draws): QoS outage {:.1} %, EH outage {:.1} %, true sum-rate mean {:.4} (min {:.4}) bit/s/Hz",
            r.model,
            r.draws,
            100.0 * r.qos_outage,
            100.0 * r.eh_outage,
            r.sum_rate_mean,
            r.sum_rate_min
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Solve(a) => solve_cmd(a),
        Command::Channel(a) => channel(a).map_err(Failure::Error),
        Command::Figures(a) => figures_cmd(a).map_err(Failure::Error),
        Command::Merge(a) => figures::merge(&a.out, &a.dirs).map_err(Failure::Error),
        Command::CheckTrends(a) => match trends::check(&a.dir) {
            Ok(0) => Ok(()),
            Ok(n) => Err(Failure::Error(format!("{n} claims broken"))),
            Err(e) => Err(Failure::Error(e)),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Infeasible(msg)) => {
            println!("infeasible: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Error(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}
