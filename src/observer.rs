//! What the executors of both solvers ([`crate::cmaes::Executor`] and
//! [`crate::moo::MoExecutor`]) tell the world after every generation, in one shape: each solver
//! has its report ([`crate::cmaes::Report`], [`crate::moo::MoReport`]), which every
//! [`Observer`] of it receives in the order the observers were added; a closure is an observer
//! through [`FnObserver`]; and one observer, [`CheckpointWriter`], writes the complete state a
//! report carries ([`StateReport`]), read back with [`load_checkpoint`]. An observer's error
//! ends the run with that error.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

/// What an observer may fail with.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Called after every generation with the executor's report `R`.
pub trait Observer<R> {
    /// Look at the report of the generation that just finished.
    fn observe(&mut self, report: &R) -> Result<(), ObserverError>;
}

/// A closure as an observer.
pub struct FnObserver<F>(pub F);

impl<R, F> Observer<R> for FnObserver<F>
where
    F: FnMut(&R) -> Result<(), ObserverError>,
{
    fn observe(&mut self, report: &R) -> Result<(), ObserverError> {
        (self.0)(report)
    }
}

/// A generation's report that carries the solver's complete state: serialised, the state
/// continues the run exactly as if it had not stopped.
pub trait StateReport {
    /// The state.
    type State: Serialize;
    /// The generation just finished (1-based, over the whole run).
    fn generation(&self) -> u64;
    /// The complete state after it.
    fn state(&self) -> &Self::State;
    /// Whether the run ends with this generation.
    fn is_last(&self) -> bool;
}

/// An observer that writes the state as JSON after every `every`-th generation (and after the
/// last), atomically (temporary file + rename).
#[derive(Debug, Clone)]
pub struct CheckpointWriter {
    path: PathBuf,
    every: u64,
}

impl CheckpointWriter {
    /// Write to `path` after every generation.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        CheckpointWriter {
            path: path.into(),
            every: 1,
        }
    }

    /// Write only every `k`-th generation (k ≥ 1) and when the run ends.
    pub fn every(mut self, k: u64) -> Self {
        self.every = k.max(1);
        self
    }
}

impl<R: StateReport> Observer<R> for CheckpointWriter {
    fn observe(&mut self, report: &R) -> Result<(), ObserverError> {
        if report.generation() % self.every == 0 || report.is_last() {
            let json = serde_json::to_vec(report.state())?;
            crate::fsutil::write_atomic(&self.path, &json)
                .map_err(|e| format!("{}: {e}", self.path.display()))?;
        }
        Ok(())
    }
}

/// Read a state written by [`CheckpointWriter`]; the error says what is wrong with the file.
pub fn load_checkpoint<T: DeserializeOwned>(path: &Path) -> Result<T, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    serde_json::from_slice(&bytes).map_err(|e| e.to_string())
}
