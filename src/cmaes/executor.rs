//! The executor: owns the optimisation loop (parallel evaluation in population order,
//! observers, termination, IPOP/BIPOP restarts, stop flag) and its serialisable state.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::margin::Discrete;
use super::problem::{CmaesError, ObserverError, Problem};
use super::solver::{Best, CmaEs, SolverConfig, StopCriteria, Termination};

/// Restart strategy after a per-run termination criterion (TolFun, TolX, Stagnation, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Restarts {
    /// A single run.
    #[default]
    None,
    /// IPOP (Auger & Hansen, CEC 2005): restart from x0 with σ0 and the population size
    /// doubled each time, at most `max_restarts` times.
    Ipop {
        /// Maximal number of restarts.
        max_restarts: u32,
    },
    /// BIPOP (Hansen, GECCO 2009 workshop): alternate between the IPOP regime (doubling λ) and
    /// a small-population regime with λ_s = ⌊λ0 (λ_l/(2 λ0))^{U²}⌋, σ = σ0·10^{−2U},
    /// U ~ U(0, 1), where λ_l is the current large population; the regime that has used fewer
    /// evaluations runs next, and a small run may use at most half the evaluations of the last
    /// large run. At most `max_restarts` restarts in total.
    Bipop {
        /// Maximal number of restarts (both regimes).
        max_restarts: u32,
    },
    /// Explore, then refine ([`ExploreRefine`], in [`ExecutorConfig::explore_refine`]): CMA-ES
    /// instances from x0 until each has found a basin, then local instances from the best of
    /// them with some coordinates held fixed. Needs an evaluation budget; `max_restarts` does
    /// not apply.
    ExploreRefine,
}

/// The parameters of [`Restarts::ExploreRefine`].
///
/// **Exploration.** CMA-ES instances of the first run's λ and σ0, each from x0 on its own
/// random stream, each ending as soon as the spread of its continuous coordinates
/// ([`CmaEs::continuous_spread`]) is below `explore_tol` (or at any other criterion): it has
/// found its basin. New explore instances start while fewer than `explore_share` of the budget
/// are spent; the best point of each goes to the archive.
///
/// **Refinement** of the `refine_starts` best archived points, one after the other, each in
/// cycles: for each group of `scan_groups` in turn, every combination of the group's grid
/// levels is evaluated with the other coordinates at the incumbent (one generation), and the
/// best becomes the incumbent; then a local CMA-ES (same λ, σ0 `refine_sigma`, at most
/// `refine_evals` evaluations) searches the other coordinates with `refine_fixed` held at the
/// incumbent's values, until its spread is below `refine_tol`. A cycle that improves the
/// incumbent by more than [`CYCLE_GAIN`] (relative) is followed by another. When every start is
/// refined and budget remains, one more explore instance runs and its best is refined if it
/// ranks among the `refine_starts` best of the archive; and so on until the budget is spent.
///
/// Scans are for coordinates whose neighbours on the grid are not their neighbours in the
/// cost: in the co-design, a motor and its gear ratio (each ratio has its own gearbox, with its
/// own mass and efficiency).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExploreRefine {
    /// Share of the evaluation budget under which new explore instances start, in (0, 1].
    pub explore_share: f64,
    /// An explore instance ends when its continuous spread is below this.
    pub explore_tol: f64,
    /// Explore instances after the first start from points drawn uniformly in the bounds
    /// instead of x0 (absent in configurations written before it existed: x0).
    #[serde(default)]
    pub explore_random: bool,
    /// How many of the best archived points are refined (≥ 1).
    pub refine_starts: usize,
    /// σ0 of the refinement's CMA-ES instances.
    pub refine_sigma: f64,
    /// A refinement instance ends when its continuous spread is below this.
    pub refine_tol: f64,
    /// Evaluation allowance of one refinement instance.
    pub refine_evals: u64,
    /// Coordinates held at the incumbent's values by the refinement's CMA-ES, ascending.
    pub refine_fixed: Vec<usize>,
    /// Groups of discrete coordinates scanned jointly (every combination of their levels).
    pub scan_groups: Vec<Vec<usize>>,
    /// Scan coarse to fine instead of every combination (absent in configurations written
    /// before it existed: every combination).
    #[serde(default)]
    pub scan_coarse: Option<CoarseScan>,
    /// The order in which the starts are refined (absent in configurations written before it
    /// existed: in turn).
    #[serde(default)]
    pub schedule: Schedule,
    /// Rungs of a ladder in every cycle but the halving schedule's first round (absent in
    /// configurations written before it existed: none).
    #[serde(default)]
    pub ladder: Option<Ladder>,
    /// Draws before the first such ladder (absent in configurations written before they
    /// existed: none).
    #[serde(default)]
    pub draws: Option<Draws>,
}

/// Short local CMA-ES instances from random points of the refinement's free coordinates,
/// once in a run: after the scans of the first cycle that is not a first-round cycle of the
/// halving schedule (the best start's, when the schedule is halving), before its ladder.
/// Each draw holds `refine_fixed` at the incumbent's values and sets every other coordinate
/// uniformly in its bounds (from the executor's own stream, so a resumed run draws the same);
/// its local CMA-ES has the refinement's σ0 and `evals` evaluations. A draw that beats the
/// incumbent becomes it; one that does not is dropped (it has the incumbent's label).
///
/// Why: a refinement's local CMA-ES only looks near its incumbent, and the cost can hold a
/// broad plateau beside a narrow valley. In Case B, the designs whose motors saturate (a
/// spring force of 3–6 kN) form a plateau at −1.043, and designs with a spring force near 1 kN
/// form a narrow valley that reaches −1.117. Local CMA-ES from the plateau reached the valley
/// in 2 of 48 tries; about one short run in 20 from a random point does, and in the default
/// runs a draw carried the incumbent off the plateau in 4 seeds of 5 (docs/search.md, "Draws
/// and a smaller explore share").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Draws {
    /// How many points are drawn (≥ 1).
    pub count: usize,
    /// The evaluation allowance of each draw's local CMA-ES (≥ 1).
    pub evals: u64,
}

/// A ladder along each scan group's **last** coordinate, between a cycle's scans and its local
/// CMA-ES: for each group in turn, that coordinate moved to each level `step`, 2·`step`, … up to
/// `radius` levels away from the incumbent's (nearest first, below before above), each followed
/// by a short local CMA-ES (`evals`, the refinement's σ0, the fixed coordinates held at the
/// rung's values). A scan holds the other coordinates at the incumbent's, so it ranks a gear
/// ratio by the cost it has with the incumbent's legs and controller; a rung re-tunes them for
/// it first. A rung that beats the incumbent becomes it; one that does not is queued as a start
/// of its own (ranked by its cost; one per [`Problem::start_key`], and none of a label already
/// refined after the first round), since a few hundred evaluations only begin its re-tuning.
/// For the co-design's 0.1 grid of gear ratios with step 10 and radius 30: 6 rungs a side, 1.0
/// to 3.0 away (docs/search.md, "The ladder").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ladder {
    /// Levels between rungs (≥ 1).
    pub step: usize,
    /// The farthest rung, in levels (≥ `step`).
    pub radius: usize,
    /// The evaluation allowance of each rung's local CMA-ES (≥ 1).
    pub evals: u64,
}

/// A scan of a group in two generations: every combination with the group's **last**
/// coordinate at every `stride`-th of its levels (the first and the last level included), then,
/// around each of the `keep` best of those, that coordinate's levels within `stride − 1` of it
/// (the group's other coordinates held at that point's, each point evaluated once). For a motor
/// and its 211 gear ratios with stride 5 and keep 3: 6 × 43 + at most 24 points instead of
/// 6 × 211.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CoarseScan {
    /// Every `stride`-th level first (≥ 2).
    pub stride: usize,
    /// How many of the coarse points are looked at closer (≥ 1).
    pub keep: usize,
}

/// The order in which [`Restarts::ExploreRefine`] refines its starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Schedule {
    /// Each start refined to the end (cycles while they gain), one after the other.
    #[default]
    InTurn,
    /// One cycle for every start, then their results refined to the end in turn, best first,
    /// while the budget lasts (successive halving in one step: many starts get a look, the
    /// budget goes to the promising ones first). Starts, and results, with the same
    /// [`Problem::start_key`] are refined once (the best of them).
    Halving,
}

/// A refinement cycle that lowers the incumbent's cost by more than this share of its
/// magnitude (at least 1e-9 absolute) is followed by another.
pub const CYCLE_GAIN: f64 = 1e-2;

/// The largest scan (combinations of one group's levels) [`Restarts::ExploreRefine`] accepts.
pub const MAX_SCAN: usize = 100_000;

/// What an instance is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Role {
    /// The first run or a restart of none/IPOP/BIPOP (runs written before roles existed).
    #[default]
    Restart,
    /// An exploration instance of [`Restarts::ExploreRefine`].
    Explore,
    /// A refinement instance of [`Restarts::ExploreRefine`].
    Refine,
    /// A scan of one group of discrete coordinates ([`ExploreRefine::scan_groups`]): a single
    /// generation of every combination of their levels.
    Scan,
    /// Another search run by the caller before this one, whose best points were added as
    /// starts ([`ExecutorState::add_starts`]); the executor never runs one itself.
    Front,
}

/// The refinement in progress ([`Restarts::ExploreRefine`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Refinement {
    /// The best point of this refinement so far.
    incumbent: Best,
    /// The incumbent's cost when the current cycle began.
    cycle_start: f64,
    /// The scan group being evaluated (when the role is [`Role::Scan`]).
    group: usize,
    /// The scan being evaluated is the fine stage of a coarse-to-fine scan.
    #[serde(default)]
    fine: bool,
    /// This refinement ends after its first cycle ([`Schedule::Halving`]'s first round).
    #[serde(default)]
    one_cycle: bool,
    /// The current cycle's ladder ([`ExploreRefine::ladder`]): each rung's coordinate and level.
    #[serde(default)]
    rungs: Vec<(usize, f64)>,
    /// The current cycle's draws ([`ExploreRefine::draws`]), run before its rungs: full points,
    /// whose `refine_fixed` coordinates are replaced by the incumbent's when a draw begins.
    #[serde(default)]
    draws: Vec<Vec<f64>>,
    /// The rung being run (an index into `draws`, then into `rungs`), if one is.
    #[serde(default)]
    rung: Option<usize>,
}

/// Factor by which IPOP (and BIPOP's large regime) increases λ at each restart (IPOP paper).
const POPSIZE_FACTOR: f64 = 2.0;

/// λ of the k-th population increase: ⌊λ0 · 2^k⌋ where, as in pycma, λ0 is the unrounded
/// default 4 + 3 ln n when no population size is given (n = 10: 10, 21, 43, 87, 174, …).
fn ipop_popsize(cfg: &SolverConfig, k: u32) -> usize {
    let base = match cfg.popsize {
        Some(p) => p as f64,
        None => 4.0 + 3.0 * (cfg.x0.len().max(1) as f64).ln(),
    };
    (base * POPSIZE_FACTOR.powi(k as i32)).floor() as usize
}

