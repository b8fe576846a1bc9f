//! The files every run directory holds, whatever the search.

/// The resolved configuration (enough to rerun), under a header naming the command.
pub const CONFIG: &str = "config.toml";
/// The complete state of the search, written atomically after every generation.
pub(crate) const CHECKPOINT: &str = "checkpoint.json";
/// Locked (`flock`) by the process working on the run.
pub(crate) const LOCK: &str = ".lock";
/// Every evaluation, one row each (published when the run ends or is interrupted).
pub const SAMPLES: &str = "samples.csv";
/// One row per generation (published when the run ends or is interrupted).
pub(crate) const GENERATIONS: &str = "generations.csv";
/// The append-only log behind `samples.csv` while the run goes on.
pub(crate) const SAMPLES_PARTIAL: &str = ".samples.partial.csv";
/// The append-only log behind `generations.csv` while the run goes on.
pub(crate) const GENERATIONS_PARTIAL: &str = ".generations.partial.csv";
/// The run's summary in words.
pub(crate) const SUMMARY: &str = "summary.md";

/// The files of the run layer itself (each search adds its own outputs to the list of files
/// whose stale temporaries a new lock removes).
pub(crate) const RUN_FILES: &[&str] = &[
    CONFIG,
    CHECKPOINT,
    SAMPLES,
    GENERATIONS,
    SAMPLES_PARTIAL,
    GENERATIONS_PARTIAL,
    SUMMARY,
];
