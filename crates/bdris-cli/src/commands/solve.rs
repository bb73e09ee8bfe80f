//! `bdris solve`: design one instance (drawn from a scenario or read from a file) with a
//! scheme, optionally verify it against sampled CSI errors, and report it. The report is
//! built by a pure function ([`build_report`]), tested on its own; [`run`] prints it.

use super::scenario::{ScenarioArgs, build_scenario};
use crate::error::CliError;
use crate::output;
use bdris_channel::Instance;
use bdris_channel::units::{bps_hz_to_mbps, w_to_dbm};
use bdris_system::design::DesignJson;
use bdris_system::robustness::{ErrorModel, RobustnessReport, verify};
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::solution_file::{InstanceSource, Reproduces, SolutionFile, SolveReport, fnv1a};
use bdris_system::{AoSettings, Effort, Outcome, Solved, TraceRow};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct SolveArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Solve this instance file (JSON schema of model.md) instead of drawing one.
    #[arg(long, value_name = "FILE")]
    pub instance: Option<PathBuf>,
    /// Write the instance that was solved.
    #[arg(long, value_name = "FILE")]
    pub instance_out: Option<PathBuf>,
    /// Write the solution (design, common rates, evaluation, trace) as JSON.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the machine-readable report (JSON) on stdout instead of the text report.
    #[arg(long)]
    pub json: bool,
    /// Design scheme: proposed (fully-connected BD-RIS), b1 (single-connected RIS),
    /// b2, b3, b4 (the paper's random benchmarks), no-ris, sdma, non-robust, group:G,
    /// reciprocal (fully-connected with a symmetric Θ: a lossless reciprocal network),
    /// group-reciprocal:G, and the graph-connected reciprocal surfaces tree, forest:G,
    /// band:Q, stem:Q (docs/schemes.md).
    #[arg(long, default_value = "proposed")]
    pub scheme: String,
    /// Search effort: `fast` (one start Θ = I, implicit β), `default` (fixed-β Stage 3
    /// from Θ = I and from the single-connected design, the better after 2 AO
    /// iterations continued: never below Benchmark-1; above 60 dB of SNR also from the
    /// design 20 dB lower), `thorough` (default + 3 random starts, all run to the end).
    /// docs/quality.md has the numbers.
    #[arg(long, default_value = "default")]
    pub effort: String,
    /// How Stage 1 optimizes the precoders: `socp` (SCA on the rank-one precoders, a
    /// second-order-cone program per step; the default) or `sdr` (the paper's SCA on the
    /// semidefinite relaxation with Gaussian randomization, the reference).
    /// docs/benchmarks.md compares them.
    #[arg(long, value_name = "ENGINE")]
    pub stage1: Option<String>,
    /// How β enters Stage 3: `implicit` (β = β*(Θ)), `fixed` (the paper's) or `both`
    /// (each step runs both and keeps the better). Default: the effort's (fast: implicit,
    /// otherwise fixed). Where EH binds hard (β well below 1 for every user) the fixed
    /// form can stall, and `implicit` or `both` usually do better (docs/quality.md).
    #[arg(long)]
    pub beta_mode: Option<String>,
    /// What the CSI error bound bounds, and so what the design is robust to:
    /// `covariance` (Lemma 1, the paper's design; the default) or `vector`
    /// (‖Δh_m‖ ≤ δ_m, the error the paper states; closed-form worst cases on the SOCP
    /// engine, S-procedure LMIs on the SDR engine, ~15× slower there).
    /// The same as `--set design.error_model=…`; works with --instance too.
    #[arg(long, value_name = "MODEL")]
    pub error_model: Option<String>,
    /// Maximum AO iterations.
    #[arg(long, default_value_t = 20)]
    pub max_outer: usize,
    /// Starting points (the first Θ = I, then seeded random Θ); the best is kept.
    /// Default: the effort's (thorough: 4, otherwise 1).
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed of the solver's randomization (Gaussian draws, random starts). Default: --seed.
    /// A figure record's `resolve` command sets it to the point's stream index.
    #[arg(long, value_name = "SEED")]
    pub solver_seed: Option<u64>,
    /// Re-solve the solution file FILE (written by `--out`): its instance and every
    /// solver option are read from the file, and the new design is compared with the
    /// file's, bit for bit. Takes the place of the instance and solver options.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["instance", "preset", "config", "overrides", "seed", "index", "scheme", "effort", "stage1", "beta_mode", "starts", "error_model", "max_outer", "solver_seed"])]
    pub from: Option<PathBuf>,
    /// Also write the solution (design, rates and the instance solved) for numpy
    /// (`FILE.npz`, `numpy.load`) or MATLAB (`FILE.mat`, level 5, `load`); repeatable.
    /// Layout: docs/model.md, "Interchange files".
    #[arg(long, value_name = "FILE")]
    pub export: Vec<PathBuf>,
    /// Include the design (theta, v0, v, beta in the layout of the solution file) in the
    /// `--json` report.
    #[arg(long)]
    pub with_design: bool,
    /// Check the design against this many sampled CSI errors under each error model
    /// (covariance, as Lemma 1 bounds; vector, as the paper states) and report the QoS
    /// and EH outage. 0: no check.
    #[arg(long, default_value_t = 0, value_name = "DRAWS")]
    pub verify: usize,
}

