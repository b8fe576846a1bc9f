//! The resolved configuration of an optimisation run (`config.toml`): every value that changes
//! the result, its defaults (the published set-up, with two documented departures), its checks,
//! and what it implies for the search space, the cost and the CMA-ES.

use serde::{Deserialize, Serialize};

use crate::cmaes::{
    DiscreteMode, ExecutorConfig, Restarts, SolverConfig, StepSizeDamping, StopCriteria,
    MAX_POPSIZE,
};
use crate::codesign::sample::{Robust, RobustStat};
use crate::codesign::setup::{
    check_rise_margin, check_robust, check_sigma0, value_name as kebab, DiscreteChoice, Setup,
};
use crate::codesign::variables::{BoundsKind, Case};
use crate::config_keys::KeyDoc;
use crate::error::ConfigError;
use crate::sim::audit::Physics;
use crate::sim::cost::{CostWeights, Energy};

/// Restart strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum RestartChoice {
    /// A single CMA-ES run (the reference).
    None,
    /// IPOP: restart with doubled population.
    Ipop,
    /// BIPOP: alternate large and small populations.
    Bipop,
    /// Explore, then refine: a front phase (`front_share`), CMA-ES instances from x0 until each
    /// has found its basin, then scans of each side's actuator and local instances with the
    /// actuators held, from the best of both (docs/search.md).
    ExploreRefine,
}

/// The evaluation budget of a default run (explore-refine): 100–150 s of Case C on 2 cores
/// (measured in docs/results.md, "Search set-ups compared", and docs/search.md).
pub const DEFAULT_MAX_EVALUATIONS: u64 = 40_000;

pub use crate::codesign::setup::MAX_ROBUST_SAMPLES;

/// What `max_generations` limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GenerationLimit {
    /// The whole run, summed over restarts (runs made before per-instance limits existed, whose
    /// restarts then never came: the first instance used the whole allowance).
    #[default]
    Total,
    /// Each CMA-ES instance; with restarts the run goes on to the next one, bounded by
    /// `max_evaluations` and `max_restarts`.
    PerInstance,
}

