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
use super::error::{MooError, ObserverError};
use super::fitness::Fitness;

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
}

/// Called after every generation; an error aborts the run with [`MooError::Observer`].
pub trait MoObserver<S, I> {
    /// Look at the report of the generation that just finished.
    fn observe(&mut self, report: &MoReport<'_, S, I>) -> Result<(), ObserverError>;
}

struct FnObserver<F>(F);

impl<S, I, F> MoObserver<S, I> for FnObserver<F>
where
    F: FnMut(&MoReport<'_, S, I>) -> Result<(), ObserverError>,
{
    fn observe(&mut self, report: &MoReport<'_, S, I>) -> Result<(), ObserverError> {
        (self.0)(report)
    }
}

/// Drives a solver on a problem until its termination.
pub struct MoExecutor<'p, S, P: MoProblem> {
    solver: S,
    problem: &'p P,
    termination: MoTermination,
    observers: Vec<Box<dyn MoObserver<S, P::Info> + 'p>>,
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
    pub fn observer(mut self, o: impl MoObserver<S, P::Info> + 'p) -> Self {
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
