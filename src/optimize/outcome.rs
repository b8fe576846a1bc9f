//! How an optimisation run ended: what its outputs and the command's report are made from.

use std::path::PathBuf;

use super::checkpoint::BestRecord;
use crate::cmaes::Termination;

/// A lower-cost sample that was not reported as the best, and why.
pub type PassedOver = (BestRecord, String);

/// How a run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Run directory.
    pub dir: PathBuf,
    /// Why the optimiser stopped.
    pub termination: Termination,
    /// Total evaluations.
    pub evaluations: u64,
    /// Total generations.
    pub generations: u64,
    /// The CMA-ES instances of the run (the first and each restart), the last one included.
    pub instances: Vec<crate::cmaes::RunSummary>,
    /// The best feasible sample that passes the physics audit, the time-step re-simulation
    /// included (under reference physics: the lowest-cost feasible sample).
    pub best: Option<BestRecord>,
    /// Lower-cost samples passed over because their re-simulation at a quarter of the time step
    /// disagrees, with the reason.
    pub passed_over: Vec<PassedOver>,
    /// Wall time of this process's part of the run [s].
    pub wall_s: f64,
    /// Wall time over all sessions of the run [s].
    pub total_s: f64,
}
