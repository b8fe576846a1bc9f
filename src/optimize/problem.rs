//! The co-design problem as CMA-ES sees it: a normalised point → decoded design → Stage-1
//! lookup → model → one episode → cost. Pure (`&self`) and thread-safe; a candidate that
//! cannot be built or simulated is infeasible with its reason and gets the infeasible cost.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::space::{Space, NAMES};
use crate::cmaes::Problem;
use crate::design::{ActuatorSource, Design, ResolvedDesign};
use crate::sim::{evaluate_design, Evaluation, Scoring};

/// Everything recorded about one evaluated candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The 13 decoded values (z0 clipped, gains rounded, motor indices 1..6, ratios raw).
    pub y: Vec<f64>,
    /// The design (loadable by `fivebar evaluate`).
    pub design: Design,
    /// The resolved actuators, if the lookup succeeded.
    pub resolved: Option<ResolvedDesign>,
    /// Simulation outcome and cost. Under `--robust` the cost is the robust statistic and the
    /// other figures are the unperturbed model's.
    pub eval: Evaluation,
    /// The robust figures (`--robust`), absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustFigures>,
}

/// Which statistic of the perturbed costs a robust search minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum RobustStat {
    /// The mean cost over the perturbed models (a failed jump costs 1e6, so it is avoided hard).
    #[default]
    Mean,
    /// The cost of the worst 10 %: the 90th percentile of the costs (the performance 90 % of the
    /// built robots reach or beat).
    P10,
}

/// What a robust evaluation found over its perturbed models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustFigures {
    /// Number of perturbed models.
    pub samples: usize,
    /// The statistic minimised.
    pub stat: RobustStat,
    /// Its value (the candidate's cost).
    pub cost: f64,
    /// The cost of the unperturbed model.
    pub unperturbed_cost: f64,
    /// P10, P50 and P90 of the perturbed costs.
    pub cost_p10: f64,
    pub cost_p50: f64,
    pub cost_p90: f64,
    /// P10 and P50 of |X| over the perturbed models (no physical jump: 0 m) [m].
    pub distance_p10_m: f64,
    pub distance_p50_m: f64,
    /// P50 of the energy of the physical jumps [J] (`None`: none).
    pub energy_p50_j: Option<f64>,
    /// Share of the perturbed models that make a physical jump.
    pub physical_share: f64,
}

/// The robust cost settings of a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robust {
    /// Perturbed models per candidate.
    pub samples: usize,
    /// The statistic minimised.
    pub stat: RobustStat,
    /// The run's seed: the perturbations of generation g come from it and g.
    pub seed: u64,
}

impl Robust {
    /// The seed of generation `g`'s perturbations: common to every candidate of the generation,
    /// new each generation, the same on every resume.
    pub fn generation_seed(&self, g: u64) -> u64 {
        self.seed ^ g.wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
}

/// The co-design problem.
pub struct CodesignProblem {
    /// Search space of the case.
    pub space: Space,
    /// Stage-1 actuator data.
    pub source: Arc<dyn ActuatorSource + Send>,
    /// Cost weights and physics mode.
    pub scoring: Scoring,
    /// The robust cost (`--robust`), if asked for.
    pub robust: Option<Robust>,
}

impl CodesignProblem {
    /// Evaluate one normalised free vector (as a candidate of generation `generation`, which
    /// only a robust cost depends on).
    pub fn sample(&self, x: &[f64], generation: u64) -> Sample {
        let decoded = self.space.decode(x);
        let done = evaluate_design(
            "candidate",
            &decoded.design,
            self.source.as_ref(),
            &self.scoring,
        );
        let mut eval = done.eval;
        let robust = match (&self.robust, &done.resolved) {
            (Some(rb), Some(r)) if eval.feasible => {
                let f = robust_figures(r, rb, generation, &self.scoring, eval.cost);
                eval.cost = f.cost;
                Some(f)
            }
            _ => None,
        };
        Sample {
            y: decoded.y,
            design: decoded.design,
            resolved: done.resolved,
            eval,
            robust,
        }
    }
}

/// The robust figures of the resolved design `d` over generation `generation`'s perturbations.
/// `unperturbed` is the cost of the unperturbed model (already evaluated).
fn robust_figures(
    d: &ResolvedDesign,
    rb: &Robust,
    generation: u64,
    s: &Scoring,
    unperturbed: f64,
) -> RobustFigures {
    use crate::robustness::{evaluate_perturbed, stats::physical_distance, Uncertainties};
    use crate::stats::quantile;
    let seed = rb.generation_seed(generation);
    let u = Uncertainties::default();
    let evals: Vec<Evaluation> = (0..rb.samples as u64)
        .map(|k| evaluate_perturbed("candidate", d, &u.sample(seed, k), &s.weights))
        .collect();
    let costs: Vec<f64> = evals.iter().map(|e| e.cost).collect();
    let dist: Vec<f64> = evals.iter().map(physical_distance).collect();
    let energy: Vec<f64> = evals
        .iter()
        .filter(|e| e.feasible)
        .map(|e| e.jump.energy_j)
        .collect();
    let q = |v: &[f64], p: f64| quantile(v, p).unwrap_or(f64::NAN);
    let cost = match rb.stat {
        RobustStat::Mean => costs.iter().sum::<f64>() / costs.len().max(1) as f64,
        RobustStat::P10 => q(&costs, 0.9),
    };
    RobustFigures {
        samples: rb.samples,
        stat: rb.stat,
        cost,
        unperturbed_cost: unperturbed,
        cost_p10: q(&costs, 0.1),
        cost_p50: q(&costs, 0.5),
        cost_p90: q(&costs, 0.9),
        distance_p10_m: q(&dist, 0.1),
        distance_p50_m: q(&dist, 0.5),
        energy_p50_j: quantile(&energy, 0.5),
        physical_share: energy.len() as f64 / evals.len().max(1) as f64,
    }
}

impl Problem for CodesignProblem {
    type Info = Sample;
    fn evaluate(&self, x: &[f64]) -> (f64, Sample) {
        self.evaluate_in(x, 0)
    }

