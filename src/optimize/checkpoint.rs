//! What an optimisation run keeps between generations: the lowest-cost feasible samples (the
//! elite, from which the reported best is chosen) and the checkpoint of the whole run, and how
//! the run layer recognises and checks such a run ([`Optimize`], its [`RunKind`]).

use serde::{Deserialize, Serialize};

use super::config::OptimizeConfig;
use crate::cmaes::ExecutorState;
use crate::codesign::sample::Sample;
use crate::run::RunKind;

/// The best feasible sample so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestRecord {
    /// Generation in which it was evaluated (1-based).
    pub generation: u64,
    /// Index in its population.
    pub index: usize,
    /// The normalised point.
    pub x: Vec<f64>,
    /// The sample.
    pub sample: Sample,
}

/// How many of the lowest-cost feasible samples a run keeps, so that the best one that passes the
/// time-step re-simulation can be reported (see [`crate::optimize::run`]).
pub const ELITE_SIZE: usize = 32;

/// Insert `rec` into `elite` (lowest cost first; among equal costs the earlier stays first),
/// keeping at most [`ELITE_SIZE`].
pub(crate) fn insert_elite(elite: &mut Vec<BestRecord>, rec: BestRecord) {
    let at = elite.partition_point(|e| e.sample.eval.cost <= rec.sample.eval.cost);
    if at < ELITE_SIZE {
        elite.insert(at, rec);
        elite.truncate(ELITE_SIZE);
    }
}

/// Everything needed to resume a run (`checkpoint.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The configuration the run was started with; a resume refuses a `config.toml` that no
    /// longer matches it.
    pub config: OptimizeConfig,
    /// The optimiser's whole state.
    pub state: ExecutorState,
    /// Length of `.samples.partial.csv` at this checkpoint \[bytes\].
    pub samples_bytes: u64,
    /// Length of `.generations.partial.csv` at this checkpoint \[bytes\].
    pub generations_bytes: u64,
    /// The best feasible sample so far.
    pub best: Option<BestRecord>,
    /// The lowest-cost feasible samples so far ([`ELITE_SIZE`] at most, lowest first; the first
    /// is `best`). Absent in checkpoints written before it existed.
    #[serde(default)]
    pub elite: Vec<BestRecord>,
    /// Wall time over all sessions of the run so far \[s\].
    pub elapsed_s: f64,
    /// All outputs written: the run is final and cannot be resumed.
    pub complete: bool,
    /// The front phase (explore-refine with a front share): its solver while it runs, then
    /// what it handed on. Absent in runs without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_phase: Option<FrontPhase>,
}

/// The front phase of a run ([`crate::optimize::front_phase`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrontPhase {
    /// The MO-CMA-ES's whole state (RNG and archive included) while the phase runs; dropped
    /// when it ends (written before that: kept). The checkpoint is written every generation,
    /// and this state was more than half of it (264 KB against 121 KB at 12 000 evaluations
    /// of Case C; 2 % of that run's wall time, docs/search.md, on wall time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<crate::moo::Optimizer>,
    /// The generations the phase ran (set when it ends; 0 in runs written before it existed,
    /// whose solver is kept).
    #[serde(default)]
    pub generations: u64,
    /// The evaluations the phase spent (as `generations`).
    #[serde(default)]
    pub evaluations: u64,
    /// Its archive's points with what the hand-over needs of their samples, in the archive's
    /// order (emptied when the phase ends). Not the whole samples: the checkpoint is written
    /// every generation, and a default front's samples are 2.6 MB.
    pub front: Vec<FrontPoint>,
    /// Once the phase has spent its budget: the starts it handed to the refinement (also in
    /// the optimiser's state), best first.
    pub starts: Option<Vec<FrontStart>>,
    /// The lowest feasible cost it evaluated.
    pub best_cost: Option<f64>,
}

/// A point of the front phase's archive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    /// Serial number of its evaluation in the phase (0-based).
    pub id: u64,
    /// Its start record (generation, index, cost, distance, energy, design).
    pub start: FrontStart,
    /// The normalised point.
    pub x: Vec<f64>,
    /// Whether it is feasible.
    pub feasible: bool,
    /// Its label ([`crate::codesign::search_hooks::actuator_key`]).
    pub label: Vec<i64>,
}

/// A start the front phase handed on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontStart {
    /// Generation and index of its evaluation in the run.
    pub generation: u64,
    pub index: usize,
    /// Its cost, distance \[m\] and energy \[J\].
    pub cost: f64,
    pub distance_m: f64,
    pub energy_j: f64,
    /// The design in one line.
    pub design: String,
}

/// An optimisation run, to the run layer.
pub struct Optimize;

/// Names of the files an optimisation writes besides the run layer's.
pub mod names {
    pub(crate) const BEST_TOML: &str = "best.toml";
    pub(crate) const BEST_JSON: &str = "best.json";
    pub(crate) const BEST_TRAJECTORY: &str = "best_trajectory.csv";
    pub(crate) const BEST_JUMP_GIF: &str = "best_jump.gif";
}

/// The files an optimisation writes besides the run layer's.
pub(crate) const WRITTEN: &[&str] = &[
    names::BEST_TOML,
    names::BEST_JSON,
    names::BEST_TRAJECTORY,
    names::BEST_JUMP_GIF,
    "best.xml",
    "best.mjb",
    "convergence.svg",
    "convergence.png",
    "trajectory.svg",
    "trajectory.png",
];

impl RunKind for Optimize {
    type Config = OptimizeConfig;
    type Checkpoint = Checkpoint;
    const COMMAND: &'static str = "optimize";
    const CONFIG_NAME: &'static str = "run configuration";
    const WRITTEN: &'static [&'static str] = WRITTEN;

    fn validate(config: &OptimizeConfig) -> Result<(), String> {
        config.validate().map_err(|e| e.to_string())
    }
    fn config_of(cp: &Checkpoint) -> &OptimizeConfig {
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
    fn check(cp: &Checkpoint, config: &OptimizeConfig) -> Result<(), String> {
        if cp.state.config() != &config.executor_config() {
            return Err(format!(
                "its optimiser configuration does not follow from {}",
                crate::run::files::CONFIG
            ));
        }
        cp.state.check()
    }
}
