//! Files that never end half-written: every output goes to a temporary name in its own
//! directory and is renamed into place, so a failed write (a full disk, a file-size
//! limit) leaves the old file or none, never a truncated one at the final name. Errors
//! name the file.
//!
//! [`Staged`] commits several files together: all are written first, then all renamed,
//! so a command whose third output fails leaves none of its outputs behind.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("bdris-files-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let mut staged = bdris_study::files::Staged::new();
//! staged.add(&dir.join("a.txt"), b"one").unwrap();
//! staged.add(&dir.join("b.txt"), b"two").unwrap();
//! assert!(!dir.join("a.txt").exists()); // nothing at a final name before the commit
//! staged.commit().unwrap();
//! assert_eq!(std::fs::read(dir.join("b.txt")).unwrap(), b"two");
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

use std::path::{Path, PathBuf};

/// The temporary name `path` is written under: in the same directory (so the rename is
/// atomic), hidden, unique to this process and ending in `path`'s own name (so a writer
/// that picks the format by extension, as plotters' bitmap backend does, sees it).
pub fn temporary(path: &Path) -> Result<PathBuf, String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let mut tmp = std::ffi::OsString::from(format!(".tmp{}.", std::process::id()));
    tmp.push(name);
    Ok(path.with_file_name(tmp))
}

/// Writes `contents` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), String> {
    write_with(path, |tmp| {
        std::fs::write(tmp, contents).map_err(|e| format!("{}: {e}", path.display()))
    })
}

/// Lets `write` create the file at a temporary path, then renames it to `path`; if
/// `write` or the rename fails, the temporary file is removed and `path` is untouched.
/// `write`'s errors are returned as they are (they should name `path`).
pub fn write_with(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), String> {
    let tmp = temporary(path)?;
    let result = write(&tmp)
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display())));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Files written under temporary names and renamed into place together by
/// [`Staged::commit`]. Dropped without a commit (an error on the way), it removes what it
/// wrote, and the final names keep their old files.
#[derive(Debug, Default)]
pub struct Staged {
    /// (temporary, final) pairs in the order added.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    /// Nothing staged.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `contents` under `path`'s temporary name. On failure every file staged so
    /// far is removed too, and the error names `path`.
    pub fn add(&mut self, path: &Path, contents: &[u8]) -> Result<(), String> {
        let tmp = temporary(path)?;
        if let Err(e) = std::fs::write(&tmp, contents) {
            let _ = std::fs::remove_file(&tmp);
            self.discard();
            return Err(format!("{}: {e}", path.display()));
        }
        self.files.push((tmp, path.to_path_buf()));
        Ok(())
    }

    /// Renames every staged file to its final name, in the order added. A rename that
    /// fails (rare: the directory's permissions changed) stops there, removes the files
    /// not yet renamed and names its file.
    pub fn commit(mut self) -> Result<(), String> {
        let files = std::mem::take(&mut self.files);
        for (k, (tmp, path)) in files.iter().enumerate() {
            if let Err(e) = std::fs::rename(tmp, path) {
                for (rest, _) in &files[k..] {
                    let _ = std::fs::remove_file(rest);
                }
                return Err(format!("{}: {e}", path.display()));
            }
        }
        Ok(())
    }

    fn discard(&mut self) {
        for (tmp, _) in self.files.drain(..) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        self.discard();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh scratch directory, removed when dropped (also when the test fails).
    struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn dir(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("bdris-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let d = dir("fail");
        let p = d.join("out.json");
        std::fs::write(&p, "old").unwrap();
        let e = write_with(&p, |tmp| {
            std::fs::write(tmp, "half").unwrap();
            Err(format!("{}: disk full", p.display()))
        })
        .unwrap_err();
        assert!(e.contains("out.json"), "{e}");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(names(&d), ["out.json"]);
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(names(&d), ["out.json"]);
    }

    #[test]
    fn the_temporary_name_keeps_the_extension() {
        let t = temporary(Path::new("/x/fig6.png")).unwrap();
        assert_eq!(t.extension().unwrap(), "png");
        assert_eq!(t.parent().unwrap(), Path::new("/x"));
        assert!(temporary(Path::new("/")).is_err());
    }

    #[test]
    fn staged_files_appear_together_or_not_at_all() {
        let d = dir("staged");
        std::fs::write(d.join("a"), "old a").unwrap();
        {
            let mut s = Staged::new();
            s.add(&d.join("a"), b"new a").unwrap();
            // A file in a directory that does not exist cannot be written.
            let e = s.add(&d.join("missing/b"), b"b").unwrap_err();
            assert!(e.contains("missing/b"), "{e}");
        }
        assert_eq!(names(&d), ["a"]);
        assert_eq!(std::fs::read_to_string(d.join("a")).unwrap(), "old a");
        // Dropped without a commit: nothing renamed, nothing left.
        {
            let mut s = Staged::new();
            s.add(&d.join("a"), b"new a").unwrap();
            s.add(&d.join("b"), b"b").unwrap();
        }
        assert_eq!(names(&d), ["a"]);
        let mut s = Staged::new();
        s.add(&d.join("a"), b"new a").unwrap();
        s.add(&d.join("b"), b"b").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&d), ["a", "b"]);
        assert_eq!(std::fs::read_to_string(d.join("a")).unwrap(), "new a");
    }
}
