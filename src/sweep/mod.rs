//! Sweeps (`fivebar sweep`): studies of many runs of one command, on this machine or as a
//! Slurm job array. A sweep file ([`file`](mod@file)) gives the command, its fixed flags and the axes;
//! each task (one combination of axis values) runs the command as a subprocess of the same
//! binary in its own run directory, so that the command's lock, checkpoint and resume do the
//! work ([`task`]). The tasks run on a local pool ([`local`]) or as a Slurm array ([`slurm`]);
//! [`status`] reads each task's state back, and [`report`] aggregates the results by
//! configuration.
//!
//! A sweep directory holds:
//! * `sweep.toml`: a copy of the sweep file, `sweep.json`: the manifest (the tasks, with their
//!   names and flags); a directory with a manifest is a sweep directory;
//! * one run directory per task, named after its axis values, which also holds the task's
//!   `task.log` (the command's output, every attempt), `task.json` (the last attempt: command,
//!   host, process, exit status, reason) and `.sweep.lock` (held while a sweep process works on
//!   the task);
//! * with Slurm: `sweep.sbatch` (the job-array script), `slurm.json` (the submitted job ids),
//!   `slurm/` (the array tasks' output).

pub mod error;
pub mod exec;
pub mod file;
pub mod launcher;
pub mod local;
pub mod report;
pub mod slurm;
pub mod status;
pub mod task;

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use error::SweepError;
pub use file::{Sweep, SweepCommand, SweepFileError, Task};
pub use launcher::Launcher;

use crate::fsutil::write_atomic;

/// Names of the files of a sweep directory and of its task directories.
pub mod files {
    /// The manifest (its presence makes a sweep directory).
    pub(crate) const MANIFEST: &str = "sweep.json";
    /// The copy of the sweep file.
    pub(crate) const SWEEP_FILE: &str = "sweep.toml";
    /// The Slurm job-array script.
    pub(crate) const SCRIPT: &str = "sweep.sbatch";
    /// The submitted Slurm jobs.
    pub(crate) const SLURM_JOBS: &str = "slurm.json";
    /// The Slurm array tasks' output (`%A_%a.out`).
    pub(crate) const SLURM_LOGS: &str = "slurm";
    /// In a task directory: the command's output over every attempt.
    pub(crate) const TASK_LOG: &str = "task.log";
    /// In a task directory: the record of the last attempt.
    pub(crate) const TASK_RECORD: &str = "task.json";
    /// In a task directory: held by the sweep process working on the task.
    pub(crate) const TASK_LOCK: &str = ".sweep.lock";
}

/// The sweep's manifest (`sweep.json`): what the sweep file resolved to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Program version that wrote it.
    pub version: String,
    /// The sweep's name.
    pub name: String,
    /// The command of every task.
    pub command: SweepCommand,
    /// The fixed flags as arguments (every task has them, first).
    pub fixed: Vec<String>,
    /// The axes' flags, in order.
    pub axes: Vec<String>,
    /// The tasks.
    pub tasks: Vec<Task>,
}

impl Manifest {
    /// The manifest of a sweep.
    pub(crate) fn of(sweep: &Sweep) -> Manifest {
        Manifest {
            version: env!("CARGO_PKG_VERSION").to_string(),
            name: sweep.name.clone(),
            command: sweep.command,
            fixed: sweep.fixed_args(),
            axes: sweep.axes.iter().map(|a| a.flag.clone()).collect(),
            tasks: sweep.tasks().to_vec(),
        }
    }

    /// Whether two manifests describe the same tasks (the program version may differ).
    fn same_tasks(&self, other: &Manifest) -> bool {
        self.name == other.name
            && self.command == other.command
            && self.fixed == other.fixed
            && self.axes == other.axes
            && self.tasks == other.tasks
    }

    /// The task with index `index`.
    pub(crate) fn task(&self, index: usize) -> Result<&Task, SweepError> {
        self.tasks.get(index).ok_or_else(|| SweepError::NoTask {
            sweep: self.name.clone(),
            index,
            count: self.tasks.len(),
        })
    }
}

/// The default sweep directory: `results/sweeps/<name>` under the working directory.
pub(crate) fn default_dir(name: &str) -> PathBuf {
    Path::new("results/sweeps").join(name)
}

/// Whether `dir` is a sweep directory (it holds a manifest).
pub(crate) fn is_sweep_dir(dir: &Path) -> bool {
    dir.join(files::MANIFEST).is_file()
}

