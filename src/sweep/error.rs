//! Why a sweep cannot be run, submitted or read. The messages name directories, files and
//! tasks, never a command-line flag: the command layer says which flag gave them.

use std::path::{Path, PathBuf};

use super::file::SweepFileError;
use crate::run::RunError;

/// An error of the sweep library.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file is not a usable sweep.
    #[error(transparent)]
    File(#[from] SweepFileError),
    /// A task's command line is not one its command accepts.
    #[error("{}: task {index} ({name}): {why}", file.display())]
    Task {
        file: PathBuf,
        index: usize,
        name: String,
        why: String,
    },
    /// The directory chosen for the sweep cannot hold it.
    #[error("{}: {why}", dir.display())]
    Dir { dir: PathBuf, why: String },
    /// A directory given as a sweep directory is none (or holds a sweep of another kind).
    #[error("{}: {why}", dir.display())]
    NotASweep { dir: PathBuf, why: String },
    /// No task has this index.
    #[error("the sweep {sweep} has {count} tasks (0 to {}); there is no task {index}", count.saturating_sub(1))]
    NoTask {
        sweep: String,
        index: usize,
        count: usize,
    },
    /// A value for the Slurm script is not usable.
    #[error("{0}")]
    Value(String),
    /// The sweep file given cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Unreadable { path: PathBuf, message: String },
    /// A file of the sweep cannot be read or written.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    /// Slurm is not there, refused or failed.
    #[error("{0}")]
    Slurm(String),
    /// A task's run directory cannot be used.
    #[error(transparent)]
    Run(#[from] RunError),
}

impl SweepError {
    /// Whether the error is the user's input (exit code 2), not a failure of the machine.
    pub fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Io { .. } | SweepError::Slurm(_) => false,
            SweepError::Run(e) => e.is_bad_input(),
            _ => true,
        }
    }

    /// A file error from an I/O error.
    pub(crate) fn io(path: &Path, what: &str, e: impl std::fmt::Display) -> SweepError {
        SweepError::Io {
            path: path.to_path_buf(),
            message: format!("cannot {what}: {e}"),
        }
    }
}