/// What `solve` reports on a solved instance, built without printing.
#[derive(Clone, Debug)]
pub struct Report {
    /// The machine report (`--json`; also the `--out` file's report fields).
    pub data: SolveReport,
    /// The text report.
    pub text: String,
}

/// The reports of design `s` of `inst` by `scheme` with settings `st` (of effort
/// `effort`), with the outage checks in `robustness` (empty: none run).
pub fn build_report(
    inst: &Instance,
    scheme: Scheme,
    st: &AoSettings,
    effort: Effort,
    s: &Solved,
    robustness: &[RobustnessReport],
) -> Report {
    let mut text = String::new();
    text_report(&mut text, inst, (scheme, st, effort), s, robustness)
        .expect("writing to a String cannot fail");
    Report {
        data: SolveReport::of_solve(inst, scheme, st, effort, s, robustness.to_vec()),
        text,
    }
}

fn text_report(
    t: &mut String,
    inst: &Instance,
    (scheme, st, effort): (Scheme, &AoSettings, Effort),
    s: &Solved,
    robustness: &[RobustnessReport],
) -> std::fmt::Result {
    let p = inst.params();
    let mbps = |r: f64| bps_hz_to_mbps(r, p.bandwidth_hz);
    writeln!(
        t,
        "bdris solve: K = {}, L = {}, M = {}, P_max = {:.1} dBm, ϱ = {} ({} errors), scheme {} ({} tunable impedance{}), effort {}, stage 1 {}, β {}",
        inst.k(),
        inst.l(),
        inst.m(),
        w_to_dbm(p.p_max_w),
        p.csi_error_ratio,
        p.error_model,
        scheme.name(),
        scheme.tunable_impedances(inst.l()),
        if scheme.tunable_impedances(inst.l()) == 1 {
            ""
        } else {
            "s"
        },
        effort,
        st.stage1.engine,
        st.stage3.beta_mode.name()
    )?;
    writeln!(
        t,
        "  {:>4} {:>12} {:>13} {:>12} {:>8} {:>14}",
        "user", "common Mb/s", "private Mb/s", "total Mb/s", "β", "EH margin (dB)"
    )?;
    for (m, u) in s.evaluation.users.iter().enumerate() {
        writeln!(
            t,
            "  {:>4} {:>12.4} {:>13.4} {:>12.4} {:>8.4} {:>14.2}",
            m + 1,
            mbps(u.common_rate),
            mbps(u.r_private),
            mbps(u.rate),
            u.beta,
            eh_margin_db(u.eh_rf_w, u.psi_w)
        )?;
    }
    let ms = |f: fn(&TraceRow) -> f64| s.trace.iter().map(f).sum::<f64>() * 1e3;
    writeln!(
        t,
        "  sum-rate {:.4} Mbit/s ({:.4} bit/s/Hz), {} AO iterations, {} SOCP + {} SDP solves (from the {} start; {} + {} over all starts)",
        s.evaluation.sum_rate_mbps,
        s.evaluation.sum_rate_bps_hz,
        s.trace.len() - 1,
        s.socp_solves,
        s.sdp_solves,
        s.start,
        s.socp_solves_all_starts,
        s.sdp_solves_all_starts
    )?;
    if s.starts.len() > 1 {
        let list: Vec<String> = s
            .starts
            .iter()
            .map(|r| {
                let rate = r
                    .sum_rate_bps_hz
                    .map_or("infeasible".to_string(), |v| format!("{v:.4}"));
                let how = if r.continued { "" } else { " (screened)" };
                format!("{} {rate}{how}", r.kind)
            })
            .collect();
        writeln!(
            t,
            "  starts: {}; spread {:.4} bit/s/Hz",
            list.join(", "),
            s.start_spread()
        )?;
    }
    writeln!(
        t,
        "  time {:.1} ms (stage 1 {:.1} ms, stage 2 {:.2} ms, stage 3 {:.1} ms)",
        s.elapsed.as_secs_f64() * 1e3,
        ms(|r| r.stage1_s),
        ms(|r| r.stage2_s),
        ms(|r| r.stage3_s)
    )?;
    writeln!(
        t,
        "  feasible: {} (QoS {}, common rate {}, power {}, EH {}, ‖ΘΘᴴ − I‖_F = {:.1e})",
        s.evaluation.feasible,
        s.evaluation.checks.qos,
        s.evaluation.checks.common_rate,
        s.evaluation.checks.power,
        s.evaluation.checks.eh,
        s.evaluation.slack.unitarity_err_fro
    )?;
    for r in robustness {
        writeln!(
            t,
            "  {:?} errors ({} draws): QoS outage {:.1} %, EH outage {:.1} %, true sum-rate mean {:.4} (min {:.4}) bit/s/Hz",
            r.model,
            r.draws,
            100.0 * r.qos_outage,
            100.0 * r.eh_outage,
            r.sum_rate_mean,
            r.sum_rate_min
        )?;
    }
    Ok(())
}

