//! What a sweep run tells the user on stderr: notes, and progress as a bar with ETA on a
//! terminal or plain lines (every 10 %) otherwise.

use bdris_study::report::{Reporter, Stderr};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;

/// The reporter of `figures`, `sweep` and `merge`.
pub struct Terminal {
    /// The bar of the current sweep, on a terminal.
    bar: Mutex<Option<ProgressBar>>,
    /// Plain lines otherwise.
    plain: Stderr,
    terminal: bool,
}

impl Terminal {
    pub fn new() -> Self {
        Terminal {
            bar: Mutex::new(None),
            plain: Stderr::default(),
            terminal: std::io::stderr().is_terminal(),
        }
    }
}

impl Reporter for Terminal {
    fn note(&self, line: &str) {
        match &*self.bar.lock().expect("bar lock") {
            // Above the bar, which redraws below it.
            Some(b) => b.suspend(|| self.plain.note(line)),
            None => self.plain.note(line),
        }
    }

    fn start(&self, label: &str, total: u64) {
        if !self.terminal {
            return self.plain.start(label, total);
        }
        let b = ProgressBar::new(total);
        b.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} ({eta} left)")
                .expect("valid template")
                .progress_chars("=> "),
        );
        b.set_prefix(label.to_string());
        *self.bar.lock().expect("bar lock") = Some(b);
    }

    fn task_done(&self) {
        match &*self.bar.lock().expect("bar lock") {
            Some(b) => b.inc(1),
            None => self.plain.task_done(),
        }
    }

    fn finish(&self) {
        if let Some(b) = self.bar.lock().expect("bar lock").take() {
            b.finish();
        }
    }
}
