//! What a front run keeps between generations: the members of the current front with their
//! samples, and the checkpoint of the whole run (the solver's state, RNG and archive included),
//! and how the run layer recognises and checks such a run ([`Front`], its [`RunKind`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::{FrontConfig, COMMAND};
use crate::codesign::sample::Sample;
use crate::moo::{MoSolver, Optimizer};
use crate::run::{files, RunKind};

/// A member of the current front: a feasible evaluated candidate no other dominates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Serial number of the evaluation (0-based, in evaluation order).
    pub id: u64,
    /// Generation in which it was evaluated (1-based).
    pub generation: u64,
    /// Index in its generation.
    pub index: usize,
    /// The normalised point evaluated.
    pub x: Vec<f64>,
    /// The sample.
    pub sample: Sample,
}

/// Everything needed to resume a front run (`checkpoint.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The configuration the run was started with.
    pub config: FrontConfig,
    /// The solver's whole state, RNG and archive included.
    pub solver: Optimizer,
    /// The samples of the archive's points (the same points, in the archive's order).
    pub front: Vec<Member>,
    /// Length of `.samples.partial.csv` at this checkpoint \[bytes\].
    pub samples_bytes: u64,
    /// Length of `.generations.partial.csv` at this checkpoint \[bytes\].
    pub generations_bytes: u64,
    /// Wall time over all sessions so far \[s\].
    pub elapsed_s: f64,
    /// All outputs written: the run is final.
    pub complete: bool,
}

/// [`Checkpoint`] with borrowed parts, as the run writes it after every generation (the same
/// JSON).
#[derive(Serialize)]
pub(crate) struct CheckpointRef<'a> {
    pub config: &'a FrontConfig,
    pub solver: &'a Optimizer,
    pub front: &'a [Member],
    pub samples_bytes: u64,
    pub generations_bytes: u64,
    pub elapsed_s: f64,
    pub complete: bool,
}

/// Names of the files of a front run besides the run layer's.
pub mod names {
    pub(crate) const FRONT_CSV: &str = "front.csv";
    pub(crate) const DROPPED_CSV: &str = "dropped.csv";
    pub(crate) const DESIGNS: &str = "designs";
    pub(crate) const FRONT_PLOT: &str = "front";
    pub(crate) const HYPERVOLUME_PLOT: &str = "hypervolume";
}

/// The files a front run writes besides the run layer's.
pub(crate) const WRITTEN: &[&str] = &[
    names::FRONT_CSV,
    names::DROPPED_CSV,
    names::DESIGNS,
    "front.svg",
    "front.png",
    "hypervolume.svg",
    "hypervolume.png",
];

/// A front run, to the run layer.
pub struct Front;

impl RunKind for Front {
    type Config = FrontConfig;
    type Checkpoint = Checkpoint;
    const COMMAND: &'static str = COMMAND;
    const CONFIG_NAME: &'static str = "configuration";
    const WRITTEN: &'static [&'static str] = WRITTEN;

    /// Its `config.toml` says `command = "front"`.
    fn recognises(dir: &Path) -> bool {
        is_front_dir(dir)
    }
    fn validate(config: &FrontConfig) -> Result<(), String> {
        config.validate().map_err(|e| e.to_string())
    }
    fn config_of(cp: &Checkpoint) -> &FrontConfig {
        &cp.config
    }
    fn complete(cp: &Checkpoint) -> bool {
        cp.complete
    }
    fn log_bytes(cp: &Checkpoint) -> [u64; 2] {
        [cp.samples_bytes, cp.generations_bytes]
    }
    fn elapsed_s(cp: &Checkpoint) -> f64 {
        cp.elapsed_s
    }
    fn check(cp: &Checkpoint, _config: &FrontConfig) -> Result<(), String> {
        if cp.solver.archive().len() != cp.front.len() {
            return Err("its front does not match the solver's archive".into());
        }
        Ok(())
    }
}

/// Whether `dir` holds a front run (its `config.toml` says `command = "front"`).
pub(crate) fn is_front_dir(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(files::CONFIG))
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| t.get("command").and_then(|c| c.as_str()) == Some(COMMAND))
}