/// 10 log10(harvested RF share / target) in dB, for the report: a margin within the
/// evaluator's 1e-6 relative tolerance of 0 (4e-6 dB) prints as 0.00, not −0.00, which
/// would read as a violation.
fn eh_margin_db(eh_rf_w: f64, psi_w: f64) -> f64 {
    if psi_w <= 0.0 {
        return f64::INFINITY;
    }
    let db = 10.0 * (eh_rf_w / psi_w).log10();
    if db.abs() < 1e-5 { 0.0 } else { db }
}

/// Runs `bdris solve`.
pub fn run(a: &SolveArgs) -> Result<(), CliError> {
    // Every option is checked before anything is solved or written.
    check_paths(a)?;
    let (scheme, st, effort, inst, earlier) = match &a.from {
        Some(path) => {
            let f = from_file(path)?;
            (
                f.scheme,
                f.settings,
                f.effort,
                f.instance,
                Some((path, f.design)),
            )
        }
        None => {
            let (scheme, st, effort) = settings(a)?;
            let inst = with_error_model(instance(a)?, a)?;
            (scheme, st, effort, inst, None)
        }
    };
    // An older --out or --export must not survive a run that produces no design, as if
    // it were its result. A run whose design cannot be written leaves them as they were:
    // this run's files are staged and renamed into place together, or not at all.
    let remove_stale = || -> Result<(), CliError> {
        for path in a.out.iter().chain(a.export.iter()) {
            if path.exists() {
                std::fs::remove_file(path)
                    .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
            }
        }
        Ok(())
    };
    let res = match solve_scheme(&inst, scheme, &st) {
        Ok(res) => res,
        Err(e) => {
            remove_stale()?;
            return Err(e.into());
        }
    };
    // The design is evaluated (and so written and verified) on this instance: the input
    // one, or for no-RIS the one without the surface.
    let inst = res.evaluated_on;
    let mut staged = bdris_study::files::Staged::new();
    if let Some(path) = &a.instance_out {
        staged
            .add(path, inst.to_json_string().as_bytes())
            .map_err(CliError::Failed)?;
    }
    let s = match res.outcome {
        Outcome::Solved(s) => s,
        Outcome::Infeasible(i) => {
            // The infeasible instance is written (to be inspected); no design is.
            staged.commit().map_err(CliError::Failed)?;
            remove_stale()?;
            if a.json {
                output::print(&format!(
                    "{}\n",
                    serde_json::json!({"status": "infeasible", "infeasibility": i})
                ))?;
            }
            return Err(CliError::Infeasible {
                why: Box::new(i),
                json: a.json,
            });
        }
    };
    let reproduces = earlier.map(|(path, d)| (path, d == s.design));
    let robustness = if a.verify > 0 {
        [ErrorModel::Covariance, ErrorModel::Vector]
            .into_iter()
            .map(|m| verify(&inst, &res.designed_for, &s.design, m, a.verify, st.seed))
            .collect::<Result<Vec<_>, _>>()?
    } else {
        Vec::new()
    };
    let mut report = build_report(&inst, scheme, &st, effort, &s, &robustness);
    if let Some((path, same)) = reproduces {
        report.data.reproduces = Some(Reproduces {
            file: path.display().to_string(),
            same_design: same,
        });
        report.text.push_str(&format!(
            "  re-solved {}: {}\n",
            path.display(),
            if same {
                "the same design, bit for bit"
            } else {
                "a DIFFERENT design from the file's (another bdris version or build?)"
            }
        ));
    }
    if a.with_design {
        report.data.design = Some(DesignJson::of(&s.design, None));
    }
    if !a.export.is_empty() {
        let vars = crate::export::variables(&inst, &s.design, &s.evaluation);
        for path in &a.export {
            let bytes = crate::export::encode(path, &vars)?;
            staged.add(path, &bytes).map_err(CliError::Failed)?;
        }
    }
    if let Some(path) = &a.out {
        let file = SolutionFile::sealed(
            &s.design,
            report.data.clone(),
            &inst,
            instance_source(a)?,
            &st,
            (env!("CARGO_PKG_VERSION"), env!("BDRIS_GIT_COMMIT")),
        );
        staged
            .add(path, file.to_json_string().as_bytes())
            .map_err(CliError::Failed)?;
    }
    staged.commit().map_err(CliError::Failed)?;
    if a.json {
        output::print(&format!(
            "{}\n",
            serde_json::to_string_pretty(&report.data).expect("serializable")
        ))
    } else {
        output::print(&report.text)
    }
}

