//! Thread limits and the evaluation pool. Every parallel stage (batch evaluation, the optimizer's
//! populations, benchmarks) runs in a pool made here, so that `--threads` means the same
//! everywhere; results never depend on the thread count (work is collected in input order).

use crate::error::ConfigError;

/// The most evaluation threads a command accepts: far above any core count this runs on, and
/// low enough that the operating system can always start them.
pub const MAX_THREADS: usize = 1024;

/// Why there is no pool.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    /// The thread count is out of range.
    #[error(transparent)]
    Threads(#[from] ConfigError),
    /// The operating system did not start the threads.
    #[error("cannot start the thread pool: {0}")]
    Start(#[from] rayon::ThreadPoolBuildError),
}

/// Check a thread count (`threads`): 1 to [`MAX_THREADS`], or `None` for one per core.
pub fn check_threads(threads: Option<usize>) -> Result<(), ConfigError> {
    match threads {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => Err(ConfigError::new(
            "threads",
            "",
            format!("must be between 1 and {MAX_THREADS}, got {n}"),
        )),
        _ => Ok(()),
    }
}

/// A rayon pool with `threads` threads (`None`: one per core), checked with [`check_threads`].
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, PoolError> {
    check_threads(threads)?;
    let n = threads.unwrap_or(0);
    Ok(rayon::ThreadPoolBuilder::new().num_threads(n).build()?)
}
