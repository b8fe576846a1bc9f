//! The multi-objective module's shared types: its errors, the problem trait and the ask/tell
//! interface both solvers implement.

use nalgebra::DVector;

use super::error::MooError;
use super::fitness::Fitness;
use super::pareto::Archive;

/// A multi-objective problem: a pure function of a point of the search space, called from
/// several threads at once.
pub trait MoProblem: Sync {
    /// Side information of one evaluation (handed to the observers with the fitness).
    type Info: Send;
    /// The fitness of `x` (the point as repaired by the solver: inside the box, discrete
    /// coordinates on their levels) as a candidate of generation `generation` (1-based; a
    /// problem whose evaluation depends on the generation, such as common random numbers drawn
    /// per generation, reads it).
    fn evaluate(&self, x: &[f64], generation: u64) -> (Fitness, Self::Info);
}

/// The ask/tell interface shared by [`super::MoCmaEs`] and [`super::Nsga2`].
pub trait MoSolver {
    /// The candidates to evaluate next, in population order (inside the box, discrete
    /// coordinates on their levels). Calling `ask` again before `tell` returns the same
    /// candidates.
    fn ask(&mut self) -> Vec<DVector<f64>>;
    /// The fitnesses of the candidates of the last `ask`, in the same order.
    fn tell(&mut self, fitness: &[Fitness]) -> Result<(), MooError>;
    /// All non-dominated feasible points evaluated so far.
    fn archive(&self) -> &Archive;
    /// Number of evaluations told so far.
    fn evaluations(&self) -> u64;
    /// Number of completed generations (the initial population counts as one).
    fn generation(&self) -> u64;
    /// Number of candidates the next `ask` returns.
    fn batch_size(&self) -> usize;
}

/// A solver borrowed mutably is a solver (an executor can drive a solver it does not own).
impl<S: MoSolver + ?Sized> MoSolver for &mut S {
    fn ask(&mut self) -> Vec<DVector<f64>> {
        (**self).ask()
    }
    fn tell(&mut self, fitness: &[Fitness]) -> Result<(), MooError> {
        (**self).tell(fitness)
    }
    fn archive(&self) -> &Archive {
        (**self).archive()
    }
    fn evaluations(&self) -> u64 {
        (**self).evaluations()
    }
    fn generation(&self) -> u64 {
        (**self).generation()
    }
    fn batch_size(&self) -> usize {
        (**self).batch_size()
    }
}
