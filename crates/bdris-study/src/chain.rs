//! Chained sweeps: the points of one realization solved in an order where each can start
//! from the designs of the points whose feasible sets it contains (the warm-start and
//! nesting policy of docs/figures.md).

use crate::error::Msg;
use crate::point::{Point, TaskSettings, dimension_axis};
use crate::records::Record;
use crate::solve::point_record;
use crate::sweep::{Kind, Sweep};
use crate::task::TaskId;
use bdris_channel::ScenarioConfig;
use bdris_system::Outcome;
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::stage1::Stage1Engine;
use std::time::Instant;

/// Whether a sweep runs one task per realization, solving its points in an order where
/// each can start from the designs of the points it contains (docs/figures.md): sum-rate
/// figures whose points share one channel.
pub(crate) fn chained(s: &Sweep) -> bool {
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
        Scheme::Proposed
            | Scheme::B1
            | Scheme::Group(_)
            | Scheme::Sdma
            | Scheme::Reciprocal
            | Scheme::GroupReciprocal(_)
            | Scheme::Tree
            | Scheme::Forest(_)
            | Scheme::Band(_)
            | Scheme::Stem(_)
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
pub(crate) fn run_chain(
    s: &Sweep,
    r: usize,
    run: TaskSettings,
    emit: &(dyn Fn(Record) -> Msg<()> + Sync),
) -> Msg<()> {
    let mut done: Vec<ChainPoint> = Vec::new();
    for Job { task, key, rest, p } in ordered_jobs(s, r, run)? {
        if let Some(same) = done.iter().find(|c| {
            c.scheme == p.scheme && c.engine == p.st.stage1.engine && c.key == key && c.rest == rest
        }) {
            emit(point_record(s, task, &same.outcome, same.time_s))?;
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
                            a.tunable_impedances(l) < arch.tunable_impedances(l)
                                && arch.contains(a, l)
                        })
                });
            }
        }
        let t0 = Instant::now();
        let outcome = solve_scheme(&p.inst, p.scheme, &st)
            .map_err(|e| e.to_string())?
            .outcome;
        let time_s = t0.elapsed().as_secs_f64();
        emit(point_record(s, task, &outcome, time_s))?;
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

/// A point of a chain before it is solved: its task, inclusion coordinates, the rest of
/// its scenario, and its problem.
struct Job {
    task: TaskId,
    key: (f64, f64, f64),
    rest: serde_json::Value,
    p: Point,
}

/// The points of realization `r` in the order a chain solves them: a linear extension of
/// the inclusion order (P_max up, R_min down, ϱ down), at one point the surfaces from
/// the smallest architecture up (the other schemes last), then task order.
fn ordered_jobs(s: &Sweep, r: usize, run: TaskSettings) -> Msg<Vec<Job>> {
    let mut jobs = Vec::new();
    for series in 0..s.series.len() {
        for point in 0..s.x.len() {
            let task = TaskId::new(series, point, r);
            let p = crate::point::point(s, task, run)?;
            let (key, rest) = order_key(&p.cfg);
            jobs.push(Job { task, key, rest, p });
        }
    }
    let rank = |p: &Point| {
        p.scheme
            .architecture()
            .map_or(usize::MAX, |a| a.tunable_impedances(p.inst.l()))
    };
    jobs.sort_by(|a, b| {
        (a.key.0)
            .total_cmp(&b.key.0)
            .then((b.key.1).total_cmp(&a.key.1))
            .then((b.key.2).total_cmp(&a.key.2))
            .then(rank(&a.p).cmp(&rank(&b.p)))
            .then(a.task.cmp(&b.task))
    });
    Ok(jobs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bdris_system::stage1::Stage1Engine;

    fn settings() -> TaskSettings {
        TaskSettings {
            seed: 1,
            quick: true,
            effort: bdris_system::Effort::Fast,
            stage1: Stage1Engine::default(),
        }
    }

    /// Fig. 6 (P_max up): every point comes after the points of smaller P_max, and at one
    /// P_max Benchmark 1 (single-connected) before the group-connected and the
    /// fully-connected surface.
    #[test]
    fn a_chain_solves_contained_points_first() {
        let s = crate::shipped::figure(6, false).unwrap();
        assert!(chained(&s));
        let jobs = ordered_jobs(&s, 0, settings()).unwrap();
        assert_eq!(jobs.len(), s.series.len() * s.x.len());
        for w in jobs.windows(2) {
            assert!(w[0].key.0 <= w[1].key.0, "P_max goes up");
        }
        let first_at = |scheme: &str| {
            jobs.iter()
                .position(|j| j.p.scheme.name() == scheme && j.key.0 == jobs[0].key.0)
        };
        let (b1, proposed) = (first_at("b1"), first_at("proposed"));
        assert!(b1.is_some() && proposed.is_some());
        assert!(b1 < proposed, "the single-connected surface first");
    }

    /// Every chained shipped figure is solved in the inclusion order: P_max up, then at
    /// one P_max R_min down (Fig. 9's series), then ϱ down (Fig. 15's axis).
    #[test]
    fn chains_follow_the_inclusion_order() {
        let mut chains = 0;
        for s in crate::shipped::all().into_iter().filter(chained) {
            chains += 1;
            let jobs = ordered_jobs(&s, 0, settings()).unwrap();
            for w in jobs.windows(2) {
                let (a, b) = (w[0].key, w[1].key);
                assert!(a.0 <= b.0, "fig {}", s.fig);
                if a.0 == b.0 {
                    assert!(a.1 >= b.1, "fig {}", s.fig);
                    if a.1 == b.1 {
                        assert!(a.2 >= b.2, "fig {}", s.fig);
                    }
                }
            }
        }
        assert!(chains >= 5, "{chains} chained figures");
    }

    /// A sweep over the system's size draws a channel per point: no chain.
    #[test]
    fn dimension_sweeps_are_not_chained() {
        let s = crate::shipped::figure(5, false).unwrap();
        assert_eq!(s.x_key.as_deref(), Some("ris_elements"));
        assert!(!chained(&s));
    }
}
