//! What a solve returns: the design with its evaluation and convergence trace, or the
//! reason there is none.

use crate::design::Design;
use crate::eval::Evaluation;
use crate::feasibility::Infeasibility;
use crate::stage3::Stage3Outcome;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// One row of the convergence trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceRow {
    /// Outer iteration (0 = the feasible start).
    pub iteration: usize,
    /// Worst-case sum-rate after the iteration, bit/s/Hz.
    pub sum_rate_bps_hz: f64,
    /// Stage times, s.
    pub stage1_s: f64,
    /// Stage 2 time, s.
    pub stage2_s: f64,
    /// Stage 3 time, s.
    pub stage3_s: f64,
    /// SDP solves in Stage 1.
    pub sdp_solves: usize,
    /// SOCP solves in Stage 1.
    pub socp_solves: usize,
    /// Stage 1 changed the precoders.
    pub stage1_improved: bool,
    /// Stage 3 changed Θ.
    pub stage3_accepted: bool,
    /// CG iterations in Stage 3.
    pub stage3_iterations: usize,
    /// Cost evaluations of Stage 3's CG (line-search trials included).
    pub stage3_cost_evaluations: usize,
    /// Smallest QoS slack, bit/s/Hz.
    pub min_qos_slack: f64,
    /// Smallest relative EH slack.
    pub min_eh_slack_rel: f64,
}

/// A solved instance.
#[derive(Clone, Debug)]
pub struct Solved {
    /// The design.
    pub design: Design,
    /// Its evaluation.
    pub evaluation: Evaluation,
    /// Convergence trace.
    pub trace: Vec<TraceRow>,
    /// SDP solves of the start that won.
    pub sdp_solves: usize,
    /// SDP solves of every start (and of the nested single-connected solve).
    pub sdp_solves_all_starts: usize,
    /// SOCP solves of the start that won (the SOCP Stage-1 engine).
    pub socp_solves: usize,
    /// SOCP solves of every start (and of the nested single-connected solve).
    pub socp_solves_all_starts: usize,
    /// Wall-clock time of the whole solve, every start included.
    pub elapsed: Duration,
    /// The start the design came from.
    pub start: StartKind,
    /// Every start of the solve (the nested Benchmark-1 solve's own starts not counted)
    /// with the sum-rate it ended at, in start order; empty for a design that was not
    /// iterated (Benchmark-4). With screening, a start that was not continued ends at its
    /// screened design.
    pub starts: Vec<StartResult>,
}

/// One start of a solve and where it ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartResult {
    /// The start, by its [`Display`](std::fmt::Display) name.
    #[serde(serialize_with = "display", deserialize_with = "parsed")]
    pub kind: StartKind,
    /// The worst-case sum-rate it ended at (bit/s/Hz), `None` if it found no feasible
    /// design.
    pub sum_rate_bps_hz: Option<f64>,
    /// It ran to the end (false: stopped after the screening iterations).
    pub continued: bool,
}

fn display<S: serde::Serializer>(k: &StartKind, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(k)
}

fn parsed<'de, D: serde::Deserializer<'de>>(d: D) -> Result<StartKind, D::Error> {
    String::deserialize(d)?
        .parse()
        .map_err(serde::de::Error::custom)
}

/// Where the time went in a solve, for the start that won (the other starts and nested
/// solves are in `elapsed_s` and the `*_all_starts` counts): the `stats` of
/// `bdris solve --json`, of a solution file and of the Python `Solution`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveStats {
    /// AO iterations of the start that won.
    pub ao_iterations: usize,
    /// SDP solves of the start that won.
    pub sdp_solves: usize,
    /// SDP solves of every start and nested solve.
    pub sdp_solves_all_starts: usize,
    /// SOCP solves of the start that won.
    pub socp_solves: usize,
    /// SOCP solves of every start and nested solve.
    pub socp_solves_all_starts: usize,
    /// Stage-1 time over the trace, s.
    pub stage1_s: f64,
    /// Stage-2 time over the trace, s.
    pub stage2_s: f64,
    /// Stage-3 time over the trace, s.
    pub stage3_s: f64,
    /// CG iterations of Stage 3 over the trace.
    pub cg_iterations: usize,
    /// Cost evaluations of Stage 3's CG over the trace (line-search trials included).
    pub cost_evaluations: usize,
    /// Wall-clock time of the whole solve, s.
    pub elapsed_s: f64,
    /// The start the design came from, by its display name.
    pub start: String,
    /// Every start with the sum-rate it ended at.
    pub starts: Vec<StartResult>,
    /// `starts.len()`.
    pub starts_run: usize,
    /// [`Solved::start_spread`], bit/s/Hz.
    pub start_sum_rate_spread_bps_hz: f64,
}