/// The resolved configuration of a run (written as `config.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeConfig {
    /// Program version that made the run.
    pub version: String,
    /// Which variables are searched.
    pub case: Case,
    /// Bounds of g and l0.
    pub bounds: BoundsKind,
    /// λ1, the weight of distance (λ2 = 1 − λ1).
    pub lambda_distance: f64,
    /// K_d, the distance scale of the cost.
    pub k_distance: f64,
    /// Random seed.
    pub seed: u64,
    /// Population size λ.
    pub popsize: usize,
    /// Initial step size in normalised units.
    pub sigma0: f64,
    /// Generation limit, of each instance or of the whole run (`generation_limit`).
    pub max_generations: u64,
    /// What `max_generations` limits. Absent in runs made before it existed (`total`).
    #[serde(default)]
    pub generation_limit: GenerationLimit,
    /// Evaluation limit (0: none).
    pub max_evaluations: u64,
    /// Motor/gear-ratio handling.
    pub discrete: DiscreteChoice,
    /// Restart strategy.
    pub restarts: RestartChoice,
    /// Maximum number of restarts (IPOP/BIPOP).
    pub max_restarts: u32,
    /// Stage-1 selection rule of the actuator table.
    pub selection: crate::actuators::Selection,
    /// Stage-1 model variant of the actuator table.
    pub variant: crate::actuators::Variant,
    /// Physics mode. Absent in the configuration of a run made before the audit existed, which
    /// ran the reference's pipeline: such a run resumes in reference physics.
    #[serde(default = "reference_physics")]
    pub physics: Physics,
    /// Perturbed models per candidate (`--robust N`; 0: the plain cost). Absent in runs made
    /// before it existed.
    #[serde(default)]
    pub robust_samples: usize,
    /// The statistic of the perturbed costs minimised (`--robust-stat`).
    #[serde(default)]
    pub robust_stat: RobustStat,
    /// The energy of the cost: mechanical (the paper's) or electrical. Absent in runs made
    /// before it existed (mechanical).
    #[serde(default)]
    pub energy: Energy,
    /// Strict physics: every candidate below the best cost found before its generation is
    /// re-simulated at a quarter of the time step during the search, and one the check rejects
    /// is infeasible. Absent in runs made before it existed (off).
    #[serde(default)]
    pub confirm_timestep: bool,
    /// Strict physics: the search's margin on the flight rise \[m\]: a jump whose centre of mass
    /// rises less than the audit's 1 cm plus this is infeasible in the search. Absent in runs
    /// made before it existed (0).
    #[serde(default)]
    pub rise_margin_m: f64,
    /// Explore-refine: new explore instances start while fewer than this share of the
    /// optimiser's budget (the evaluation budget less the front phase's) are spent.
    #[serde(default = "defaults::explore_share")]
    pub explore_share: f64,
    /// Explore-refine: an explore instance ends when the spread of its continuous coordinates
    /// (normalised units) is below this.
    #[serde(default = "defaults::explore_tol")]
    pub explore_tol: f64,
    /// Explore-refine: explore instances after the first start at points drawn uniformly in
    /// the box instead of x0. Absent in runs made before it existed (x0).
    #[serde(default)]
    pub explore_random: bool,
    /// Explore-refine: how many of the best explore results are refined.
    #[serde(default = "defaults::refine_starts")]
    pub refine_starts: usize,
    /// Explore-refine: σ0 of a refinement (normalised units).
    #[serde(default = "defaults::refine_sigma")]
    pub refine_sigma: f64,
    /// Explore-refine: a refinement ends when its continuous spread is below this.
    #[serde(default = "defaults::refine_tol")]
    pub refine_tol: f64,
    /// Explore-refine: the evaluation allowance of one local CMA-ES of a refinement.
    #[serde(default = "defaults::refine_evals")]
    pub refine_evals: u64,
    /// Explore-refine: the share of the evaluation budget spent first on a front search (the
    /// default `fivebar front`'s MO-CMA-ES, same seed), whose best distinct points join the
    /// explore results as starts of the refinement; 0: none. Absent in runs made before it
    /// existed (none).
    #[serde(default)]
    pub front_share: f64,
    /// Explore-refine: how many of the front phase's best distinct points are starts.
    #[serde(default = "defaults::front_starts")]
    pub front_starts: usize,
    /// Explore-refine: the order of the refinements. Absent in runs made before it existed
    /// (in turn).
    #[serde(default)]
    pub schedule: ScheduleChoice,
    /// Explore-refine: how each side's motor and gear ratio are scanned. Absent in runs made
    /// before it existed (every combination).
    #[serde(default)]
    pub scan: ScanChoice,
    /// Explore-refine: the allowance of each rung of the gear-ratio ladder (each side's ratio
    /// moved 1.0, 2.0 and 3.0 either way, the legs and controller re-tuned by a short local
    /// CMA-ES) in every cycle after the halving schedule's first round; 0: no ladder. Absent in
    /// runs made before it existed (none).
    #[serde(default)]
    pub ladder_evals: u64,
    /// Explore-refine: how many random points of the legs and controller (the actuators held)
    /// get a short local CMA-ES, once in a run, before the ladder of the best start's first
    /// cycle after the halving schedule's first round; 0: none. Absent in runs made before
    /// they existed (none). Why: in Case B, the designs whose motors saturate (a spring force of
    /// 3–6 kN) form a plateau at −1.043, and designs with a spring force near 1 kN form a narrow
    /// valley that reaches −1.117; local CMA-ES from the plateau reached the valley in 2 of 48
    /// tries, about one short run in 20 from a random point does, and in the default runs a draw
    /// carried the incumbent off the plateau in 4 seeds of 5 (docs/search.md, "Draws and a
    /// smaller explore share").
    #[serde(default)]
    pub draws: usize,
    /// Explore-refine: the allowance of each draw's local CMA-ES.
    #[serde(default = "defaults::draw_evals")]
    pub draw_evals: u64,
}

