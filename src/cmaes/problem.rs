//! The CMA-ES module's shared types: the problem it minimises, its errors and its limits.

/// Error type returned by observers.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// The largest population size the commands accept (`optimize`, `cmaes-bench`): far above useful
/// values (IPOP from λ = 8 reaches 8·2⁹ = 4096), low enough that a population always fits in
/// memory.
pub const MAX_POPSIZE: usize = 100_000;

/// An optimisation problem: a pure cost function of a point of the search space.
///
/// `evaluate` is called from several threads at once (hence `Sync`) and must not depend on the
/// order of calls. It returns the cost (lower is better) and side information that the executor
/// hands to the observers with the cost. A candidate whose evaluation fails should get a large
/// finite cost from the implementer (the co-design problem uses 1e6); NaN costs are accepted and
/// ranked worst.
pub trait Problem: Sync {
    /// Side information produced by one evaluation (e.g. the simulated metrics).
    type Info: Send;
    /// Cost of the point `x` (length = dimension of the search space).
    fn evaluate(&self, x: &[f64]) -> (f64, Self::Info);

    /// Cost of `x` as a candidate of generation `generation` (1-based, counted over restarts).
    /// The executor calls this; a problem whose cost depends on the generation (common random
    /// numbers drawn per generation) overrides it. By default it is [`Problem::evaluate`].
    fn evaluate_in(&self, x: &[f64], generation: u64) -> (f64, Self::Info) {
        let _ = generation;
        self.evaluate(x)
    }

    /// Whether [`Problem::confirm`] does anything; the executor skips the pass when not.
    fn confirms(&self) -> bool {
        false
    }

    /// A second, dearer look at a candidate whose cost is below the best cost found before its
    /// generation (the candidates that would steer the search, or become its result): the
    /// confirmed cost and information. The executor calls it in parallel after a generation's
    /// evaluations, before the solver sees the costs. By default the cost stands.
    fn confirm(&self, x: &[f64], cost: f64, info: Self::Info) -> (f64, Self::Info) {
        let _ = x;
        (cost, info)
    }

    /// A label of the region a start lies in, for a search that refines several starts
    /// ([`crate::cmaes::Restarts::ExploreRefine`]): of two starts with the same label only the
    /// better is refined. By default every point is its own.
    fn start_key(&self, x: &[f64]) -> Option<Vec<i64>> {
        let _ = x;
        None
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
