//! What a run tells the person who started it: notes (what runs, what was skipped or
//! repaired) and progress. The library never prints on its own: the caller chooses a
//! [`Reporter`] ([`Stderr`] for a terminal program, [`Quiet`] for tests, or its own: a
//! progress bar, a notebook widget).

use std::io::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Receives a run's notes and progress; called from the worker threads.
pub trait Reporter: Sync + Send {
    /// One line for the user: what a sweep runs, a line of a results file ignored, a
    /// record counted once.
    fn note(&self, line: &str);
    /// Sweep `label` starts `total` tasks.
    fn start(&self, label: &str, total: u64) {
        let _ = (label, total);
    }
    /// One task of the current sweep finished.
    fn task_done(&self) {}
    /// The current sweep's tasks are done.
    fn finish(&self) {}
    /// Whether the run should stop (a user's interrupt): asked after every record, so
    /// what finished is kept and `resume` continues from there.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Notes and progress (a line every 10 % of the tasks) on stderr. A line that cannot be
/// written (a full or closed stderr) is dropped: reporting never fails a run.
#[derive(Default)]
pub struct Stderr {
    current: Mutex<(String, u64)>,
    done: AtomicU64,
}

impl Reporter for Stderr {
    fn note(&self, line: &str) {
        let _ = writeln!(std::io::stderr(), "{line}");
    }

    fn start(&self, label: &str, total: u64) {
        *self.current.lock().expect("reporter lock") = (label.to_string(), total);
        self.done.store(0, Ordering::SeqCst);
    }

    fn task_done(&self) {
        let d = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        let (label, total) = self.current.lock().expect("reporter lock").clone();
        let step = (total / 10).max(1);
        if d % step == 0 || d == total {
            self.note(&format!("{label}: {d}/{total} tasks"));
        }
    }
}

/// Says nothing.
pub struct Quiet;

impl Reporter for Quiet {
    fn note(&self, _: &str) {}
}