/// The ladder's geometry on the 0.1 grid of gear ratios: rungs 1.0 apart, up to 3.0 away.
const LADDER_STEP: usize = 10;
const LADDER_RADIUS: usize = 30;

/// The order of explore-refine's refinements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ScheduleChoice {
    /// Each start refined to the end, one after the other.
    #[default]
    InTurn,
    /// One refinement cycle for every start, then their results refined to the end, best
    /// first, while the budget lasts.
    Halving,
}

/// How explore-refine scans a side's motor and gear ratio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ScanChoice {
    /// Every motor at every gear ratio (6 × 211 points).
    #[default]
    Full,
    /// Every motor at every fifth gear ratio, then the ratios within 0.4 of the three best of
    /// those (6 × 43 + at most 24 points).
    Coarse,
}

/// The coarse scan's stride (every fifth ratio: 0.5 apart) and how many of its best points are
/// looked at closer.
const COARSE_SCAN: crate::cmaes::CoarseScan = crate::cmaes::CoarseScan { stride: 5, keep: 3 };

/// The defaults of the explore-refine keys (also for configurations written before them).
mod defaults {
    pub(crate) fn explore_share() -> f64 {
        0.25
    }
    pub(crate) fn explore_tol() -> f64 {
        0.02
    }
    pub(crate) fn refine_starts() -> usize {
        5
    }
    pub(crate) fn refine_sigma() -> f64 {
        0.03
    }
    pub(crate) fn refine_tol() -> f64 {
        1e-3
    }
    pub(crate) fn refine_evals() -> u64 {
        2000
    }
    pub(crate) fn front_starts() -> usize {
        5
    }
    pub(crate) fn draw_evals() -> u64 {
        160
    }
}

/// The front phase's share of the budget in a default run: 8000 of 40 000, the default
/// `fivebar front`'s budget (docs/search.md, "Front starts, halving and the ladder, without the draws").
pub(crate) const DEFAULT_FRONT_SHARE: f64 = 0.2;

/// The physics of runs made before the audit existed.
fn reference_physics() -> Physics {
    Physics::Reference
}

