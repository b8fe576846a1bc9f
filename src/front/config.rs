//! The resolved configuration of a front run (`config.toml`): every value that changes the
//! result, its defaults, its checks, and the solver and problem it implies.

use serde::{Deserialize, Serialize};

use crate::codesign::sample::{Robust, RobustStat};
use crate::codesign::setup::{
    check_rise_margin, check_robust, check_sigma0, DiscreteChoice, Setup,
};
use crate::codesign::variables::{BoundsKind, Case};
use crate::config_keys::KeyDoc;
use crate::error::ConfigError;
use crate::moo::{MoCmaConfig, MoCmaEs, MooError, Nsga2, Nsga2Config, Optimizer};
use crate::sim::audit::Physics;
use crate::sim::cost::{CostWeights, Energy};

/// The multi-objective algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// MO-CMA-ES (Igel, Hansen & Roth 2007; success rule of Voß, Hansen & Igel 2010), μ = λ.
    MoCmaEs,
    /// NSGA-II with pymoo 0.6's operators and defaults (the baseline).
    Nsga2,
}

/// The default evaluation budget of a front run.
pub const DEFAULT_MAX_EVALUATIONS: u64 = 8000;
/// The default initial step size of a front run's MO-CMA-ES, as a fraction of the box: 0.1, the
/// best median hypervolume of Case C in strict physics with the energy cap (docs/moo.md; the
/// library's test-problem default is [`crate::moo::DEFAULT_SIGMA0`] = 0.2).
pub const DEFAULT_SIGMA0: f64 = 0.1;

/// The largest population a front run accepts.
pub const MAX_POPSIZE: usize = 1000;

/// The resolved configuration of a front run (written as `config.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontConfig {
    /// Always `"front"`: tells a front run's directory from an optimisation's.
    pub command: String,
    /// Program version that made the run.
    pub version: String,
    /// Which variables are searched.
    pub case: Case,
    /// Bounds of g and l0.
    pub bounds: BoundsKind,
    /// λ1 of the cost reported for each front point (the search itself has no weights).
    pub lambda_distance: f64,
    /// K_d, the distance scale of that cost.
    pub k_distance: f64,
    /// Random seed.
    pub seed: u64,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// μ (= λ) of the MO-CMA-ES, or the population of NSGA-II.
    pub popsize: usize,
    /// Initial step size of the MO-CMA-ES, as a fraction of the (normalised) box width.
    pub sigma0: f64,
    /// Evaluation budget: generations run while the next one fits.
    pub max_evaluations: u64,
    /// The largest energy searched \[J\]: a jump that takes more is outside the front's region
    /// (default: the hypervolume's reference energy, 60 J).
    pub max_energy_j: f64,
    /// Motor and gear-ratio coordinates: discrete levels (`margin`: on their grids, with the
    /// MO-CMA-ES's floor on their spread) or rounded at decode time (`round`).
    pub discrete: DiscreteChoice,
    /// Stage-1 selection rule of the actuator table.
    pub selection: crate::actuators::Selection,
    /// Stage-1 model variant of the actuator table.
    pub variant: crate::actuators::Variant,
    /// Physics mode.
    pub physics: Physics,
    /// Perturbed models per candidate (`--robust N`; 0: the plain jump): the search's objectives
    /// are then the P10 of |X| and the P50 of the energy over them.
    #[serde(default)]
    pub robust_samples: usize,
    /// The energy of the second objective (and of the cost column): mechanical or electrical.
    /// Absent in runs made before it existed (mechanical).
    #[serde(default)]
    pub energy: Energy,
    /// Strict physics: the search's margin on the flight rise \[m\] (as `optimize`'s). Absent in
    /// runs made before it existed (0).
    #[serde(default)]
    pub rise_margin_m: f64,
}

/// The value of [`FrontConfig::command`].
pub(crate) const COMMAND: &str = "front";

