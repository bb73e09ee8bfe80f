//! Long work off the interpreter's thread: the work runs on a thread of its own (the GIL
//! released), while this thread wakes every 50 ms to honour Ctrl-C and to call a
//! progress callback, so a notebook can interrupt a batch and draw a progress bar.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Runs `job` on its own thread; `counts()` gives (done, total) for `progress(done,
/// total)`, called on this thread when they change. Ctrl-C, or an exception raised by
/// `progress`, sets `cancel` (the job stops at its next check) and is returned beside
/// the job's result once the job has ended.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    counts: impl Fn() -> (u64, u64),
    cancel: &AtomicBool,
    job: impl FnOnce() -> T + Send,
) -> (T, Option<PyErr>) {
    std::thread::scope(|scope| {
        let handle = scope.spawn(job);
        let mut shown = None;
        let mut interrupt: Option<PyErr> = None;
        loop {
            let finished = py.detach(|| {
                std::thread::sleep(Duration::from_millis(50));
                handle.is_finished()
            });
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::SeqCst);
                    interrupt = Some(e);
                }
            }
            let now = counts();
            if let (Some(cb), None) = (progress, &interrupt) {
                if shown != Some(now) {
                    shown = Some(now);
                    if let Err(e) = cb.call1(now) {
                        cancel.store(true, Ordering::SeqCst);
                        interrupt = Some(e);
                    }
                }
            }
            if finished {
                break;
            }
        }
        let out = handle.join().expect("the worker thread does not panic");
        (out, interrupt)
    })
}
