//! The loop that drives a multi-objective solver on a problem, as pymoo's `minimize` drives an
//! algorithm: ask, evaluate in parallel (population order kept), tell, let the observers see
//! the generation, until the termination or a stop flag. The observers checkpoint and log; the
//! executor owns neither files nor threads (the caller's rayon pool evaluates).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use nalgebra::DVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::api::{MoProblem, MoSolver};
use super::error::MooError;
use super::fitness::Fitness;
use crate::observer::{FnObserver, Observer, ObserverError, StateReport};

/// When a run ends: generations run while the next one fits into the evaluation budget
/// (pymoo's `("n_eval", N)`, without overshooting it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MoTermination {
    /// The evaluation budget.
    pub max_evaluations: u64,
}

impl MoTermination {
    /// At most `n` evaluations.
    pub fn evaluations(n: u64) -> MoTermination {
        MoTermination { max_evaluations: n }
    }

    /// Whether `solver` may run its next generation.
    fn allows<S: MoSolver>(&self, solver: &S) -> bool {
        solver.evaluations() + solver.batch_size() as u64 <= self.max_evaluations
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MoStop {
    /// The next generation would not fit into the budget.
    Budget,
    /// The stop flag was raised (Ctrl-C) before the budget was spent.
    Interrupted,
}

/// What the observers see after every generation.
pub struct MoReport<'a, S, I> {
    /// The generation just evaluated (1-based).
    pub generation: u64,
    /// The serial number of its first evaluation (0-based, in evaluation order).
    pub first_id: u64,
    /// Its candidates, in population order.
    pub xs: &'a [DVector<f64>],
    /// Their fitnesses.
    pub fitness: &'a [Fitness],
    /// Their side information.
    pub infos: &'a [I],
    /// The solver after `tell`: checkpoint this.
    pub solver: &'a S,
    /// Whether the run ends with this generation (the next would not fit into the budget).
    pub last: bool,
}

impl<S: Serialize, I> StateReport for MoReport<'_, S, I> {
    type State = S;
    fn generation(&self) -> u64 {
        self.generation
    }
    fn state(&self) -> &S {
        self.solver
    }
    fn is_last(&self) -> bool {
        self.last
    }
}

/// The observers of an executor, each for the reports of every generation.
type Observers<'p, S, I> = Vec<Box<dyn for<'r> Observer<MoReport<'r, S, I>> + 'p>>;

/// Drives a solver on a problem until its termination.
pub struct MoExecutor<'p, S, P: MoProblem> {
    solver: S,
    problem: &'p P,
    termination: MoTermination,
    observers: Observers<'p, S, P::Info>,
    stop: Option<Arc<AtomicBool>>,
}

impl<'p, S: MoSolver, P: MoProblem> MoExecutor<'p, S, P> {
    /// An executor of `solver` (fresh, or restored from a checkpoint) on `problem`.
    pub fn new(solver: S, problem: &'p P, termination: MoTermination) -> Self {
        MoExecutor {
            solver,
            problem,
            termination,
            observers: Vec::new(),
            stop: None,
        }
    }

    /// Add an observer (called in the order added).
    pub fn observer(mut self, o: impl for<'r> Observer<MoReport<'r, S, P::Info>> + 'p) -> Self {
        self.observers.push(Box::new(o));
        self
    }

    /// Add a closure as an observer.
    pub fn observe_with(
        self,
        f: impl FnMut(&MoReport<'_, S, P::Info>) -> Result<(), ObserverError> + 'p,
    ) -> Self {
        self.observer(FnObserver(f))
    }

    /// Stop before the next generation once `flag` is raised.
    pub fn stop_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop = Some(flag);
        self
    }

    /// The solver.
    pub fn solver(&self) -> &S {
        &self.solver
    }

    /// The solver, when the run is over.
    pub fn into_solver(self) -> S {
        self.solver
    }