/// The keys a front run is configured by, with what they mean, in the order of the command line
/// (the help text of `fivebar front` and docs/reference.md read them, with the defaults from
/// [`FrontConfig::defaults`]).
pub(crate) const KEYS: &[KeyDoc] = &[
    ("case", "Which variables are searched: nominal, A, B, C"),
    ("bounds", "Bounds of g and l0: paper or reference"),
    ("lambda_distance", "λ1 of the cost column of front.csv (the search itself has no weights)"),
    ("seed", "Random seed"),
    ("algorithm", "The multi-objective algorithm: mo-cma-es or nsga2"),
    ("popsize", "μ = λ of the MO-CMA-ES, or NSGA-II's population (even; pymoo's 100 with nsga2 unless given)"),
    ("sigma0", "Initial step size of the MO-CMA-ES as a fraction of the box"),
    ("max_evaluations", "Evaluation budget: generations run while the next one fits"),
    ("max_energy_j", "The largest energy searched (J; the hypervolume's reference): a jump that takes more is outside the front; inf searches every energy"),
    ("discrete", "Motor and gear-ratio coordinates: margin (discrete levels) or round"),
    ("selection", "Stage-1 selection rule of the actuator table (min-cost with {variant} paper unless given)"),
    ("variant", "Stage-1 model variant"),
    ("physics", "strict: DC motors within their limits, non-physical jumps infeasible; strict-ideal: the same, ideal torque source; reference: nothing rejected"),
    ("energy", "The second objective: mechanical or electrical energy; sets the default {max_energy_j} and the hypervolume's reference (60 J or 150 J)"),
    ("rise_margin_m", "Strict physics: a candidate must rise this much (m) above the audit's 1 cm minimum (docs/search.md); 0: the audit's minimum alone"),
    ("robust_samples", "Robust front: each candidate on N perturbed models, searched by the P10 of |X| and the P50 of the energy over them; 0: the plain jump"),
];

/// The help text of `key`: what it means and its default.
pub fn help(key: &str) -> String {
    crate::config_keys::help(KEYS, key, &FrontConfig::defaults(Case::C), None)
}

/// The keys as a Markdown table (docs/reference.md's), each named by `name`: default, meaning.
pub fn table(name: &dyn Fn(&str) -> String) -> String {
    crate::config_keys::table(KEYS, &FrontConfig::defaults(Case::C), None, name)
}

impl FrontConfig {
    /// The same configuration counting `energy`, with its default largest energy (the
    /// hypervolume's reference energy, [`Energy::reference_j`]).
    pub fn with_energy(mut self, energy: Energy) -> FrontConfig {
        self.energy = energy;
        self.max_energy_j = energy.reference_j();
        self
    }

    /// The same configuration with `algorithm`, and its default population (pymoo's 100 for
    /// NSGA-II).
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> FrontConfig {
        self.algorithm = algorithm;
        if algorithm == Algorithm::Nsga2 {
            self.popsize = 100;
        }
        self
    }

    /// The defaults for `case`: MO-CMA-ES with μ = λ = 20 and σ0 = 0.1 (measured in
    /// docs/moo.md), energies up to 60 J, 8000 evaluations, seed 5, the paper's bounds, discrete motors and gear
    /// grid, strict physics, the reference Stage-1 table.
    pub fn defaults(case: Case) -> FrontConfig {
        FrontConfig {
            command: COMMAND.to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            case,
            bounds: BoundsKind::Paper,
            lambda_distance: crate::sim::cost::LAMBDA_DISTANCE,
            k_distance: crate::sim::cost::K_DISTANCE,
            seed: 5,
            algorithm: Algorithm::MoCmaEs,
            popsize: crate::moo::DEFAULT_MU,
            sigma0: DEFAULT_SIGMA0,
            max_evaluations: DEFAULT_MAX_EVALUATIONS,
            max_energy_j: Energy::Mechanical.reference_j(),
            discrete: DiscreteChoice::Margin,
            selection: crate::actuators::Selection::Reference,
            variant: crate::actuators::Variant::Reference,
            physics: Physics::Strict,
            robust_samples: 0,
            energy: Energy::Mechanical,
            rise_margin_m: crate::sim::SEARCH_RISE_MARGIN_M,
        }
    }

    /// What the keys given imply for those not given: an algorithm its population
    /// ([`FrontConfig::with_algorithm`]), an energy its cap ([`FrontConfig::with_energy`]),
    /// and the paper variant selection by minimum cost.
    pub fn imply(&mut self, given: &dyn Fn(&str) -> bool) {
        if !given("popsize") && self.algorithm == Algorithm::Nsga2 {
            self.popsize = 100;
        }
        if !given("max_energy_j") {
            self.max_energy_j = self.energy.reference_j();
        }
        if !given("selection") {
            self.selection = self.variant.implied_selection();
        }
    }

