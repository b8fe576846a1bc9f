//! What the executor tells the world after every generation: the report ([`Report`]), in the
//! shape both solvers share ([`crate::observer`]: its observers, and the one that checkpoints the
//! state it carries, read back with [`load_checkpoint`]).

use std::path::Path;

use nalgebra::DVector;

use super::state::ExecutorState;
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::{Best, Termination};
use crate::observer::StateReport;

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

impl<I> StateReport for Report<'_, I> {
    type State = ExecutorState;
    fn generation(&self) -> u64 {
        self.generation
    }
    fn state(&self) -> &ExecutorState {
        self.state
    }
    fn is_last(&self) -> bool {
        self.finished.is_some()
    }
}

/// Read a checkpoint written by [`crate::observer::CheckpointWriter`] from a CMA-ES run.
pub fn load_checkpoint(path: &Path) -> Result<ExecutorState, CmaesError> {
    crate::observer::load_checkpoint(path).map_err(|message| CmaesError::Checkpoint {
        path: path.display().to_string(),
        message,
    })
}