/// Everything an optimisation needs (plain data, serialisable; written next to results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExecutorConfig {
    /// The first run's configuration (x0, σ0, λ, seed, bounds, discrete coordinates).
    pub solver: SolverConfig,
    /// Termination criteria.
    pub stop: StopCriteria,
    /// Restart strategy.
    pub restarts: Restarts,
    /// The parameters of [`Restarts::ExploreRefine`] (absent otherwise, and in configurations
    /// written before it existed).
    #[serde(default)]
    pub explore_refine: Option<ExploreRefine>,
}

/// Summary of one CMA-ES instance (the first run or a restart).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Population size λ.
    pub popsize: usize,
    /// Initial step size.
    pub sigma0: f64,
    /// Whether this was a BIPOP small-population run.
    pub small_regime: bool,
    /// Generations of this instance.
    pub generations: u64,
    /// Evaluations of this instance.
    pub evaluations: u64,
    /// Best finite cost of this instance.
    pub best_f: Option<f64>,
    /// Why it stopped.
    pub termination: Termination,
    /// What it was for.
    #[serde(default)]
    pub role: Role,
    /// The coordinates it held fixed, with their values.
    #[serde(default)]
    pub fixed: Vec<(usize, f64)>,
    /// Which local CMA-ES of a refinement it was (absent in runs written before it existed:
    /// a cycle's own).
    #[serde(default)]
    pub step: Step,
}

/// Which local CMA-ES of a refinement ([`Role::Refine`]) an instance was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Step {
    /// A cycle's own local CMA-ES from its incumbent (and every instance of another role).
    #[default]
    Local,
    /// A rung of a ladder ([`Ladder`]).
    Rung,
    /// A draw ([`Draws`]).
    Draw,
}

/// The complete state of an optimisation: configuration, current solver (RNG included),
/// restart bookkeeping, totals and the best point. Serialise it to checkpoint, and pass it to
/// [`Executor::resume`] to continue exactly as an uninterrupted run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExecutorState {
    config: ExecutorConfig,
    solver: CmaEs,
    /// Number of restarts done (index of the current instance).
    run_index: u32,
    small_regime: bool,
    /// λ of the last large-regime (or IPOP) instance.
    large_popsize: usize,
    /// Number of population increases done (large regime).
    large_doublings: u32,
    evals_large: u64,
    evals_small: u64,
    last_large_evals: u64,
    /// Evaluation allowance of the current instance (BIPOP small regime).
    run_budget: Option<u64>,
    /// RNG of the restart strategy (BIPOP draws), separate from the solvers' streams.
    rng: ChaCha8Rng,
    evaluations: u64,
    generations: u64,
    best: Option<Best>,
    runs: Vec<RunSummary>,
    finished: Option<Termination>,
    /// What the current instance is for.
    #[serde(default)]
    role: Role,
    /// The coordinates the current instance holds fixed (index in x, value), ascending: its
    /// solver searches the others.
    #[serde(default)]
    fixed: Vec<(usize, f64)>,
    /// The best point of every finished explore instance, in order.
    #[serde(default)]
    archive: Vec<Best>,
    /// Archived points waiting for their refinement, best first.
    #[serde(default)]
    refine_queue: Vec<Best>,
    /// The refinement in progress.
    #[serde(default)]
    refinement: Option<Refinement>,
    /// The points of the current scan (when the role is [`Role::Scan`]).
    #[serde(default)]
    scan: Vec<Vec<f64>>,
    /// Points known from elsewhere ([`ExecutorState::add_starts`]), refined with the best
    /// explore results when the exploration ends.
    #[serde(default)]
    starts: Vec<Best>,
    /// [`Schedule::Halving`]: the first round (one cycle per start) is under way.
    #[serde(default)]
    first_round: bool,
    /// [`Schedule::Halving`]: the results of the first round's refinements, in order.
    #[serde(default)]
    round_results: Vec<Best>,
    /// The labels ([`Problem::start_key`]) of the refinements begun after the halving
    /// schedule's first round: a rung's result of one of them is not proposed again.
    #[serde(default)]
    refined_labels: Vec<Vec<i64>>,
    /// [`ExploreRefine::draws`] were drawn (they are drawn once in a run).
    #[serde(default)]
    drawn: bool,
}

impl ExecutorState {
    /// The configuration.
    pub fn config(&self) -> &ExecutorConfig {
        &self.config
    }
    /// The current CMA-ES instance.
    pub fn solver(&self) -> &CmaEs {
        &self.solver
    }
    /// Number of restarts done so far.
    pub fn restarts(&self) -> u32 {
        self.run_index
    }
    /// Total evaluations (all instances).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
    /// Total generations (all instances).
    pub fn generations(&self) -> u64 {
        self.generations
    }
    /// Check that a deserialised state is one a run can continue from (see
    /// [`CmaEs::check_state`]); a checkpoint edited by hand may not be.
    pub fn check(&self) -> Result<(), String> {
        let n = self.config.solver.x0.len();
        if self.role == Role::Scan {
            if self.scan.is_empty() || self.scan.iter().any(|x| x.len() != n) {
                return Err(format!("a scan without points of dimension {n}"));
            }
            if self.refinement.is_none() {
                return Err("a scan outside a refinement".into());
            }
        } else if self.solver.dim() + self.fixed.len() != n {
            return Err(format!(
                "the solver has dimension {} and {} fixed coordinates, the configuration {n}",
                self.solver.dim(),
                self.fixed.len(),
            ));
        }
        if self.fixed.iter().any(|&(i, v)| i >= n || !v.is_finite())
            || self.fixed.windows(2).any(|w| w[0].0 >= w[1].0)
        {
            return Err(
                "the fixed coordinates are not ascending indices with finite values".into(),
            );
        }
        if self.solver.evaluations() > self.evaluations {
            return Err("the solver counts more evaluations than the run".into());
        }
        if self
            .starts
            .iter()
            .chain(&self.round_results)
            .chain(&self.refine_queue)
            .any(|b| b.x.len() != n || !b.f.is_finite())
        {
            return Err(format!(
                "a start that is not a point of dimension {n} with a finite cost"
            ));
        }
        self.solver.check_state()
    }

    /// Add points known from elsewhere (another search's best, with their costs on this
    /// problem) as starts of [`Restarts::ExploreRefine`]'s refinement: when the exploration
    /// ends they are ranked with its best results and refined with them. Only before the
    /// exploration has ended.
    pub fn add_starts(&mut self, starts: Vec<Best>) -> Result<(), CmaesError> {
        let n = self.config.solver.x0.len();
        if self.config.restarts != Restarts::ExploreRefine {
            return Err(CmaesError::Config(
                "starts from elsewhere need explore-refine".into(),
            ));
        }
        if self.role != Role::Explore || self.runs.iter().any(|r| r.role != Role::Explore) {
            return Err(CmaesError::Config(
                "starts can only be added while the exploration lasts".into(),
            ));
        }
        if let Some(b) = starts.iter().find(|b| b.x.len() != n || !b.f.is_finite()) {
            return Err(CmaesError::Config(format!(
                "a start of dimension {} with cost {} (the problem has dimension {n})",
                b.x.len(),
                b.f
            )));
        }
        self.starts.extend(starts);
        Ok(())
    }
    /// Best point over all instances.
    pub fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }
    /// Summaries of the finished instances.
    pub fn runs(&self) -> &[RunSummary] {
        &self.runs
    }
    /// The final termination reason, once the optimisation has ended.
    pub fn finished(&self) -> Option<Termination> {
        self.finished
    }
    /// What the current instance is for.
    pub fn role(&self) -> Role {
        self.role
    }

    /// The point of the whole space for a point `y` of the current solver: the fixed
    /// coordinates inserted.
    fn expand(&self, y: &[f64]) -> DVector<f64> {
        let n = y.len() + self.fixed.len();
        let mut out = Vec::with_capacity(n);
        let (mut k, mut f) = (0, 0);
        for i in 0..n {
            if f < self.fixed.len() && self.fixed[f].0 == i {
                out.push(self.fixed[f].1);
                f += 1;
            } else {
                out.push(y[k]);
                k += 1;
            }
        }
        DVector::from_vec(out)
    }

    /// The spread below which the current instance ends ([`Termination::Converged`]).
    fn spread_tol(&self) -> Option<f64> {
        let er = self.config.explore_refine.as_ref()?;
        match self.role {
            Role::Explore => Some(er.explore_tol),
            Role::Refine => Some(er.refine_tol),
            Role::Restart | Role::Scan | Role::Front => None,
        }
    }
}

/// What the observers see after every generation.
#[derive(Debug)]
pub struct Report<'a, I> {
    /// Index of the CMA-ES instance (0 = first run, k = k-th restart).
    pub run: u32,
    /// Its population size.
    pub popsize: usize,
    /// Total generations so far, this one included.
    pub generation: u64,
    /// Generations of this instance, this one included.
    pub run_generation: u64,
    /// Total evaluations so far, this generation included.
    pub evaluations: u64,
    /// The evaluated points of this generation, in population order.
    pub xs: &'a [DVector<f64>],
    /// Their costs.
    pub costs: &'a [f64],
    /// Their side information.
    pub infos: &'a [I],
    /// σ of the instance after this generation's update.
    pub sigma: f64,
    /// Best point so far over all instances.
    pub best: Option<&'a Best>,
    /// Set when the instance stopped at this generation (a restart follows unless `finished`).
    pub run_termination: Option<Termination>,
    /// Set when the whole optimisation ended at this generation.
    pub finished: Option<Termination>,
    /// The full state after this generation (restart already prepared): checkpoint this.
    pub state: &'a ExecutorState,
}

/// Called after every generation. An error aborts the run with [`CmaesError::Observer`].
pub trait Observer<I> {
    /// Look at the report of the generation that just finished.
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError>;
}

struct FnObserver<F>(F);

impl<I, F> Observer<I> for FnObserver<F>
where
    F: FnMut(&Report<'_, I>) -> Result<(), ObserverError>,
{
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError> {
        (self.0)(report)
    }
}

/// An observer that writes the state as JSON after every `every`-th generation (and at the
/// end), atomically (temporary file + rename).
#[derive(Debug, Clone)]
pub struct CheckpointWriter {
    path: PathBuf,
    every: u64,
}

impl CheckpointWriter {
    /// Write to `path` after every generation.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        CheckpointWriter {
            path: path.into(),
            every: 1,
        }
    }

    /// Write only every `k`-th generation (k ≥ 1) and when the optimisation ends.
    pub fn every(mut self, k: u64) -> Self {
        self.every = k.max(1);
        self
    }
}

impl<I> Observer<I> for CheckpointWriter {
    fn observe(&mut self, report: &Report<'_, I>) -> Result<(), ObserverError> {
        if report.generation % self.every == 0 || report.finished.is_some() {
            let json = serde_json::to_vec(report.state)?;
            crate::fsutil::write_atomic(&self.path, &json)
                .map_err(|e| format!("{}: {e}", self.path.display()))?;
        }
        Ok(())
    }
}

