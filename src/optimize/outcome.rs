//! How an optimisation run ended: what its outputs and the command's report are made from.

use std::path::PathBuf;

use super::checkpoint::BestRecord;
use crate::cmaes::Termination;

/// A lower-cost sample that was not reported as the best, and why.
pub(crate) type PassedOver = (BestRecord, String);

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
    /// The starts the front phase handed to the refinement (empty without one), best first.
    pub front_starts: Vec<super::checkpoint::FrontStart>,
    /// The best feasible sample that passes the physics audit, the time-step re-simulation
    /// included (under reference physics: the lowest-cost feasible sample).
    pub best: Option<BestRecord>,
    /// Lower-cost samples passed over because their re-simulation at a quarter of the time step
    /// disagrees, with the reason.
    pub passed_over: Vec<PassedOver>,
    /// Wall time of this process's part of the run \[s\].
    pub wall_s: f64,
    /// Wall time over all sessions of the run \[s\].
    pub total_s: f64,
}

impl Outcome {
    /// The run in a few lines, as `fivebar optimize` prints it: how it stopped, the designs
    /// passed over, the best, where the results are.
    pub(crate) fn report(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "stopped: {} after {} generations, {} evaluations, {:.1} s ({:.0} evaluations/s)",
            self.termination,
            self.generations,
            self.evaluations,
            self.wall_s,
            self.evaluations as f64 / self.total_s.max(1e-9)
        );
        if !self.passed_over.is_empty() {
            let _ = writeln!(
                s,
                "{} lower-cost design(s) passed over: their re-simulation at a quarter of the time step disagrees (see summary.md)",
                self.passed_over.len()
            );
        }
        if let Some(b) = &self.best {
            let e = &b.sample.eval;
            let _ = writeln!(
                s,
                "best (generation {}, candidate {}): distance {:+.4} m, energy {:.3} J, height {:.3} m, cost {:.5}",
                b.generation, b.index, e.jump.distance_m, e.jump.energy_j, e.jump.height_m, e.cost
            );
            let _ = writeln!(s, "  {}", b.sample.design);
        }
        let _ = writeln!(s, "results in {}", self.dir.display());
        s
    }
}
