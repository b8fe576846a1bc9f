//! What the executor tells the world after every generation: the report ([`Report`]), the
//! observers that receive it ([`Observer`]), and the one that checkpoints the state
//! ([`CheckpointWriter`], read back with [`load_checkpoint`]).

use std::path::{Path, PathBuf};

use nalgebra::DVector;

use super::state::ExecutorState;
use crate::cmaes::problem::{CmaesError, ObserverError};
use crate::cmaes::solver::{Best, Termination};

/// What the observers see after every generation.
#[derive(Debug)]
pub struct Report<'a, I> {
    /// Index of the CMA-ES instance (0 = first run, k = k-th restart).
    pub run: u32,
    /// Its population size.
    pub popsize: usize,
    /// Total generations so far, this one included.
    pub generation: u64,
    /// Generations of this instance, this one included.
    pub run_generation: u64,
    /// Total evaluations so far, this generation included.
    pub evaluations: u64,
    /// The evaluated points of this generation, in population order.
    pub xs: &'a [DVector<f64>],
    /// Their costs.
    pub costs: &'a [f64],
    /// Their side information.
    pub infos: &'a [I],
    /// σ of the instance after this generation's update.
    pub sigma: f64,
    /// Best point so far over all instances.
    pub best: Option<&'a Best>,
    /// Set when the instance stopped at this generation (a restart follows unless `finished`).
    pub run_termination: Option<Termination>,
    /// Set when the whole optimisation ended at this generation.
    pub finished: Option<Termination>,
    /// The full state after this generation (restart already prepared): checkpoint this.
    pub state: &'a ExecutorState,
}

/// Called after every generation. An error aborts the run with [`CmaesError::Observer`].
pub trait Observer<I> {
    /// Look at the report of the generation that just finished.
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError>;
}

/// A closure as an observer.
pub(super) struct FnObserver<F>(pub(super) F);

impl<I, F> Observer<I> for FnObserver<F>
where
    F: FnMut(&Report<'_, I>) -> Result<(), ObserverError>,
{
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError> {
        (self.0)(report)
    }
}

/// An observer that writes the state as JSON after every `every`-th generation (and at the
/// end), atomically (temporary file + rename).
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

    /// Write only every `k`-th generation (k ≥ 1) and when the optimisation ends.
    pub fn every(mut self, k: u64) -> Self {
        self.every = k.max(1);
        self
    }
}

impl<I> Observer<I> for CheckpointWriter {
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError> {
        if report.generation % self.every == 0 || report.finished.is_some() {
            let json = serde_json::to_vec(report.state)?;
            crate::fsutil::write_atomic(&self.path, &json)
                .map_err(|e| format!("{}: {e}", self.path.display()))?;
        }
        Ok(())
    }
}

/// Read a checkpoint written by [`CheckpointWriter`].
pub fn load_checkpoint(path: &Path) -> Result<ExecutorState, CmaesError> {
    let err = |message: String| CmaesError::Checkpoint {
        path: path.display().to_string(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    serde_json::from_slice(&bytes).map_err(|e| err(e.to_string()))
}