/// Read a checkpoint written by [`CheckpointWriter`].
pub fn load_checkpoint(path: &Path) -> Result<ExecutorState, CmaesError> {
    let err = |message: String| CmaesError::Checkpoint {
        path: path.display().to_string(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    serde_json::from_slice(&bytes).map_err(|e| err(e.to_string()))
}

/// Result of an optimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Why it ended.
    pub termination: Termination,
    /// Best point over all instances (None if no cost was finite).
    pub best: Option<Best>,
    /// Total evaluations.
    pub evaluations: u64,
    /// Total generations.
    pub generations: u64,
    /// Summaries of all instances (the last one included).
    pub runs: Vec<RunSummary>,
}

/// Owns the loop: ask, evaluate the population in parallel (rayon, population order kept),
/// tell, observe, check termination, restart.
pub struct Executor<'p, P: Problem> {
    problem: &'p P,
    state: ExecutorState,
    observers: Vec<Box<dyn Observer<P::Info> + 'p>>,
    stop_flag: Option<Arc<AtomicBool>>,
}

impl<'p, P: Problem> Executor<'p, P> {
    /// A new optimisation of `problem`.
    pub fn new(problem: &'p P, config: ExecutorConfig) -> Result<Self, CmaesError> {
        let solver = CmaEs::new(&config.solver)?;
        let explore_refine = config.restarts == Restarts::ExploreRefine;
        if explore_refine {
            check_explore_refine(&config)?;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(config.solver.seed);
        rng.set_stream(u64::MAX);
        let state = ExecutorState {
            large_popsize: solver.popsize(),
            large_doublings: 0,
            solver,
            run_index: 0,
            small_regime: false,
            evals_large: 0,
            evals_small: 0,
            last_large_evals: 0,
            run_budget: None,
            rng,
            evaluations: 0,
            generations: 0,
            best: None,
            runs: Vec::new(),
            finished: None,
            role: if explore_refine {
                Role::Explore
            } else {
                Role::Restart
            },
            fixed: Vec::new(),
            archive: Vec::new(),
            refine_queue: Vec::new(),
            refinement: None,
            scan: Vec::new(),
            starts: Vec::new(),
            first_round: false,
            round_results: Vec::new(),
            refined_labels: Vec::new(),
            drawn: false,
            config,
        };
        Ok(Executor {
            problem,
            state,
            observers: Vec::new(),
            stop_flag: None,
        })
    }

    /// Continue an optimisation from a checkpointed state.
    pub fn resume(problem: &'p P, state: ExecutorState) -> Self {
        Executor {
            problem,
            state,
            observers: Vec::new(),
            stop_flag: None,
        }
    }

    /// Add an observer.
    pub fn observer(mut self, observer: impl Observer<P::Info> + 'p) -> Self {
        self.observers.push(Box::new(observer));
        self
    }

    /// Add a closure as observer.
    pub fn observe_with(
        self,
        f: impl FnMut(&Report<'_, P::Info>) -> Result<(), ObserverError> + 'p,
    ) -> Self {
        self.observer(FnObserver(f))
    }

    /// A flag checked between generations; when raised the run ends with
    /// [`Termination::Interrupted`] (the state stays resumable).
    pub fn stop_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.stop_flag = Some(flag);
        self
    }

    /// The current state.
    pub fn state(&self) -> &ExecutorState {
        &self.state
    }

    /// Consume the executor and return its state.
    pub fn into_state(self) -> ExecutorState {
        self.state
    }

    fn result(&self, termination: Termination) -> RunResult {
        RunResult {
            termination,
            best: self.state.best.clone(),
            evaluations: self.state.evaluations,
            generations: self.state.generations,
            runs: self.state.runs.clone(),
        }
    }

    /// Run until a global termination criterion, or until the restarts are used up.
    pub fn run(&mut self) -> Result<RunResult, CmaesError> {
        if let Some(t) = self.state.finished {
            return Ok(self.result(t));
        }
        loop {
            if self
                .stop_flag
                .as_ref()
                .is_some_and(|f| f.load(Ordering::SeqCst))
            {
                return Ok(self.result(Termination::Interrupted));
            }
            let scanning = self.state.role == Role::Scan;
            let mut xs: Vec<DVector<f64>> = if scanning {
                self.state
                    .scan
                    .iter()
                    .map(|x| DVector::from_column_slice(x))
                    .collect()
            } else {
                let asked = self.state.solver.ask();
                if self.state.fixed.is_empty() {
                    asked
                } else {
                    asked
                        .iter()
                        .map(|y| self.state.expand(y.as_slice()))
                        .collect()
                }
            };
            // Explore-refine never passes its budget: the last generation is cut to what is
            // left (the run ends with it, so the solver is not told).
            let cut = self.state.config.restarts == Restarts::ExploreRefine
                && self.state.config.stop.max_evaluations.is_some_and(|m| {
                    let left = m.saturating_sub(self.state.evaluations) as usize;
                    let cut = left < xs.len();
                    xs.truncate(left);
                    cut
                });
            let problem = self.problem;
            let generation = self.state.generations + 1;
            let evaluated: Vec<(f64, P::Info)> = xs
                .par_iter()
                .map(|x| problem.evaluate_in(x.as_slice(), generation))
                .collect();
            let evaluated = if problem.confirms() {
                // Below the best cost found before this generation (deterministic: fixed for
                // the whole generation), the problem has a second look.
                let bar = self.state.best.as_ref().map_or(f64::INFINITY, |b| b.f);
                evaluated
                    .into_par_iter()
                    .zip(xs.par_iter())
                    .map(|((f, info), x)| {
                        if f < bar {
                            problem.confirm(x.as_slice(), f, info)
                        } else {
                            (f, info)
                        }
                    })
                    .collect()
            } else {
                evaluated
            };
            let (costs, infos): (Vec<f64>, Vec<P::Info>) = evaluated.into_iter().unzip();
            if !scanning && !cut {
                self.state.solver.tell(&costs)?;
            }

            let st = &mut self.state;
            st.evaluations += costs.len() as u64;
            st.generations += 1;
            // The best point of this instance (or scan) so far, in the whole space.
            let instance_best = if scanning {
                costs
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| f.is_finite())
                    .min_by(|a, b| a.1.total_cmp(b.1))
                    .map(|(i, &f)| Best {
                        x: xs[i].iter().copied().collect(),
                        f,
                    })
            } else {
                st.solver.best().map(|b| Best {
                    x: st.expand(&b.x).iter().copied().collect(),
                    f: b.f,
                })
            };
            if let Some(b) = &instance_best {
                if st.best.as_ref().is_none_or(|g| b.f < g.f) {
                    st.best = Some(b.clone());
                }
            }
            let run = st.run_index;
            let popsize = xs.len();
            let (run_generation, sigma) = if scanning {
                (1, 0.0)
            } else {
                (st.solver.generation(), st.solver.sigma())
            };

            let stop = &st.config.stop;
            let gen_best = costs
                .iter()
                .copied()
                .filter(|f| !f.is_nan())
                .fold(f64::INFINITY, f64::min);
            let global = if stop.target.is_some_and(|t| gen_best <= t) {
                Some(Termination::TargetReached)
            } else if stop.max_evaluations.is_some_and(|m| st.evaluations >= m) {
                Some(Termination::MaxEvaluations)
            } else if stop.max_generations.is_some_and(|m| st.generations >= m) {
                Some(Termination::MaxIterations)
            } else {
                None
            };
            let local = if global.is_some() {
                None
            } else if scanning {
                Some(Termination::Scanned)
            } else if st.run_budget.is_some_and(|b| st.solver.evaluations() >= b) {
                Some(Termination::RunBudget)
            } else if stop
                .max_run_generations
                .is_some_and(|m| st.solver.generation() >= m)
            {
                Some(Termination::RunIterations)
            } else if st
                .spread_tol()
                .is_some_and(|tol| st.solver.continuous_spread().is_some_and(|s| s < tol))
            {
                Some(Termination::Converged)
            } else {
                st.solver.termination(stop)
            };
            let run_termination = global.or(local);
            if let Some(t) = run_termination {
                self.end_instance(t, instance_best, scanning.then_some(&costs[..]))?;
            }
            let report = Report {
                run,
                popsize,
                generation: self.state.generations,
                run_generation,
                evaluations: self.state.evaluations,
                xs: &xs,
                costs: &costs,
                infos: &infos,
                sigma,
                best: self.state.best.as_ref(),
                run_termination,
                finished: self.state.finished,
                state: &self.state,
            };
            for o in &mut self.observers {
                o.observe(&report).map_err(CmaesError::Observer)?;
            }
            if let Some(t) = self.state.finished {
                return Ok(self.result(t));
            }
        }
    }