/// Where the solved instance came from: a scenario with its overrides, seed and index, an
/// instance file with the FNV-1a hash of its bytes, or an earlier solution file.
fn instance_source(a: &SolveArgs) -> Result<InstanceSource, CliError> {
    Ok(match (&a.from, &a.instance) {
        (Some(path), _) => InstanceSource::From {
            from: path.display().to_string(),
        },
        (None, Some(path)) => {
            let bytes = std::fs::read(path)
                .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
            InstanceSource::File {
                file: path.display().to_string(),
                fnv1a: fnv1a(&bytes),
                set: a.scenario.overrides.clone(),
            }
        }
        (None, None) => InstanceSource::Scenario {
            preset: a
                .scenario
                .preset
                .clone()
                .or_else(|| a.scenario.config.is_none().then(|| "default".to_string())),
            config: a.scenario.config.as_ref().map(|p| p.display().to_string()),
            set: a.scenario.overrides.clone(),
            seed: a.scenario.seed,
            index: a.scenario.index(),
        },
    })
}

/// What `--from` reads from a solution file.
struct FromFile {
    scheme: Scheme,
    settings: AoSettings,
    effort: Effort,
    instance: Instance,
    design: bdris_system::Design,
}

fn from_file(path: &std::path::Path) -> Result<FromFile, CliError> {
    let what = path.display().to_string();
    let bad = |m: String| CliError::Failed(format!("--from {what}: {m}"));
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if v.get("provenance").is_none() {
        return Err(bad(
            "no provenance: not a solution file of `bdris solve --out` (bdris ≥ 0.1 with --from support)"
                .into(),
        ));
    }
    let file = SolutionFile::from_json_str(&text, "")
        .map_err(|e| bad(format!("not a solution file of `bdris solve --out`{e}")))?;
    let prov = file.provenance.as_ref().expect("checked above");
    let instance = prov.instance(&what)?;
    let solver = &prov.solver;
    let usage = |e: bdris_system::SystemError| CliError::usage(format!("--{e}"));
    let settings = solver.settings().map_err(usage)?;
    let scheme = solver.scheme;
    let eval_inst = scheme.evaluation_instance(&instance)?;
    let design = file.design.to_design(&eval_inst)?;
    // An edited file is named, not re-solved as if bdris had written it.
    if prov.integrity.is_none() {
        crate::output::note!(
            "bdris solve: --from {what}: no provenance.integrity (a file of an older bdris): its contents are taken as written"
        );
    }
    if let Some((key, part)) = file.tampered(&instance, &design) {
        return Err(bad(format!(
            "{part} was changed after bdris wrote the file (provenance.integrity.{key} does not match): --from re-solves only an unedited solution file"
        )));
    }
    // The stored design, evaluated by this build on the stored instance, must give the
    // stored result.
    let ev = bdris_system::evaluate(&eval_inst, &design)?;
    let stored = &file.report;
    if stored.sum_rate_bps_hz.to_bits() != ev.sum_rate_bps_hz.to_bits()
        || stored.evaluation.feasible != ev.feasible
    {
        return Err(bad(format!(
            "its design evaluates to {} bit/s/Hz (feasible: {}) on its instance here, the file says {} (feasible: {}): written by another evaluator, or edited",
            ev.sum_rate_bps_hz, ev.feasible, stored.sum_rate_bps_hz, stored.evaluation.feasible
        )));
    }
    Ok(FromFile {
        scheme,
        settings,
        effort: solver.effort,
        instance,
        design,
    })
}