    fn evaluate_in(&self, x: &[f64], generation: u64) -> (f64, Sample) {
        let s = self.sample(x, generation);
        (s.eval.cost, s)
    }
}

/// Columns of `samples.csv`.
pub fn samples_header() -> Vec<String> {
    let mut cols = vec!["generation".to_string(), "index".into(), "run".into()];
    cols.extend(NAMES.iter().map(|n| n.to_string()));
    cols.extend(
        [
            "motor_l",
            "motor_r",
            "gearbox_l",
            "gearbox_r",
            "mass_l_kg",
            "mass_r_kg",
            "efficiency_l",
            "efficiency_r",
            "torque_limit_l_nm",
            "torque_limit_r_nm",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    cols.extend(Evaluation::csv_columns());
    cols.extend(ROBUST_COLUMNS.iter().map(|s| s.to_string()));
    cols
}

/// The robust columns of `samples.csv` (empty without `--robust`).
const ROBUST_COLUMNS: [&str; 8] = [
    "robust_unperturbed_cost",
    "robust_cost_p10",
    "robust_cost_p50",
    "robust_cost_p90",
    "robust_distance_p10_m",
    "robust_distance_p50_m",
    "robust_energy_p50_j",
    "robust_physical_share",
];

/// One `samples.csv` row (numbers as shortest round-trip decimals).
pub fn sample_row(generation: u64, index: usize, run: u32, s: &Sample) -> Vec<String> {
    let mut f: Vec<String> = vec![generation.to_string(), index.to_string(), run.to_string()];
    f.extend(s.y.iter().map(|v| v.to_string()));
    f.push(s.design.actuator.left.motor.to_string());
    f.push(s.design.actuator.right.motor.to_string());
    match &s.resolved {
        Some(r) => {
            for a in [&r.left, &r.right] {
                f.push(a.gearbox.clone());
            }
            for a in [&r.left, &r.right] {
                f.push(a.mass_kg.to_string());
            }
            for a in [&r.left, &r.right] {
                f.push(a.efficiency.to_string());
            }
            for a in [&r.left, &r.right] {
                f.push(a.torque_limit_nm.to_string());
            }
        }
        None => f.extend(std::iter::repeat_n(String::new(), 8)),
    }
    f.extend(s.eval.csv_fields());
    match &s.robust {
        Some(r) => f.extend(
            [
                r.unperturbed_cost,
                r.cost_p10,
                r.cost_p50,
                r.cost_p90,
                r.distance_p10_m,
                r.distance_p50_m,
                r.energy_p50_j.unwrap_or(f64::NAN),
                r.physical_share,
            ]
            .map(|v| {
                if v.is_nan() {
                    String::new()
                } else {
                    v.to_string()
                }
            }),
        ),
        None => f.extend(std::iter::repeat_n(String::new(), ROBUST_COLUMNS.len())),
    }
    f
}