    /// Record the end of the current instance and either finish or start the next one.
    /// `best` is the instance's (or scan's) best point, in the whole space; `scan_costs` the
    /// costs of a scan's points, in order.
    fn end_instance(
        &mut self,
        t: Termination,
        best: Option<Best>,
        scan_costs: Option<&[f64]>,
    ) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let s = &st.solver;
        // A scan is one generation of its points, without a solver.
        let (popsize, sigma0, generations, evaluations) = if st.role == Role::Scan {
            (st.scan.len(), 0.0, 1, st.scan.len() as u64)
        } else {
            (s.popsize(), s.sigma0(), s.generation(), s.evaluations())
        };
        st.runs.push(RunSummary {
            popsize,
            sigma0,
            small_regime: st.small_regime,
            generations,
            evaluations,
            best_f: best.as_ref().map(|b| b.f),
            termination: t,
            role: st.role,
            fixed: st.fixed.clone(),
            step: match st.refinement.as_ref().and_then(|r| r.rung.map(|k| (r, k))) {
                Some((r, k)) if st.role == Role::Refine && k < r.draws.len() => Step::Draw,
                Some(_) if st.role == Role::Refine => Step::Rung,
                _ => Step::Local,
            },
        });
        if st.config.restarts == Restarts::ExploreRefine {
            if t.is_global() {
                st.finished = Some(t);
                return Ok(());
            }
            return self.next_explore_refine(best, scan_costs.unwrap_or(&[]));
        }
        if st.small_regime {
            st.evals_small += s.evaluations();
        } else {
            st.evals_large += s.evaluations();
            st.last_large_evals = s.evaluations();
        }
        let max_restarts = match st.config.restarts {
            Restarts::None => 0,
            Restarts::Ipop { max_restarts } | Restarts::Bipop { max_restarts } => max_restarts,
            Restarts::ExploreRefine => unreachable!("handled above"),
        };
        if t.is_global() || st.run_index >= max_restarts {
            st.finished = Some(t);
            return Ok(());
        }
        let cfg = &st.config.solver;
        let lambda0 = cfg.resolved_popsize();
        let small =
            matches!(st.config.restarts, Restarts::Bipop { .. }) && st.evals_small < st.evals_large;
        let (popsize, sigma0, budget) = if small {
            let u: f64 = st.rng.gen();
            let ratio = st.large_popsize as f64 / (2.0 * lambda0 as f64);
            let lambda_s = ((lambda0 as f64 * ratio.powf(u * u)).floor() as usize).max(2);
            let sigma_s = cfg.sigma0 * 10f64.powf(-2.0 * u);
            (
                lambda_s,
                sigma_s,
                Some((st.last_large_evals / 2).max(lambda_s as u64)),
            )
        } else {
            st.large_doublings += 1;
            st.large_popsize = ipop_popsize(cfg, st.large_doublings);
            (st.large_popsize, cfg.sigma0, None)
        };
        st.run_index += 1;
        st.solver = CmaEs::with_overrides(cfg, popsize, sigma0, st.run_index as u64)?;
        st.small_regime = small;
        st.run_budget = budget;
        Ok(())
    }

    /// The step after one of [`Restarts::ExploreRefine`] (not the last), given the best point
    /// of the step that ended: another explore instance while the budget's explore share
    /// lasts, then the refinements in turn (scans, then a local CMA-ES, in cycles), then an
    /// explore instance and its refinement, and so on.
    fn next_explore_refine(
        &mut self,
        ended: Option<Best>,
        scan_costs: &[f64],
    ) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let er =
            st.config.explore_refine.clone().ok_or_else(|| {
                CmaesError::Config("explore-refine without its parameters".into())
            })?;
        st.run_index += 1;
        match st.role {
            Role::Explore => {
                let Some(b) = ended else {
                    return self.begin_explore();
                };
                st.archive.push(b.clone());
                // Points of the archive strictly better than this one (earlier ones win ties).
                let rank = st.archive.iter().filter(|a| a.f < b.f).count();
                let refined_before = st.runs.iter().any(|r| r.role == Role::Refine);
                if refined_before {
                    // A late explore instance: refined if it is among the best of the archive.
                    if rank < er.refine_starts {
                        return self.begin_refinement(b);
                    }
                    return self.begin_explore();
                }
                let budget = st.config.stop.max_evaluations.unwrap_or(0) as f64;
                if (st.evaluations as f64) < er.explore_share * budget {
                    return self.begin_explore();
                }
                let mut archive = st.archive.clone();
                let mut from_elsewhere = std::mem::take(&mut st.starts);
                archive.sort_by(|a, b| a.f.total_cmp(&b.f));
                // The best explore results of distinct labels; the starts from elsewhere join
                // them, ranked together (a stable sort: the explore results first among equal
                // costs), one per label.
                let mut starts = self.distinct(archive);
                starts.truncate(er.refine_starts.max(1));
                starts.append(&mut from_elsewhere);
                starts.sort_by(|a, b| a.f.total_cmp(&b.f));
                let starts = self.distinct(starts);
                let st = &mut self.state;
                st.refine_queue = starts;
                st.first_round = er.schedule == Schedule::Halving;
                self.next_start()
            }
            Role::Scan | Role::Refine => {
                let was_scan = st.role == Role::Scan;
                let r = st.refinement.as_mut().ok_or_else(|| {
                    CmaesError::Config("a refinement step without its state".into())
                })?;
                // A rung that does not beat the incumbent proposes its result as a start of
                // its own (its legs and controller are re-tuned for another gear ratio); a
                // draw that does not is dropped.
                let mut proposal = None;
                if let Some(b) = ended {
                    if b.f < r.incumbent.f {
                        r.incumbent = b;
                    } else if !was_scan && r.rung.is_some_and(|k| k >= r.draws.len()) {
                        proposal = Some(b);
                    }
                }
                if let Some(p) = proposal {
                    let label = self.problem.start_key(&p.x);
                    // Without labels every proposal is a start of its own.
                    let same = |x: &[f64]| label.is_some() && self.problem.start_key(x) == label;
                    let taken = same(&r.incumbent.x)
                        || label
                            .as_ref()
                            .is_some_and(|l| st.refined_labels.contains(l))
                        || st.refine_queue.iter().any(|q| q.f <= p.f && same(&q.x));
                    if !taken {
                        st.refine_queue.retain(|q| !same(&q.x));
                        let at = st.refine_queue.partition_point(|q| q.f <= p.f);
                        st.refine_queue.insert(at, p);
                    }
                }
                if was_scan {
                    if let (Some(c), false) = (er.scan_coarse, r.fine) {
                        let fine =
                            fine_points(&st.config.solver, &er, r.group, c, &st.scan, scan_costs);
                        let left = st
                            .config
                            .stop
                            .max_evaluations
                            .map_or(u64::MAX, |m| m.saturating_sub(st.evaluations));
                        if !fine.is_empty() && fine.len() as u64 <= left {
                            r.fine = true;
                            st.scan = fine;
                            st.fixed.clear();
                            st.run_budget = None;
                            return Ok(());
                        }
                    }
                    r.fine = false;
                    let next = r.group + 1;
                    if next < er.scan_groups.len() && self.scan_fits(next) {
                        if let Some(r) = self.state.refinement.as_mut() {
                            r.group = next;
                        }
                        return self.begin_scan();
                    }
                    return self.begin_ladder();
                }
                if let Some(k) = r.rung {
                    // A rung ended: the next one, or the cycle's local CMA-ES.
                    if k + 1 < r.rungs.len() + r.draws.len() {
                        r.rung = Some(k + 1);
                        return self.begin_rung();
                    }
                    r.rung = None;
                    r.rungs.clear();
                    r.draws.clear();
                    return self.begin_local();
                }
                if r.one_cycle {
                    // The first round of the halving schedule: one cycle, then the next start.
                    let done = r.incumbent.clone();
                    st.round_results.push(done);
                    st.refinement = None;
                    return self.next_start();
                }
                let gain = r.cycle_start - r.incumbent.f;
                if gain > (CYCLE_GAIN * r.incumbent.f.abs()).max(1e-9) {
                    r.cycle_start = r.incumbent.f;
                    return self.begin_cycle();
                }
                st.refinement = None;
                self.next_start()
            }
            Role::Restart | Role::Front => Err(CmaesError::Config(
                "explore-refine cannot continue a plain restart".into(),
            )),
        }
    }

    /// `starts` (best first) without the ones whose [`Problem::start_key`] an earlier one has,
    /// under [`Schedule::Halving`] (in turn, as before it existed: all of them).
    fn distinct(&self, starts: Vec<Best>) -> Vec<Best> {
        let halving = self
            .state
            .config
            .explore_refine
            .as_ref()
            .is_some_and(|er| er.schedule == Schedule::Halving);
        if !halving {
            return starts;
        }
        let mut seen: Vec<Vec<i64>> = Vec::new();
        starts
            .into_iter()
            .filter(|b| match self.problem.start_key(&b.x) {
                Some(k) if seen.contains(&k) => false,
                Some(k) => {
                    seen.push(k);
                    true
                }
                None => true,
            })
            .collect()
    }

    /// The next queued refinement, or an explore instance when none is left. When the first
    /// round of [`Schedule::Halving`] has looked at every start, its results are queued, best
    /// first and one per [`Problem::start_key`], to be refined to the end.
    fn next_start(&mut self) -> Result<(), CmaesError> {
        if self.state.refine_queue.is_empty() && self.state.first_round {
            self.state.first_round = false;
            let mut results = std::mem::take(&mut self.state.round_results);
            results.sort_by(|a, b| a.f.total_cmp(&b.f));
            self.state.refine_queue = self.distinct(results);
        }
        let st = &mut self.state;
        if st.refine_queue.is_empty() {
            return self.begin_explore();
        }
        let b = st.refine_queue.remove(0);
        self.begin_refinement(b)
    }

    fn begin_explore(&mut self) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let random = st
            .config
            .explore_refine
            .as_ref()
            .is_some_and(|er| er.explore_random);
        let cfg = match (&st.config.solver.bounds, random) {
            // Every explore instance after the first from a point drawn uniformly in the box
            // (from the strategy's own stream, which the checkpoint keeps).
            (Some((lo, hi)), true) => SolverConfig {
                x0: lo
                    .iter()
                    .zip(hi)
                    .map(|(&l, &h)| st.rng.gen_range(l..=h))
                    .collect(),
                ..st.config.solver.clone()
            },
            _ => st.config.solver.clone(),
        };
        st.solver = CmaEs::with_overrides(
            &cfg,
            cfg.resolved_popsize(),
            cfg.sigma0,
            st.run_index as u64,
        )?;
        st.role = Role::Explore;
        st.fixed.clear();
        st.scan.clear();
        st.run_budget = None;
        Ok(())
    }

    fn begin_refinement(&mut self, start: Best) -> Result<(), CmaesError> {
        if !self.state.first_round {
            if let Some(label) = self.problem.start_key(&start.x) {
                if !self.state.refined_labels.contains(&label) {
                    self.state.refined_labels.push(label);
                }
            }
        }
        self.state.refinement = Some(Refinement {
            cycle_start: start.f,
            incumbent: start,
            group: 0,
            fine: false,
            one_cycle: self.state.first_round,
            rungs: Vec::new(),
            draws: Vec::new(),
            rung: None,
        });
        self.begin_cycle()
    }

    /// A refinement cycle: the scans, then the local CMA-ES (only the latter without groups).
    fn begin_cycle(&mut self) -> Result<(), CmaesError> {
        let groups = self
            .state
            .config
            .explore_refine
            .as_ref()
            .map_or(0, |er| er.scan_groups.len());
        if let Some(r) = self.state.refinement.as_mut() {
            r.group = 0;
            r.fine = false;
        }
        if groups > 0 && self.scan_fits(0) {
            self.begin_scan()
        } else {
            self.begin_local()
        }
    }

    /// Whether the scan of group `g` fits in what is left of the budget (a scan cut short
    /// would favour the first levels; the local CMA-ES runs instead).
    fn scan_fits(&self, g: usize) -> bool {
        let st = &self.state;
        let Some(size) = st.config.explore_refine.as_ref().and_then(|er| {
            let group = &er.scan_groups[g];
            match er.scan_coarse {
                Some(c) => coarse_size(&st.config.solver, group, c.stride),
                None => scan_size(&st.config.solver, group),
            }
        }) else {
            return false;
        };
        let left = st
            .config
            .stop
            .max_evaluations
            .map_or(u64::MAX, |m| m.saturating_sub(st.evaluations));
        size as u64 <= left
    }

    /// The scan of the current group around the incumbent: every combination of the group's
    /// levels, the first coordinate's levels varying slowest.
    fn begin_scan(&mut self) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let (Some(er), Some(r)) = (&st.config.explore_refine, &st.refinement) else {
            return Err(CmaesError::Config("a scan outside a refinement".into()));
        };
        let group = &er.scan_groups[r.group];
        let mut points = vec![r.incumbent.x.clone()];
        for (k, &i) in group.iter().enumerate() {
            let d = discrete_of(&st.config.solver, i).ok_or_else(|| {
                CmaesError::Config(format!("scan coordinate {i} is not discrete"))
            })?;
            let levels: Vec<f64> = match er.scan_coarse {
                Some(c) if k + 1 == group.len() => coarse_levels(d.levels.len(), c.stride)
                    .map(|j| d.levels[j])
                    .collect(),
                _ => d.levels.clone(),
            };
            points = points
                .into_iter()
                .flat_map(|p| {
                    levels.iter().map(move |&v| {
                        let mut q = p.clone();
                        q[i] = v;
                        q
                    })
                })
                .collect();
        }
        st.scan = points;
        st.role = Role::Scan;
        st.fixed.clear();
        st.run_budget = None;
        Ok(())
    }

    /// After a cycle's scans: the run's draws ([`ExploreRefine::draws`]) if they are still to
    /// come, then the cycle's ladder ([`ExploreRefine::ladder`]; neither in the halving
    /// schedule's first round), then its local CMA-ES.
    fn begin_ladder(&mut self) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let (Some(er), Some(r)) = (&st.config.explore_refine, &mut st.refinement) else {
            return Err(CmaesError::Config("a ladder outside a refinement".into()));
        };
        if r.one_cycle {
            return self.begin_local();
        }
        let mut rungs = Vec::new();
        if let Some(l) = er.ladder {
            for g in &er.scan_groups {
                let Some(d) = g.last().and_then(|&i| discrete_of(&st.config.solver, i)) else {
                    continue;
                };
                let Some(j) = d.levels.iter().position(|&v| v == r.incumbent.x[d.index]) else {
                    continue;
                };
                for k in (l.step..=l.radius).step_by(l.step.max(1)) {
                    for jj in [
                        j.checked_sub(k),
                        Some(j + k).filter(|&jj| jj < d.levels.len()),
                    ]
                    .into_iter()
                    .flatten()
                    {
                        rungs.push((d.index, d.levels[jj]));
                    }
                }
            }
        }
        let mut draws = Vec::new();
        if let (Some(dr), Some((lo, hi)), false) = (er.draws, &st.config.solver.bounds, st.drawn) {
            st.drawn = true;
            for _ in 0..dr.count {
                let mut x = r.incumbent.x.clone();
                for (i, v) in x.iter_mut().enumerate() {
                    if er.refine_fixed.binary_search(&i).is_err() {
                        *v = st.rng.gen_range(lo[i]..=hi[i]);
                    }
                }
                draws.push(x);
            }
        }
        if rungs.is_empty() && draws.is_empty() {
            return self.begin_local();
        }
        r.rungs = rungs;
        r.draws = draws;
        r.rung = Some(0);
        self.begin_rung()
    }

    /// The current rung: a short local CMA-ES from a draw with the incumbent's `refine_fixed`
    /// coordinates, or (after the draws) from the incumbent with a rung's coordinate at its
    /// level.
    fn begin_rung(&mut self) -> Result<(), CmaesError> {
        let st = &self.state;
        let (Some(er), Some(r)) = (&st.config.explore_refine, &st.refinement) else {
            return Err(CmaesError::Config("a rung outside a refinement".into()));
        };
        let Some(k) = r.rung else {
            return Err(CmaesError::Config("a rung without its ladder".into()));
        };
        let (start, evals) = if let Some(d) = r.draws.get(k) {
            let mut start = d.clone();
            for &i in &er.refine_fixed {
                start[i] = r.incumbent.x[i];
            }
            (start, er.draws.map(|d| d.evals))
        } else {
            let mut start = r.incumbent.x.clone();
            let rung = r.rungs.get(k - r.draws.len());
            if let Some(&(i, v)) = rung {
                start[i] = v;
            }
            (start, rung.and(er.ladder).map(|l| l.evals))
        };
        let Some(evals) = evals else {
            return Err(CmaesError::Config("a rung without its ladder".into()));
        };
        self.begin_local_from(start, evals)
    }

    /// The local CMA-ES of a cycle, from the incumbent, with `refine_fixed` held.
    fn begin_local(&mut self) -> Result<(), CmaesError> {
        let st = &self.state;
        let (Some(er), Some(r)) = (&st.config.explore_refine, &st.refinement) else {
            return Err(CmaesError::Config(
                "a refinement step without its state".into(),
            ));
        };
        let (start, evals) = (r.incumbent.x.clone(), er.refine_evals);
        self.begin_local_from(start, evals)
    }

    /// A local CMA-ES from `start` with `refine_fixed` held at its values, of at most `evals`
    /// evaluations (at least one generation).
    fn begin_local_from(&mut self, start: Vec<f64>, evals: u64) -> Result<(), CmaesError> {
        let st = &mut self.state;
        let Some(er) = &st.config.explore_refine else {
            return Err(CmaesError::Config(
                "a refinement step without its state".into(),
            ));
        };
        let cfg = &st.config.solver;
        let lambda = cfg.resolved_popsize();
        st.fixed = er.refine_fixed.iter().map(|&i| (i, start[i])).collect();
        let reduced = SolverConfig {
            x0: start,
            ..cfg.clone()
        }
        .without(&er.refine_fixed);
        st.solver = CmaEs::with_overrides(&reduced, lambda, er.refine_sigma, st.run_index as u64)?;
        st.role = Role::Refine;
        st.scan.clear();
        st.run_budget = Some(evals.max(lambda as u64));
        Ok(())
    }
}