    /// Run generations until the termination (or the stop flag).
    pub fn run(&mut self) -> Result<MoStop, MooError> {
        loop {
            if !self.termination.allows(&self.solver) {
                return Ok(MoStop::Budget);
            }
            if self.stop.as_ref().is_some_and(|f| f.load(Ordering::SeqCst)) {
                return Ok(MoStop::Interrupted);
            }
            let first_id = self.solver.evaluations();
            let generation = self.solver.generation() + 1;
            let xs = self.solver.ask();
            let problem = self.problem;
            let (fitness, infos): (Vec<Fitness>, Vec<P::Info>) = xs
                .par_iter()
                .map(|x| problem.evaluate(x.as_slice(), generation))
                .collect::<Vec<_>>()
                .into_iter()
                .unzip();
            self.solver.tell(&fitness)?;
            let report = MoReport {
                generation,
                first_id,
                xs: &xs,
                fitness: &fitness,
                infos: &infos,
                solver: &self.solver,
                last: !self.termination.allows(&self.solver),
            };
            for o in &mut self.observers {
                o.observe(&report).map_err(MooError::Observer)?;
            }
        }
    }
}

/// Evaluate `xs` in parallel (rayon) as generation 0; the fitnesses in the order of `xs`.
pub fn evaluate_all<P: MoProblem>(problem: &P, xs: &[DVector<f64>]) -> Vec<Fitness> {
    xs.par_iter()
        .map(|x| problem.evaluate(x.as_slice(), 0).0)
        .collect()
}

/// Run `solver` on `problem` while the next generation fits into `max_evaluations`; `observe`
/// sees the solver after every generation (checkpoint there). Returns the evaluations used.
pub fn run<S: MoSolver, P: MoProblem>(
    solver: &mut S,
    problem: &P,
    max_evaluations: u64,
    mut observe: impl FnMut(&S),
) -> Result<u64, MooError> {
    let mut ex = MoExecutor::new(
        &mut *solver,
        problem,
        MoTermination::evaluations(max_evaluations),
    )
    .observe_with(|r: &MoReport<'_, &mut S, P::Info>| {
        observe(r.solver);
        Ok(())
    });
    ex.run()?;
    Ok(ex.solver().evaluations())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::moo::{MoCmaConfig, MoCmaEs, SearchSpace};
    use crate::observer::{load_checkpoint, CheckpointWriter};

    struct Line;
    impl MoProblem for Line {
        type Info = ();
        fn evaluate(&self, x: &[f64], _generation: u64) -> (Fitness, ()) {
            (Fitness::Feasible(vec![x[0], 1.0 - x[0] + x[1] * x[1]]), ())
        }
    }

    fn points(es: &MoCmaEs) -> Vec<Vec<u64>> {
        es.archive()
            .entries()
            .iter()
            .map(|e| e.x.iter().map(|v| v.to_bits()).collect())
            .collect()
    }

    #[test]
    fn the_checkpoint_writer_continues_a_front_search_exactly() {
        let fresh = || MoCmaEs::new(&MoCmaConfig::new(SearchSpace::unit(2), 3)).unwrap();
        let mut whole = MoExecutor::new(fresh(), &Line, MoTermination::evaluations(400));
        assert_eq!(whole.run().unwrap(), MoStop::Budget);
        let whole = whole.into_solver();

        // Half the budget with a checkpoint every 3rd generation: the last generation (10, not
        // a multiple of 3) is written too, so the checkpoint is the solver where it stopped.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint.json");
        let mut half = MoExecutor::new(fresh(), &Line, MoTermination::evaluations(200))
            .observer(CheckpointWriter::new(&path).every(3));
        half.run().unwrap();
        let stopped = half.into_solver();
        assert_eq!(stopped.generation(), 10);
        let restored: MoCmaEs = load_checkpoint(&path).unwrap();
        assert_eq!(points(&restored), points(&stopped));

        let mut rest = MoExecutor::new(restored, &Line, MoTermination::evaluations(400));
        rest.run().unwrap();
        assert_eq!(points(&rest.into_solver()), points(&whole));
        assert!(load_checkpoint::<MoCmaEs>(&dir.path().join("none.json")).is_err());
    }
}
