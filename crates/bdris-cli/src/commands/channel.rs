//! `bdris channel`: draw one realization, print a summary, optionally write it.

use super::scenario::{ScenarioArgs, build_scenario};
use crate::error::CliError;
use crate::output;
use bdris_channel::geometry::distance;
use bdris_channel::units::w_to_dbm;
use bdris_channel::{Realization, Scenario};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct ChannelArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Write the drawn instance as JSON (schema of model.md).
    #[arg(long, value_name = "FILE")]
    pub instance_out: Option<PathBuf>,
}

/// Runs `bdris channel`.
pub fn run(a: &ChannelArgs) -> Result<(), CliError> {
    let s = build_scenario(&a.scenario)?;
    let r = s.realize(a.scenario.seed, a.scenario.index());
    let mut text = String::new();
    summary(&mut text, &s, &r, a).expect("writing to a String cannot fail");
    output::print(&text)?;
    if let Some(path) = &a.instance_out {
        output::write_atomic(path, r.instance.to_json_string().as_bytes())?;
        output::print(&format!("  instance written to {}\n", path.display()))?;
    }
    Ok(())
}

fn summary(t: &mut String, s: &Scenario, r: &Realization, a: &ChannelArgs) -> std::fmt::Result {
    let inst = &r.instance;
    let c = s.config();
    let p = s.params();
    writeln!(
        t,
        "bdris channel: seed {} realization {}",
        a.scenario.seed,
        a.scenario.index()
    )?;
    writeln!(
        t,
        "  K = {} BS antennas (ULA), L = {} RIS elements (URA {} × {}), M = {} users",
        inst.k(),
        inst.l(),
        s.ris_array().n_y,
        s.ris_array().n_z,
        inst.m()
    )?;
    writeln!(
        t,
        "  P_max = {:.1} dBm, noise = {:.1} dBm, EH target = {}, ϱ = {}",
        w_to_dbm(p.p_max_w),
        w_to_dbm(p.noise_w),
        if p.eh.threshold_w > 0.0 {
            format!("{:.1} dBm", w_to_dbm(p.eh.threshold_w))
        } else {
            "off".into()
        },
        p.csi_error_ratio
    )?;
    let d_br = distance(&c.geometry.bs, &c.geometry.ris);
    let sv = inst.g().singular_values();
    writeln!(
        t,
        "  G: BS–RIS {:.1} m, path loss {:.1} dB, ‖G‖_F² = {:.3e}, σ₁(G) = {:.3e}",
        d_br,
        10.0 * c.links.bs_ris.path_loss(d_br).log10(),
        inst.g().norm_squared(),
        sv.max()
    )?;
    writeln!(
        t,
        "  {:>4} {:>16} {:>9} {:>9} {:>12} {:>12} {:>14}",
        "user", "position (m)", "RIS (m)", "BS (m)", "‖h_r‖² (dB)", "‖f‖² (dB)", "best gain (dB)"
    )?;
    for (m, u) in r.users.iter().enumerate() {
        let hr = inst.h_r()[m].norm_squared();
        let f = inst.f()[m].norm_squared();
        // Upper bound on ‖f + Gᴴ Θ h_r‖² over unitary Θ: (‖f‖ + σ₁(G) ‖h_r‖)².
        let best = (f.sqrt() + sv.max() * hr.sqrt()).powi(2);
        writeln!(
            t,
            "  {:>4} {:>16} {:>9.1} {:>9.1} {:>12.1} {:>12.1} {:>14.1}",
            m + 1,
            format!("({:.1}, {:.1})", u[0], u[1]),
            distance(&c.geometry.ris, u),
            distance(&c.geometry.bs, u),
            10.0 * hr.log10(),
            10.0 * f.log10(),
            10.0 * best.log10()
        )?;
    }
    Ok(())
}
