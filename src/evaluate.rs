//! One candidate, end to end: resolved design → MJCF in memory → model → one episode → cost.
//! Every failure on the way becomes an infeasible evaluation with its reason; nothing panics and
//! nothing is retried (MuJoCo is deterministic: the episode runs once).

use serde::{Deserialize, Serialize};

use crate::design::ResolvedDesign;
use crate::episode::{BuiltModel, CostWeights, EpisodeResult, StepRecord, INFEASIBLE_COST};

/// The outcome of evaluating one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Signed jump distance [m].
    pub distance_m: f64,
    /// Positive mechanical energy [J].
    pub energy_j: f64,
    /// Apex height relative to the start [m].
    pub height_m: f64,
    /// Number of mj_step calls.
    pub steps: usize,
    /// Iteration of the start of the push-off (0: none).
    pub start_step: usize,
    /// Iteration of takeoff (0: none).
    pub takeoff_step: usize,
    /// Iteration of touch-down (0: none).
    pub landing_step: usize,
    /// Iteration in which the jump completed (0: none).
    pub done_step: usize,
    /// Cost J (1e6 if infeasible).
    pub cost: f64,
    /// Whether the candidate is feasible.
    pub feasible: bool,
    /// Why it is infeasible ("" if feasible).
    pub reason: String,
}

impl Evaluation {
    /// An infeasible evaluation that never reached the episode.
    pub fn failed(reason: impl Into<String>) -> Evaluation {
        Evaluation {
            distance_m: 0.0,
            energy_j: INFEASIBLE_COST,
            height_m: -1e6,
            steps: 0,
            start_step: 0,
            takeoff_step: 0,
            landing_step: 0,
            done_step: 0,
            cost: INFEASIBLE_COST,
            feasible: false,
            reason: one_line(&reason.into()),
        }
    }

    /// Evaluation of a finished episode.
    pub fn from_episode(r: &EpisodeResult, weights: &CostWeights) -> Evaluation {
        let (cost, feasible, reason) = match weights.cost(r) {
            Ok(c) => (c, true, String::new()),
            Err(why) => (INFEASIBLE_COST, false, why),
        };
        Evaluation {
            distance_m: r.distance_m,
            energy_j: r.energy_j,
            height_m: r.height_m,
            steps: r.steps,
            start_step: r.start_step,
            takeoff_step: r.takeoff_step,
            landing_step: r.landing_step,
            done_step: r.done_step,
            cost,
            feasible,
            reason,
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Build the model of `design` and run one episode. `trace` receives the per-step records.
pub fn evaluate(
    name: &str,
    design: &ResolvedDesign,
    weights: &CostWeights,
    trace: Option<&mut Vec<StepRecord>>,
) -> Evaluation {
    let built = match BuiltModel::new(name, design) {
        Ok((b, _xml)) => b,
        Err(e) => return Evaluation::failed(e.to_string()),
    };
    match built.run(trace) {
        Ok(r) => Evaluation::from_episode(&r, weights),
        Err(e) => Evaluation::failed(e.to_string()),
    }
}
