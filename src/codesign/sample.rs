//! What a search records about one candidate ([`Sample`]: the decoded values, the design, its
//! actuators and evaluation, and the robust figures of a `--robust` search), and its row of
//! `samples.csv` (every search writes the same columns).

use serde::{Deserialize, Serialize};

use crate::design::{Design, ResolvedDesign};
use crate::sim::Evaluation;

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
    /// P10 and P50 of |X| over the perturbed models (no physical jump: 0 m) \[m\].
    pub distance_p10_m: f64,
    pub distance_p50_m: f64,
    /// P50 of the energy of the physical jumps \[J\] (`None`: none).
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
    pub(crate) fn generation_seed(&self, g: u64) -> u64 {
        self.seed ^ g.wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
}

/// Columns of `samples.csv`: generation, index and run, the search variables `names`, the
/// actuators, the evaluation's columns and the robust ones.
pub(crate) fn samples_header(names: &[&str]) -> Vec<String> {
    let mut cols = vec!["generation".to_string(), "index".into(), "run".into()];
    cols.extend(names.iter().map(|n| n.to_string()));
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
pub(crate) fn sample_row(generation: u64, index: usize, run: u32, s: &Sample) -> Vec<String> {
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