    /// The configuration `keys` give (named as `config.toml` names them) over the defaults of
    /// their case (C if none), with what they imply ([`FrontConfig::imply`]); validated.
    /// `Err`: one line naming the key.
    pub fn from_keys(
        keys: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<FrontConfig, String> {
        let case = Case::from_keys(keys)?;
        let mut c = crate::config_keys::overlay(&FrontConfig::defaults(case), keys)?;
        c.imply(&|k| keys.contains_key(k));
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }

    /// Check the values.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.command != COMMAND {
            return Err(ConfigError::new(
                "command",
                format!("{:?}", self.command),
                "is not a front configuration",
            ));
        }
        CostWeights::new(self.lambda_distance)?;
        check_sigma0(self.sigma0)?;
        let min_pop = match self.algorithm {
            Algorithm::MoCmaEs => 2,
            Algorithm::Nsga2 => 4,
        };
        if !(min_pop..=MAX_POPSIZE).contains(&self.popsize) {
            return Err(ConfigError::new(
                "popsize",
                self.popsize,
                format!("must be between {min_pop} and {MAX_POPSIZE}"),
            ));
        }
        if self.algorithm == Algorithm::Nsga2 && self.popsize % 2 != 0 {
            return Err(ConfigError::new(
                "popsize",
                self.popsize,
                "must be even for nsga2 (its mating makes pairs)",
            ));
        }
        if self.max_energy_j.is_nan() || self.max_energy_j <= 0.0 {
            return Err(ConfigError::new(
                "max_energy_j",
                self.max_energy_j,
                "must be positive (joules; inf searches every energy)",
            ));
        }
        check_robust(self.robust_samples, self.physics)?;
        check_rise_margin(self.rise_margin_m)?;
        if self.max_evaluations < self.popsize as u64 {
            return Err(ConfigError::new(
                "max_evaluations",
                self.max_evaluations,
                format!(
                    "must be at least the population ({}): not even one generation fits",
                    self.popsize
                ),
            ));
        }
        Ok(())
    }

    /// The co-design part of the configuration (the problem every search shares): its robust
    /// evaluation uses perturbations common to a generation, new each generation (their
    /// statistic is not a cost here, so `stat` only names it).
    pub(crate) fn setup(&self) -> Setup {
        Setup {
            case: self.case,
            bounds: self.bounds,
            discrete: self.discrete,
            lambda_distance: self.lambda_distance,
            k_distance: self.k_distance,
            energy: self.energy,
            physics: self.physics,
            robust: (self.robust_samples > 0).then_some(Robust {
                samples: self.robust_samples,
                stat: RobustStat::Mean,
                seed: self.seed,
            }),
            max_energy_j: self.max_energy_j,
            rise_margin_m: self.rise_margin_m,
        }
    }

    /// The solver at its start.
    pub(crate) fn solver(&self) -> Result<Optimizer, MooError> {
        let space = self.setup().search_space();
        Ok(match self.algorithm {
            Algorithm::MoCmaEs => {
                let mut c = MoCmaConfig::new(space, self.seed);
                c.mu = self.popsize;
                c.sigma0 = self.sigma0;
                Optimizer::MoCmaEs(MoCmaEs::new(&c)?)
            }
            Algorithm::Nsga2 => {
                let mut c = Nsga2Config::new(space, self.seed);
                c.pop_size = self.popsize;
                Optimizer::Nsga2(Nsga2::new(&c)?)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip_through_toml() {
        let c = FrontConfig::defaults(Case::C);
        c.validate().unwrap();
        let back: FrontConfig = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
        // Every energy (`--max-energy inf`) survives the file too.
        let all = FrontConfig {
            max_energy_j: f64::INFINITY,
            ..c.clone()
        };
        all.validate().unwrap();
        let back: FrontConfig = toml::from_str(&toml::to_string(&all).unwrap()).unwrap();
        assert_eq!(back, all);
        // Case C: 13 coordinates, two motors and two gear grids discrete.
        assert_eq!(c.setup().search_space().dim(), 13);
        assert_eq!(c.setup().search_space().discrete.len(), 4);
    }

    #[test]
    fn bad_values_are_named() {
        let c = FrontConfig::defaults(Case::C);
        let bad = |f: &dyn Fn(&mut FrontConfig)| {
            let mut c = c.clone();
            f(&mut c);
            c.validate().unwrap_err()
        };
        assert_eq!(bad(&|c| c.sigma0 = 0.0).key, "sigma0");
        assert_eq!(bad(&|c| c.popsize = 1).key, "popsize");
        assert!(bad(&|c| {
            c.algorithm = Algorithm::Nsga2;
            c.popsize = 21
        })
        .problem
        .contains("even"));
        assert_eq!(bad(&|c| c.max_evaluations = 10).key, "max_evaluations");
        assert_eq!(bad(&|c| c.max_energy_j = f64::NAN).key, "max_energy_j");
        assert!(bad(&|c| c.lambda_distance = 1.5)
            .to_string()
            .contains("1.5"));
    }
}
