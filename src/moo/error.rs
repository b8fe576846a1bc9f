//! Errors of the multi-objective module.

/// Errors of the multi-objective module.
#[derive(Debug, thiserror::Error)]
pub enum MooError {
    /// The configuration is invalid.
    #[error("invalid multi-objective configuration: {0}")]
    Config(String),
    /// `tell` received a number of fitnesses different from the number of candidates asked.
    #[error("tell: expected {expected} fitnesses (one per candidate of the last ask), got {got}")]
    FitnessCount { expected: usize, got: usize },
    /// `tell` was called without a preceding `ask`.
    #[error("tell called without a pending ask")]
    NoPendingAsk,
    /// A fitness is malformed (wrong number of objectives, negative violation).
    #[error("tell: fitness of candidate {index}: {message}")]
    BadFitness { index: usize, message: String },
    /// An observer failed (e.g. a checkpoint could not be written).
    #[error("observer failed: {0}")]
    Observer(ObserverError),
}

pub use crate::observer::ObserverError;
