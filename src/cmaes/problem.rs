//! The CMA-ES module's shared types: the problem it minimises, what a problem may tell the
//! search beyond its costs ([`Confirmation`], [`Labels`]), its errors and its limits.

pub use crate::observer::ObserverError;

/// The largest population size a configuration may ask for: far above useful values (IPOP from
/// λ = 8 reaches 8·2⁹ = 4096), low enough that a population always fits in memory.
pub const MAX_POPSIZE: usize = 100_000;

/// An optimisation problem: a pure cost function of a point of the search space.
///
/// `evaluate` is called from several threads at once (hence `Sync`) and must not depend on the
/// order of calls. It returns the cost (lower is better) and side information that the executor
/// hands to the observers with the cost. A candidate whose evaluation fails should get a large
/// finite cost from the implementer; NaN costs are accepted and ranked worst.
pub trait Problem: Sync {
    /// Side information produced by one evaluation (e.g. the simulated metrics).
    type Info: Send;
    /// Cost of the point `x` (length = dimension of the search space) as a candidate of
    /// generation `generation` (1-based, counted over all instances of a run). A deterministic
    /// cost ignores the generation; a noisy one may draw its noise per generation (common
    /// random numbers), so that the candidates of one generation are ranked on the same draws.
    fn evaluate(&self, x: &[f64], generation: u64) -> (f64, Self::Info);
}

/// A second, dearer look at the candidates that would steer a search: every candidate whose
/// cost is below the best cost found before its generation (the ones the solver would follow,
/// or that would become the result). Given to an executor with
/// [`crate::cmaes::Executor::confirm_with`]; it is called in parallel after a generation's
/// evaluations, before the solver sees the costs, and its cost replaces the first.
pub trait Confirmation<I>: Sync {
    /// The confirmed cost and information of the candidate `x`, evaluated at `cost` with `info`.
    fn confirm(&self, x: &[f64], cost: f64, info: I) -> (f64, I);
}

impl<I, C: Confirmation<I> + ?Sized> Confirmation<I> for &C {
    fn confirm(&self, x: &[f64], cost: f64, info: I) -> (f64, I) {
        (**self).confirm(x, cost, info)
    }
}

/// Labels of regions of the search space: points with the same label lie in one region. Given
/// to an executor with [`crate::cmaes::Executor::label_with`]; a strategy that refines several
/// starts ([`crate::cmaes::Restarts::ExploreRefine`]) refines one start per label. Without
/// labels every point is a region of its own.
pub trait Labels: Sync {
    /// The label of the region `x` lies in.
    fn label(&self, x: &[f64]) -> Vec<i64>;
}

impl<L: Labels + ?Sized> Labels for &L {
    fn label(&self, x: &[f64]) -> Vec<i64> {
        (**self).label(x)
    }
}

/// Errors of the CMA-ES module.
#[derive(Debug, thiserror::Error)]
pub enum CmaesError {
    /// The configuration is invalid (dimension, σ0, bounds, grids, population size, ...).
    #[error("invalid CMA-ES configuration: {0}")]
    Config(String),
    /// `tell` received a number of costs different from the population size.
    #[error("tell: expected {expected} costs (one per candidate of the last ask), got {got}")]
    CostCount { expected: usize, got: usize },
    /// `tell` was called without a preceding `ask`.
    #[error("tell called without a pending ask")]
    NoPendingAsk,
    /// An observer failed (e.g. a checkpoint could not be written).
    #[error("observer failed: {0}")]
    Observer(ObserverError),
    /// Reading or decoding a checkpoint failed.
    #[error("checkpoint {path}: {message}")]
    Checkpoint { path: String, message: String },
}