impl Solved {
    /// The largest minus the smallest sum-rate the feasible starts ended at (0 with one
    /// start): how much the start mattered on this instance.
    pub fn start_spread(&self) -> f64 {
        let rates = self.starts.iter().filter_map(|s| s.sum_rate_bps_hz);
        let (lo, hi) = rates.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r), hi.max(r))
        });
        if hi >= lo { hi - lo } else { 0.0 }
    }

    /// Where the time went, for the start that won: AO iterations, solves, stage times,
    /// CG iterations and cost evaluations ([`SolveStats`]).
    pub fn stats(&self) -> SolveStats {
        let sum = |f: fn(&TraceRow) -> f64| self.trace.iter().map(f).sum::<f64>();
        SolveStats {
            ao_iterations: self.trace.len().saturating_sub(1),
            sdp_solves: self.sdp_solves,
            sdp_solves_all_starts: self.sdp_solves_all_starts,
            socp_solves: self.socp_solves,
            socp_solves_all_starts: self.socp_solves_all_starts,
            stage1_s: sum(|r| r.stage1_s),
            stage2_s: sum(|r| r.stage2_s),
            stage3_s: sum(|r| r.stage3_s),
            cg_iterations: self.trace.iter().map(|r| r.stage3_iterations).sum(),
            cost_evaluations: self.trace.iter().map(|r| r.stage3_cost_evaluations).sum(),
            elapsed_s: self.elapsed.as_secs_f64(),
            start: self.start.to_string(),
            starts: self.starts.clone(),
            starts_run: self.starts.len(),
            start_sum_rate_spread_bps_hz: self.start_spread(),
        }
    }
}

/// The outcome of a solve: a design, or the reason there is none.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Feasible design found.
    Solved(Box<Solved>),
    /// No feasible design.
    Infeasible(Infeasibility),
}

impl TraceRow {
    /// A one-row trace for a design that was not iterated (Benchmark-4).
    pub fn single(ev: &Evaluation) -> Self {
        row(0, ev, [0.0; 3], (0, 0), false, Stage3Outcome::default())
    }
}

pub(crate) fn row(
    iteration: usize,
    ev: &Evaluation,
    times: [f64; 3],
    (sdp_solves, socp_solves): (usize, usize),
    stage1_improved: bool,
    stage3: Stage3Outcome,
) -> TraceRow {
    TraceRow {
        iteration,
        sum_rate_bps_hz: ev.sum_rate_bps_hz,
        stage1_s: times[0],
        stage2_s: times[1],
        stage3_s: times[2],
        sdp_solves,
        socp_solves,
        stage1_improved,
        stage3_accepted: stage3.accepted,
        stage3_iterations: stage3.iterations,
        stage3_cost_evaluations: stage3.cost_evaluations,
        min_qos_slack: ev.slack.qos.iter().copied().fold(f64::INFINITY, f64::min),
        min_eh_slack_rel: ev
            .slack
            .eh_rel
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
    }
}