/// The discrete coordinate `i` of `config`, if it is one.
fn discrete_of(config: &SolverConfig, i: usize) -> Option<&Discrete> {
    config.discrete.iter().find(|d| d.index == i)
}

/// The level indices of a coarse scan of `n` levels: every `stride`-th, and the last.
fn coarse_levels(n: usize, stride: usize) -> impl Iterator<Item = usize> {
    (0..n)
        .step_by(stride.max(1))
        .chain((n > 0 && (n - 1) % stride.max(1) != 0).then_some(n - 1))
}

/// The number of points of the coarse stage of a scan of `group`; `None` if one of its
/// coordinates is not discrete.
fn coarse_size(config: &SolverConfig, group: &[usize], stride: usize) -> Option<usize> {
    let (&last, rest) = group.split_last()?;
    let n = discrete_of(config, last)?.levels.len();
    scan_size(config, rest).map(|m| m.saturating_mul(coarse_levels(n, stride).count()))
}

/// The fine stage of a coarse-to-fine scan of group `g` after its coarse stage (`coarse`, with
/// `costs`): around each of the `keep` best finite coarse points (the earlier first among
/// equal costs), the group's last coordinate at its levels within `stride − 1` that the coarse
/// stage did not evaluate, the other coordinates held; each point once, in that order.
fn fine_points(
    config: &SolverConfig,
    er: &ExploreRefine,
    g: usize,
    c: CoarseScan,
    coarse: &[Vec<f64>],
    costs: &[f64],
) -> Vec<Vec<f64>> {
    let Some(&last) = er.scan_groups[g].last() else {
        return Vec::new();
    };
    let Some(d) = discrete_of(config, last) else {
        return Vec::new();
    };
    let mut ranked: Vec<usize> = (0..coarse.len().min(costs.len()))
        .filter(|&k| costs[k].is_finite())
        .collect();
    ranked.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    let n = d.levels.len();
    let on_grid: Vec<usize> = coarse_levels(n, c.stride).collect();
    let mut out: Vec<Vec<f64>> = Vec::new();
    for &k in ranked.iter().take(c.keep) {
        let p = &coarse[k];
        let Some(j) = d.levels.iter().position(|&v| v == p[last]) else {
            continue;
        };
        let lo = j.saturating_sub(c.stride - 1);
        let hi = (j + c.stride - 1).min(n - 1);
        for jj in (lo..=hi).filter(|jj| !on_grid.contains(jj)) {
            let mut q = p.clone();
            q[last] = d.levels[jj];
            if !out.contains(&q) {
                out.push(q);
            }
        }
    }
    out
}

/// The number of points of a scan of `group` (every combination of its coordinates' levels);
/// `None` if one of them is not discrete.
fn scan_size(config: &SolverConfig, group: &[usize]) -> Option<usize> {
    group.iter().try_fold(1usize, |n, &i| {
        discrete_of(config, i).map(|d| n.saturating_mul(d.levels.len()))
    })
}

