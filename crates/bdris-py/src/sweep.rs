//! `bdris.run_sweep`: a sweep file (or a paper figure) run by bdris-study's runner, as
//! `bdris sweep` / `bdris figures` run it, with progress and Ctrl-C from Python.

use crate::convert::value_error;
use bdris_study::report::{Reporter, Stderr};
use bdris_study::{RunOptions, StudyError, sweep_file};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// What the runner tells Python: counts the main thread reads for `progress`, notes on
/// stderr if `verbose`, and the interrupt flag the main thread sets on Ctrl-C.
struct PyReport {
    verbose: bool,
    plain: Stderr,
    done: AtomicU64,
    total: AtomicU64,
    cancel: AtomicBool,
}

impl Reporter for PyReport {
    fn note(&self, line: &str) {
        if self.verbose {
            self.plain.note(line);
        }
    }

    fn start(&self, label: &str, total: u64) {
        self.done.store(0, Ordering::SeqCst);
        self.total.store(total, Ordering::SeqCst);
        if self.verbose {
            self.plain.start(label, total);
        }
    }

    fn task_done(&self) {
        self.done.fetch_add(1, Ordering::SeqCst);
        if self.verbose {
            self.plain.task_done();
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

fn study_error(e: StudyError) -> PyErr {
    value_error(e)
}

/// run_sweep(sweep, out="results", realizations=None, quick=False, threads=None,
/// resume=False, seed=1, effort="default", stage1="socp", progress=None, verbose=True)
///
/// Runs a sweep as `bdris sweep FILE` does: `sweep` is a sweep file's path (TOML, the
/// format of docs/figures.md) or a paper figure's number (3–19, as `bdris figures
/// --fig N`). Results go to `out/NAME/` (records, `sweep.json`, the CSV and its plots);
/// the same options give the same records as the binary. `realizations` defaults to 100
/// (2 with `quick`). `progress(done, total)` is called from this thread as tasks finish
/// (tqdm: `progress=lambda d, t: bar.update(d - bar.n)`). Ctrl-C stops the run after the
/// records in progress and raises KeyboardInterrupt; finished records are kept and
/// `resume=True` continues them.
///
/// Returns {"dir": str, "csv": str, "rows": [dict]}, a
/// row per curve point: series, label, scheme, x, impedances (the surface's tunable
/// impedances at that point, 0 without a RIS), mean, stderr (Mbit/s, or outage
/// fractions for outage sweeps), feasible_fraction, count, mean_ao_iterations,
/// mean_solve_time_s.
#[pyfunction]
#[pyo3(signature = (sweep, out = PathBuf::from("results"), realizations = None, quick = false, threads = None, resume = false, seed = 1, effort = "default", stage1 = "socp", progress = None, verbose = true))]
#[allow(clippy::too_many_arguments)]
pub fn run_sweep<'py>(
    py: Python<'py>,
    sweep: &Bound<'py, PyAny>,
    out: PathBuf,
    realizations: Option<usize>,
    quick: bool,
    threads: Option<usize>,
    resume: bool,
    seed: u64,
    effort: &str,
    stage1: &str,
    progress: Option<Bound<'py, PyAny>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let s = if let Ok(fig) = sweep.extract::<u32>() {
        bdris_study::shipped::figure(fig, false).map_err(study_error)?
    } else {
        let path: PathBuf = sweep.extract().map_err(|_| {
            value_error("sweep: expected a sweep file's path or a figure number (3–19)")
        })?;
        sweep_file::load(&path).map_err(study_error)?
    };
    let s = if quick {
        bdris_study::sweep::quick(s)
    } else {
        s
    };
    let report = Arc::new(PyReport {
        verbose,
        plain: Stderr::default(),
        done: AtomicU64::new(0),
        total: AtomicU64::new(0),
        cancel: AtomicBool::new(false),
    });
    let opts = RunOptions {
        realizations: realizations.unwrap_or(if quick { 2 } else { 100 }),
        quick,
        out: out.clone(),
        threads,
        resume,
        shard: None,
        seed,
        effort: effort
            .parse()
            .map_err(|e: bdris_system::SystemError| value_error(e))?,
        stage1: stage1
            .parse()
            .map_err(|e: bdris_system::SystemError| value_error(e))?,
        reporter: report.clone(),
        stop_after: None,
    };
    let (outcome, interrupt) = crate::wait::run_interruptible(
        py,
        progress.as_ref(),
        || {
            (
                report.done.load(Ordering::SeqCst),
                report.total.load(Ordering::SeqCst),
            )
        },
        &report.cancel,
        || bdris_study::run(std::slice::from_ref(&s), &opts),
    );
    if let Some(e) = interrupt {
        return Err(e);
    }
    outcome.map_err(study_error)?;
    let dir = out.join(s.dir_name());
    let csv = dir.join(format!("{}.csv", s.dir_name()));
    let rows = PyList::empty(py);
    for r in bdris_study::figure_csv::read(&csv).map_err(study_error)? {
        let d = PyDict::new(py);
        let p = &r.point;
        d.set_item("series", p.series)?;
        d.set_item("label", &r.label)?;
        d.set_item("scheme", &r.scheme)?;
        d.set_item("x", p.x)?;
        d.set_item("impedances", p.impedances)?;
        d.set_item("mean", p.mean)?;
        d.set_item("stderr", p.stderr)?;
        d.set_item("feasible_fraction", p.feasible)?;
        d.set_item("count", p.count)?;
        d.set_item("mean_ao_iterations", p.ao_iterations)?;
        d.set_item("mean_solve_time_s", p.time_s)?;
        rows.append(d)?;
    }
    let res = PyDict::new(py);
    res.set_item("dir", dir.display().to_string())?;
    res.set_item("csv", csv.display().to_string())?;
    res.set_item("rows", rows)?;
    Ok(res)
}
