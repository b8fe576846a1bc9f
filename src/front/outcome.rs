//! How a front run ended: what its outputs and the command's report are made from.

use std::path::PathBuf;

use super::checkpoint::Member;

/// How a run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Run directory.
    pub dir: PathBuf,
    /// Whether Ctrl-C stopped it before its budget was spent.
    pub interrupted: bool,
    /// Evaluations and generations done.
    pub evaluations: u64,
    pub generations: u64,
    /// The archive's members at the end, before the re-simulation check.
    pub archive: Vec<Member>,
    /// Wall time of this process's part [s] and over all sessions [s].
    pub wall_s: f64,
    pub total_s: f64,
    /// The reported front's size and hypervolume [m·J], and how many archive designs its
    /// re-simulation check left out.
    pub front_size: usize,
    pub hypervolume: f64,
    pub dropped: usize,
}
