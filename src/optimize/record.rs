//! What the observers of an optimisation run share ([`RunRecord`]): the run's logs, its elite,
//! its front phase, and the offsets the front phase adds to the optimiser's numbers.

use nalgebra::DVector;

use super::checkpoint::{insert_elite, BestRecord, Checkpoint, FrontPhase};
use super::config::OptimizeConfig;
use crate::cmaes::ExecutorState;
use crate::codesign::sample::{sample_row, Sample};
use crate::run::{Run, RunError};
use crate::stats::median;

/// One generation as the logs see it, numbered as the run counts (the front phase's first).
pub(crate) struct Generation<'a> {
    pub(crate) generation: u64,
    pub(crate) run: u32,
    pub(crate) evaluations: u64,
    /// The step size of the generation's instance (NaN: none, as for the MO-CMA-ES).
    pub(crate) sigma: f64,
    pub(crate) xs: &'a [DVector<f64>],
    pub(crate) costs: &'a [f64],
    pub(crate) infos: &'a [Sample],
}

/// What the observers of one run share: the run (its logs and times), the lowest-cost feasible
/// samples and the front phase. Observers run one after the other on the executor's thread.
pub struct RunRecord {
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
            let (generations, evaluations) = p
                .solver
                .as_ref()
                .map_or((p.generations, p.evaluations), |s| {
                    (s.generation(), s.evaluations())
                });
            Offset {
                generations,
                evaluations,
                runs: 1,
            }
        })
    }
}

impl RunRecord {
    /// Add `g`'s feasible samples to the elite.
    pub(crate) fn add_to_elite(&mut self, g: &Generation<'_>) {
        for (i, s) in g.infos.iter().enumerate().filter(|(_, s)| s.eval.feasible) {
            insert_elite(
                &mut self.elite,
                BestRecord {
                    generation: g.generation,
                    index: i,
                    x: g.xs[i].iter().copied().collect(),
                    sample: s.clone(),
                },
            );
        }
    }

    /// Append `g`'s rows to `samples.csv`.
    pub(crate) fn log_samples(&mut self, g: &Generation<'_>) -> Result<(), RunError> {
        let rows = g
            .infos
            .iter()
            .enumerate()
            .map(|(i, s)| sample_row(g.generation, i, g.run, s));
        self.run.samples.append_rows(rows).map(|_| ())
    }

    /// Append `g`'s row to `generations.csv` (with the elite's best so far) and note the time.
    pub(crate) fn log_generation(&mut self, g: &Generation<'_>) -> Result<(), RunError> {
        let elapsed = self.run.elapsed_s();
        self.elapsed_s = elapsed;
        let feasible = g.infos.iter().filter(|s| s.eval.feasible).count();
        let gen_best = g.costs.iter().copied().fold(f64::INFINITY, f64::min);
        let (bc, bd, be) = self.best_figures();
        let row = [
            g.generation.to_string(),
            g.run.to_string(),
            g.xs.len().to_string(),
            g.evaluations.to_string(),
            gen_best.to_string(),
            median(g.costs).unwrap_or(f64::NAN).to_string(),
            g.sigma.to_string(),
            bc.to_string(),
            bd.to_string(),
            be.to_string(),
            feasible.to_string(),
            format!("{elapsed:.3}"),
        ];
        self.run.generations.append_rows([row]).map(|_| ())
    }

    /// The run's checkpoint now: `state` the optimiser's, `front_phase` the phase's as it is to
    /// be resumed.
    pub(crate) fn checkpoint(
        &self,
        config: &OptimizeConfig,
        state: &ExecutorState,
        front_phase: Option<FrontPhase>,
    ) -> Checkpoint {
        let [samples_bytes, generations_bytes] = self.run.log_bytes();
        Checkpoint {
            config: config.clone(),
            state: state.clone(),
            samples_bytes,
            generations_bytes,
            best: self.elite.first().cloned(),
            elite: self.elite.clone(),
            elapsed_s: self.elapsed_s,
            complete: false,
            front_phase,
        }
    }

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