/// Check the parameters of [`Restarts::ExploreRefine`] against the configuration.
fn check_explore_refine(config: &ExecutorConfig) -> Result<(), CmaesError> {
    let bad = |m: String| Err(CmaesError::Config(format!("explore-refine: {m}")));
    let Some(er) = &config.explore_refine else {
        return bad("its parameters are missing".into());
    };
    if config.stop.max_evaluations.is_none() {
        return bad("needs an evaluation budget".into());
    }
    if !(er.explore_share > 0.0 && er.explore_share <= 1.0) {
        return bad(format!(
            "explore share {} is not in (0, 1]",
            er.explore_share
        ));
    }
    for (name, v) in [
        ("explore tolerance", er.explore_tol),
        ("refine sigma", er.refine_sigma),
        ("refine tolerance", er.refine_tol),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(format!("{name} {v} is not positive"));
        }
    }
    let n = config.solver.x0.len();
    for g in &er.scan_groups {
        if let Some(&i) = g
            .iter()
            .find(|&&i| discrete_of(&config.solver, i).is_none())
        {
            return bad(format!("scan coordinate {i} is not a discrete coordinate"));
        }
        let size = scan_size(&config.solver, g).unwrap_or(0);
        if g.is_empty() || size > MAX_SCAN {
            return bad(format!(
                "a scan group must have 1 to {MAX_SCAN} combinations, {g:?} has {size}"
            ));
        }
    }
    if er
        .ladder
        .is_some_and(|l| l.step == 0 || l.radius < l.step || l.evals == 0)
    {
        return bad(
            "a ladder needs a step of at least 1, a radius of at least a step and an allowance"
                .into(),
        );
    }
    if er.draws.is_some_and(|d| d.count == 0 || d.evals == 0) {
        return bad("draws need a count and an allowance of at least 1".into());
    }
    if er.draws.is_some() && config.solver.bounds.is_none() {
        return bad("draws need bounds to draw in".into());
    }
    if er.scan_coarse.is_some_and(|c| c.stride < 2 || c.keep == 0) {
        return bad("a coarse scan needs a stride of at least 2 and keeps at least 1".into());
    }
    let mut fixed = er.refine_fixed.clone();
    fixed.sort_unstable();
    fixed.dedup();
    if fixed != er.refine_fixed || fixed.iter().any(|&i| i >= n) || fixed.len() >= n {
        return bad(format!(
            "the fixed coordinates {:?} are not distinct ascending indices below {n} leaving one free",
            er.refine_fixed
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{Discrete, DiscreteMode};
    use std::sync::Mutex;

    struct Fun(BenchFunction);
    impl Problem for Fun {
        type Info = usize;
        fn evaluate(&self, x: &[f64]) -> (f64, usize) {
            (self.0.eval(x), x.len())
        }
    }

    fn config(x0: Vec<f64>, sigma0: f64, seed: u64) -> ExecutorConfig {
        ExecutorConfig {
            solver: SolverConfig::new(x0, sigma0, seed),
            stop: StopCriteria {
                target: Some(1e-8),
                max_evaluations: Some(100_000),
                ..StopCriteria::default()
            },
            restarts: Restarts::None,
            explore_refine: None,
        }
    }

    /// Every cost of every generation, as bits, plus the result.
    fn trace<P: Problem>(
        problem: &P,
        cfg: ExecutorConfig,
        threads: usize,
    ) -> (Vec<Vec<u64>>, RunResult) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut gens = Vec::new();
            let result = Executor::new(problem, cfg)
                .unwrap()
                .observe_with(|r| {
                    assert_eq!(r.infos.len(), r.costs.len());
                    gens.push(r.costs.iter().map(|c| c.to_bits()).collect());
                    Ok(())
                })
                .run()
                .unwrap();
            (gens, result)
        })
    }

    #[test]
    fn same_seed_same_sequence_on_one_and_two_threads() {
        let p = Fun(BenchFunction::Rosenbrock);
        let cfg = config(vec![0.1; 6], 0.5, 42);
        let (a, ra) = trace(&p, cfg.clone(), 1);
        let (b, rb) = trace(&p, cfg.clone(), 1);
        let (c, rc) = trace(&p, cfg.clone(), 2);
        assert!(a.len() > 50);
        assert_eq!(a, b);
        assert_eq!(a, c);
        assert_eq!(ra, rb);
        assert_eq!(ra, rc);
        assert_eq!(ra.termination, Termination::TargetReached);
        // A different seed gives a different sequence.
        let (d, _) = trace(&p, config(vec![0.1; 6], 0.5, 43), 2);
        assert_ne!(a, d);
    }

    #[test]
    fn checkpoint_resume_equals_uninterrupted_run_across_a_restart() {
        // Rastrigin with IPOP: several restarts within the budget; checkpoint after the
        // first restart, resume from JSON, compare bit for bit.
        let p = Fun(BenchFunction::Rastrigin);
        let mut cfg = config(vec![3.0; 3], 2.0, 5);
        cfg.restarts = Restarts::Ipop { max_restarts: 4 };
        cfg.stop.max_evaluations = Some(6_000);
        let (full, full_result) = trace(&p, cfg.clone(), 2);
        assert!(full_result.runs.len() >= 2, "{:?}", full_result.runs);

        let first_run_gens = full_result.runs[0].generations;
        let cut = first_run_gens + 7;
        let (mut before, interrupted, state) = interrupted_at(&p, cfg, cut);
        assert_eq!(interrupted.termination, Termination::Interrupted);
        assert_eq!(interrupted.generations, cut);
        assert_eq!(state.generations(), cut);
        assert_eq!(state.restarts(), 1);
        let (after, resumed) = resumed(&p, state);
        before.extend(after);
        assert_eq!(before, full);
        assert_eq!(resumed, full_result);
    }

    /// Run `cfg` with a checkpoint after every generation and the stop flag raised at
    /// generation `cut`: every generation's costs (as bits), the result, and the state read
    /// back from the checkpoint.
    fn interrupted_at<P: Problem>(
        p: &P,
        cfg: ExecutorConfig,
        cut: u64,
    ) -> (Vec<Vec<u64>>, RunResult, ExecutorState) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.json");
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let mut before = Vec::new();
        let result = Executor::new(p, cfg)
            .unwrap()
            .observer(CheckpointWriter::new(&path))
            .observe_with(|r| {
                before.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
                if r.generation == cut {
                    flag.store(true, Ordering::SeqCst);
                }
                Ok(())
            })
            .stop_flag(stop)
            .run()
            .unwrap();
        (before, result, load_checkpoint(&path).unwrap())
    }

    /// Continue `state` to its end: every generation's costs (as bits) and the result.
    fn resumed<P: Problem>(p: &P, state: ExecutorState) -> (Vec<Vec<u64>>, RunResult) {
        let mut after = Vec::new();
        let result = Executor::resume(p, state)
            .observe_with(|r| {
                after.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
                Ok(())
            })
            .run()
            .unwrap();
        (after, result)
    }

    #[test]
    fn interrupted_before_start_and_finished_state_returns_at_once() {
        let p = Fun(BenchFunction::Sphere);
        let stop = Arc::new(AtomicBool::new(true));
        let r = Executor::new(&p, config(vec![1.0; 2], 1.0, 0))
            .unwrap()
            .stop_flag(stop)
            .run()
            .unwrap();
        assert_eq!(r.termination, Termination::Interrupted);
        assert_eq!(r.evaluations, 0);
        let mut ex = Executor::new(&p, config(vec![1.0; 2], 1.0, 0)).unwrap();
        let r1 = ex.run().unwrap();
        let r2 = ex.run().unwrap();
        assert_eq!(r1, r2);
    }

    #[test]
    fn distinct_termination_reasons() {
        let p = Fun(BenchFunction::Sphere);
        // Max iterations.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.max_generations = Some(5);
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(
            (r.termination, r.generations),
            (Termination::MaxIterations, 5)
        );
        // Max evaluations (checked after the generation that crosses the limit).
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.max_evaluations = Some(50);
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::MaxEvaluations);
        assert_eq!(r.evaluations, 56); // λ = 8, ⌈50/8⌉ = 7 generations
                                       // Without a target, the sphere ends on a precision criterion.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.target = None;
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert!(
            matches!(r.termination, Termination::TolFun | Termination::TolX),
            "{:?}",
            r.termination
        );
        // TolX with a loose tolerance.
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.target = None;
        cfg.stop.tol_x = 1e-3;
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::TolX);
        // Condition number with a tiny limit on an ill-conditioned function.
        let pe = Fun(BenchFunction::Ellipsoid);
        let mut cfg = config(vec![3.0; 4], 2.0, 1);
        cfg.stop.tol_condition = 1e3;
        let r = Executor::new(&pe, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::ConditionNumber);
        // Stagnation on a function that is pure noise: costs never improve.
        struct Noise;
        impl Problem for Noise {
            type Info = ();
            fn evaluate(&self, x: &[f64]) -> (f64, ()) {
                let h = x.iter().fold(0u64, |a, v| a.rotate_left(7) ^ v.to_bits());
                ((h % 1000) as f64, ())
            }
        }
        let mut cfg = config(vec![0.0; 2], 1.0, 1);
        cfg.stop.target = None;
        let r = Executor::new(&Noise, cfg).unwrap().run().unwrap();
        assert_eq!(r.termination, Termination::Stagnation);
        // n = 2, λ = 6: more than 100 entries of every 5th generation are needed first.
        assert!(r.generations >= 505, "{}", r.generations);
    }

    #[test]
    fn ipop_doubles_the_population_and_bipop_mixes_regimes() {
        let p = Fun(BenchFunction::Rastrigin);
        let mut cfg = config(vec![3.0; 4], 2.0, 2);
        cfg.stop.target = Some(-1.0); // unreachable: use all restarts
        cfg.restarts = Restarts::Ipop { max_restarts: 3 };
        cfg.stop.max_evaluations = Some(1_000_000);
        let r = Executor::new(&p, cfg.clone()).unwrap().run().unwrap();
        let sizes: Vec<usize> = r.runs.iter().map(|s| s.popsize).collect();
        // n = 4: λ0 = 4 + 3 ln 4 = 8.16.
        assert_eq!(sizes, vec![8, 16, 32, 65]);
        assert!(!r.runs.last().unwrap().termination.is_global());
        assert_eq!(
            r.evaluations,
            r.runs.iter().map(|s| s.evaluations).sum::<u64>()
        );

        cfg.restarts = Restarts::Bipop { max_restarts: 8 };
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.runs.len(), 9);
        let small: Vec<&RunSummary> = r.runs.iter().filter(|s| s.small_regime).collect();
        let large: Vec<&RunSummary> = r.runs.iter().filter(|s| !s.small_regime).collect();
        assert!(!small.is_empty() && large.len() >= 2, "{:?}", r.runs);
        // Hansen (2009): a small run has σ = σ0·10^{−2U} ∈ [σ0/100, σ0] and
        // λ_s = ⌊λ0 (λ_l/(2 λ0))^{U²}⌋ between ⌊λ0·min(1, ρ)⌋ and ⌊λ0·max(1, ρ)⌋, ρ = λ_l/(2 λ0),
        // with λ0 = 8 here and λ_l the last large λ (8, then 16, 32, 65 as above); it may use
        // half the evaluations of the last large run (at least one generation).
        let mut lambda_l = 8.0;
        let mut last_large_evals = 0;
        for (k, s) in r.runs.iter().enumerate() {
            if s.small_regime {
                assert!((0.02..=2.0).contains(&s.sigma0), "run {k}: σ0 {}", s.sigma0);
                let rho: f64 = lambda_l / 16.0;
                let (lo, hi) = ((8.0 * rho.min(1.0)).floor(), (8.0 * rho.max(1.0)).floor());
                let l = s.popsize as f64;
                assert!(lo <= l && l <= hi, "run {k}: λ_s {l} not in [{lo}, {hi}]");
                let budget = (last_large_evals / 2).max(s.popsize as u64);
                assert!(s.evaluations < budget + s.popsize as u64, "run {k}: {s:?}");
            } else {
                assert_eq!(s.sigma0, 2.0, "run {k}");
                lambda_l = s.popsize as f64;
                last_large_evals = s.evaluations;
            }
        }
    }

    #[test]
    fn checkpoint_resume_equals_uninterrupted_run_across_bipop_restarts() {
        // BIPOP also draws its small-regime λ and σ from the executor's own random stream:
        // that stream must be checkpointed too. Cut inside the first small-regime run.
        let p = Fun(BenchFunction::Rastrigin);
        let mut cfg = config(vec![3.0; 3], 2.0, 5);
        cfg.restarts = Restarts::Bipop { max_restarts: 6 };
        cfg.stop.max_evaluations = Some(6_000);
        let (full, full_result) = trace(&p, cfg.clone(), 2);
        let k = full_result
            .runs
            .iter()
            .position(|s| s.small_regime)
            .expect("a small-regime run");
        assert!(full_result.runs.len() > k + 1, "{:?}", full_result.runs);
        let before_small: u64 = full_result.runs[..k].iter().map(|s| s.generations).sum();
        let cut = before_small + 1;

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.json");
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let mut before = Vec::new();
        let interrupted = Executor::new(&p, cfg)
            .unwrap()
            .observer(CheckpointWriter::new(&path))
            .observe_with(|r| {
                before.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
                if r.generation == cut {
                    flag.store(true, Ordering::SeqCst);
                }
                Ok(())
            })
            .stop_flag(stop)
            .run()
            .unwrap();
        assert_eq!(interrupted.termination, Termination::Interrupted);
        let state = load_checkpoint(&path).unwrap();
        assert_eq!(state.generations(), cut);
        let mut after = Vec::new();
        let resumed = Executor::resume(&p, state)
            .observe_with(|r| {
                after.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
                Ok(())
            })
            .run()
            .unwrap();
        before.extend(after);
        assert_eq!(before, full);
        assert_eq!(resumed, full_result);
    }

    /// Scaled sphere Σ_{i<5} 1e4 x_i² + Σ_{i≥5} x_i²: the continuous half dominates the
    /// ranking, so σ shrinks before the integer half has reached 0 — the situation where plain
    /// rounding freezes the integer coordinates on a plateau.
    struct MixedSphere;
    impl Problem for MixedSphere {
        type Info = ();
        fn evaluate(&self, x: &[f64]) -> (f64, ()) {
            let f = x
                .iter()
                .enumerate()
                .map(|(i, v)| if i < 5 { 1e4 * v * v } else { v * v })
                .sum();
            (f, ())
        }
    }

    #[test]
    fn mixed_integer_sphere_converges_with_margin_and_stalls_without() {
        // 10-D, coordinates 5..9 on the integer grid −10..=10 starting at 2, the others at 3;
        // the optimum needs every integer coordinate at exactly 0.
        let n = 10;
        let run = |mode: DiscreteMode, seed: u64| {
            let mut x0 = vec![3.0; n];
            x0[5..].iter_mut().for_each(|v| *v = 2.0);
            let mut cfg = config(x0, 1.0, seed);
            cfg.solver.discrete = (5..n).map(|i| Discrete::grid(i, -10.0, 1.0, 21)).collect();
            cfg.solver.discrete_mode = mode;
            cfg.stop.target = Some(1e-10);
            cfg.stop.max_evaluations = Some(20_000);
            let r = Executor::new(&MixedSphere, cfg)
                .unwrap()
                .observe_with(|rep| {
                    // Every evaluated point has its integer coordinates on the grid.
                    assert!(rep
                        .xs
                        .iter()
                        .all(|x| x.iter().skip(5).all(|v| v.fract() == 0.0)));
                    Ok(())
                })
                .run()
                .unwrap();
            r.termination == Termination::TargetReached
        };
        let margin = (0..10)
            .filter(|&s| run(DiscreteMode::Margin { alpha: None }, s))
            .count();
        let plain = (0..10).filter(|&s| run(DiscreteMode::Round, s)).count();
        // Measured: margin 10/10, plain rounding 0/10.
        assert_eq!(margin, 10, "margin successes");
        assert!(
            plain <= 3,
            "plain rounding succeeded {plain}/10: expected it to stall"
        );
    }

    #[test]
    fn observer_errors_abort_the_run() {
        let p = Fun(BenchFunction::Sphere);
        let calls = Mutex::new(0);
        let r = Executor::new(&p, config(vec![1.0; 2], 1.0, 0))
            .unwrap()
            .observe_with(|_| {
                *calls.lock().unwrap() += 1;
                Err("disk full".into())
            })
            .run();
        assert!(matches!(r, Err(CmaesError::Observer(_))));
        assert_eq!(*calls.lock().unwrap(), 1);
    }

    /// A mixed problem whose two discrete coordinates are categorical: 5 levels each, a cost
    /// table with its minimum (−1) at levels (1, 3), far from the table's other good cells,
    /// plus a sphere in the three continuous coordinates centred at 0.3 + 0.1·(first level).
    struct Categorical;
    const TABLE: [[f64; 5]; 5] = [
        [0.2, 0.9, 0.1, 0.8, 0.3],
        [0.7, 0.6, 0.9, -1.0, 0.8],
        [0.05, 0.8, 0.7, 0.9, 0.6],
        [0.9, 0.4, 0.8, 0.7, 0.9],
        [0.3, 0.9, 0.2, 0.8, 0.0],
    ];
    impl Problem for Categorical {
        type Info = ();
        fn evaluate(&self, x: &[f64]) -> (f64, ()) {
            let level = |v: f64| ((v * 4.0).round() as usize).min(4);
            let (a, b) = (level(x[3]), level(x[4]));
            let c = 0.3 + 0.1 * a as f64;
            let sphere: f64 = x[..3].iter().map(|v| (v - c).powi(2)).sum();
            (sphere + TABLE[a][b], ())
        }
    }

    fn explore_refine_config(seed: u64, budget: u64) -> ExecutorConfig {
        let mut solver = SolverConfig::new(vec![0.5; 5], 0.2, seed);
        solver.popsize = Some(8);
        solver.bounds = Some((vec![0.0; 5], vec![1.0; 5]));
        solver.discrete = vec![
            Discrete::uniform(3, 0.0, 1.0, 5),
            Discrete::uniform(4, 0.0, 1.0, 5),
        ];
        solver.discrete_mode = DiscreteMode::Margin { alpha: None };
        ExecutorConfig {
            solver,
            stop: StopCriteria {
                max_evaluations: Some(budget),
                ..StopCriteria::default()
            },
            restarts: Restarts::ExploreRefine,
            explore_refine: Some(ExploreRefine {
                explore_share: 0.3,
                explore_tol: 0.05,
                explore_random: false,
                refine_starts: 2,
                refine_sigma: 0.05,
                refine_tol: 1e-4,
                refine_evals: 600,
                refine_fixed: vec![3, 4],
                scan_groups: vec![vec![3, 4]],
                scan_coarse: None,
                schedule: Schedule::InTurn,
                ladder: None,
                draws: None,
            }),
        }
    }

    #[test]
    fn explore_refine_scans_every_combination_and_finds_the_categorical_optimum() {
        let (gens, result) = trace(&Categorical, explore_refine_config(3, 6000), 2);
        // The optimum: table cell (1, 3) = −1 with the sphere at 0.4 (cost −1).
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.0).abs() < 1e-6, "{best:?}");
        assert!((best.x[3] - 0.25).abs() < 1e-12 && (best.x[4] - 0.75).abs() < 1e-12);
        for v in &best.x[..3] {
            assert!((v - 0.4).abs() < 1e-3, "{best:?}");
        }
        // Explore instances first, then scans of all 25 combinations and local instances with
        // both discrete coordinates held.
        let roles: Vec<Role> = result.runs.iter().map(|r| r.role).collect();
        assert_eq!(roles[0], Role::Explore);
        let scans: Vec<&RunSummary> = result
            .runs
            .iter()
            .filter(|r| r.role == Role::Scan)
            .collect();
        assert!(!scans.is_empty());
        assert!(scans.iter().all(|r| r.popsize == 25 && r.evaluations == 25));
        let local = result.runs.iter().find(|r| r.role == Role::Refine).unwrap();
        assert_eq!(
            local.fixed.iter().map(|f| f.0).collect::<Vec<_>>(),
            vec![3, 4]
        );
        assert_eq!(
            result.evaluations, 6000,
            "the last generation is cut to the budget"
        );
        assert_eq!(gens.len() as u64, result.generations);
    }

    #[test]
    fn explore_refine_is_deterministic_and_resumes_bit_for_bit_inside_a_refinement() {
        // Random explore starts: the strategy's stream must survive the checkpoint too.
        let mut cfg = explore_refine_config(11, 4000);
        cfg.explore_refine.as_mut().unwrap().explore_random = true;
        let (full, full_result) = trace(&Categorical, cfg.clone(), 2);
        let (one, one_result) = trace(&Categorical, cfg.clone(), 1);
        assert_eq!(full, one);
        assert_eq!(full_result, one_result);
        // Interrupt three generations after the first scan (inside a refinement).
        let mut generations = 0;
        let mut cut = 0;
        for (k, r) in full_result.runs.iter().enumerate() {
            generations += r.generations;
            if r.role == Role::Scan {
                cut = generations + 3;
                assert!(k > 0);
                break;
            }
        }
        assert!(cut > 0, "no scan in {:?}", full_result.runs);
        let (mut before, interrupted, state) = interrupted_at(&Categorical, cfg, cut);
        assert_eq!(interrupted.termination, Termination::Interrupted);
        state.check().unwrap();
        assert_eq!(state.role(), Role::Refine);
        let (after, resumed) = resumed(&Categorical, state);
        before.extend(after);
        assert_eq!(before, full);
        assert_eq!(resumed, full_result);
    }

    /// Explore-refine with coarse-to-fine scans (stride 2, the 3 best looked at closer) and
    /// the halving schedule.
    fn halving_config(seed: u64, budget: u64) -> ExecutorConfig {
        let mut cfg = explore_refine_config(seed, budget);
        let er = cfg.explore_refine.as_mut().unwrap();
        er.scan_coarse = Some(CoarseScan { stride: 2, keep: 3 });
        er.schedule = Schedule::Halving;
        cfg
    }

    /// One generation's points and its costs (as bits).
    type Generation = (Vec<Vec<f64>>, Vec<u64>);

    /// Every generation's points and costs, and the result, of `state` run to its end.
    fn points_of(state: ExecutorState) -> (Vec<Generation>, RunResult) {
        let mut gens = Vec::new();
        let result = Executor::resume(&Categorical, state)
            .observe_with(|r| {
                let xs = r.xs.iter().map(|x| x.iter().copied().collect()).collect();
                gens.push((xs, r.costs.iter().map(|c| c.to_bits()).collect()));
                Ok(())
            })
            .run()
            .unwrap();
        (gens, result)
    }

    #[test]
    fn coarse_scans_look_closer_and_halving_gives_every_start_one_cycle_first() {
        // The optimum's level of coordinate 4 (3 of 0..4) is off the coarse grid (0, 2, 4):
        // only the fine stage can reach it.
        let far_x = vec![0.41, 0.42, 0.43, 0.25, 0.0];
        let far = Best {
            f: Categorical.evaluate(&far_x).0,
            x: far_x.clone(),
        };
        let mut state = Executor::new(&Categorical, halving_config(3, 6000))
            .unwrap()
            .into_state();
        state.add_starts(vec![far.clone()]).unwrap();
        let (gens, result) = points_of(state);
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.0).abs() < 1e-6, "{best:?}");
        assert_eq!(best.x[4], 0.75);

        // Coarse scans: every level of coordinate 3 with coordinate 4 at 0, 0.5, 1; each followed
        // by a fine scan of coordinate 4's levels next to the 3 best, each point once.
        let scans: Vec<usize> = (0..result.runs.len())
            .filter(|&k| result.runs[k].role == Role::Scan)
            .collect();
        assert!(scans.len() >= 8, "{:?}", result.runs);
        for pair in scans.chunks(2) {
            let (coarse, fine) = (&result.runs[pair[0]], &result.runs[pair[1]]);
            assert_eq!(coarse.popsize, 15);
            assert!((1..=6).contains(&fine.popsize), "{fine:?}");
        }
        let coarse_points: Vec<&Vec<Vec<f64>>> = gens
            .iter()
            .filter(|g| g.0.len() == 15)
            .map(|g| &g.0)
            .collect();
        for pts in &coarse_points {
            assert!(pts.iter().all(|p| [0.0, 0.5, 1.0].contains(&p[4])));
        }
        for g in gens.iter().filter(|g| (1..=6).contains(&g.0.len())) {
            let pts = &g.0;
            assert!(pts.iter().all(|p| [0.25, 0.75].contains(&p[4])), "{pts:?}");
            for (i, p) in pts.iter().enumerate() {
                assert!(!pts[..i].contains(p), "a fine point twice");
            }
        }
        // Halving: the first round scans around each of the three starts (the two best explore
        // results and the one from elsewhere) once, before any start gets a second cycle.
        let continuous = |pts: &Vec<Vec<f64>>| pts[0][..3].to_vec();
        let first_round: Vec<Vec<f64>> = coarse_points
            .iter()
            .take(3)
            .map(|p| continuous(p))
            .collect();
        assert!(
            first_round.contains(&far_x[..3].to_vec()),
            "{first_round:?}"
        );
        for (i, c) in first_round.iter().enumerate() {
            assert!(
                !first_round[..i].contains(c),
                "a start refined twice in round one"
            );
        }
    }

    /// A problem whose starts are labelled by their first discrete coordinate's level: of the
    /// starts in one level only the best is refined.
    struct Labelled;
    impl Problem for Labelled {
        type Info = ();
        fn evaluate(&self, x: &[f64]) -> (f64, ()) {
            Categorical.evaluate(x)
        }
        fn start_key(&self, x: &[f64]) -> Option<Vec<i64>> {
            Some(vec![(x[3] * 4.0).round() as i64])
        }
    }

    #[test]
    fn starts_of_one_label_are_refined_once_and_halving_resumes_bit_for_bit() {
        let cfg = halving_config(5, 5000);
        let start = |x2: f64, x3: f64| {
            let x = vec![0.5, 0.5, x2, x3, 0.0];
            Best {
                f: Labelled.evaluate(&x).0,
                x,
            }
        };
        // Three starts from elsewhere, two of one label (level 2 of coordinate 3, where none of
        // this seed's explore results lies), the one with x2 = 0.55 the better of those.
        let (better, worse) = (start(0.55, 0.5), start(0.6, 0.52));
        assert!(better.f < worse.f);
        let starts = vec![worse.clone(), better.clone(), start(0.7, 0.0)];
        let fresh = || {
            let mut s = Executor::new(&Labelled, cfg.clone()).unwrap().into_state();
            s.add_starts(starts.clone()).unwrap();
            s
        };
        let run = |state: ExecutorState, cut: Option<u64>| {
            let stop = Arc::new(AtomicBool::new(false));
            let flag = stop.clone();
            let mut gens: Vec<(usize, Vec<f64>, Vec<u64>)> = Vec::new();
            let mut ex = Executor::resume(&Labelled, state)
                .observe_with(|r| {
                    let costs = r.costs.iter().map(|c| c.to_bits()).collect();
                    gens.push((r.xs.len(), r.xs[0].iter().copied().collect(), costs));
                    if Some(r.generation) == cut {
                        flag.store(true, Ordering::SeqCst);
                    }
                    Ok(())
                })
                .stop_flag(stop);
            let result = ex.run().unwrap();
            let state = ex.into_state();
            (gens, result, state)
        };
        let (whole, result, _) = run(fresh(), None);
        // The coarse scans around a start hold its continuous coordinates: the better start of
        // level 2 is scanned, the worse never.
        let scanned: Vec<Vec<f64>> = whole
            .iter()
            .filter(|g| g.0 == 15)
            .map(|g| g.1[..3].to_vec())
            .collect();
        assert!(scanned.contains(&better.x[..3].to_vec()), "{scanned:?}");
        assert!(!scanned.contains(&worse.x[..3].to_vec()), "{scanned:?}");
        // Interrupted in the first round (after the third coarse scan), resumed through a
        // serialised checkpoint: the same generations and result.
        let cut = whole
            .iter()
            .enumerate()
            .filter(|(_, g)| g.0 == 15)
            .map(|(k, _)| k as u64 + 1)
            .nth(2)
            .unwrap()
            + 1;
        let (mut before, stopped, state) = run(fresh(), Some(cut));
        assert_eq!(stopped.termination, Termination::Interrupted);
        let state: ExecutorState =
            serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
        state.check().unwrap();
        // Starts are only taken while the exploration lasts.
        assert!(state.clone().add_starts(vec![start(0.5, 0.5)]).is_err());
        let (after, resumed, _) = run(state, None);
        before.extend(after);
        assert_eq!(before, whole);
        assert_eq!(resumed, result);
    }

    #[test]
    fn ladder_rungs_follow_the_first_round_and_resume_bit_for_bit() {
        let mut cfg = halving_config(7, 6000);
        cfg.explore_refine.as_mut().unwrap().ladder = Some(Ladder {
            step: 1,
            radius: 2,
            evals: 40,
        });
        let state = || {
            Executor::new(&Categorical, cfg.clone())
                .unwrap()
                .into_state()
        };
        let (gens, result) = points_of(state());
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.0).abs() < 1e-6, "{best:?}");
        // A rung: a local CMA-ES of 40 evaluations (5 generations of 8) with both discrete
        // coordinates held; a cycle's own local has 600.
        let is_rung = |r: &RunSummary| r.role == Role::Refine && r.evaluations <= 40;
        let first = result.runs.iter().position(is_rung).expect("a rung");
        let locals_before = result.runs[..first]
            .iter()
            .filter(|r| r.role == Role::Refine)
            .count();
        assert!(
            locals_before >= 2,
            "the first round (two starts) has no ladder"
        );
        let mut k = first;
        while k < result.runs.len() {
            if !is_rung(&result.runs[k]) {
                k += 1;
                continue;
            }
            // One ladder: at most 4 rungs (1 and 2 levels either way), each another level of
            // coordinate 4, then the cycle's local.
            let start = k;
            while k < result.runs.len() && is_rung(&result.runs[k]) {
                k += 1;
            }
            let levels: Vec<f64> = result.runs[start..k].iter().map(|r| r.fixed[1].1).collect();
            assert!(levels.len() <= 4, "{levels:?}");
            for (i, v) in levels.iter().enumerate() {
                assert!([0.0, 0.25, 0.5, 0.75, 1.0].contains(v));
                assert!(!levels[..i].contains(v), "{levels:?}");
            }
            if k < result.runs.len() {
                assert_eq!(result.runs[k].role, Role::Refine);
                assert!(result.runs[k].evaluations > 40);
            }
        }
        // Interrupted inside the first ladder, resumed through a serialised checkpoint.
        let cut: u64 = result.runs[..=first]
            .iter()
            .map(|r| r.generations)
            .sum::<u64>()
            - 2;
        let (before, stopped, st) = interrupted_at(&Categorical, cfg.clone(), cut);
        assert_eq!(stopped.termination, Termination::Interrupted);
        let st: ExecutorState = serde_json::from_str(&serde_json::to_string(&st).unwrap()).unwrap();
        st.check().unwrap();
        let (after, resumed_result) = resumed(&Categorical, st);
        let whole: Vec<Vec<u64>> = gens.iter().map(|g| g.1.clone()).collect();
        assert_eq!([before, after].concat(), whole);
        assert_eq!(resumed_result, result);
    }

    /// [`Categorical`], except that at its optimal levels (1, 3) the continuous coordinates
    /// also have a narrow valley beside the sphere: x0 above 0.85, floor −0.5 at
    /// x1 = x2 = 0.4. The optimum is −1.5; the sphere's is −1, at x0 = 0.4, 11 refinement σ0
    /// (0.05) from the valley's edge.
    struct Valley;
    impl Problem for Valley {
        type Info = ();
        fn evaluate(&self, x: &[f64]) -> (f64, ()) {
            let (f, ()) = Categorical.evaluate(x);
            let level = |v: f64| ((v * 4.0).round() as usize).min(4);
            if (level(x[3]), level(x[4])) != (1, 3) || x[0] <= 0.85 {
                return (f, ());
            }
            let valley = -1.5 + (x[1] - 0.4).powi(2) + (x[2] - 0.4).powi(2);
            (f.min(valley), ())
        }
    }

    #[test]
    fn draws_leave_a_plateau_once_and_resume_bit_for_bit() {
        let with = |draws: Option<Draws>| {
            // One explore instance, and a budget that leaves few late ones.
            let mut cfg = halving_config(2, 3000);
            let er = cfg.explore_refine.as_mut().unwrap();
            er.explore_share = 0.01;
            er.draws = draws;
            cfg
        };
        let cfg = with(Some(Draws {
            count: 30,
            evals: 40,
        }));
        let run = |cfg: ExecutorConfig| {
            let mut gens = Vec::new();
            let result = Executor::new(&Valley, cfg)
                .unwrap()
                .observe_with(|r| {
                    gens.push(r.costs.iter().map(|c| c.to_bits()).collect::<Vec<u64>>());
                    Ok(())
                })
                .run()
                .unwrap();
            (gens, result)
        };
        let (gens, result) = run(cfg.clone());
        let best = result.best.clone().unwrap();
        assert!((best.f + 1.5).abs() < 1e-3, "{best:?}");
        // 30 draws of 40 evaluations (5 generations of 8), one after the other, after the
        // first round's one cycle (one start: the one explore result) and the next cycle's
        // scans, each holding the incumbent's discrete coordinates.
        let is_draw = |r: &RunSummary| r.role == Role::Refine && r.evaluations <= 40;
        let first = result.runs.iter().position(is_draw).expect("a draw");
        let draws = &result.runs[first..first + 30];
        assert!(draws.iter().all(is_draw), "{draws:?}");
        // Once in the run: any other short local is the last instance, cut by the budget.
        let last = result.runs.len() - 1;
        assert!((first + 30..last).all(|k| !is_draw(&result.runs[k])));
        assert!(draws
            .iter()
            .all(|r| r.fixed == draws[0].fixed && r.fixed.len() == 2));
        let refines_before = result.runs[..first]
            .iter()
            .filter(|r| r.role == Role::Refine)
            .count();
        assert_eq!(refines_before, 1, "{:?}", result.runs);
        // The valley was first reached by a draw, and the cycle's local CMA-ES went on from it.
        let found = result
            .runs
            .iter()
            .position(|r| r.best_f.is_some_and(|f| f < -1.1));
        assert!(
            found.is_some_and(|k| (first..first + 30).contains(&k)),
            "{:?}",
            result.runs
        );
        let after = &result.runs[first + 30];
        assert!(after.role == Role::Refine && after.evaluations > 40);
        assert!(after.best_f.unwrap() < -1.4, "{after:?}");
        // Interrupted inside the draws, resumed through a serialised checkpoint.
        let cut: u64 = result.runs[..first + 3]
            .iter()
            .map(|r| r.generations)
            .sum::<u64>()
            - 2;
        let (before, stopped, st) = interrupted_at(&Valley, cfg, cut);
        assert_eq!(stopped.termination, Termination::Interrupted);
        let st: ExecutorState = serde_json::from_str(&serde_json::to_string(&st).unwrap()).unwrap();
        st.check().unwrap();
        let (after, resumed_result) = resumed(&Valley, st);
        assert_eq!([before, after].concat(), gens);
        assert_eq!(resumed_result, result);
    }

    #[test]
    fn explore_refine_refuses_what_it_cannot_run() {
        let err = |cfg: ExecutorConfig| match Executor::new(&Categorical, cfg) {
            Err(CmaesError::Config(m)) => m,
            other => panic!(
                "expected a configuration error, got {:?}",
                other.map(|_| ())
            ),
        };
        let mut cfg = explore_refine_config(1, 1000);
        cfg.stop.max_evaluations = None;
        assert!(err(cfg).contains("evaluation budget"));
        let mut cfg = explore_refine_config(1, 1000);
        cfg.explore_refine.as_mut().unwrap().scan_groups = vec![vec![0]];
        assert!(err(cfg).contains("coordinate 0 is not a discrete coordinate"));
        let mut cfg = explore_refine_config(1, 1000);
        cfg.explore_refine = None;
        assert!(err(cfg).contains("parameters are missing"));
        let mut cfg = explore_refine_config(1, 1000);
        cfg.explore_refine.as_mut().unwrap().draws = Some(Draws {
            count: 0,
            evals: 10,
        });
        assert!(err(cfg).contains("draws need a count"));
        let mut cfg = explore_refine_config(1, 1000);
        cfg.explore_refine.as_mut().unwrap().draws = Some(Draws {
            count: 4,
            evals: 10,
        });
        cfg.solver.bounds = None;
        assert!(err(cfg).contains("draws need bounds"));
    }
}