/// Where a start of Algorithm 1 comes from (reported in [`Solved::start`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartKind {
    /// Θ = I with [`initial_design`](crate::starts::initial_design).
    Identity,
    /// `AoSettings::initial`.
    Given,
    /// The k-th seeded random Θ on the architecture's manifold (k ≥ 1).
    Random(usize),
    /// `AoSettings::warm_start`: a design of a tighter instance.
    Warm,
    /// The single-connected design of the same instance ([`AoSettings::nest`](crate::AoSettings::nest)).
    SingleConnected,
    /// A group-connected design of the same instance given as
    /// [`AoSettings::nest_design`](crate::AoSettings::nest_design).
    SmallerArchitecture,
    /// The channel-aligned Θ, tried when no start found a feasible design
    /// ([`AoSettings::rescue_starts`](crate::AoSettings::rescue_starts)).
    Aligned,
    /// The k-th seeded random Θ tried after the channel-aligned one (k ≥ 1).
    Rescue(usize),
    /// [`crate::starts::strongest_user_start`].
    StrongestUser,
    /// The design of the same channel at a lower P_max
    /// ([`AoSettings::continuation`](crate::AoSettings::continuation)).
    Continuation,
    /// The reciprocal fully-connected design of the same instance copied onto a reciprocal
    /// group-connected or graph family's network ([`crate::starts::mapped_start`], with
    /// [`AoSettings::nest`](crate::AoSettings::nest)). Where the network carries it
    /// exactly (and the copy is feasible) the copy is the result, with the reciprocal
    /// solve's trace and solve counts; elsewhere a start.
    MappedReciprocal,
}

impl std::fmt::Display for StartKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartKind::Identity => f.write_str("identity"),
            StartKind::Given => f.write_str("given"),
            StartKind::Random(k) => write!(f, "random {k}"),
            StartKind::SingleConnected => f.write_str("single-connected design"),
            StartKind::Warm => f.write_str("warm start"),
            StartKind::SmallerArchitecture => f.write_str("smaller-architecture design"),
            StartKind::Aligned => f.write_str("channel-aligned"),
            StartKind::Rescue(k) => write!(f, "rescue {k}"),
            StartKind::StrongestUser => f.write_str("strongest user"),
            StartKind::Continuation => f.write_str("lower-power design"),
            StartKind::MappedReciprocal => f.write_str("reciprocal design on the graph"),
        }
    }
}

impl std::str::FromStr for StartKind {
    type Err = crate::SystemError;
    /// Reads a start back from its [`Display`](std::fmt::Display) name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let numbered = |prefix: &str| s.strip_prefix(prefix).and_then(|k| k.parse().ok());
        Ok(match s {
            "identity" => StartKind::Identity,
            "given" => StartKind::Given,
            "single-connected design" => StartKind::SingleConnected,
            "warm start" => StartKind::Warm,
            "smaller-architecture design" => StartKind::SmallerArchitecture,
            "channel-aligned" => StartKind::Aligned,
            "strongest user" => StartKind::StrongestUser,
            "lower-power design" => StartKind::Continuation,
            "reciprocal design on the graph" => StartKind::MappedReciprocal,
            _ => match (numbered("random "), numbered("rescue ")) {
                (Some(k), _) => StartKind::Random(k),
                (_, Some(k)) => StartKind::Rescue(k),
                _ => {
                    return Err(crate::SystemError::invalid(
                        "start",
                        format!("unknown start `{s}`"),
                    ));
                }
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every start reads back from its display name, through `FromStr` and through a
    /// `StartResult`'s serde; an unknown name is an error naming it.
    #[test]
    fn starts_read_back_from_their_names() {
        let kinds = [
            StartKind::Identity,
            StartKind::Given,
            StartKind::Random(3),
            StartKind::Warm,
            StartKind::SingleConnected,
            StartKind::SmallerArchitecture,
            StartKind::Aligned,
            StartKind::Rescue(12),
            StartKind::StrongestUser,
            StartKind::Continuation,
            StartKind::MappedReciprocal,
        ];
        for k in kinds {
            assert_eq!(k.to_string().parse::<StartKind>().unwrap(), k);
            let r = StartResult {
                kind: k,
                sum_rate_bps_hz: Some(1.5),
                continued: true,
            };
            let back: StartResult =
                serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
            assert_eq!(back, r);
        }
        for bad in ["random", "random x", "rescue -1", "Identity", ""] {
            let e = bad.parse::<StartKind>().unwrap_err().to_string();
            assert!(e.contains("start") && e.contains(bad), "{e}");
        }
    }
}
