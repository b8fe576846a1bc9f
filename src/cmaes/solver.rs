//! The CMA-ES solver: state, `ask`, `tell`, and the per-run termination criteria.

use std::collections::VecDeque;
use std::fmt;

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::bounds::BoundTransform;
use super::margin::{Discrete, DiscreteMode};
use super::params::{StepSizeDamping, StrategyParams};
use super::problem::CmaesError;

/// Configuration of one CMA-ES run (plain data, serialisable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverConfig {
    /// Initial mean x0 (inside the bounds, if any).
    pub x0: Vec<f64>,
    /// Initial step size σ0 (> 0), in the units of x.
    pub sigma0: f64,
    /// Population size λ; `None` for the default 4 + ⌊3 ln n⌋.
    pub popsize: Option<usize>,
    /// Seed of the random number generator.
    pub seed: u64,
    /// Box bounds (lower, upper), one pair per coordinate; `None` for an unbounded search.
    pub bounds: Option<(Vec<f64>, Vec<f64>)>,
    /// Discrete coordinates and their grids.
    pub discrete: Vec<Discrete>,
    /// How discrete coordinates are handled.
    pub discrete_mode: DiscreteMode,
    /// Step-size damping formula (the tutorial's by default; see [`StepSizeDamping`]).
    #[serde(default)]
    pub damping: StepSizeDamping,
}

impl SolverConfig {
    /// An unbounded, continuous configuration with default population size.
    pub fn new(x0: Vec<f64>, sigma0: f64, seed: u64) -> Self {
        SolverConfig {
            x0,
            sigma0,
            popsize: None,
            seed,
            bounds: None,
            discrete: Vec::new(),
            discrete_mode: DiscreteMode::Round,
            damping: StepSizeDamping::Tutorial,
        }
    }

    /// The same configuration searching `space`: its box as the bounds and its discrete
    /// coordinates.
    pub fn with_space(mut self, space: &crate::search_space::SearchSpace) -> Self {
        self.bounds = Some((space.lower.clone(), space.upper.clone()));
        self.discrete = space.discrete.clone();
        self
    }

    /// The same configuration with the coordinates `fixed` (indices, ascending) removed: x0,
    /// bounds and discrete coordinates of the others, in their order (discrete indices
    /// renumbered). The caller inserts the fixed values back into every point it evaluates.
    pub fn without(&self, fixed: &[usize]) -> SolverConfig {
        let keep: Vec<usize> = (0..self.x0.len()).filter(|i| !fixed.contains(i)).collect();
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        SolverConfig {
            x0: pick(&self.x0),
            bounds: self.bounds.as_ref().map(|(lo, hi)| (pick(lo), pick(hi))),
            discrete: self
                .discrete
                .iter()
                .filter_map(|d| {
                    keep.iter()
                        .position(|&i| i == d.index)
                        .map(|index| Discrete {
                            index,
                            levels: d.levels.clone(),
                        })
                })
                .collect(),
            ..self.clone()
        }
    }

    /// The population size this configuration resolves to.
    pub fn resolved_popsize(&self) -> usize {
        self.popsize
            .unwrap_or_else(|| StrategyParams::default_popsize(self.x0.len().max(1)))
    }
}

/// Per-run termination thresholds (plain data, serialisable). The global limits (generations,
/// evaluations, target) apply to the whole executor run, summed over restarts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopCriteria {
    /// Stop after this many generations in total (`MaxIterations`).
    pub max_generations: Option<u64>,
    /// End a CMA-ES instance after this many of its own generations (`RunIterations`), a local
    /// criterion: with restarts, the next instance follows. Absent in configurations written
    /// before it existed.
    #[serde(default)]
    pub max_run_generations: Option<u64>,
    /// Stop after this many evaluations in total (`MaxEvaluations`), checked after each
    /// generation.
    pub max_evaluations: Option<u64>,
    /// Stop as soon as a cost ≤ target is evaluated (`TargetReached`).
    pub target: Option<f64>,
    /// `TolFun`: the range of the costs of the current generation and of the best costs of the
    /// last ⌊10 + 30 n/λ⌋ generations are both below this (pycma `tolfun`, 1e-11).
    pub tol_fun: f64,
    /// `TolFunHist`: the range of the best costs of the last ⌊10 + 30 n/λ⌋ generations (at
    /// least 10 of them recorded) is below this (pycma `tolfunhist`, 1e-12).
    pub tol_fun_hist: f64,
    /// `TolX`: σ·max(|p_c,i|, √C_ii) (times A_i) below this for every coordinate, in the
    /// units of x (pycma `tolx`, 1e-11).
    pub tol_x: f64,
    /// `ConditionNumber`: the condition number of C exceeds this (pycma `tolconditioncov`,
    /// 1e14).
    pub tol_condition: f64,
    /// `TolUpSigma`: σ·√λ_max(C)/σ0 exceeds this, a sign of divergence (pycma `tolupsigma`,
    /// 1e20).
    pub tol_up_sigma: f64,
    /// `Stagnation`, pycma's `tolstagnation` with its default T = ⌊100 + 100 n^1.5/λ⌋
    /// generations (685 for the co-design's n = 13, λ = 8, stage2-jump.md §8.3). The best and
    /// median costs of every 5th generation are kept; with l = ⌊max(T/10, entries/10)⌋, the run
    /// stagnates when more than n (5 + 100/λ) generations and more than 100 entries are
    /// recorded, the best cost so far is more than T/2 generations old, and the medians of the
    /// newest l entries of both histories are not better than those of the l before them.
    pub stagnation: bool,
    /// `TolFlatFitness`, pycma's `tolflatfitness`: the best cost of a generation equals the
    /// cost at rank ⌊0.75 λ⌋ for more than F generations in a row. F = 1 (pycma's default), or
    /// 3 + 30 k/n when k of the n coordinates are discrete and handled with margin (pycma's
    /// default with `integer_variables`), since identical grid points then give equal costs.
    pub flat_fitness: bool,
    /// `NoEffectAxis` / `NoEffectCoord` (tutorial, appendix B.3): adding 0.1 σ times a
    /// principal axis, or 0.2 σ √C_ii to a coordinate, does not change the mean.
    pub no_effect: bool,
}

impl Default for StopCriteria {
    fn default() -> Self {
        StopCriteria {
            max_generations: None,
            max_run_generations: None,
            max_evaluations: None,
            target: None,
            tol_fun: 1e-11,
            tol_fun_hist: 1e-12,
            tol_x: 1e-11,
            tol_condition: 1e14,
            tol_up_sigma: 1e20,
            stagnation: true,
            flat_fitness: true,
            no_effect: true,
        }
    }
}

