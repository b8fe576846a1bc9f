//! Errors of Stage 1.

/// Errors of Stage 1.
#[derive(Debug, thiserror::Error)]
pub enum Stage1Error {
    /// The selection grid is invalid (bad input).
    #[error("{0}")]
    InvalidGrid(crate::error::ConfigError),
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The table could not be serialised.
    #[error("cannot serialise the actuator table: {0}")]
    Serialize(String),
}
