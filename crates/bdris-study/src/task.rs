//! Tasks: one (series, point, realization) of a sweep, their order, and shards.

use crate::sweep::{Kind, Sweep};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One task of a sweep: a series, a point of its x axis (0 for a convergence sweep,
/// whose x is the AO iteration) and a channel realization. Tasks order by series, then
/// point, then realization: the order of [`tasks`] and of a merged results file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct TaskId {
    /// Series index.
    pub series: usize,
    /// Point index on the x axis.
    pub point: usize,
    /// Realization index.
    pub realization: usize,
}

impl TaskId {
    /// The task of series `series`, point `point`, realization `realization`.
    pub fn new(series: usize, point: usize, realization: usize) -> Self {
        TaskId {
            series,
            point,
            realization,
        }
    }
}

impl std::fmt::Display for TaskId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "series {} x {} realization {}",
            self.series, self.point, self.realization
        )
    }
}

/// The points a series has: its x values, or one for a convergence sweep.
pub fn points_per_series(s: &Sweep) -> usize {
    if s.kind == Kind::Convergence {
        1
    } else {
        s.x.len()
    }
}

/// Every task of a sweep at `realizations` realizations per point, in [`TaskId`] order.
pub fn tasks(s: &Sweep, realizations: usize) -> Vec<TaskId> {
    let points = points_per_series(s);
    let mut t = Vec::with_capacity(s.series.len() * points * realizations);
    for series in 0..s.series.len() {
        for point in 0..points {
            for realization in 0..realizations {
                t.push(TaskId::new(series, point, realization));
            }
        }
    }
    t
}

/// A deterministic share of a run's tasks: `index` of `count` (0 ≤ index < count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// How many shards the run is split into.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`; `None` unless 0 ≤ index < count.
    pub fn new(index: usize, count: usize) -> Option<Self> {
        (index < count).then_some(Shard { index, count })
    }

    /// Whether the unit of work numbered `i` (a task's index in [`tasks`], or a chained
    /// sweep's realization) belongs to this shard.
    pub fn holds(&self, i: usize) -> bool {
        i % self.count == self.index
    }

    /// The results file name of this shard.
    pub fn file_name(&self) -> String {
        format!("results.shard-{}-of-{}.jsonl", self.index, self.count)
    }

    /// The shard of a results file name (`results.shard-i-of-n.jsonl`); `None` for an
    /// unsharded `results.jsonl` or any other name.
    pub fn of_file(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_str()?;
        let rest = name
            .strip_prefix("results.shard-")?
            .strip_suffix(".jsonl")?;
        let (i, n) = rest.split_once("-of-")?;
        Shard::new(i.parse().ok()?, n.parse().ok()?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The results file of an unsharded run.
pub const RESULTS_FILE: &str = "results.jsonl";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_file_names_round_trip_and_shards_partition_the_work() {
        for count in 1..6 {
            let shards: Vec<Shard> = (0..count).map(|i| Shard::new(i, count).unwrap()).collect();
            for s in &shards {
                assert_eq!(Shard::of_file(Path::new(&s.file_name())), Some(*s));
            }
            // Every unit of work is in exactly one shard.
            for i in 0..50 {
                assert_eq!(shards.iter().filter(|s| s.holds(i)).count(), 1);
            }
        }
        assert_eq!(Shard::new(3, 3), None);
        assert_eq!(Shard::of_file(Path::new(RESULTS_FILE)), None);
        assert_eq!(
            Shard::of_file(Path::new("results.shard-2-of-2.jsonl")),
            None
        );
        assert_eq!(
            Shard::of_file(Path::new("results.shard-x-of-2.jsonl")),
            None
        );
    }

    #[test]
    fn tasks_are_in_task_order_and_complete() {
        let s = crate::shipped::figure(6, true).unwrap();
        let t = tasks(&s, 3);
        assert_eq!(t.len(), s.series.len() * s.x.len() * 3);
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(t[0], TaskId::new(0, 0, 0));
        assert_eq!(t[1], TaskId::new(0, 0, 1));
        let c = crate::shipped::figure(3, true).unwrap();
        assert_eq!(c.kind, Kind::Convergence);
        assert!(tasks(&c, 2).iter().all(|t| t.point == 0));
    }
}