/// Why a run (or a single CMA-ES instance, before a restart) stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Termination {
    /// The generation limit was reached.
    MaxIterations,
    /// The evaluation limit was reached.
    MaxEvaluations,
    /// A cost ≤ target was found.
    TargetReached,
    /// Costs are flat: current generation and recent best costs within `tol_fun`.
    TolFun,
    /// Recent best costs within `tol_fun_hist`.
    TolFunHist,
    /// The search distribution is smaller than `tol_x` in every coordinate.
    TolX,
    /// σ grew by more than `tol_up_sigma` (divergence).
    TolUpSigma,
    /// No improvement of the best and median costs over many generations.
    Stagnation,
    /// The best and most of the other costs of a generation are equal, repeatedly.
    TolFlatFitness,
    /// The condition number of C exceeds `tol_condition`.
    ConditionNumber,
    /// A step along a principal axis no longer changes the mean (numerical precision).
    NoEffectAxis,
    /// A step along a coordinate no longer changes the mean (numerical precision).
    NoEffectCoord,
    /// The eigendecomposition of C failed to converge within its iteration cap.
    EigenFailure,
    /// An update of the distribution would have left the finite range (and was undone).
    NumericalFailure,
    /// A BIPOP small-population run used up its evaluation allowance.
    RunBudget,
    /// A CMA-ES instance reached its own generation limit (`max_run_generations`).
    RunIterations,
    /// The stop flag was raised (e.g. Ctrl-C); the last checkpoint can be resumed.
    Interrupted,
    /// The spread of the continuous coordinates fell below the instance's tolerance
    /// ([`crate::cmaes::ExploreRefine`]): the instance has found its basin (exploration) or
    /// its optimum to the precision asked (refinement).
    Converged,
    /// A scan of discrete coordinates ([`crate::cmaes::ExploreRefine`]) was evaluated.
    Scanned,
}

impl Termination {
    /// Whether this reason ends the whole optimisation (no restart follows).
    pub fn is_global(self) -> bool {
        matches!(
            self,
            Termination::MaxIterations
                | Termination::MaxEvaluations
                | Termination::TargetReached
                | Termination::Interrupted
        )
    }
}

impl fmt::Display for Termination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Termination::MaxIterations => "max iterations",
            Termination::MaxEvaluations => "max evaluations",
            Termination::TargetReached => "target reached",
            Termination::TolFun => "tolfun",
            Termination::TolFunHist => "tolfunhist",
            Termination::TolX => "tolx",
            Termination::TolUpSigma => "tolupsigma",
            Termination::Stagnation => "stagnation",
            Termination::TolFlatFitness => "tolflatfitness",
            Termination::ConditionNumber => "condition number",
            Termination::NoEffectAxis => "no effect axis",
            Termination::NoEffectCoord => "no effect coordinate",
            Termination::EigenFailure => "eigendecomposition failed",
            Termination::NumericalFailure => "numerical failure",
            Termination::RunBudget => "run budget",
            Termination::RunIterations => "run generation limit",
            Termination::Interrupted => "interrupted",
            Termination::Converged => "converged",
            Termination::Scanned => "scanned",
        };
        f.write_str(s)
    }
}

/// The best point found so far and its (finite) cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// The point, as evaluated (inside the bounds, discrete coordinates on their grid).
    pub x: Vec<f64>,
    /// Its cost.
    pub f: f64,
}

/// Numerical safeguards (documented constants).
/// Eigenvalues of C below λ_max·1e-16 (below double precision) are lifted by adding a multiple
/// of the identity to C; the `ConditionNumber` criterion (1e14) stops a run before that matters.
const EIGEN_FLOOR: f64 = 1e-16;
/// Iteration cap of the symmetric eigensolver, per dimension (QR sweeps converge in a few per
/// eigenvalue).
const EIGEN_ITER_PER_DIM: usize = 100;
/// The log step-size change per generation is clipped to ±1 (pycma `max_delta_log_sigma`).
const MAX_DELTA_LOG_SIGMA: f64 = 1.0;
/// σ is kept in [σ0·1e-30, σ0·1e30]: far outside anything the termination criteria allow,
/// it only prevents 0 and ∞ from ever entering the state.
const SIGMA_RANGE: f64 = 1e30;
/// Constant term of the h_σ threshold (pycma): ‖p_σ‖²/(1 − (1 − c_σ)^{2g})/n − 1 < 1 + 4/(n + 1).
const H_SIGMA_A: f64 = 1.0;
/// `TolFunHist` needs at least this many recorded best costs (pycma: `len(fit.hist) > 9`).
const TOLFUNHIST_MIN_LEN: usize = 10;

/// Length of the best-cost history of `TolFun`/`TolFunHist`: ⌊10 + 30 n/λ⌋. pycma appends the
/// best cost and drops the oldest while `len(fit.hist) > 10 + 30 N/popsize` (a float), which
/// keeps the largest whole number of entries not above that bound.
fn hist_len(n: usize, lambda: usize) -> usize {
    (10.0 + 30.0 * n as f64 / lambda as f64).floor() as usize
}

/// The stagnation histories record every 5th generation (pycma: `countiter % 5 == 0`) ...
const STAGNATION_EVERY: u64 = 5;
/// ... and keep at most 20 000 entries (pycma: `len(fit.histbest) > 2e4`).
const STAGNATION_MAX: usize = 20_000;

/// The samples of the last `ask`, kept for `tell`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Pending {
    /// y_k = B D z_k ~ N(0, C).
    y: Vec<DVector<f64>>,
    /// The evaluated points.
    x: Vec<DVector<f64>>,
}

