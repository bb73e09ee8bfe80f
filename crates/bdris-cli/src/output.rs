//! Writing what a command produces: stdout that tolerates a closed pipe, and files that
//! never end half-written.

use crate::error::CliError;
use std::io::Write;
use std::path::Path;

/// Writes `text` to stdout. A closed pipe (`bdris solve --json | head -1`) is not an
/// error: the reader has what it wanted. Any other write error names stdout.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Failed(format!("stdout: {e}"))),
    }
}

/// Writes `contents` to `path` through a temporary file in the same directory and a
/// rename, so a failed write (full disk, a file-size limit) leaves the old file or none,
/// never a truncated one. Errors name the path.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    bdris_study::files::write_atomic(path, contents).map_err(CliError::Failed)
}

/// Lets writes beyond a file-size limit (`ulimit -f`) fail with an error the command
/// reports and cleans up after, instead of the signal that kills the process by default
/// and leaves a temporary file behind.
pub fn fail_oversized_writes() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to "ignore" at start-up, before any other
    // thread exists, installs no handler code and races with nothing.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// True if the two paths name the same file (resolved through the directories that
/// exist, so one not yet written counts too), or are equal as written.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (resolved(a), resolved(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The absolute path `p` names: canonical if it exists, else its directory's canonical
/// path joined with its name (so `a.npz` and `./a.npz` are one file before either is
/// written).
fn resolved(p: &Path) -> Option<std::path::PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Some(dir.canonicalize().ok()?.join(p.file_name()?))
}

/// `eprintln!` that cannot panic: a message that cannot be written (a full or closed
/// stderr) is dropped, and the command ends with its own exit code.
macro_rules! note {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}
pub(crate) use note;
