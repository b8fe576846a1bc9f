//! CMA-ES (covariance matrix adaptation evolution strategy) written on nalgebra, shaped like
//! argmin: a pure `&self` cost ([`Problem`]), a solver that owns its state and its seeded RNG
//! ([`CmaEs`], with `ask`/`tell`), an executor that owns the loop ([`Executor`]: parallel
//! evaluation in population order, observers, termination reasons, IPOP/BIPOP restarts, stop
//! flag) and serialisable checkpoints ([`ExecutorState`], [`CheckpointWriter`]).
//!
//! The algorithm follows N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv 1604.00772
//! (cited below as "tutorial"), with the defaults of the reference implementation pycma 4.x
//! where the tutorial leaves a choice (active covariance update, cμ offset, step-size clipping,
//! termination thresholds). Every constant is documented where it is defined, mostly in
//! [`StrategyParams::new`] and [`StopCriteria::default`].
//!
//! Search-space extras needed by the co-design problem:
//! - box bounds through a smooth piecewise-quadratic boundary transformation
//!   ([`BoundTransform`]), so that every evaluated point lies inside the box;
//! - discrete (grid) coordinates ([`Discrete`]), either plainly rounded to the grid
//!   ([`DiscreteMode::Round`]) or handled by CMA-ES with margin ([`DiscreteMode::Margin`],
//!   Hamano, Saito, Nomura, Shirakawa, GECCO 2022), which keeps a minimum probability that a
//!   discrete coordinate moves to a neighbouring level so that it does not freeze.
//!
//! Determinism: all random numbers are drawn in `ask` from a `ChaCha8Rng` that is part of the
//! state; evaluation is parallel (rayon) but results are collected in population order and
//! ranked with a stable sort, so a seed gives bit-identical results on any number of threads, and
//! a resumed checkpoint continues exactly as an uninterrupted run.

#![forbid(unsafe_code)]

pub mod bench;
mod bounds;
mod executor;
mod margin;
mod params;
mod problem;
mod solver;
pub mod testfns;

pub use bounds::BoundTransform;
pub use executor::{
    load_checkpoint, CheckpointWriter, CoarseScan, Draws, Executor, ExecutorConfig, ExecutorState,
    ExploreRefine, Ladder, Observer, Report, Restarts, Role, RunResult, RunSummary, Schedule, Step,
};
pub use margin::{Discrete, DiscreteMode};
pub use params::{StepSizeDamping, StrategyParams};
pub use problem::{CmaesError, ObserverError, Problem, MAX_POPSIZE};
pub use solver::{Best, CmaEs, SolverConfig, StopCriteria, Termination};
