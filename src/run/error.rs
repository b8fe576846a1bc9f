//! Why a run directory cannot be used. The messages name the directory and the file, never a
//! command-line flag: the command layer says which flag gave the directory.

use std::path::{Path, PathBuf};

/// A run directory that cannot be claimed, locked, resumed or written.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Another process holds the run's lock.
    #[error("{}: another fivebar process is working on this run", dir.display())]
    Busy { dir: PathBuf },
    /// The directory already holds a run (a new run never overwrites one).
    #[error("{}: already holds a run", dir.display())]
    Taken { dir: PathBuf },
    /// The directory cannot be created or written.
    #[error("{}: cannot write there: {source}", dir.display())]
    NotWritable {
        dir: PathBuf,
        source: std::io::Error,
    },
    /// The directory does not exist.
    #[error("{}: no such directory", dir.display())]
    NoSuchDir { dir: PathBuf },
    /// The directory holds no run of this kind, or its files cannot be read.
    #[error("{}: {why}", dir.display())]
    NotResumable { dir: PathBuf, why: String },
    /// The directory holds no run that can be read (for a report), and why.
    #[error("{}: {why}", dir.display())]
    Unreadable { dir: PathBuf, why: String },
    /// A file of the run cannot be read, written or parsed.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
}

impl RunError {
    /// Whether the error is the user's (a directory they named), not a failure of the machine.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, RunError::File { .. })
    }

    /// The one line of a bad-input error, its directory named as the caller's front end names
    /// the argument that gave it: `named("out", dir)` for a new run's directory,
    /// `named("resume", dir)` for a run to continue (`--out DIR` on the command line, `out=DIR`
    /// in Python). `None` for a failing file, which is not the user's.
    pub fn line_naming(&self, named: &dyn Fn(&str, &Path) -> String) -> Option<String> {
        Some(match self {
            RunError::Taken { dir } => format!(
                "{}: already holds a run (use {} or another directory)",
                named("out", dir),
                named("resume", dir)
            ),
            RunError::NotWritable { dir, source } => {
                format!("{}: cannot write there: {source}", named("out", dir))
            }
            RunError::NoSuchDir { dir } => format!("{}: no such directory", named("resume", dir)),
            RunError::NotResumable { dir, why } => format!("{}: {why}", named("resume", dir)),
            RunError::Busy { .. } | RunError::Unreadable { .. } => self.to_string(),
            RunError::File { .. } => return None,
        })
    }

    /// A file error from an I/O error.
    pub(crate) fn io(path: impl Into<PathBuf>, what: &str, e: std::io::Error) -> RunError {
        RunError::File {
            path: path.into(),
            message: format!("cannot {what}: {e}"),
        }
    }
}

/// Why a search failed once it ran (bad input is refused before it starts).
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The run directory or one of its files.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The evaluation threads.
    #[error(transparent)]
    Pool(#[from] crate::parallel::PoolError),
    /// The solver refused its configuration or state.
    #[error("the solver failed: {0}")]
    Solver(Box<dyn std::error::Error + Send + Sync>),
    /// An output of the run.
    #[error(transparent)]
    Output(#[from] crate::error::OutputError),
}

/// Why [`launch`](super::launch) failed: each step's own error. A run directory's error names
/// the front end's argument (`--out DIR`, `out=DIR`), so the front end words it
/// ([`LaunchError::worded`]).
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// Claiming the run directory, or taking over the run to resume.
    #[error(transparent)]
    Claim(RunError),
    /// The run's Stage-1 table ([`crate::actuators::ActuatorTable::cached`], already worded).
    #[error("{0:#}")]
    Table(anyhow::Error),
    /// The search itself.
    #[error(transparent)]
    Search(SearchError),
}

impl LaunchError {
    /// The error a front end reports: a run directory's as `run_error` words it, the others
    /// as they are (their causes kept, for the exit code).
    pub fn worded(self, run_error: impl FnOnce(RunError) -> anyhow::Error) -> anyhow::Error {
        match self {
            LaunchError::Claim(e) => run_error(e),
            LaunchError::Table(e) => e,
            LaunchError::Search(e) => anyhow::Error::new(e),
        }
    }
}