/// The keys a run is configured by, with what they mean, in the order of the command line (the
/// help text of `fivebar optimize` and docs/reference.md's table of defaults read them, with the
/// defaults from [`OptimizeConfig::defaults`]).
pub(crate) const KEYS: &[KeyDoc] = &[
    ("case", "Which variables are optimised: nominal (controller and z0), A (legs), B (actuators), C (everything)"),
    ("bounds", "Bounds of g and l0: paper (g 4–25, l0 0.2–7) or reference (the published code's: g 4–35, l0 0–10)"),
    ("lambda_distance", "Weight λ1 of distance in the cost (λ2 = 1 − λ1); the published Nominal and A runs behave as if λ1 ≈ 0.99 (docs/paper.md)"),
    ("seed", "Random seed"),
    ("popsize", "Population size λ of the CMA-ES instances (ipop and bipop change it at each restart)"),
    ("sigma0", "Initial step size in normalised units"),
    ("max_generations", "Generation limit of each CMA-ES instance (without restarts: of the run)"),
    ("max_evaluations", "Evaluation budget of the whole run (0: none); explore-refine stops at it exactly, the other strategies after the generation that reaches it"),
    ("discrete", "Motor and gear-ratio coordinates: margin (CMA-ES with margin) or round (plain rounding at decode time, as the reference)"),
    ("restarts", "Search strategy: explore-refine (front phase, explore instances, actuator scans, local refinements; docs/search.md), or none, ipop or bipop"),
    ("max_restarts", "Most restarts of ipop and bipop"),
    ("selection", "Stage-1 selection rule of the actuator table (min-cost with {variant} paper unless given)"),
    ("variant", "Stage-1 model variant"),
    ("physics", "strict: DC motors within their limits, non-physical jumps infeasible; strict-ideal: the same, ideal torque source; reference: the published pipeline"),
    ("energy", "The energy E of the cost: mechanical (the paper's positive work at the hips) or electrical (what the motors draw); both are reported"),
    ("robust_samples", "Robust co-design: a candidate's cost is a statistic over N perturbed models (those of `fivebar robustness`); 0: the plain cost"),
    ("robust_stat", "The statistic of the perturbed costs: mean, or p10 (the cost of the worst 10 %)"),
    ("confirm_timestep", "Strict physics: re-simulate each new best at a quarter of the time step; one the check rejects is infeasible"),
    ("rise_margin_m", "Strict physics: a candidate must rise this much (m) above the audit's 1 cm minimum (docs/search.md); 0: the audit's minimum alone"),
    ("explore_share", "explore-refine: new explore instances start while fewer than this share of the optimiser's budget ({max_evaluations} less the front phase's) are spent"),
    ("explore_tol", "explore-refine: an explore instance ends when the spread (standard deviation) of its continuous coordinates, in normalised units, is below this"),
    ("explore_random", "explore-refine: explore instances after the first start at points drawn uniformly in the box instead of x0"),
    ("refine_starts", "explore-refine: how many of the best explore results start refinements (one per motor pair and ratio third under halving)"),
    ("refine_sigma", "explore-refine: initial step size of a refinement, in normalised units"),
    ("refine_tol", "explore-refine: a refinement ends when its continuous spread is below this"),
    ("refine_evals", "explore-refine: the evaluation allowance of one local CMA-ES of a refinement"),
    ("front_share", "explore-refine: the share of {max_evaluations} spent first on a front search whose best points are starts; 0: none (default with {robust_samples} > 0)"),
    ("front_starts", "explore-refine: how many of the front phase's best distinct points (motor pair, ratio third or direction) are starts"),
    ("schedule", "explore-refine: halving (one cycle per start, then the best refined to the end) or in-turn (each start to the end, then explore)"),
    ("scan", "explore-refine: coarse (every motor at every fifth ratio, then near the three best) or full (every motor and ratio)"),
    ("ladder_evals", "explore-refine: the allowance of each rung of the gear-ratio ladder (each ratio moved ±1, ±2, ±3, legs and controller re-tuned); 0: none"),
    ("draws", "explore-refine: random legs-and-controller points, actuators held, each tuned by {draw_evals} evaluations once in a run; 0: none"),
    ("draw_evals", "explore-refine: the evaluation allowance of each draw's local CMA-ES"),
];

/// The help text of `key`: what it means, its default and, where it differs, the published
/// set-up's ([`OptimizeConfig::reference`]).
pub fn help(key: &str) -> String {
    crate::config_keys::help(
        KEYS,
        key,
        &OptimizeConfig::defaults(Case::C),
        Some(("the published set-up", &OptimizeConfig::reference(Case::C))),
    )
}

/// The keys as a Markdown table (docs/reference.md's), each named by `name`: default, the published
/// set-up's value where it differs (in a column headed `preset`, as the caller names the
/// published set-up), meaning.
pub fn table(name: &dyn Fn(&str) -> String, preset: &str) -> String {
    crate::config_keys::table(
        KEYS,
        &OptimizeConfig::defaults(Case::C),
        Some((preset, &OptimizeConfig::reference(Case::C))),
        name,
    )
}