/// The scheme, the solver settings and the effort the options ask for.
fn settings(a: &SolveArgs) -> Result<(Scheme, AoSettings, Effort), CliError> {
    if a.verify > 1_000_000 {
        crate::output::note!(
            "bdris solve: --verify {} evaluates the design that many times per error model: expect a long run",
            a.verify
        );
    }
    solver_settings(
        &a.scheme,
        &a.effort,
        a.stage1.as_deref(),
        a.beta_mode.as_deref(),
        a.max_outer,
        a.starts,
        a.solver_seed.unwrap_or(a.scenario.seed),
    )
}

/// The solver settings of these options (shared by the command line and `--from`).
fn solver_settings(
    scheme: &str,
    effort: &str,
    stage1: Option<&str>,
    beta_mode: Option<&str>,
    max_outer: usize,
    starts: Option<usize>,
    seed: u64,
) -> Result<(Scheme, AoSettings, Effort), CliError> {
    let usage = |e: bdris_system::SystemError| CliError::usage(format!("--{e}"));
    let effort: Effort = effort.parse().map_err(usage)?;
    let scheme: Scheme = scheme.parse().map_err(usage)?;
    let stage1 = stage1.map(str::parse).transpose().map_err(usage)?;
    let beta_mode = beta_mode.map(str::parse).transpose().map_err(usage)?;
    let st = AoSettings::from_options(effort, stage1, beta_mode, max_outer, starts, seed)
        .map_err(usage)?;
    if let Some(n) = starts.filter(|&n| n > 64) {
        crate::output::note!(
            "bdris solve: --starts {n} runs Algorithm 1 {n} times: expect ~{n}× a solve's time"
        );
    }
    Ok((scheme, st, effort))
}

/// No output file may be the input instance or another output.
fn check_paths(a: &SolveArgs) -> Result<(), CliError> {
    for path in &a.export {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("npz" | "mat")) {
            return Err(CliError::usage(format!(
                "--export {}: the extension must be .npz (numpy) or .mat (MATLAB)",
                path.display()
            )));
        }
    }
    let mut outs: Vec<(&str, &PathBuf)> = Vec::new();
    outs.extend(a.out.iter().map(|p| ("--out", p)));
    outs.extend(a.instance_out.iter().map(|p| ("--instance-out", p)));
    outs.extend(a.export.iter().map(|p| ("--export", p)));
    for input in a.instance.iter().chain(a.from.iter()) {
        for (flag, out) in &outs {
            if output::same_file(out, input) {
                return Err(CliError::usage(format!(
                    "{flag} {}: is the input file; write elsewhere",
                    input.display()
                )));
            }
        }
    }
    for (i, (flag_a, a_path)) in outs.iter().enumerate() {
        for (flag_b, b_path) in &outs[i + 1..] {
            if output::same_file(a_path, b_path) {
                return Err(CliError::usage(format!(
                    "{flag_a} and {flag_b} are the same file {}: each output needs its own",
                    a_path.display()
                )));
            }
        }
    }
    Ok(())
}