/// A CMA-ES instance: owns the full state (distribution, paths, histories, RNG).
///
/// Serialisable; a deserialised instance continues exactly where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CmaEs {
    params: StrategyParams,
    bounds: Option<BoundTransform>,
    discrete: Vec<Discrete>,
    /// `discrete_of[i]`: index into `discrete` for coordinate i.
    discrete_of: Vec<Option<usize>>,
    /// Margin α when CMA-ES with margin is active.
    margin: Option<f64>,
    /// Mean m of the internal (unbounded) distribution.
    mean: DVector<f64>,
    sigma: f64,
    sigma0: f64,
    /// Diagonal scaling A of CMA-ES with margin (1 for continuous coordinates).
    a: DVector<f64>,
    c: DMatrix<f64>,
    /// Eigenvectors of C (columns).
    b: DMatrix<f64>,
    /// Square roots of the eigenvalues of C.
    d: DVector<f64>,
    /// C^{-1/2} = B D⁻¹ Bᵀ.
    inv_sqrt_c: DMatrix<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: u64,
    evaluations: u64,
    eigen_generation: u64,
    eigen_failed: bool,
    /// An update would have left the finite range and was undone (`NumericalFailure`).
    #[serde(default)]
    numerical_failure: bool,
    rng: ChaCha8Rng,
    pending: Option<Pending>,
    best: Option<Best>,
    /// Best cost of each of the last ⌊10 + 30 n/λ⌋ generations (newest last).
    hist_best: VecDeque<f64>,
    /// Best and median cost of every 5th generation, for the stagnation criterion (newest
    /// last).
    stag_best: VecDeque<f64>,
    stag_median: VecDeque<f64>,
    /// 1-based evaluation count at which the best cost so far was evaluated (pycma
    /// `best.evals`).
    best_evaluation: u64,
    /// Consecutive generations with a flat fitness (pycma `fit.flatfit_iterations`).
    flat_generations: u64,
    /// max − min of the costs of the last generation.
    last_range: f64,
    /// Best cost of the last generation, if finite.
    last_best: Option<f64>,
}

/// Costs that are not finite are ranked worst and stored as f64::MAX, so that no NaN or ∞ is
/// ever part of the state (the state must serialise exactly).
fn rank_key(f: f64) -> f64 {
    if f.is_nan() || f == f64::INFINITY {
        f64::MAX
    } else if f == f64::NEG_INFINITY {
        f64::MIN
    } else {
        f
    }
}

impl CmaEs {
    /// A new instance for `config` (random stream 0 of the seed).
    pub fn new(config: &SolverConfig) -> Result<Self, CmaesError> {
        Self::with_overrides(config, config.resolved_popsize(), config.sigma0, 0)
    }

    /// A new instance with the population size, σ0 and random stream set explicitly (restarts
    /// use a fresh stream of the same seed each).
    pub fn with_overrides(
        config: &SolverConfig,
        popsize: usize,
        sigma0: f64,
        stream: u64,
    ) -> Result<Self, CmaesError> {
        let n = config.x0.len();
        let params = StrategyParams::with_damping(n, popsize, config.damping)?;
        if !(sigma0.is_finite() && sigma0 > 0.0) {
            return Err(CmaesError::Config(format!(
                "sigma0 must be positive and finite, got {sigma0}"
            )));
        }
        if config.x0.iter().any(|v| !v.is_finite()) {
            return Err(CmaesError::Config("x0 must be finite".into()));
        }
        let bounds = match &config.bounds {
            Some((lo, hi)) => {
                if lo.len() != n {
                    return Err(CmaesError::Config(format!(
                        "bounds have {} coordinates, x0 has {n}",
                        lo.len()
                    )));
                }
                let t = BoundTransform::new(lo, hi)?;
                if !t.contains(&config.x0) {
                    return Err(CmaesError::Config("x0 is outside the bounds".into()));
                }
                Some(t)
            }
            None => None,
        };
        let mut discrete_of = vec![None; n];
        for (k, d) in config.discrete.iter().enumerate() {
            d.validate(n).map_err(CmaesError::Config)?;
            if discrete_of[d.index].is_some() {
                return Err(CmaesError::Config(format!(
                    "discrete coordinate {} is given twice",
                    d.index
                )));
            }
            if let Some(t) = &bounds {
                let (l, u) = (t.lower()[d.index], t.upper()[d.index]);
                if d.levels[0] < l || d.levels[d.levels.len() - 1] > u {
                    return Err(CmaesError::Config(format!(
                        "levels of discrete coordinate {} leave its bounds [{l}, {u}]",
                        d.index
                    )));
                }
            }
            discrete_of[d.index] = Some(k);
        }
        let margin = match config.discrete_mode {
            DiscreteMode::Round => None,
            DiscreteMode::Margin { alpha } if !config.discrete.is_empty() => {
                let a = alpha.unwrap_or(1.0 / (n as f64 * popsize as f64));
                if !(a > 0.0 && a < 0.5) {
                    return Err(CmaesError::Config(format!(
                        "margin alpha must be in (0, 0.5), got {a}"
                    )));
                }
                Some(a)
            }
            DiscreteMode::Margin { .. } => None,
        };
        // Internal mean: the preimage of x0 under the boundary transformation, except for
        // margin-handled discrete coordinates, which live unbounded in the internal space.
        let mean = DVector::from_iterator(
            n,
            (0..n).map(
                |i| match (&bounds, margin.is_some() && discrete_of[i].is_some()) {
                    (Some(t), false) => t.inverse_coord(i, config.x0[i]),
                    _ => config.x0[i],
                },
            ),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(stream);
        let mut s = CmaEs {
            params,
            bounds,
            discrete: config.discrete.clone(),
            discrete_of,
            margin,
            mean,
            sigma: sigma0,
            sigma0,
            a: DVector::from_element(n, 1.0),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            inv_sqrt_c: DMatrix::identity(n, n),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            evaluations: 0,
            eigen_generation: 0,
            eigen_failed: false,
            numerical_failure: false,
            rng,
            pending: None,
            best: None,
            hist_best: VecDeque::new(),
            stag_best: VecDeque::new(),
            stag_median: VecDeque::new(),
            best_evaluation: 0,
            flat_generations: 0,
            last_range: f64::MAX,
            last_best: None,
        };
        s.apply_margin();
        Ok(s)
    }

    /// The largest standard deviation of the search distribution over the continuous
    /// coordinates, σ·A_i·√C_ii, in the units of x (internal units: the boundary transformation
    /// is the identity inside the box). Discrete coordinates under margin are left out: the
    /// margin keeps their spread from shrinking. `None` when every coordinate is discrete.
    pub fn continuous_spread(&self) -> Option<f64> {
        (0..self.params.n)
            .filter(|&i| self.margin.is_none() || self.discrete_of[i].is_none())
            .map(|i| self.sigma * self.a[i] * self.c[(i, i)].sqrt())
            .reduce(f64::max)
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.params.n
    }

    /// Population size λ.
    pub fn popsize(&self) -> usize {
        self.params.lambda
    }

    /// The strategy parameters in use.
    pub fn params(&self) -> &StrategyParams {
        &self.params
    }

    /// Number of completed generations (`tell` calls).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Number of evaluations told so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Current step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Initial step size σ0 of this instance.
    pub fn sigma0(&self) -> f64 {
        self.sigma0
    }

    /// The mean of the distribution mapped to the search space (inside the bounds, discrete
    /// coordinates on their grid): the current point estimate.
    pub fn mean(&self) -> DVector<f64> {
        self.phenotype(&self.mean)
    }

    /// The mean of the internal (unbounded) distribution.
    pub fn internal_mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The covariance matrix C (the distribution's covariance is σ² A C A).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// The best point evaluated so far, if any cost was finite.
    pub fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }

    /// Condition number of C (ratio of largest to smallest eigenvalue, at the last
    /// decomposition).
    pub fn condition_number(&self) -> f64 {
        let max = self.d.max();
        let min = self.d.min();
        (max / min).powi(2)
    }

    /// Check the invariants of the state: σ and σ0 positive and finite, the mean, paths,
    /// margin scaling and C finite and of dimension n, C symmetric with a positive diagonal,
    /// and the strategy parameters those of (n, λ). Every state `tell` produces passes; a
    /// deserialised one may not.
    pub fn check_state(&self) -> Result<(), String> {
        let n = self.params.n;
        let finite = |v: &DVector<f64>| v.len() == n && v.iter().all(|x| x.is_finite());
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(format!("step size σ = {} is not positive", self.sigma));
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return Err(format!("σ0 = {} is not positive", self.sigma0));
        }
        if !(finite(&self.mean) && finite(&self.p_sigma) && finite(&self.p_c) && finite(&self.a)) {
            return Err("the mean or an evolution path is not finite or has the wrong size".into());
        }
        let square = |m: &DMatrix<f64>| m.nrows() == n && m.ncols() == n;
        let c = &self.c;
        if !(square(c) && square(&self.b) && square(&self.inv_sqrt_c) && finite(&self.d))
            || c.iter().any(|x| !x.is_finite())
        {
            return Err(
                "the covariance matrix or its decomposition is not finite or has the wrong size"
                    .into(),
            );
        }
        if self.discrete_of.len() != n
            || self.discrete.iter().enumerate().any(|(k, d)| {
                d.index >= n || self.discrete_of[d.index] != Some(k) || d.levels.is_empty()
            })
            || self.discrete_of.iter().flatten().count() != self.discrete.len()
        {
            return Err("the discrete coordinates do not match the dimension".into());
        }
        if self.stag_best.len() != self.stag_median.len()
            || self.best_evaluation > self.evaluations
            || self.pending.as_ref().is_some_and(|p| {
                p.y.len() != self.params.lambda
                    || p.x.len() != self.params.lambda
                    || p.y.iter().chain(&p.x).any(|v| v.len() != n)
            })
        {
            return Err("the histories or the pending population are inconsistent".into());
        }
        if (0..n).any(|i| c[(i, i)] <= 0.0 || (0..i).any(|j| c[(i, j)] != c[(j, i)])) {
            return Err("the covariance matrix is not symmetric with a positive diagonal".into());
        }
        let derived = |d| StrategyParams::with_damping(n, self.params.lambda, d).ok();
        if ![StepSizeDamping::Tutorial, StepSizeDamping::Pycma46]
            .into_iter()
            .any(|d| derived(d).as_ref() == Some(&self.params))
        {
            return Err("the strategy parameters do not match its dimension and population".into());
        }
        Ok(())
    }

