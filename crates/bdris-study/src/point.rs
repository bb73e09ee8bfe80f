//! One task's problem: the scenario, channel realization, scheme and solver settings of a
//! (series, point, realization), and the `bdris solve` command that solves it alone.

use crate::error::Msg;
use crate::sweep::{CONVERGENCE_ITERS, GROUP_SIZE, Kind, Sweep, format_value};
use crate::task::TaskId;
use bdris_channel::ScenarioConfig;
use bdris_channel::rng::stream_id;
use bdris_system::schemes::Scheme;
use bdris_system::stage1::Stage1Engine;
use bdris_system::{AoSettings, Effort};

/// What every task of a run shares: the channels' base seed, whether it is a quick run,
/// and how each point is solved (search effort, Stage-1 engine).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TaskSettings {
    pub seed: u64,
    pub quick: bool,
    pub effort: Effort,
    pub stage1: Stage1Engine,
}

/// Whether the sweep's x-axis changes the dimensions of the channel (L or K), so that its
/// points cannot share one channel realization.
pub(crate) fn dimension_axis(s: &Sweep) -> bool {
    matches!(
        s.x_key.as_deref(),
        Some("ris_elements" | "bs_antennas" | "users" | "ris_shape")
    )
}

/// One point of a sweep, ready to solve: its scenario (after the series' overrides and
/// the swept value), instance, scheme, settings and stream id.
pub(crate) struct Point {
    pub cfg: ScenarioConfig,
    pub inst: bdris_channel::Instance,
    pub scheme: Scheme,
    pub st: AoSettings,
    pub id: u64,
}

/// The problem of task `t`.
pub(crate) fn point(s: &Sweep, t: TaskId, run: TaskSettings) -> Msg<Point> {
    let series = &s.series[t.series];
    let cfg = s.config_at(t.series, t.point)?;
    let scenario = cfg.validate().map_err(|e| e.to_string())?;
    // Common random numbers: every series and x-point of realization r sees the same
    // channel (and the same solver seed), so curves are paired comparisons, except where
    // the x-axis changes the system's dimensions (L, K): there each point draws its own.
    let id = if dimension_axis(s) {
        stream_id(&[s.fig as u64, t.point as u64, t.realization as u64])
    } else {
        stream_id(&[s.fig as u64, t.realization as u64])
    };
    let inst = scenario.realize(run.seed, id).instance;
    let scheme: Scheme = s
        .scheme_name_at(t.series, t.point)
        .parse()
        .map_err(|e: bdris_system::SystemError| e.to_string())?;
    let mut st = AoSettings::with_effort(run.effort);
    st.stage1.engine = series.stage1.unwrap_or(run.stage1);
    st.seed = id;
    if s.kind == Kind::Convergence {
        st.max_outer = CONVERGENCE_ITERS;
    } else if run.quick {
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

/// `bdris solve` arguments that solve task `t`'s instance alone: the base preset, every
/// override and the swept value as `--set`, the channel seed and realization index, the
/// solver seed, the scheme and the effort (and the AO cap of quick and convergence runs).
pub(crate) fn resolve_command(s: &Sweep, t: TaskId, run: TaskSettings) -> Msg<String> {
    let p = point(s, t, run)?;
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
        run.seed, p.id, p.st.seed
    );
    if let Some(b) = &s.base {
        cmd.push_str(&format!(" --preset {}", quote(&b.preset)));
        for (k, v) in &b.set {
            cmd.push_str(&format!(" --set {}", quote(&format!("{k}={v}"))));
        }
    }
    for (k, v) in &s.series[t.series].set {
        cmd.push_str(&format!(" --set {}", quote(&format!("{k}={v}"))));
    }
    match s.x_key.as_deref() {
        Some(GROUP_SIZE) | None => {}
        Some(key) => cmd.push_str(&format!(
            " --set {}",
            quote(&format!("{key}={}", format_value(key, s.x[t.point])))
        )),
    }
    cmd.push_str(&format!(
        " --scheme {} --effort {} --stage1 {}",
        quote(&p.scheme.name()),
        run.effort,
        p.st.stage1.engine
    ));
    if p.st.max_outer != AoSettings::default().max_outer {
        cmd.push_str(&format!(" --max-outer {}", p.st.max_outer));
    }
    Ok(cmd)
}
