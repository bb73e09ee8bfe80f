//! Solving one task into its record: the design's worst-case sum-rate (and convergence
//! trace), or for an outage figure the design checked against sampled CSI errors.

use crate::error::Msg;
use crate::point::{Point, TaskSettings, point};
use crate::records::{OutageRecord, Record};
use crate::sweep::{CONVERGENCE_ITERS, Kind, OUTAGE_DRAWS, Sweep};
use crate::task::TaskId;
use bdris_system::Outcome;
use bdris_system::robustness::verify;
use bdris_system::schemes::{SchemeOutcome, solve_scheme};
use std::time::Instant;

/// Solves task `t` and returns its record.
pub(crate) fn run_task(s: &Sweep, t: TaskId, run: TaskSettings) -> Msg<Record> {
    let Point {
        inst,
        scheme,
        st,
        id,
        ..
    } = point(s, t, run)?;
    let t0 = Instant::now();
    let res = solve_scheme(&inst, scheme, &st).map_err(|e| e.to_string())?;
    let time_s = t0.elapsed().as_secs_f64();
    if let Kind::Outage(model) = s.kind {
        return outage_record(&res, model, t, id, run.quick, time_s);
    }
    Ok(point_record(s, t, &res.outcome, time_s))
}

/// The record of a solved point of a sum-rate or convergence figure.
pub(crate) fn point_record(s: &Sweep, t: TaskId, out: &Outcome, time_s: f64) -> Record {
    match out {
        Outcome::Solved(x) if x.evaluation.feasible => {
            let trace = (s.kind == Kind::Convergence).then(|| {
                let mut t: Vec<f64> = x.trace.iter().map(|r| r.sum_rate_bps_hz).collect();
                let last = *t.last().unwrap_or(&0.0);
                t.resize(CONVERGENCE_ITERS + 1, last);
                t
            });
            Record {
                series: t.series,
                x: t.point,
                r: t.realization,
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
            series: t.series,
            x: t.point,
            r: t.realization,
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

/// The record of an outage-figure task: the design checked against sampled errors (the
/// draws seeded by the task's stream id, so every series of a point sees the same
/// errors). `feasible` says a design was found (for the non-robust scheme: at ϱ = 0); a
/// realization without one counts as full outage.
fn outage_record(
    res: &SchemeOutcome,
    model: bdris_system::robustness::ErrorModel,
    t: TaskId,
    id: u64,
    quick: bool,
    time_s: f64,
) -> Msg<Record> {
    let draws = if quick {
        OUTAGE_DRAWS / 4
    } else {
        OUTAGE_DRAWS
    };
    let (feasible, sum_rate, iters, outage) = match &res.outcome {
        Outcome::Solved(x) => {
            let rep = verify(
                &res.evaluated_on,
                &res.designed_for,
                &x.design,
                model,
                draws,
                id,
            )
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
        series: t.series,
        x: t.point,
        r: t.realization,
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