    /// The margin α in use, if CMA-ES with margin is active.
    pub fn margin(&self) -> Option<f64> {
        self.margin
    }

    /// Map an internal point to the search space: boundary transformation, then encoding of
    /// discrete coordinates.
    fn phenotype(&self, internal: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.params.n,
            internal.iter().enumerate().map(|(i, &v)| {
                let disc = self.discrete_of[i].map(|k| &self.discrete[k]);
                match (disc, self.margin.is_some()) {
                    // Margin: encode the unbounded value; the levels lie inside the box.
                    (Some(d), true) => d.encode(v),
                    (Some(d), false) => {
                        let t = self.bounds.as_ref().map_or(v, |b| b.transform_coord(i, v));
                        d.encode(t)
                    }
                    (None, _) => self.bounds.as_ref().map_or(v, |b| b.transform_coord(i, v)),
                }
            }),
        )
    }

    /// Sample a new population of λ points. The returned points are the ones to evaluate: they
    /// lie inside the bounds, with discrete coordinates on their grids. Calling `ask` again
    /// before `tell` discards the previous population.
    pub fn ask(&mut self) -> Vec<DVector<f64>> {
        let n = self.params.n;
        let mut ys = Vec::with_capacity(self.params.lambda);
        let mut xs = Vec::with_capacity(self.params.lambda);
        for _ in 0..self.params.lambda {
            let z = DVector::from_iterator(
                n,
                (0..n).map(|_| -> f64 { StandardNormal.sample(&mut self.rng) }),
            );
            let y = &self.b * z.component_mul(&self.d);
            let internal = &self.mean + self.sigma * self.a.component_mul(&y);
            xs.push(self.phenotype(&internal));
            ys.push(y);
        }
        self.pending = Some(Pending {
            y: ys,
            x: xs.clone(),
        });
        xs
    }

    /// Update the distribution with the costs of the last `ask`'s points, in the same order.
    /// NaN and +∞ rank worst.
    pub fn tell(&mut self, costs: &[f64]) -> Result<(), CmaesError> {
        let pending = self.pending.take().ok_or(CmaesError::NoPendingAsk)?;
        let lambda = self.params.lambda;
        if costs.len() != lambda {
            let expected = lambda;
            self.pending = Some(pending);
            return Err(CmaesError::CostCount {
                expected,
                got: costs.len(),
            });
        }
        let n = self.params.n;
        let nf = n as f64;
        let p = &self.params;
        let keys: Vec<f64> = costs.iter().map(|&f| rank_key(f)).collect();
        // Stable sort: ties keep population order, so the ranking is deterministic.
        let mut order: Vec<usize> = (0..lambda).collect();
        order.sort_by(|&i, &j| keys[i].total_cmp(&keys[j]));

        self.generation += 1;
        self.evaluations += lambda as u64;

        // Best so far (finite costs only); `order[0]` is the first minimum in population order.
        let ib = order[0];
        if costs[ib].is_finite() && self.best.as_ref().is_none_or(|b| costs[ib] < b.f) {
            self.best = Some(Best {
                x: pending.x[ib].as_slice().to_vec(),
                f: costs[ib],
            });
            self.best_evaluation = self.evaluations - lambda as u64 + ib as u64 + 1;
        }

        // The mean and paths before the update, restored if the update leaves the finite range
        // (extreme σ0 or costs): the state must stay finite to be checkpointed and resumed. C and
        // σ are only replaced once the new values are known to be finite.
        let before = (self.mean.clone(), self.p_sigma.clone(), self.p_c.clone());

        // Weighted recombination of the μ best steps (tutorial, eq. 41): ⟨y⟩_w = Σ w_i y_{i:λ}.
        let mut y_w = DVector::zeros(n);
        for (rank, &k) in order.iter().take(p.mu).enumerate() {
            y_w.axpy(p.weights[rank], &pending.y[k], 1.0);
        }
        // m ← m + c_m σ A ⟨y⟩_w (eq. 42, with the margin scaling A).
        self.mean += (p.c_m * self.sigma) * self.a.component_mul(&y_w);

        // Step-size path (eq. 43): p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ) μ_eff) C^{-1/2} ⟨y⟩_w.
        let cs = p.c_sigma;
        self.p_sigma = (1.0 - cs) * &self.p_sigma
            + ((cs * (2.0 - cs) * p.mueff).sqrt()) * (&self.inv_sqrt_c * &y_w);
        let ps_norm = self.p_sigma.norm();
        // h_σ: stall the rank-one path while p_σ is long. pycma's squared form:
        // ‖p_σ‖²/(1 − (1 − c_σ)^{2g})/n − 1 < 1 + 4/(n + 1) (the tutorial's eq. after 45 uses
        // the unsquared norm with threshold (1.4 + 2/(n + 1)) E‖N(0, I)‖; nearly the same).
        let g = self.generation as f64;
        let h_sigma = ps_norm * ps_norm / (1.0 - (1.0 - cs).powf(2.0 * g)) / nf - 1.0
            < H_SIGMA_A + 4.0 / (nf + 1.0);
        let h = if h_sigma { 1.0 } else { 0.0 };
        // Rank-one path (eq. 45): p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c) μ_eff) ⟨y⟩_w.
        let cc = p.c_c;
        self.p_c = (1.0 - cc) * &self.p_c + (h * (cc * (2.0 - cc) * p.mueff).sqrt()) * &y_w;

        // Covariance update with active weights (eq. 46–47): negative weights are rescaled by
        // n/‖C^{-1/2} y_i‖² so that the rank-μ update stays bounded.
        let delta_h = (1.0 - h) * cc * (2.0 - cc);
        let w_sum: f64 = p.weights.iter().sum();
        let decay = 1.0 + p.c1 * delta_h - p.c1 - p.c_mu * w_sum;
        let mut c_new = decay * &self.c;
        c_new.ger(p.c1, &self.p_c, &self.p_c, 1.0);
        for (rank, &k) in order.iter().enumerate() {
            let w = p.weights[rank];
            if w == 0.0 {
                continue;
            }
            let y = &pending.y[k];
            let w_o = if w > 0.0 {
                w
            } else {
                let m2 = (&self.inv_sqrt_c * y).norm_squared();
                if m2 > 0.0 {
                    w * nf / m2
                } else {
                    w
                }
            };
            c_new.ger(p.c_mu * w_o, y, y, 1.0);
        }
        // Enforce symmetry.
        let c_new = 0.5 * (&c_new + c_new.transpose());

        // Cumulative step-size adaptation (eq. 44), log change clipped to ±1 as in pycma.
        let ds = (cs / p.d_sigma) * (ps_norm / p.chi_n - 1.0);
        let sigma = (self.sigma * ds.clamp(-MAX_DELTA_LOG_SIGMA, MAX_DELTA_LOG_SIGMA).exp())
            .clamp(self.sigma0 / SIGMA_RANGE, self.sigma0 * SIGMA_RANGE);

        let finite = |v: &DVector<f64>| v.iter().all(|x| x.is_finite());
        if sigma.is_finite()
            && finite(&self.mean)
            && finite(&self.p_sigma)
            && finite(&self.p_c)
            && c_new.iter().all(|x| x.is_finite())
        {
            self.c = c_new;
            self.sigma = sigma;
        } else {
            (self.mean, self.p_sigma, self.p_c) = before;
            self.numerical_failure = true;
        }
        if self.generation - self.eigen_generation >= self.params.eigen_interval {
            self.decompose();
        }
        self.apply_margin();

        // Histories for the termination criteria.
        let sorted = |rank: usize| keys[order[rank]];
        let best_k = sorted(0);
        self.last_range = sorted(lambda - 1) - best_k;
        self.last_best = Some(best_k);
        let hist_len = hist_len(n, lambda);
        self.hist_best.push_back(best_k);
        while self.hist_best.len() > hist_len {
            self.hist_best.pop_front();
        }
        if self.generation % STAGNATION_EVERY == 0 {
            // pycma's median of the sorted costs (mean of the middle two for even λ; halves
            // first, so that two f64::MAX keys do not overflow).
            let i = lambda / 2;
            let median_k = if lambda % 2 == 1 {
                sorted(i)
            } else {
                sorted(i - 1) / 2.0 + sorted(i) / 2.0
            };
            self.stag_best.push_back(best_k);
            self.stag_median.push_back(median_k);
            while self.stag_best.len() > STAGNATION_MAX {
                self.stag_best.pop_front();
                self.stag_median.pop_front();
            }
        }
        // pycma: flat unless the best cost is below the one at rank ⌊0.75 λ⌋.
        if best_k < sorted((0.75 * lambda as f64) as usize) {
            self.flat_generations = 0;
        } else {
            self.flat_generations += 1;
        }
        Ok(())
    }

    /// Eigendecomposition C = B D² Bᵀ with an iteration cap; on failure the previous
    /// decomposition is kept and the `EigenFailure` criterion fires.
    fn decompose(&mut self) {
        let n = self.params.n;
        self.eigen_generation = self.generation;
        let Some(eig) =
            SymmetricEigen::try_new(self.c.clone(), f64::EPSILON, EIGEN_ITER_PER_DIM * n.max(1))
        else {
            self.eigen_failed = true;
            return;
        };
        let mut ev = eig.eigenvalues;
        let max_ev = ev.max();
        if !(max_ev.is_finite() && max_ev > 0.0) || ev.iter().any(|v| !v.is_finite()) {
            self.eigen_failed = true;
            return;
        }
        let floor = max_ev * EIGEN_FLOOR;
        let min_ev = ev.min();
        if min_ev < floor {
            let shift = floor - min_ev;
            for i in 0..n {
                self.c[(i, i)] += shift;
            }
            ev.add_scalar_mut(shift);
        }
        self.b = eig.eigenvectors;
        self.d = ev.map(f64::sqrt);
        let d_inv = self.d.map(|v| 1.0 / v);
        self.inv_sqrt_c = &self.b * DMatrix::from_diagonal(&d_inv) * self.b.transpose();
    }

    /// Margin correction of every margin-handled discrete coordinate (updates m_j and A_j).
    fn apply_margin(&mut self) {
        let Some(alpha) = self.margin else {
            return;
        };
        for d in &self.discrete {
            let j = d.index;
            let sd_c = self.c[(j, j)].sqrt();
            let s = self.sigma * self.a[j] * sd_c;
            let (m, s_new) = super::margin::margin_correct(d, self.mean[j], s, alpha);
            self.mean[j] = m;
            if s_new != s && sd_c > 0.0 {
                self.a[j] = s_new / (self.sigma * sd_c);
            }
        }
    }

    /// The first per-run termination criterion that holds, if any (checked after `tell`).
    pub fn termination(&self, stop: &StopCriteria) -> Option<Termination> {
        if self.generation == 0 {
            return None;
        }
        let n = self.params.n;
        if self.eigen_failed {
            return Some(Termination::EigenFailure);
        }
        if self.numerical_failure {
            return Some(Termination::NumericalFailure);
        }
        // pycma: `len(fit.hist) > 9`, not a full history.
        let hist_min = self.hist_best.len() >= TOLFUNHIST_MIN_LEN;
        let hist_range = || {
            let max = self.hist_best.iter().copied().fold(f64::MIN, f64::max);
            let min = self.hist_best.iter().copied().fold(f64::MAX, f64::min);
            max - min
        };
        if self.generation > 1 && self.last_range < stop.tol_fun && hist_range() < stop.tol_fun {
            return Some(Termination::TolFun);
        }
        if hist_min && hist_range() < stop.tol_fun_hist {
            return Some(Termination::TolFunHist);
        }
        let tolx = (0..n).all(|i| {
            self.sigma * self.a[i] * self.p_c[i].abs().max(self.c[(i, i)].sqrt()) < stop.tol_x
        });
        if tolx {
            return Some(Termination::TolX);
        }
        if self.sigma * self.d.max() / self.sigma0 > stop.tol_up_sigma {
            return Some(Termination::TolUpSigma);
        }
        if self.condition_number() > stop.tol_condition {
            return Some(Termination::ConditionNumber);
        }
        if stop.no_effect {
            // NoEffectAxis: axis i = g mod n, step 0.1 σ d_i b_i.
            let i = (self.generation % n as u64) as usize;
            let step = (0.1 * self.sigma * self.d[i]) * self.b.column(i);
            if (0..n).all(|k| self.mean[k] + self.a[k] * step[k] == self.mean[k]) {
                return Some(Termination::NoEffectAxis);
            }
            if (0..n).any(|k| {
                self.mean[k] + 0.2 * self.sigma * self.a[k] * self.c[(k, k)].sqrt() == self.mean[k]
            }) {
                return Some(Termination::NoEffectCoord);
            }
        }
        if stop.stagnation && self.stagnated() {
            return Some(Termination::Stagnation);
        }
        if stop.flat_fitness && self.flat_generations as f64 > self.flat_fitness_limit() {
            return Some(Termination::TolFlatFitness);
        }
        None
    }

    /// pycma's default `tolflatfitness`: 1, or 3 + 30 k/n with k discrete coordinates handled
    /// with margin.
    fn flat_fitness_limit(&self) -> f64 {
        if self.margin.is_some() && !self.discrete.is_empty() {
            3.0 + 30.0 * self.discrete.len() as f64 / self.params.n as f64
        } else {
            1.0
        }
    }

    /// pycma's default `tolstagnation` T = int(100 + 100 n^1.5/λ) [generations], evaluated once
    /// per run as pycma does for its default.
    fn stagnation_limit(&self) -> f64 {
        let n = self.params.n as f64;
        let lambda = self.params.lambda as f64;
        (100.0 + 100.0 * n.powf(1.5) / lambda).floor()
    }

    /// pycma's `tolstagnation` test (see [`StopCriteria::stagnation`]).
    fn stagnated(&self) -> bool {
        let n = self.params.n as f64;
        let lambda = self.params.lambda as f64;
        let g = self.generation as f64;
        let t = self.stagnation_limit();
        let entries = self.stag_best.len();
        let l = (t / 10.0).max(entries as f64 / 10.0);
        if l > g {
            return false;
        }
        let l = l as usize;
        let since_best = (self.evaluations - self.best_evaluation) as f64 / lambda;
        if !(g > n * (5.0 + 100.0 / lambda) && since_best > t / 2.0) {
            return false;
        }
        if !(entries > 100 && 2 * l < entries) {
            return false;
        }
        // Newest l entries against the l before them.
        let not_better = |h: &VecDeque<f64>| {
            let newest = h.range(entries - l..).copied().collect();
            let before = h.range(entries - 2 * l..entries - l).copied().collect();
            median(newest) >= median(before)
        };
        not_better(&self.stag_median) && not_better(&self.stag_best)
    }

    /// Best cost of the last generation (non-finite costs as f64::MAX), if any.
    pub fn last_generation_best(&self) -> Option<f64> {
        self.last_best
    }
}