impl OptimizeConfig {
    /// The default set-up for `case`: the published one of stage2-jump.md §8.3 (the reference's
    /// x0 in physical units, σ0 0.1, λ 8, seed 5, λ1 0.55, K_d 20, pycma's termination
    /// defaults) except for deliberate departures: the paper's bounds, CMA-ES with margin for
    /// the discrete coordinates (the reference: its code's bounds and rounding), and the
    /// explore-refine search within [`DEFAULT_MAX_EVALUATIONS`] evaluations (λ 16, a front
    /// phase on a fifth of them, coarse-to-fine scans, the halving schedule, the quarter-step
    /// confirmation; the reference: one run of 1000 generations, whose result depends on the
    /// seed far more than on anything else; see docs/search.md).
    pub fn defaults(case: Case) -> OptimizeConfig {
        OptimizeConfig {
            version: env!("CARGO_PKG_VERSION").to_string(),
            case,
            bounds: BoundsKind::Paper,
            lambda_distance: crate::sim::cost::LAMBDA_DISTANCE,
            k_distance: crate::sim::cost::K_DISTANCE,
            seed: 5,
            popsize: 16,
            sigma0: 0.1,
            max_generations: 1000,
            generation_limit: GenerationLimit::PerInstance,
            max_evaluations: DEFAULT_MAX_EVALUATIONS,
            discrete: DiscreteChoice::Margin,
            restarts: RestartChoice::ExploreRefine,
            max_restarts: 9,
            selection: crate::actuators::Selection::Reference,
            variant: crate::actuators::Variant::Reference,
            physics: Physics::Strict,
            robust_samples: 0,
            robust_stat: RobustStat::Mean,
            energy: Energy::Mechanical,
            confirm_timestep: true,
            rise_margin_m: crate::sim::SEARCH_RISE_MARGIN_M,
            // Of the optimiser's budget after the front phase: 4800 of 32 000, so that the
            // draws (6400) and the continuation's cycles fit (0.3 left Case B's continuation
            // without the budget for a cycle after its draws; docs/search.md, "Draws").
            explore_share: 0.15,
            explore_tol: defaults::explore_tol(),
            explore_random: false,
            refine_starts: defaults::refine_starts(),
            refine_sigma: defaults::refine_sigma(),
            refine_tol: defaults::refine_tol(),
            refine_evals: 1000,
            front_share: DEFAULT_FRONT_SHARE,
            front_starts: defaults::front_starts(),
            schedule: ScheduleChoice::Halving,
            scan: ScanChoice::Coarse,
            ladder_evals: 320,
            draws: 40,
            draw_evals: defaults::draw_evals(),
        }
    }

    /// The published set-up (`--preset reference`): a single CMA-ES run of 1000 generations
    /// with the published code's bounds and rounding (stage2-jump.md §8.3), in strict physics.
    pub fn reference(case: Case) -> OptimizeConfig {
        OptimizeConfig {
            bounds: BoundsKind::Reference,
            discrete: DiscreteChoice::Round,
            restarts: RestartChoice::None,
            popsize: 8,
            max_generations: 1000,
            max_evaluations: 0,
            confirm_timestep: false,
            rise_margin_m: 0.0,
            front_share: 0.0,
            ..OptimizeConfig::defaults(case)
        }
    }

    /// What the keys given imply for those not given: a robust search has no front phase (the
    /// front phase searches the plain jump) unless `front_share` is given, and the paper
    /// variant selects by minimum cost unless `selection` is given.
    pub fn imply(&mut self, given: &dyn Fn(&str) -> bool) {
        if !given("front_share") && self.robust_samples > 0 {
            self.front_share = 0.0;
        }
        if !given("selection") {
            self.selection = self.variant.implied_selection();
        }
    }

    /// The configuration `keys` give (named as `config.toml` names them) over the defaults of
    /// their case (C if none), or over the published set-up's with `reference`, with what they
    /// imply ([`OptimizeConfig::imply`]); validated. `Err`: one line naming the key.
    pub fn from_keys(
        keys: &serde_json::Map<String, serde_json::Value>,
        reference: bool,
    ) -> Result<OptimizeConfig, String> {
        let case = Case::from_keys(keys)?;
        let base = if reference {
            OptimizeConfig::reference(case)
        } else {
            OptimizeConfig::defaults(case)
        };
        let mut c = crate::config_keys::overlay(&base, keys)?;
        c.imply(&|k| keys.contains_key(k));
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }

    /// Check the values.
    pub fn validate(&self) -> Result<(), ConfigError> {
        CostWeights::new(self.lambda_distance)?;
        check_sigma0(self.sigma0)?;
        if !(2..=MAX_POPSIZE).contains(&self.popsize) {
            return Err(ConfigError::new(
                "popsize",
                self.popsize,
                format!("must be between 2 and {MAX_POPSIZE}"),
            ));
        }
        if self.max_generations == 0 {
            return Err(ConfigError::new(
                "max_generations",
                "",
                "must be at least 1",
            ));
        }
        check_robust(self.robust_samples, self.physics)?;
        check_rise_margin(self.rise_margin_m)?;
        if !(self.explore_share > 0.0 && self.explore_share <= 1.0) {
            return Err(ConfigError::new(
                "explore_share",
                self.explore_share,
                "must be in (0, 1]",
            ));
        }
        for (key, v) in [
            ("explore_tol", self.explore_tol),
            ("refine_sigma", self.refine_sigma),
            ("refine_tol", self.refine_tol),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(ConfigError::new(key, v, "must be in (0, 1]"));
            }
        }
        if self.refine_evals == 0 {
            return Err(ConfigError::new("refine_evals", 0, "must be at least 1"));
        }
        if self.draw_evals == 0 {
            return Err(ConfigError::new("draw_evals", 0, "must be at least 1"));
        }
        if self.refine_starts == 0 {
            return Err(ConfigError::new("refine_starts", 0, "must be at least 1"));
        }
        if !(0.0..1.0).contains(&self.front_share) {
            return Err(ConfigError::new(
                "front_share",
                self.front_share,
                "must be in [0, 1)",
            ));
        }
        if self.front_share > 0.0 && self.robust_samples > 0 {
            return Err(ConfigError::new(
                "front_share",
                self.front_share,
                "must be 0 with {robust_samples} (the front phase searches the plain jump)",
            ));
        }
        if self.restarts != RestartChoice::None
            && self.generation_limit == GenerationLimit::PerInstance
            && self.max_evaluations == 0
        {
            return Err(ConfigError::new(
                "restarts",
                kebab(&self.restarts),
                "needs {max_evaluations}, the budget of the whole run ({max_generations} limits each instance)",
            ));
        }
        Ok(())
    }

    /// The co-design part of the configuration (the problem every search shares).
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
                stat: self.robust_stat,
                seed: self.seed,
            }),
            max_energy_j: f64::INFINITY,
            rise_margin_m: self.rise_margin_m,
        }
    }

    /// The co-design problem the run searches, on the actuator table `table`.
    pub fn problem(
        &self,
        table: std::sync::Arc<crate::actuators::ActuatorTable>,
    ) -> crate::codesign::problem::CodesignProblem {
        crate::codesign::problem::CodesignProblem {
            confirm_timestep: self.confirm_timestep,
            ..self.setup().problem(table)
        }
    }

    /// Whether the run begins with a front phase (explore-refine with a front share), and its
    /// evaluation budget: the share of the whole budget, in whole generations of the front's
    /// population (0: none).
    pub(crate) fn front_evaluations(&self) -> u64 {
        if self.restarts != RestartChoice::ExploreRefine || self.front_share <= 0.0 {
            return 0;
        }
        let mu = crate::moo::DEFAULT_MU as u64;
        let share = (self.front_share * self.max_evaluations as f64).floor() as u64;
        share / mu * mu
    }

    /// The front phase's configuration: the default `fivebar front` of this case, seed,
    /// bounds, discrete handling, Stage-1 table, physics and energy, on the phase's budget.
    pub(crate) fn front_config(&self) -> crate::front::config::FrontConfig {
        let mut f = crate::front::config::FrontConfig {
            bounds: self.bounds,
            lambda_distance: self.lambda_distance,
            k_distance: self.k_distance,
            seed: self.seed,
            max_evaluations: self.front_evaluations(),
            discrete: self.discrete,
            selection: self.selection,
            variant: self.variant,
            physics: self.physics,
            rise_margin_m: self.rise_margin_m,
            ..crate::front::config::FrontConfig::defaults(self.case)
        };
        f = f.with_energy(self.energy);
        f
    }

    /// The CMA-ES configuration. Under explore-refine with margin, the scan groups are each
    /// side's motor and gear ratio: each ratio has its own gearbox, with its own mass and
    /// efficiency, so neighbouring ratios are not neighbours in the cost and a local search
    /// along the ratio grid does not cross them; the refinement holds them and searches the legs
    /// and the controller.
    pub fn executor_config(&self) -> ExecutorConfig {
        let setup = self.setup();
        ExecutorConfig {
            solver: SolverConfig {
                popsize: Some(self.popsize),
                discrete_mode: match self.discrete {
                    DiscreteChoice::Round => DiscreteMode::Round,
                    DiscreteChoice::Margin => DiscreteMode::Margin { alpha: None },
                },
                damping: StepSizeDamping::Tutorial,
                ..SolverConfig::new(setup.space().x0(), self.sigma0, self.seed)
            }
            .with_space(&setup.search_space()),
            stop: {
                // A single instance: both readings of the limit are the same global limit (the
                // reference's maxiter), so runs without restarts are exactly as before.
                let per_instance = self.generation_limit == GenerationLimit::PerInstance
                    && self.restarts != RestartChoice::None;
                StopCriteria {
                    max_generations: (!per_instance).then_some(self.max_generations),
                    max_run_generations: per_instance.then_some(self.max_generations),
                    // The front phase's evaluations come first, out of the same budget.
                    max_evaluations: (self.max_evaluations > 0)
                        .then_some(self.max_evaluations - self.front_evaluations()),
                    ..StopCriteria::default()
                }
            },
            restarts: match self.restarts {
                RestartChoice::None => Restarts::None,
                RestartChoice::Ipop => Restarts::Ipop {
                    max_restarts: self.max_restarts,
                },
                RestartChoice::Bipop => Restarts::Bipop {
                    max_restarts: self.max_restarts,
                },
                RestartChoice::ExploreRefine => Restarts::ExploreRefine,
            },
            explore_refine: (self.restarts == RestartChoice::ExploreRefine).then(|| {
                crate::cmaes::ExploreRefine {
                    explore_share: self.explore_share,
                    explore_tol: self.explore_tol,
                    explore_random: self.explore_random,
                    refine_starts: self.refine_starts,
                    refine_sigma: self.refine_sigma,
                    refine_tol: self.refine_tol,
                    refine_evals: self.refine_evals,
                    refine_fixed: {
                        let mut f: Vec<usize> = match self.discrete {
                            DiscreteChoice::Margin => setup.space().actuator_groups().concat(),
                            DiscreteChoice::Round => setup.space().motor_positions(),
                        };
                        f.sort_unstable();
                        f
                    },
                    scan_groups: match self.discrete {
                        DiscreteChoice::Margin => setup.space().actuator_groups(),
                        DiscreteChoice::Round => Vec::new(),
                    },
                    scan_coarse: (self.scan == ScanChoice::Coarse).then_some(COARSE_SCAN),
                    ladder: (self.ladder_evals > 0).then_some(crate::cmaes::Ladder {
                        step: LADDER_STEP,
                        radius: LADDER_RADIUS,
                        evals: self.ladder_evals,
                    }),
                    draws: (self.draws > 0).then_some(crate::cmaes::Draws {
                        count: self.draws,
                        evals: self.draw_evals,
                    }),
                    schedule: match self.schedule {
                        ScheduleChoice::InTurn => crate::cmaes::Schedule::InTurn,
                        ScheduleChoice::Halving => crate::cmaes::Schedule::Halving,
                    },
                }
            }),
        }
    }
}