/// The instance to solve: drawn from the scenario options, or read from `--instance`
/// with `--set` applied to its parameters (the scenario-only options are refused there,
/// never ignored).
fn instance(a: &SolveArgs) -> Result<Instance, CliError> {
    let Some(path) = &a.instance else {
        return Ok(build_scenario(&a.scenario)?
            .realize(a.scenario.seed, a.scenario.index())
            .instance);
    };
    let sc = &a.scenario;
    for (flag, given) in [
        ("--preset", sc.preset.is_some()),
        ("--config", sc.config.is_some()),
        ("--index", sc.index.is_some()),
    ] {
        if given {
            return Err(CliError::usage(format!(
                "{flag} chooses how a channel is drawn and has no meaning with --instance (the channel is given); --set can change the instance's parameters"
            )));
        }
    }
    let inst = Instance::load(path)?;
    let mut p = *inst.params();
    for (k, v) in sc.pairs()? {
        p.set(k, v)
            .map_err(|e| CliError::usage(format!("--set {e}")))?;
    }
    Ok(inst.with_params(p)?)
}

/// `inst` with `--error-model` applied (after `--set`, so the flag wins).
fn with_error_model(inst: Instance, a: &SolveArgs) -> Result<Instance, CliError> {
    let Some(m) = &a.error_model else {
        return Ok(inst);
    };
    let mut p = *inst.params();
    p.set("design.error_model", m)
        .map_err(|e| CliError::usage(format!("--error-model: {e}")))?;
    Ok(inst.with_params(p)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_channel::{Preset, ScenarioConfig};

    /// The report's numbers are the solve's: JSON fields, the text's per-user rows and
    /// its sum-rate line, and the robustness lines when outage checks ran.
    #[test]
    fn report_carries_the_solved_numbers() {
        let inst = ScenarioConfig::preset(Preset::Default)
            .validate()
            .unwrap()
            .realize(5, 0)
            .instance;
        let Outcome::Solved(s) = solve_scheme(&inst, Scheme::B1, &AoSettings::default())
            .unwrap()
            .outcome
        else {
            panic!("seed 5 is feasible")
        };
        let rob = vec![verify(&inst, &inst, &s.design, ErrorModel::Covariance, 20, 1).unwrap()];
        let st = AoSettings::default();
        let r = build_report(&inst, Scheme::B1, &st, Effort::Default, &s, &rob);
        let json = serde_json::to_value(&r.data).unwrap();
        assert_eq!(json["status"], "solved");
        assert_eq!(json["scheme"], "b1");
        assert_eq!(
            json["sum_rate_bps_hz"].as_f64().unwrap().to_bits(),
            s.evaluation.sum_rate_bps_hz.to_bits()
        );
        assert_eq!(json["ao_iterations"], s.trace.len() - 1);
        assert_eq!(json["robustness"][0]["draws"], 20);
        assert!(
            r.text.starts_with("bdris solve: K = 3, L = 30, M = 4"),
            "{}",
            r.text
        );
        let rows = r
            .text
            .lines()
            .filter(|l| l.trim_start().starts_with(char::is_numeric));
        assert_eq!(rows.count(), inst.m(), "one row per user:\n{}", r.text);
        let sum_line = format!("({:.4} bit/s/Hz)", s.evaluation.sum_rate_bps_hz);
        assert!(r.text.contains(&sum_line), "{}", r.text);
        assert!(
            r.text.contains("Covariance errors (20 draws)"),
            "{}",
            r.text
        );
        assert_eq!(json["effort"], "default");
        let stats = &json["stats"];
        assert_eq!(stats["ao_iterations"], s.trace.len() - 1);
        assert!(
            stats["cg_iterations"].as_u64().unwrap() > 0
                && stats["cost_evaluations"].as_u64().unwrap()
                    >= stats["cg_iterations"].as_u64().unwrap()
        );
        assert!(stats["stage1_s"].as_f64().unwrap() > 0.0);
        assert_eq!(json["start"], s.start.to_string());
        let none = build_report(&inst, Scheme::B1, &st, Effort::Default, &s, &[]);
        let none_json = serde_json::to_value(&none.data).unwrap();
        assert!(none_json.get("robustness").is_none() && !none.text.contains("draws"));
    }
}