/// Median of a non-empty list (mean of the two middle values for even length).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    /// Only the criterion under test: everything else switched off.
    fn only(stagnation: bool, flat_fitness: bool) -> StopCriteria {
        StopCriteria {
            tol_fun: 0.0,
            tol_fun_hist: 0.0,
            tol_x: 0.0,
            tol_condition: f64::INFINITY,
            tol_up_sigma: f64::INFINITY,
            stagnation,
            flat_fitness,
            no_effect: false,
            ..StopCriteria::default()
        }
    }

    #[test]
    fn stagnation_fires_exactly_where_pycmas_rule_says() {
        // n = 4, λ = 8: T = ⌊100 + 100·8/8⌋ = 200. Costs that ignore x: the best ever (0, the
        // first point of generation 1) is never beaten, and the later generations alternate
        // between two patterns, so the windowed medians never improve. pycma's conditions:
        // g > 4 (5 + 100/8) = 70, (8g − 1)/8 > T/2 → g ≥ 101, more than 100 entries of every
        // 5th generation → g ≥ 505, and l = max(20, 101/10) = 20 with 2l < 101.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        let stop = only(true, false);
        for g in 1..=505u64 {
            es.ask();
            let costs: Vec<f64> = if g == 1 {
                (0..8).map(|i| i as f64).collect()
            } else {
                let b = if g % 2 == 0 { 1.0 } else { 1.5 };
                (0..8).map(|i| b + i as f64).collect()
            };
            es.tell(&costs).unwrap();
            let t = es.termination(&stop);
            if g < 505 {
                assert_eq!(t, None, "generation {g}");
            } else {
                assert_eq!(t, Some(Termination::Stagnation));
            }
        }
        // Costs that keep improving: no stagnation.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        for g in 1..=600u64 {
            es.ask();
            let base = 1000.0 - g as f64;
            es.tell(&(0..8).map(|i| base + i as f64).collect::<Vec<_>>())
                .unwrap();
            assert_eq!(es.termination(&stop), None, "generation {g}");
        }
    }

    #[test]
    fn an_update_that_leaves_the_finite_range_is_undone_and_ends_the_run() {
        // A linear cost from σ0 = 1e300: σ grows every generation until σ·y overflows.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 3], 1e300, 1)).unwrap();
        let stop = StopCriteria::default();
        let mut reason = None;
        for _ in 0..1000 {
            let xs = es.ask();
            let costs: Vec<f64> = xs.iter().map(|x| x[0]).collect();
            es.tell(&costs).unwrap();
            reason = es.termination(&stop);
            if reason.is_some() {
                break;
            }
        }
        assert_eq!(reason, Some(Termination::NumericalFailure));
        assert_eq!(es.check_state(), Ok(()));
        // JSON has no NaN or ∞ (serde_json writes null): the state reads back.
        let text = serde_json::to_string(&es).unwrap();
        let back: CmaEs = serde_json::from_str(&text).unwrap();
        assert_eq!(back.sigma, es.sigma);
    }

    #[test]
    fn check_state_refuses_edited_states() {
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.5; 3], 0.3, 1)).unwrap();
        for _ in 0..3 {
            let xs = es.ask();
            es.tell(&xs.iter().map(|x| sphere(x.as_slice())).collect::<Vec<_>>())
                .unwrap();
        }
        assert_eq!(es.check_state(), Ok(()));
        let json: serde_json::Value = serde_json::to_value(&es).unwrap();
        let edited = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut v = json.clone();
            edit(&mut v);
            let es: CmaEs = serde_json::from_value(v).unwrap();
            es.check_state()
        };
        // nalgebra writes a vector as [data, rows, cols]: shorten the data and the row count.
        assert!(edited(&|v| {
            v["d"][0].as_array_mut().unwrap().pop();
            v["d"][1] = serde_json::json!(2);
        })
        .is_err());
        assert!(edited(&|v| v["sigma"] = serde_json::json!(0.0)).is_err());
        assert!(edited(&|v| v["best_evaluation"] = serde_json::json!(10_000)).is_err());
    }

    #[test]
    fn flat_fitness_counts_generations_whose_best_ties_rank_three_quarters() {
        let stop = only(false, true);
        // λ = 8: flat when the best equals the cost at rank 6, for more than 1 generation.
        let mut es = CmaEs::new(&SolverConfig::new(vec![0.0; 4], 1.0, 3)).unwrap();
        let flat = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 9.0];
        let not_flat = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 3.0, 9.0];
        for (costs, expected) in [
            (&flat, None),
            (&not_flat, None),
            (&flat, None),
            (&flat, Some(Termination::TolFlatFitness)),
        ] {
            es.ask();
            es.tell(costs).unwrap();
            assert_eq!(es.termination(&stop), expected);
        }
        // With margin on 2 of 4 coordinates the limit is 3 + 30·2/4 = 18 generations.
        let mut cfg = SolverConfig::new(vec![0.0; 4], 1.0, 3);
        cfg.bounds = Some((vec![-5.0; 4], vec![5.0; 4]));
        cfg.discrete = (0..2)
            .map(|index| Discrete {
                index,
                levels: (-5..=5).map(f64::from).collect(),
            })
            .collect();
        cfg.discrete_mode = DiscreteMode::Margin { alpha: None };
        let mut es = CmaEs::new(&cfg).unwrap();
        for g in 1..=19 {
            es.ask();
            es.tell(&flat).unwrap();
            let expected = (g == 19).then_some(Termination::TolFlatFitness);
            assert_eq!(es.termination(&stop), expected, "generation {g}");
        }
    }

    /// Run ask/tell until f ≤ target or the generation limit; returns (best f, evaluations).
    fn minimise(
        cfg: &SolverConfig,
        f: impl Fn(&[f64]) -> f64,
        target: f64,
        gens: u64,
    ) -> (f64, u64) {
        let mut es = CmaEs::new(cfg).unwrap();
        for _ in 0..gens {
            let xs = es.ask();
            let costs: Vec<f64> = xs.iter().map(|x| f(x.as_slice())).collect();
            es.tell(&costs).unwrap();
            if es.best().unwrap().f <= target {
                break;
            }
        }
        (es.best().unwrap().f, es.evaluations())
    }

    /// Median evaluations to f ≤ 1e-10 over seeds 0–9 against pycma 4.6 on the same problem
    /// (`cma.CMAEvolutionStrategy(n * [x0], σ0, {'seed': s, 'ftarget': 1e-10})` with ask/tell
    /// until the target, default options, seeds 1–200), as (n, pycma median, lowest and highest
    /// of pycma's twenty ten-seed block medians):
    ///
    /// - sphere, x0 = 3·1, σ0 = 2: n = 2: 312 (300–330); n = 5: 864 (824–912);
    /// - Rosenbrock, x0 = 0.1·1, σ0 = 0.5: n = 2: 480 (441–519); n = 4: 1312 (1196–1396).
    ///
    /// Every pycma block median lies within 10% of its 200-seed median (0.91–1.08), so a ten-seed
    /// median within ±10% is what pycma's own figures support.
    fn assert_like_pycma(f: fn(&[f64]) -> f64, x0: f64, sigma0: f64, n: usize, pycma: f64) {
        let mut evals: Vec<f64> = (0..10)
            .map(|seed| {
                let cfg = SolverConfig::new(vec![x0; n], sigma0, seed);
                let (best, evals) = minimise(&cfg, f, 1e-10, 2000);
                assert!(best <= 1e-10, "n={n} seed={seed}: {best} after {evals}");
                evals as f64
            })
            .collect();
        let m = median(std::mem::take(&mut evals));
        assert!(
            (0.9 * pycma..=1.1 * pycma).contains(&m),
            "n={n}: median {m} evaluations, pycma {pycma}"
        );
    }

    #[test]
    fn sphere_reaches_target_in_as_many_evaluations_as_pycma() {
        assert_like_pycma(sphere, 3.0, 2.0, 2, 312.0);
        assert_like_pycma(sphere, 3.0, 2.0, 5, 864.0);
    }

    #[test]
    fn rosenbrock_reaches_target_in_as_many_evaluations_as_pycma() {
        assert_like_pycma(rosenbrock, 0.1, 0.5, 2, 480.0);
        assert_like_pycma(rosenbrock, 0.1, 0.5, 4, 1312.0);
    }

    #[test]
    fn bounds_are_never_violated() {
        // Optimum (2, 2, ..., −3) outside the box: the search presses against the bounds.
        let n = 6;
        let lo = vec![0.0; n];
        let hi = vec![1.0; n];
        let mut cfg = SolverConfig::new(vec![0.95; n], 0.8, 3);
        cfg.bounds = Some((lo.clone(), hi.clone()));
        let f = |x: &[f64]| {
            x.iter()
                .enumerate()
                .map(|(i, v)| (v - if i == n - 1 { -3.0 } else { 2.0 }).powi(2))
                .sum::<f64>()
        };
        let mut es = CmaEs::new(&cfg).unwrap();
        let mut count = 0;
        for _ in 0..300 {
            let xs = es.ask();
            for x in &xs {
                assert!(x.iter().all(|v| (0.0..=1.0).contains(v)), "{x:?}");
                count += 1;
            }
            let costs: Vec<f64> = xs.iter().map(|x| f(x.as_slice())).collect();
            es.tell(&costs).unwrap();
        }
        assert!(count > 2000);
        // Converged to the corner (1, ..., 1, 0): optimum of the box.
        let best = es.best().unwrap();
        let expect = 5.0 * 1.0 + 9.0;
        assert!((best.f - expect).abs() < 1e-6, "{}", best.f);
        let m = es.mean();
        assert!((m[0] - 1.0).abs() < 1e-3 && m[n - 1].abs() < 1e-3, "{m:?}");
    }

    #[test]
    fn nan_costs_rank_worst_and_never_become_best() {
        let cfg = SolverConfig::new(vec![1.0; 3], 0.5, 1);
        let mut es = CmaEs::new(&cfg).unwrap();
        for _ in 0..50 {
            let xs = es.ask();
            let costs: Vec<f64> = xs
                .iter()
                .enumerate()
                .map(|(k, x)| {
                    if k % 3 == 0 {
                        f64::NAN
                    } else {
                        sphere(x.as_slice())
                    }
                })
                .collect();
            es.tell(&costs).unwrap();
        }
        let b = es.best().unwrap();
        assert!(b.f.is_finite() && b.f < 1e-2, "{}", b.f);
        assert!(es.sigma().is_finite());
        let json = serde_json::to_string(&es).unwrap();
        let back: CmaEs = serde_json::from_str(&json).unwrap();
        assert_eq!(back.sigma().to_bits(), es.sigma().to_bits());
    }

    #[test]
    fn tell_checks_its_input() {
        let cfg = SolverConfig::new(vec![1.0; 3], 0.5, 1);
        let mut es = CmaEs::new(&cfg).unwrap();
        assert!(matches!(es.tell(&[1.0]), Err(CmaesError::NoPendingAsk)));
        let xs = es.ask();
        assert!(matches!(
            es.tell(&[1.0]),
            Err(CmaesError::CostCount { expected, got: 1 }) if expected == xs.len()
        ));
        // The population is still pending after a wrong count.
        assert!(es.tell(&vec![1.0; xs.len()]).is_ok());
    }

    #[test]
    fn rejects_bad_configs() {
        assert!(CmaEs::new(&SolverConfig::new(vec![], 1.0, 0)).is_err());
        assert!(CmaEs::new(&SolverConfig::new(vec![1.0], -1.0, 0)).is_err());
        assert!(CmaEs::new(&SolverConfig::new(vec![1.0], f64::NAN, 0)).is_err());
        let mut cfg = SolverConfig::new(vec![2.0], 1.0, 0);
        cfg.bounds = Some((vec![0.0], vec![1.0]));
        assert!(CmaEs::new(&cfg).is_err());
        let mut cfg = SolverConfig::new(vec![0.5], 1.0, 0);
        cfg.bounds = Some((vec![0.0], vec![1.0]));
        cfg.discrete = vec![Discrete::grid(0, 0.0, 1.0, 3)];
        assert!(CmaEs::new(&cfg).is_err(), "levels outside the bounds");
    }

    #[test]
    fn tolfun_history_length_is_pycmas() {
        // pycma keeps at most 10 + 30 N/popsize entries: 40 for (10, 10), 24 for (10, 21)
        // (24.29), 58 for (13, 8) (58.75), 11 for (10, 300) (11.0).
        assert_eq!(hist_len(10, 10), 40);
        assert_eq!(hist_len(10, 21), 24);
        assert_eq!(hist_len(13, 8), 58);
        assert_eq!(hist_len(10, 300), 11);
        // The solver keeps exactly that many.
        let mut cfg = SolverConfig::new(vec![1.0; 10], 0.5, 1);
        cfg.popsize = Some(21);
        let mut es = CmaEs::new(&cfg).unwrap();
        for _ in 0..40 {
            let xs = es.ask();
            let costs: Vec<f64> = xs.iter().map(|x| sphere(x.as_slice())).collect();
            es.tell(&costs).unwrap();
        }
        assert_eq!(es.hist_best.len(), 24);
    }

    #[test]
    fn median_of_even_and_odd_lists() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn termination_defaults_are_pycmas() {
        // stage2-jump.md §8.3: tolfun 1e-11, tolx 1e-11, tolfunhist 1e-12, tolconditioncov
        // 1e14, tolstagnation int(100 + 100·13^1.5/8) = 685, tolflatfitness 1.
        let stop = StopCriteria::default();
        assert_eq!(stop.tol_fun, 1e-11);
        assert_eq!(stop.tol_x, 1e-11);
        assert_eq!(stop.tol_fun_hist, 1e-12);
        assert_eq!(stop.tol_condition, 1e14);
        assert!(stop.stagnation && stop.flat_fitness);
        let mut cfg = SolverConfig::new(vec![0.5; 13], 0.1, 5);
        cfg.popsize = Some(8);
        cfg.bounds = Some((vec![0.0; 13], vec![1.0; 13]));
        let es = CmaEs::new(&cfg).unwrap();
        assert_eq!(es.stagnation_limit(), 685.0);
        assert_eq!(es.flat_fitness_limit(), 1.0);
    }
}
