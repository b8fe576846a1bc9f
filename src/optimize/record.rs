//! What the observers of an optimisation run share ([`RunRecord`]): the run's logs, its elite,
//! its front phase, and the offsets the front phase adds to the optimiser's numbers.

use super::checkpoint::{BestRecord, FrontPhase};
use crate::run::Run;

/// What the observers of one run share: the run (its logs and times), the lowest-cost feasible
/// samples and the front phase. Observers run one after the other on the executor's thread.
pub(crate) struct RunRecord {
    pub(crate) run: Run,
    /// The lowest-cost feasible samples, lowest first.
    pub(crate) elite: Vec<BestRecord>,
    /// Wall time over all sessions at the end of the last generation [s] (set by the
    /// generations log, recorded by the checkpoint).
    pub(crate) elapsed_s: f64,
    /// The front phase, if the run has one.
    pub(crate) front_phase: Option<FrontPhase>,
    /// What the front phase adds to the optimiser's numbers in the logs.
    pub(crate) offset: Offset,
}

/// Generations, evaluations and instances before the optimiser's first (the front phase's).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Offset {
    pub(crate) generations: u64,
    pub(crate) evaluations: u64,
    pub(crate) runs: u32,
}

impl Offset {
    pub(crate) fn of(phase: Option<&FrontPhase>) -> Offset {
        phase.map_or(Offset::default(), |p| {
            use crate::moo::MoSolver as _;
            Offset {
                generations: p.solver.generation(),
                evaluations: p.solver.evaluations(),
                runs: 1,
            }
        })
    }
}

impl RunRecord {
    /// Cost, signed distance and energy of the best sample so far (NaN before the first).
    pub(crate) fn best_figures(&self) -> (f64, f64, f64) {
        self.elite
            .first()
            .map_or((f64::NAN, f64::NAN, f64::NAN), |b| {
                let e = &b.sample.eval;
                (e.cost, e.jump.distance_m, e.jump.energy_j)
            })
    }
}
