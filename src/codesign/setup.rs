//! What every search of the co-design shares in its configuration (the case, the bounds, the
//! discrete coordinates, the cost weights, the physics, the robust cost, the Stage-1 rules), and
//! how it becomes the search space, the scoring and the problem. `optimize` and `front` keep
//! these values in their own `config.toml` (each in its own order, as its runs record them)
//! and give them here as a [`Setup`].

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::problem::CodesignProblem;
use super::sample::Robust;
use super::variables::{BoundsKind, Case, Space};
use crate::actuators::{ActuatorTable, Selection, Variant};
use crate::design::{Design, ResolvedDesign};
use crate::error::ConfigError;
use crate::search_space::{Discrete, SearchSpace};
use crate::sim::audit::Physics;
use crate::sim::cost::{CostWeights, Energy};
use crate::sim::Scoring;

/// How the motor and gear-ratio coordinates are searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum DiscreteChoice {
    /// Plain CMA-ES; motors and ratios are rounded when decoded (the reference).
    Round,
    /// CMA-ES with margin on the motor and gear-ratio grids (Hamano et al. 2022).
    Margin,
}

/// The co-design part of a search's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Which variables are searched.
    pub case: Case,
    /// Bounds of g and l0.
    pub bounds: BoundsKind,
    /// Motor and gear-ratio coordinates: on their grids (`margin`) or rounded when decoded.
    pub discrete: DiscreteChoice,
    /// λ1, the weight of distance (λ2 = 1 − λ1).
    pub lambda_distance: f64,
    /// K_d, the distance scale of the cost.
    pub k_distance: f64,
    /// The energy the cost (or the front's second objective) counts.
    pub energy: Energy,
    /// Physics mode.
    pub physics: Physics,
    /// The robust cost, if asked for.
    pub robust: Option<Robust>,
    /// The largest energy a multi-objective search searches \[J\] (infinity: no cap).
    pub max_energy_j: f64,
    /// The search's margin on the flight rise \[m\] ([`Scoring::rise_margin_m`]).
    pub rise_margin_m: f64,
}

impl Setup {
    /// The search space of the case.
    pub(crate) fn space(&self) -> Space {
        Space::new(self.case, self.bounds)
    }

    /// The solvers' view of it: the unit box, with the motor and gear-ratio grids as discrete
    /// coordinates under `margin`.
    pub fn search_space(&self) -> SearchSpace {
        let space = self.space();
        let unit = SearchSpace::unit(space.dim());
        match self.discrete {
            DiscreteChoice::Round => unit,
            DiscreteChoice::Margin => unit.with_discrete(
                space
                    .discrete_levels()
                    .into_iter()
                    .map(|(index, levels)| Discrete { index, levels })
                    .collect(),
            ),
        }
    }

    /// The cost weights.
    pub(crate) fn weights(&self) -> CostWeights {
        CostWeights {
            lambda_distance: self.lambda_distance,
            k_distance: self.k_distance,
            energy: self.energy,
        }
    }

    /// How candidates are scored: the weights and the physics mode (no per-candidate
    /// re-simulation; the reported designs are re-simulated at the end).
    pub(crate) fn scoring(&self) -> Scoring {
        Scoring::new(self.weights(), self.physics).with_rise_margin(self.rise_margin_m)
    }

    /// The problem, with the actuators of `table`.
    pub(crate) fn problem(&self, table: Arc<ActuatorTable>) -> CodesignProblem {
        CodesignProblem {
            space: self.space(),
            source: table,
            scoring: self.scoring(),
            robust: self.robust,
            max_energy_j: self.max_energy_j,
            confirm_timestep: false,
        }
    }
}

/// The design file that reproduces `resolved`: the plain design with the reference Stage-1
/// table (which `fivebar evaluate` uses), else with the actuators' mass and efficiency written
/// as overrides.
pub(crate) fn reproducible_design(
    design: &Design,
    resolved: &ResolvedDesign,
    selection: Selection,
    variant: Variant,
) -> Design {
    if selection == Selection::Reference && variant == Variant::Reference {
        design.clone()
    } else {
        design.with_actuator_values(resolved)
    }
}

/// The most perturbed models per candidate a robust search accepts.
pub const MAX_ROBUST_SAMPLES: usize = 1000;

/// The checked scoring of `evaluate` and `batch` (and of a program's calls): λ1, the physics,
/// the energy of the cost, a re-simulation of every jump at a quarter of the time step if
/// `timestep_audit`, and the margin on the flight rise (0: the audit's minimum alone).
pub fn scoring(
    lambda_distance: f64,
    physics: Physics,
    energy: Energy,
    timestep_audit: bool,
    rise_margin_m: f64,
) -> Result<Scoring, ConfigError> {
    let weights = CostWeights::new(lambda_distance)?.with_energy(energy);
    check_rise_margin(rise_margin_m)?;
    Ok(Scoring::new(weights, physics)
        .with_timestep_audit(timestep_audit)
        .with_rise_margin(rise_margin_m))
}

/// Check a search's margin on the flight rise \[m\]: finite, in [0, 0.5].
pub(crate) fn check_rise_margin(margin_m: f64) -> Result<(), ConfigError> {
    if !(margin_m.is_finite() && (0.0..=0.5).contains(&margin_m)) {
        return Err(ConfigError::new(
            "rise_margin_m",
            margin_m,
            "must be a height in [0, 0.5] m",
        ));
    }
    Ok(())
}

/// Check an initial step size in normalised units: (0, 1].
pub(crate) fn check_sigma0(sigma0: f64) -> Result<(), ConfigError> {
    if !(sigma0 > 0.0 && sigma0 <= 1.0) {
        return Err(ConfigError::new(
            "sigma0",
            sigma0,
            "must be in (0, 1] (the search space is normalised to [0, 1])",
        ));
    }
    Ok(())
}

/// Check a robust search's perturbed models per candidate: at most [`MAX_ROBUST_SAMPLES`], and
/// none under reference physics (the perturbed jumps are judged in strict physics).
pub(crate) fn check_robust(samples: usize, physics: Physics) -> Result<(), ConfigError> {
    if samples > MAX_ROBUST_SAMPLES {
        return Err(ConfigError::new(
            "robust_samples",
            samples,
            format!("must be at most {MAX_ROBUST_SAMPLES}"),
        ));
    }
    if samples > 0 && physics == Physics::Reference {
        return Err(ConfigError::new(
            "robust_samples",
            samples,
            "judges the perturbed jumps in strict physics; it cannot be combined with {physics} reference",
        ));
    }
    Ok(())
}

/// The command-line spelling of a clap value (`--bounds paper`), for the command lines runs
/// record.
pub fn value_name<T: clap::ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}
