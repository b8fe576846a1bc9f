//! Claiming the directory of a new run: a directory the user named, or the first free
//! `results/<name>`, `results/<name>-2`, … — locked, and never one that already holds a run.

use std::path::{Path, PathBuf};

use super::error::RunError;
use super::lock::{lock, try_lock, RunLock};

/// How a search tells whether a directory already holds one of its results.
pub trait Taken {
    /// Whether `dir` holds a result that a new run must not overwrite.
    fn taken(&self, dir: &Path) -> bool;
}

impl<F: Fn(&Path) -> bool> Taken for F {
    fn taken(&self, dir: &Path) -> bool {
        self(dir)
    }
}

/// Create `dir` if needed and check that it is a writable directory.
pub(crate) fn ensure_writable(dir: &Path) -> Result<(), RunError> {
    crate::fsutil::ensure_writable_dir(dir).map_err(|source| RunError::NotWritable {
        dir: dir.to_path_buf(),
        source,
    })
}

/// The directory of a new run, locked: `out` if given (refused if it holds a result, checked
/// again under the lock, since another process may start one there), else the first free
/// `results/<default_name>`, `-2`, … (a directory that holds a result, or that another process
/// holds, is passed over, so two runs started together get different directories). `written`
/// names the search's files (for the lock's clean-up of stale temporaries).
pub fn claim(
    out: Option<&Path>,
    default_name: &str,
    taken: &dyn Taken,
    written: &[&str],
) -> Result<(PathBuf, RunLock), RunError> {
    if let Some(d) = out {
        let refuse = || RunError::Taken {
            dir: d.to_path_buf(),
        };
        if taken.taken(d) {
            return Err(refuse());
        }
        ensure_writable(d)?;
        let held = lock(d, written)?;
        if taken.taken(d) {
            return Err(refuse());
        }
        return Ok((d.to_path_buf(), held));
    }
    let base = format!("results/{default_name}");
    for k in 1.. {
        let dir = match k {
            1 => PathBuf::from(&base),
            _ => PathBuf::from(format!("{base}-{k}")),
        };
        if taken.taken(&dir) {
            continue;
        }
        ensure_writable(&dir)?;
        if let Some(held) = try_lock(&dir, written)? {
            if !taken.taken(&dir) {
                return Ok((dir, held));
            }
        }
    }
    unreachable!("the directory numbers are unbounded")
}
