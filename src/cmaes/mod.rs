//! CMA-ES (covariance matrix adaptation evolution strategy) written on nalgebra, shaped like
//! argmin: a pure `&self` cost ([`Problem`]), a solver that is a plain ask/tell state machine
//! owning its state and its seeded RNG ([`CmaEs`]), restart strategies that decide what runs
//! after each instance (`strategy/`: none, IPOP, BIPOP, explore-refine, each a file behind one
//! trait), an executor that owns the loop ([`Executor`]: parallel evaluation in population
//! order, observers, termination reasons, stop flag) and serialisable checkpoints
//! ([`ExecutorState`], [`CheckpointWriter`]); the observers and the checkpoint writer have the
//! shape the multi-objective executor's have too ([`crate::observer`]). A problem may tell the search more than its costs
//! through two optional hooks given to the executor: a [`Confirmation`] of the candidates that
//! would steer it, and [`Labels`] of regions for the strategies that refine several starts.
//!
//! The algorithm follows N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv 1604.00772
//! (cited below as "tutorial"), with the defaults of the reference implementation pycma 4.x
//! where the tutorial leaves a choice (active covariance update, cμ offset, step-size clipping,
//! termination thresholds). Every constant is documented where it is defined, mostly in
//! [`StrategyParams::new`] and [`StopCriteria::default`].
//!
//! Search-space extras for mixed problems:
//! - box bounds through a smooth piecewise-quadratic boundary transformation
//!   ([`BoundTransform`]), so that every evaluated point lies inside the box;
//! - discrete (grid) coordinates ([`Discrete`]), either plainly rounded to the grid
//!   ([`DiscreteMode::Round`]) or handled by CMA-ES with margin ([`DiscreteMode::Margin`],
//!   Hamano, Saito, Nomura, Shirakawa, GECCO 2022), which keeps a minimum probability that a
//!   discrete coordinate moves to a neighbouring level so that it does not freeze.
//!
//! Determinism: all random numbers are drawn in `ask` from a `ChaCha8Rng` that is part of the
//! state (and, for the strategies, from a stream of their own, part of the state too);
//! evaluation is parallel (rayon) but results are collected in population order and ranked with
//! a stable sort, so a seed gives bit-identical results on any number of threads, and a resumed
//! checkpoint continues exactly as an uninterrupted run.

#![forbid(unsafe_code)]

pub mod bench;
mod bounds;
mod executor;
mod instances;
mod margin;
mod params;
mod problem;
mod solver;
mod strategy;
#[cfg(test)]
mod test_runs;
pub mod testfns;

pub use crate::observer::{CheckpointWriter, Observer};
pub use bounds::BoundTransform;
pub use executor::{load_checkpoint, Executor, ExecutorConfig, ExecutorState, Report};
pub use instances::{Role, RunResult, RunSummary, Step};
pub use margin::{Discrete, DiscreteMode};
pub use params::{StepSizeDamping, StrategyParams};
pub use problem::{CmaesError, Confirmation, Labels, ObserverError, Problem, MAX_POPSIZE};
pub use solver::{Best, CmaEs, SolverConfig, StopCriteria, Termination};
pub use strategy::{
    CoarseScan, Draws, ExploreRefine, Ladder, Restarts, Schedule, CYCLE_GAIN, MAX_SCAN,
};
