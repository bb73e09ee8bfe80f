//! The `bdris` command line. Today: `bdris channel` draws and summarizes one realization
//! (and can write it as an instance file); the solver commands arrive with `bdris-system`.

use bdris_channel::geometry::distance;
use bdris_channel::units::w_to_dbm;
use bdris_channel::{Preset, Scenario, ScenarioConfig};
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
    /// Draw one channel realization of a scenario and print a summary.
    Channel(ChannelArgs),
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
}

#[derive(Args)]
struct ChannelArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Seed of the realization.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Realization index within the seed.
    #[arg(long, default_value_t = 0)]
    index: u64,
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
    let r = s.realize(a.seed, a.index);
    let inst = &r.instance;
    let c = s.config();
    let p = s.params();
    println!("bdris channel: seed {} realization {}", a.seed, a.index);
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Channel(a) => channel(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}
