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
use bdris_system::schemes::{Scheme, solve_scheme};
use bdris_system::stage1::Stage1Engine;
use bdris_system::{Architecture, Instance, Outcome, StartKind};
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
    /// The instance it was solved on (for a copy of another point's design).
    inst: Instance,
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
/// there exactly instead of at two local optima. A point whose network carries the
/// reciprocal design exactly takes the chain's reciprocal design where that is better
/// ([`adopt_reciprocal`]). The realization's records are written when its chain is done.
pub(crate) fn run_chain(
    s: &Sweep,
    r: usize,
    run: TaskSettings,
    emit: &(dyn Fn(Record) -> Msg<()> + Sync),
) -> Msg<()> {
    let mut done: Vec<ChainPoint> = Vec::new();
    // Each task with the point whose outcome it reports, in solve order.
    let mut written: Vec<(TaskId, usize)> = Vec::new();
    for Job { task, key, rest, p } in ordered_jobs(s, r, run)? {
        if let Some(same) = done.iter().position(|c| {
            c.scheme == p.scheme && c.engine == p.st.stage1.engine && c.key == key && c.rest == rest
        }) {
            written.push((task, same));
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
        written.push((task, done.len()));
        done.push(ChainPoint {
            scheme: p.scheme,
            engine,
            key,
            rest,
            outcome,
            time_s,
            inst: p.inst,
        });
    }
    adopt_reciprocal(&mut done)?;
    for (task, k) in written {
        emit(point_record(s, task, &done[k].outcome, done[k].time_s))?;
    }
    Ok(())
}

/// Bands and stems of half-width or count at least 2D − 1 (D = min(K, M)) carry any
/// reciprocal design's action on the channels exactly (docs/schemes.md), so their best
/// design is as good as the reciprocal fully-connected surface's. Each one's own solve
/// copies the reciprocal design its nested reciprocal solve finds from the designs below
/// that surface, while the chain's reciprocal point starts from the best design of every
/// surface it contains and ends at least as high: a point of such an architecture whose
/// outcome is below the reciprocal point's (same P_max, R_min, ϱ, engine and scenario)
/// takes the exact copy of that design ([`bdris_system::starts::exact_copy`], evaluated
/// again), with the start `MappedReciprocal` and its own solve's trace and counts (an
/// infeasible point: the reciprocal point's). A point that cannot carry the design
/// exactly keeps its outcome. The time of each copy tried is added to the point's.
fn adopt_reciprocal(done: &mut [ChainPoint]) -> Msg<()> {
    for i in 0..done.len() {
        let l = done[i].inst.l();
        let Some(arch) = done[i]
            .scheme
            .architecture()
            .filter(|a| a.copies_reciprocal(l))
        else {
            continue;
        };
        let own = done[i].feasible().map(|(rate, _)| rate);
        // The best feasible reciprocal fully-connected point here (a figure may reach that
        // surface under several names: reciprocal, group-reciprocal:L, band:L−1).
        let reciprocal = done
            .iter()
            .filter(|c| {
                c.key == done[i].key
                    && c.engine == done[i].engine
                    && c.rest == done[i].rest
                    && c.scheme
                        .architecture()
                        .is_some_and(|a| a.canonical(l) == Architecture::Reciprocal)
            })
            .filter_map(|c| match &c.outcome {
                Outcome::Solved(x) if x.evaluation.feasible => Some(x),
                _ => None,
            })
            .max_by(|a, b| (a.evaluation.sum_rate_bps_hz).total_cmp(&b.evaluation.sum_rate_bps_hz));
        let Some(rec) = reciprocal else {
            continue;
        };
        if own.is_some_and(|o| o >= rec.evaluation.sum_rate_bps_hz) {
            continue;
        }
        let rec = rec.clone();
        let t0 = Instant::now();
        let copy = bdris_system::starts::exact_copy(&done[i].inst, arch, &rec.design)
            .map_err(|e| e.to_string())?;
        done[i].time_s += t0.elapsed().as_secs_f64();
        let Some((design, evaluation)) =
            copy.filter(|(_, ev)| own.is_none_or(|o| ev.sum_rate_bps_hz > o))
        else {
            continue;
        };
        let mut solved = match &done[i].outcome {
            Outcome::Solved(x) => x.clone(),
            Outcome::Infeasible(_) => rec,
        };
        solved.design = design;
        solved.evaluation = evaluation;
        solved.start = StartKind::MappedReciprocal;
        done[i].outcome = Outcome::Solved(solved);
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

    /// Known answer of the adoption: a band of half-width 5 (= 2D − 1 for K = 3, M = 4)
    /// holding a worse design (the single-connected one, on every network) takes the
    /// chain's reciprocal design, at its sum-rate to 1e-9 relative (the copy's residual
    /// is ~1e-13), symmetric and on the band's network; the tree, which cannot carry it,
    /// and a band at another P_max keep theirs.
    #[test]
    fn a_band_that_carries_the_reciprocal_design_takes_it() {
        use bdris_system::{AoSettings, Effort};
        let mut cfg = ScenarioConfig::preset(bdris_channel::Preset::Default);
        cfg.ris_elements = 32;
        let inst = cfg.validate().unwrap().realize(3, 0).instance;
        let st = AoSettings::with_effort(Effort::Fast);
        let solved = |scheme: Scheme| solve_scheme(&inst, scheme, &st).unwrap().outcome;
        let rate = |o: &Outcome| match o {
            Outcome::Solved(x) if x.evaluation.feasible => x.evaluation.sum_rate_bps_hz,
            _ => panic!("infeasible"),
        };
        let rec = solved(Scheme::Reciprocal);
        let single = solved(Scheme::B1);
        assert!(rate(&single) < rate(&rec) * (1.0 - 1e-3));
        let point = |scheme: Scheme, p_max: f64, outcome: Outcome| ChainPoint {
            scheme,
            engine: Stage1Engine::default(),
            key: (p_max, 0.0, 0.1),
            rest: serde_json::Value::Null,
            outcome,
            time_s: 0.0,
            inst: inst.clone(),
        };
        // A reciprocal point without a feasible design is no source, whatever its rate.
        let mut unfit = single.clone();
        if let Outcome::Solved(x) = &mut unfit {
            x.evaluation.feasible = false;
            x.evaluation.sum_rate_bps_hz = 1e3;
        }
        let mut done = vec![
            point(Scheme::B1, 30.0, single.clone()),
            point(Scheme::Tree, 30.0, single.clone()),
            point(Scheme::Band(5), 30.0, single.clone()),
            point(Scheme::Band(5), 20.0, single.clone()),
            point(Scheme::GroupReciprocal(32), 30.0, unfit),
            point(Scheme::Reciprocal, 30.0, rec.clone()),
        ];
        adopt_reciprocal(&mut done).unwrap();
        // The copies tried (the tree's fails) are timed; the points not tried are not.
        assert!(done[1].time_s > 0.0 && done[2].time_s > 0.0);
        assert!(done[0].time_s == 0.0 && done[3].time_s == 0.0);
        let r = rate(&rec);
        assert!((rate(&done[2].outcome) - r).abs() <= 1e-9 * r);
        let Outcome::Solved(band) = &done[2].outcome else {
            unreachable!()
        };
        assert_eq!(band.start, StartKind::MappedReciprocal);
        let theta = &band.design.theta;
        assert_eq!(theta, &theta.transpose());
        Architecture::Band(5)
            .manifold(32)
            .unwrap()
            .check_point(theta, 1e-9)
            .unwrap();
        for k in [0, 1, 3] {
            assert_eq!(rate(&done[k].outcome), rate(&single), "point {k}");
        }
        assert_eq!(rate(&done[5].outcome), r);
    }

    /// A sweep over the system's size draws a channel per point: no chain.
    #[test]
    fn dimension_sweeps_are_not_chained() {
        let s = crate::shipped::figure(5, false).unwrap();
        assert_eq!(s.x_key.as_deref(), Some("ris_elements"));
        assert!(!chained(&s));
    }
}