/// Read the manifest of a sweep directory ([`SweepError::NotASweep`] if there is none or it is
/// not valid).
pub(crate) fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let path = dir.join(files::MANIFEST);
    let text = fs::read_to_string(&path).map_err(|_| SweepError::NotASweep {
        dir: dir.to_path_buf(),
        why: format!("not a sweep directory (no {})", files::MANIFEST),
    })?;
    serde_json::from_str(&text).map_err(|e| SweepError::NotASweep {
        dir: dir.to_path_buf(),
        why: format!("{}: not a valid manifest: {e}", files::MANIFEST),
    })
}

/// Make `dir` the sweep directory of `sweep`: create it and write the copy of the sweep file
/// (`text`) and the manifest, or, if it already is one, check that it is this sweep's (same
/// name, command and tasks). A directory that holds other files and no manifest is refused, as
/// is another sweep's. Returns the manifest.
pub(crate) fn prepare(dir: &Path, sweep: &Sweep, text: &str) -> Result<Manifest, SweepError> {
    let manifest = Manifest::of(sweep);
    let refuse = |why: String| SweepError::Dir {
        dir: dir.to_path_buf(),
        why,
    };
    if is_sweep_dir(dir) {
        let have = read_manifest(dir)?;
        if !have.same_tasks(&manifest) {
            return Err(refuse(format!(
                "holds another sweep ({} with {} tasks; see {}): the tasks of this sweep file \
                 differ; use another directory",
                have.name,
                have.tasks.len(),
                dir.join(files::SWEEP_FILE).display()
            )));
        }
        return Ok(have);
    }
    if dir.is_file() {
        return Err(refuse("is a file".into()));
    }
    if dir.is_dir() {
        let mut entries = fs::read_dir(dir).map_err(|e| refuse(format!("cannot read: {e}")))?;
        if entries.next().is_some() {
            return Err(refuse(format!(
                "is not empty and holds no sweep (no {})",
                files::MANIFEST
            )));
        }
    }
    crate::fsutil::ensure_writable_dir(dir)
        .map_err(|e| refuse(format!("cannot write there: {e}")))?;
    let copy = dir.join(files::SWEEP_FILE);
    write_atomic(&copy, text.as_bytes()).map_err(|e| SweepError::io(&copy, "write", e))?;
    let path = dir.join(files::MANIFEST);
    let json = serde_json::to_string_pretty(&manifest)
        .map_err(|e| SweepError::io(&path, "serialise the manifest", e))?;
    write_atomic(&path, format!("{json}\n").as_bytes())
        .map_err(|e| SweepError::io(&path, "write", e))?;
    Ok(manifest)
}

/// `n word` or `n words`: `1 task`, `4 tasks`.
pub(crate) fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// Seconds since the Unix epoch, now.
pub(crate) fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// A Unix time as `YYYY-MM-DDTHH:MM:SSZ` (UTC).
pub(crate) fn utc(unix_s: f64) -> String {
    let s = unix_s.max(0.0) as i64;
    let (days, rem) = (s.div_euclid(86_400), s.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant, "chrono-compatible low-level date
    // algorithms", days_from_civil inverted).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// This machine's host name (from the kernel), or `?`.
pub(crate) fn hostname() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "?".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0.0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400.0), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_700_000_000.5), "2023-11-14T22:13:20Z");
    }

    fn sweep(axes: &str) -> Sweep {
        Sweep::parse(
            &format!("name = \"s\"\ncommand = \"optimize\"\n[axes]\n{axes}\n"),
            "s.toml",
        )
        .unwrap()
    }

    #[test]
    fn a_sweep_directory_is_prepared_once_and_refuses_another_sweep() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("s");
        let a = sweep("seed = [1, 2]");
        let m = prepare(&dir, &a, "text a").unwrap();
        assert_eq!(m.tasks.len(), 2);
        assert!(is_sweep_dir(&dir));
        assert_eq!(read_manifest(&dir).unwrap(), m);
        // The same tasks again: accepted, the first copy kept.
        prepare(&dir, &a, "text a, with a comment").unwrap();
        assert_eq!(
            fs::read_to_string(dir.join(files::SWEEP_FILE)).unwrap(),
            "text a"
        );
        let e = prepare(&dir, &sweep("seed = [1, 2, 3]"), "b").unwrap_err();
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("holds another sweep"), "{e}");
        let busy = tmp.path().join("busy");
        fs::create_dir(&busy).unwrap();
        fs::write(busy.join("x"), "").unwrap();
        let e = prepare(&busy, &a, "a").unwrap_err();
        assert!(
            e.to_string().contains("is not empty and holds no sweep"),
            "{e}"
        );
        assert!(m.task(2).is_err() && m.task(1).is_ok());
    }
}
