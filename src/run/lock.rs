//! The lock that keeps a second process out of a run directory: an exclusive advisory lock
//! (`flock`) on `.lock`, held while a process works on the run. The operating system releases
//! it when the process ends, however it ends, so a killed run never leaves a stale lock.

use std::fs::{self, OpenOptions};
use std::path::Path;

use super::error::RunError;
use super::files;

/// The lock on a run directory (released when dropped or when the process ends).
#[derive(Debug)]
pub struct RunLock {
    _file: fs::File,
}

/// Lock the run directory `dir` (which must exist); another process holding the lock is
/// [`RunError::Busy`], as two processes on one run would interleave their logs. `written`
/// names the run's files whose stale temporaries are removed once the lock is held.
pub(crate) fn lock(dir: &Path, written: &[&str]) -> Result<RunLock, RunError> {
    try_lock(dir, written)?.ok_or_else(|| RunError::Busy {
        dir: dir.to_path_buf(),
    })
}

/// As [`lock`], with `None` when another process holds the lock.
pub(crate) fn try_lock(dir: &Path, written: &[&str]) -> Result<Option<RunLock>, RunError> {
    use fs4::fs_std::FileExt;
    let path = dir.join(files::LOCK);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| RunError::io(&path, "create", e))?;
    let locked = FileExt::try_lock_exclusive(&file).map_err(|e| RunError::io(&path, "lock", e))?;
    if !locked {
        return Ok(None);
    }
    remove_stale_temporaries(dir, written);
    Ok(Some(RunLock { _file: file }))
}

/// Remove the `.<name>.tmp-<pid>` temporaries of the files `written` (the run layer's and the
/// search's) that a process which no longer runs left behind (it was killed between writing
/// and renaming). Other files, and temporaries of live processes, are left alone: an output
/// directory may be shared.
fn remove_stale_temporaries(dir: &Path, written: &[&str]) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let stale = files::RUN_FILES.iter().chain(written).any(|f| {
            name.strip_prefix(&format!(".{f}.tmp-"))
                .and_then(|pid| pid.parse::<u32>().ok())
                .is_some_and(|pid| !process_alive(pid))
        });
        if stale {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Whether a process with this id runs (Linux: `/proc/<pid>` exists).
fn process_alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}
