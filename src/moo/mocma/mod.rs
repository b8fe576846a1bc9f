//! The MO-CMA-ES: C. Igel, N. Hansen, S. Roth, "Covariance Matrix Adaptation for
//! Multi-objective Optimization", Evolutionary Computation 15(1), 2007 (cited as "IHR07"), with
//! the success definition of T. Voß, N. Hansen, C. Igel, "Improved Step Size Adaptation for
//! the MO-CMA-ES", GECCO 2010 ("VHI10").
//!
//! μ individuals each carry their own elitist (1+1)-CMA-ES state: search point x, step size σ,
//! smoothed success rate p̄_succ, evolution path p_c and covariance matrix C. A generation:
//!
//! 1. λ offspring: with λ = μ, offspring k is sampled from parent k (IHR07's generational
//!    (μ+μ) scheme); otherwise each offspring's parent is drawn uniformly from the first level
//!    of the population (the rule of the steady-state variant, Igel, Suttorp & Hansen, EMO
//!    2007, as DEAP's implementation of VHI10 does for λ ≠ μ). x' = x + σ A∘y with
//!    y = L z ~ N(0, C), z ~ N(0, I), L the Cholesky factor of C and A the discrete floor below
//!    (A = 1 without discrete coordinates).
//! 2. (μ+λ) selection on parents ∪ offspring: constrained-domination levels (feasible
//!    non-dominated fronts, then infeasible candidates by violation); the level that does not
//!    fit is reduced one at a time by removing the candidate with the smallest exact 2-D
//!    exclusive hypervolume contribution, recomputed after each removal, with the two extreme
//!    points of the front counted as infinite (the reference point at infinity, so the ends of
//!    the front are always kept — Shark's MOCMA, written by IHR07's and VHI10's authors, keeps
//!    the boundary elements the same way). An infeasible level that does not fit keeps its
//!    newest candidates. Ties remove the candidate with the lowest index (parents come before
//!    offspring), so an offspring equal to its parent replaces it, as the (1+1)-ES's "≤"
//!    acceptance does.
//! 3. Success (VHI10, population based): an offspring is successful iff it is selected. Its
//!    parent's step size is updated with that success; a selected offspring updates its own
//!    step size with success 1 and its covariance with its step y (IHR07, procedures
//!    `updateStepSize` and `updateCovariance`):
//!    p̄ ← (1 − c_p) p̄ + c_p s;  σ ← σ exp((p̄ − p_t)/(d (1 − p_t)));
//!    if p̄ < p_thresh: p_c ← (1 − c_c) p_c + √(c_c (2 − c_c)) y, C ← (1 − c_cov) C + c_cov p_c p_cᵀ;
//!    else: p_c ← (1 − c_c) p_c, C ← (1 − c_cov) C + c_cov (p_c p_cᵀ + c_c (2 − c_c) C).
//!
//! **Box constraints** are IHR07's: a point outside the box is evaluated at the closest point of
//! the box, and for selection its objectives (or its violation) are penalised by
//! α‖x − clip(x)‖² with α = 1e-6 (IHR07; Shark's `PenalizingEvaluator` uses the same 1e-6).
//! The individual keeps its unclipped x, so the Gaussian is not distorted; the archive records
//! the evaluated point and the unpenalised objectives.
//!
//! **Discrete coordinates** are evaluated at their nearest level. Alone, an elitist strategy
//! whose σ shrinks would stop leaving the level it sits on. [`DiscreteFloor`] keeps each
//! discrete coordinate's marginal standard deviation at least s_min = h / Φ⁻¹(1 − α/2), h the
//! half-width of the cell of the individual's current level (half the distance between its two
//! thresholds; for an end level, the distance from the level to its one threshold). A point at
//! the centre of its cell — where leaving is least likely — then moves to another level with
//! probability at least α. The floor acts through a diagonal scaling A_j = max(1, s_min/(σ√C_jj))
//! of the sampled step only; σ, p_c and C learn from the unscaled y, as CMA-ES with margin does
//! (Hamano, Saito, Nomura, Shirakawa, GECCO 2022, whose idea — a lower bound on the probability
//! of changing a discrete value — this transfers to (1+1) individuals). The default is that
//! paper's α = 1/(nλ) with λ the offspring of one generation: the floor then keeps at least
//! λα = 1/n expected level changes per generation and discrete coordinate, the margin paper's
//! rate for one CMA-ES population. (α = 1/n, i.e. λ = 1 per individual, was measured too: no
//! better on the mixed-integer toys, and no better on fivebar's problem; see docs/moo.md.)

use nalgebra::{Cholesky, DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::api::MoSolver;
use super::error::MooError;
use super::fitness::{constrained_levels, Fitness};
use super::normal::norm_ppf_upper;
use super::pareto::{hypervolume_contributions_2d, Archive};
use crate::search_space::SearchSpace;

/// Number of objectives the MO-CMA-ES handles (its selection uses the exact 2-D hypervolume).
pub const MOCMA_OBJECTIVES: usize = 2;

/// Target success probability p_t = 1/(5 + √λ/2) with λ = 1 (IHR07's (1+λ) setting; the value
/// of Shark's and DEAP's MO-CMA-ES).
const P_TARGET: f64 = 1.0 / (5.0 + 0.5);
/// Success-rate threshold p_thresh = 0.44 above which the evolution path is not updated
/// (IHR07; Shark, DEAP).
const P_THRESH: f64 = 0.44;
/// Box-constraint penalty α (IHR07; Shark's default 1e-6).
const BOX_PENALTY: f64 = 1e-6;
/// σ is kept within [σ0·1e-30, σ0·1e30] (as in `crate::cmaes`): far outside anything useful, it
/// only keeps 0 and ∞ out of the state.
const SIGMA_RANGE: f64 = 1e30;
/// Iteration cap of the symmetric eigensolver used to repair a C that lost definiteness, per
/// dimension (QR sweeps converge in a few per eigenvalue).
const EIGEN_ITER_PER_DIM: usize = 100;
/// A repaired C has its eigenvalues lifted to at least λ_max·1e-14 (the condition number at
/// which `crate::cmaes` stops a run).
const EIGEN_FLOOR: f64 = 1e-14;
/// Smallest allowed floor probability α (Φ⁻¹(1 − α/2) ≤ 4.9 keeps [`norm_ppf_upper`] in range).
const MIN_FLOOR_ALPHA: f64 = 1e-6;

/// The lower bound on the marginal standard deviation of discrete coordinates (see the module
/// documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum DiscreteFloor {
    /// No floor: plain (1+1)-CMA-ES steps, rounded at evaluation.
    Off,
    /// Keep the probability of leaving the current level at least `alpha` (`None`: 1/(nλ),
    /// λ the offspring per generation).
    Level {
        /// Probability, in [1e-6, 0.5].
        alpha: Option<f64>,
    },
}

impl Default for DiscreteFloor {
    fn default() -> Self {
        DiscreteFloor::Level { alpha: None }
    }
}

/// Configuration of an MO-CMA-ES run (plain data, serialisable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MoCmaConfig {
    /// Box and discrete coordinates.
    pub space: SearchSpace,
    /// Number of parents μ (≥ 1).
    pub mu: usize,
    /// Offspring per generation λ; `None` for λ = μ (one offspring per parent).
    pub lambda: Option<usize>,
    /// Initial step size, as a fraction of each coordinate's width: C starts as
    /// diag((u_i − l_i)²) and σ at `sigma0`.
    pub sigma0: f64,
    /// Seed of the random number generator.
    pub seed: u64,
    /// Initial points (at most μ, inside the box); the rest of the μ initial individuals are
    /// drawn uniformly from the box.
    #[serde(default)]
    pub initial: Vec<Vec<f64>>,
    /// The floor on discrete coordinates' spread.
    #[serde(default)]
    pub discrete_floor: DiscreteFloor,
}

/// Default μ = λ (see docs/moo.md for the measurements behind it).
pub const DEFAULT_MU: usize = 20;
/// Default initial step size as a fraction of the box width (docs/moo.md).
pub const DEFAULT_SIGMA0: f64 = 0.2;

impl MoCmaConfig {
    /// The defaults: μ = λ = [`DEFAULT_MU`], σ0 = [`DEFAULT_SIGMA0`], uniform initial points,
    /// the discrete floor with α = 1/(nλ).
    pub fn new(space: SearchSpace, seed: u64) -> Self {
        MoCmaConfig {
            space,
            mu: DEFAULT_MU,
            lambda: None,
            sigma0: DEFAULT_SIGMA0,
            seed,
            initial: Vec::new(),
            discrete_floor: DiscreteFloor::default(),
        }
    }

    /// λ as resolved (μ when not given).
    pub fn resolved_lambda(&self) -> usize {
        self.lambda.unwrap_or(self.mu)
    }
}

/// Strategy constants of the (1+1) individuals (IHR07 with λ = 1, as in Shark and DEAP), derived
/// from n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Params {
    /// Step-size damping d = 1 + n/2.
    d: f64,
    /// Success-rate learning rate c_p = p_t/(2 + p_t).
    c_p: f64,
    /// Evolution-path learning rate c_c = 2/(n + 2).
    c_c: f64,
    /// Covariance learning rate c_cov = 2/(n² + 6).
    c_cov: f64,
}

impl Params {
    fn new(n: usize) -> Self {
        let n = n as f64;
        Params {
            d: 1.0 + n / 2.0,
            c_p: P_TARGET / (2.0 + P_TARGET),
            c_c: 2.0 / (n + 2.0),
            c_cov: 2.0 / (n * n + 6.0),
        }
    }
}

/// One individual: a search point with its (1+1)-CMA-ES state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Individual {
    /// Search point (may lie outside the box).
    x: DVector<f64>,
    /// The point that was evaluated (repaired).
    evaluated: DVector<f64>,
    /// The fitness as evaluated.
    fitness: Fitness,
    /// The fitness with the box penalty, used for selection.
    penalised: Fitness,
    sigma: f64,
    p_succ: f64,
    p_c: DVector<f64>,
    c: DMatrix<f64>,
}

/// A candidate of the last `ask`, waiting for its fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Candidate {
    /// Index of the parent in the population (`None` for the initial population).
    parent: Option<usize>,
    x: DVector<f64>,
    evaluated: DVector<f64>,
    /// The unscaled step y ~ N(0, C) (zero for initial points).
    y: DVector<f64>,
}

/// The MO-CMA-ES solver: owns the population, the pending candidates, the archive and the RNG.
/// Serialisable; a deserialised solver continues exactly where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MoCmaEs {
    config: MoCmaConfig,
    params: Params,
    /// Φ⁻¹(1 − α/2) of the discrete floor (`None` when off).
    floor_z: Option<f64>,
    population: Vec<Individual>,
    pending: Option<Vec<Candidate>>,
    rng: ChaCha8Rng,
    archive: Archive,
    generation: u64,
    evaluations: u64,
    /// Number of times a covariance matrix had to be repaired before sampling.
    covariance_repairs: u64,
}

impl MoCmaEs {
    /// A new solver for `config`.
    pub fn new(config: &MoCmaConfig) -> Result<Self, MooError> {
        config.space.validate().map_err(MooError::Config)?;
        let n = config.space.dim();
        if config.mu == 0 {
            return Err(MooError::Config("mu must be at least 1".into()));
        }
        if config.resolved_lambda() == 0 {
            return Err(MooError::Config("lambda must be at least 1".into()));
        }
        if !(config.sigma0.is_finite() && config.sigma0 > 0.0) {
            return Err(MooError::Config(format!(
                "sigma0 must be positive and finite, got {}",
                config.sigma0
            )));
        }
        if config.initial.len() > config.mu {
            return Err(MooError::Config(format!(
                "{} initial points for mu = {}",
                config.initial.len(),
                config.mu
            )));
        }
        for (k, p) in config.initial.iter().enumerate() {
            if !config.space.contains(p) {
                return Err(MooError::Config(format!(
                    "initial point {k} is not inside the box (or has the wrong length)"
                )));
            }
        }
        let floor_z = match config.discrete_floor {
            DiscreteFloor::Off => None,
            DiscreteFloor::Level { alpha } => {
                let a = alpha.unwrap_or_else(|| {
                    (1.0 / (n * config.resolved_lambda()) as f64).max(MIN_FLOOR_ALPHA)
                });
                if !(MIN_FLOOR_ALPHA..=0.5).contains(&a) {
                    return Err(MooError::Config(format!(
                        "discrete floor alpha must be in [{MIN_FLOOR_ALPHA}, 0.5], got {a}"
                    )));
                }
                Some(norm_ppf_upper(1.0 - a / 2.0))
            }
        };
        Ok(MoCmaEs {
            params: Params::new(n),
            floor_z,
            population: Vec::new(),
            pending: None,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            archive: Archive::new(),
            generation: 0,
            evaluations: 0,
            covariance_repairs: 0,
            config: config.clone(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MoCmaConfig {
        &self.config
    }

    /// The evaluated points of the current population.
    pub fn population_points(&self) -> Vec<&DVector<f64>> {
        self.population.iter().map(|i| &i.evaluated).collect()
    }

    /// The fitnesses of the current population (as evaluated, without the box penalty).
    pub fn population_fitness(&self) -> Vec<&Fitness> {
        self.population.iter().map(|i| &i.fitness).collect()
    }

    /// The step sizes σ of the current population.
    pub fn sigmas(&self) -> Vec<f64> {
        self.population.iter().map(|i| i.sigma).collect()
    }

    /// How often a covariance matrix had to be repaired (lifted eigenvalues) before sampling.
    pub fn covariance_repairs(&self) -> u64 {
        self.covariance_repairs
    }

    /// The Cholesky factor of individual `i`'s C; repairs C (and counts it) when it is not
    /// numerically positive definite.
    fn factor(&mut self, i: usize) -> DMatrix<f64> {
        if let Some(ch) = Cholesky::new(self.population[i].c.clone()) {
            return ch.l();
        }
        self.covariance_repairs += 1;
        let n = self.config.space.dim();
        let repaired = SymmetricEigen::try_new(
            self.population[i].c.clone(),
            f64::EPSILON,
            EIGEN_ITER_PER_DIM * n,
        )
        .and_then(|eig| {
            let max = eig.eigenvalues.max();
            if !(max.is_finite() && max > 0.0) {
                return None;
            }
            let floor = max * EIGEN_FLOOR;
            let vals = eig.eigenvalues.map(|v| v.max(floor));
            let c =
                &eig.eigenvectors * DMatrix::from_diagonal(&vals) * eig.eigenvectors.transpose();
            let c = (&c + c.transpose()) * 0.5;
            Cholesky::new(c.clone()).map(|ch| (c, ch.l()))
        });
        match repaired {
            Some((c, l)) => {
                self.population[i].c = c;
                l
            }
            None => {
                // Start the shape afresh (the initial C) rather than sample from garbage.
                let w = DVector::from_vec(self.config.space.widths());
                let c = DMatrix::from_diagonal(&w.component_mul(&w));
                self.population[i].c = c;
                DMatrix::from_diagonal(&w)
            }
        }
    }

    /// The diagonal scaling A of the discrete floor for individual `ind`.
    fn floor_scaling(&self, ind: &Individual) -> DVector<f64> {
        let n = self.config.space.dim();
        let mut a = DVector::from_element(n, 1.0);
        let Some(z) = self.floor_z else {
            return a;
        };
        for d in &self.config.space.discrete {
            let j = d.index;
            let lv = &d.levels;
            let k = d.level_index(
                ind.x[j].clamp(self.config.space.lower[j], self.config.space.upper[j]),
            );
            let lower_t = (k > 0).then(|| 0.5 * (lv[k - 1] + lv[k]));
            let upper_t = (k + 1 < lv.len()).then(|| 0.5 * (lv[k] + lv[k + 1]));
            let h = match (lower_t, upper_t) {
                (Some(lo), Some(hi)) => 0.5 * (hi - lo),
                (None, Some(hi)) => hi - lv[k],
                (Some(lo), None) => lv[k] - lo,
                (None, None) => continue,
            };
            let s = ind.sigma * ind.c[(j, j)].sqrt();
            let s_min = h / z;
            if s > 0.0 && s.is_finite() && s < s_min {
                a[j] = s_min / s;
            }
        }
        a
    }

    fn sample_offspring(&mut self) -> Vec<Candidate> {
        let mu = self.population.len();
        let lambda = self.config.resolved_lambda();
        let parents: Vec<usize> = if lambda == mu {
            (0..mu).collect()
        } else {
            let fits: Vec<Fitness> = self
                .population
                .iter()
                .map(|i| i.penalised.clone())
                .collect();
            let first = constrained_levels(&fits).swap_remove(0);
            (0..lambda)
                .map(|_| first[self.rng.gen_range(0..first.len())])
                .collect()
        };
        let n = self.config.space.dim();
        let mut out = Vec::with_capacity(lambda);
        for p in parents {
            let l = self.factor(p);
            let z = DVector::from_iterator(
                n,
                (0..n).map(|_| self.rng.sample::<f64, _>(StandardNormal)),
            );
            let y = &l * z;
            let ind = &self.population[p];
            let a = self.floor_scaling(ind);
            let x = &ind.x + y.component_mul(&a) * ind.sigma;
            let evaluated = self.config.space.repair(&x);
            out.push(Candidate {
                parent: Some(p),
                x,
                evaluated,
                y,
            });
        }
        out
    }

    fn initial_candidates(&mut self) -> Vec<Candidate> {
        let n = self.config.space.dim();
        let mut out = Vec::with_capacity(self.config.mu);
        for k in 0..self.config.mu {
            let x = match self.config.initial.get(k) {
                Some(p) => DVector::from_column_slice(p),
                None => self.config.space.sample_uniform(&mut self.rng),
            };
            let evaluated = self.config.space.repair(&x);
            out.push(Candidate {
                parent: None,
                x,
                evaluated,
                y: DVector::zeros(n),
            });
        }
        out
    }

    /// IHR07 `updateStepSize`.
    fn update_step_size(&self, ind: &mut Individual, success: bool) {
        let p = &self.params;
        let s = if success { 1.0 } else { 0.0 };
        ind.p_succ = (1.0 - p.c_p) * ind.p_succ + p.c_p * s;
        let sigma = ind.sigma * ((ind.p_succ - P_TARGET) / (p.d * (1.0 - P_TARGET))).exp();
        let s0 = self.config.sigma0;
        ind.sigma = sigma.clamp(s0 / SIGMA_RANGE, s0 * SIGMA_RANGE);
    }

    /// IHR07 `updateCovariance` with the step y = (x' − x_parent)/σ_parent (unscaled by the
    /// discrete floor).
    fn update_covariance(&self, ind: &mut Individual, y: &DVector<f64>) {
        let p = &self.params;
        let c_c2 = p.c_c * (2.0 - p.c_c);
        let (p_c, c) = if ind.p_succ < P_THRESH {
            let p_c = &ind.p_c * (1.0 - p.c_c) + y * c_c2.sqrt();
            let c = &ind.c * (1.0 - p.c_cov) + (&p_c * p_c.transpose()) * p.c_cov;
            (p_c, c)
        } else {
            let p_c = &ind.p_c * (1.0 - p.c_c);
            let c = &ind.c * (1.0 - p.c_cov + p.c_cov * c_c2) + (&p_c * p_c.transpose()) * p.c_cov;
            (p_c, c)
        };
        // Keep the old values if an update left the finite range (cannot happen for finite
        // steps; it keeps ∞ and NaN out of the state).
        if p_c.iter().chain(c.iter()).all(|v| v.is_finite()) {
            ind.p_c = p_c;
            ind.c = c;
        }
    }

    fn penalised(&self, x: &DVector<f64>, fitness: &Fitness) -> Fitness {
        fitness.penalised(BOX_PENALTY * self.config.space.box_distance_sq(x))
    }
}

/// Which of `fits` survive a (μ+λ) selection of `mu` (see the module documentation).
fn select(fits: &[Fitness], mu: usize) -> Vec<bool> {
    let mut chosen = vec![false; fits.len()];
    let mut count = 0;
    for level in constrained_levels(fits) {
        if count >= mu {
            break;
        }
        let room = mu - count;
        let kept: Vec<usize> = if level.len() <= room {
            level
        } else if fits[level[0]].is_feasible() {
            let mut front = level;
            while front.len() > room {
                let objs: Vec<&[f64]> = front
                    .iter()
                    .map(|&i| {
                        fits[i]
                            .objectives()
                            .expect("a level of the sort that overflows is feasible")
                    })
                    .collect();
                let c = hypervolume_contributions_2d(&objs, [f64::INFINITY; 2]);
                // Smallest contribution; ties: the lowest index (front is in increasing order,
                // and the strict `<` keeps the first).
                let mut worst = 0;
                for k in 1..front.len() {
                    if c[k] < c[worst] {
                        worst = k;
                    }
                }
                front.remove(worst);
            }
            front
        } else {
            // Equal violations: keep the newest.
            level[level.len() - room..].to_vec()
        };
        count += kept.len();
        for i in kept {
            chosen[i] = true;
        }
    }
    chosen
}

impl MoSolver for MoCmaEs {
    fn ask(&mut self) -> Vec<DVector<f64>> {
        if self.pending.is_none() {
            let cands = if self.population.is_empty() {
                self.initial_candidates()
            } else {
                self.sample_offspring()
            };
            self.pending = Some(cands);
        }
        self.pending
            .as_ref()
            .expect("ask fills the pending candidates just above")
            .iter()
            .map(|c| c.evaluated.clone())
            .collect()
    }

    fn tell(&mut self, fitness: &[Fitness]) -> Result<(), MooError> {
        let Some(cands) = self.pending.as_ref() else {
            return Err(MooError::NoPendingAsk);
        };
        if fitness.len() != cands.len() {
            return Err(MooError::FitnessCount {
                expected: cands.len(),
                got: fitness.len(),
            });
        }
        let fits: Vec<Fitness> = fitness
            .iter()
            .enumerate()
            .map(|(k, f)| f.sanitised(MOCMA_OBJECTIVES, k))
            .collect::<Result<_, _>>()?;
        let cands = self
            .pending
            .take()
            .expect("tell returned early when nothing was pending");
        for (k, (c, f)) in cands.iter().zip(&fits).enumerate() {
            if let Some(obj) = f.objectives() {
                self.archive
                    .insert(c.evaluated.as_slice(), obj, self.evaluations + k as u64);
            }
        }
        self.evaluations += cands.len() as u64;
        self.generation += 1;

        if self.population.is_empty() {
            let n = self.config.space.dim();
            let w = DVector::from_vec(self.config.space.widths());
            let c0 = DMatrix::from_diagonal(&w.component_mul(&w));
            for (c, f) in cands.into_iter().zip(fits) {
                let penalised = self.penalised(&c.x, &f);
                self.population.push(Individual {
                    x: c.x,
                    evaluated: c.evaluated,
                    fitness: f,
                    penalised,
                    sigma: self.config.sigma0,
                    p_succ: P_TARGET,
                    p_c: DVector::zeros(n),
                    c: c0.clone(),
                });
            }
            return Ok(());
        }

        let mu = self.population.len();
        // Q = parents ++ offspring; offspring inherit their parent's strategy state as it was
        // when they were sampled (no parent has been updated yet).
        let mut q = self.population.clone();
        let mut steps = Vec::with_capacity(cands.len());
        let mut parent_of = Vec::with_capacity(cands.len());
        for (c, f) in cands.into_iter().zip(fits) {
            let p = c.parent.expect("offspring have parents");
            let penalised = self.penalised(&c.x, &f);
            let parent = &self.population[p];
            q.push(Individual {
                x: c.x,
                evaluated: c.evaluated,
                fitness: f,
                penalised,
                sigma: parent.sigma,
                p_succ: parent.p_succ,
                p_c: parent.p_c.clone(),
                c: parent.c.clone(),
            });
            steps.push(c.y);
            parent_of.push(p);
        }
        let pen: Vec<Fitness> = q.iter().map(|i| i.penalised.clone()).collect();
        let chosen = select(&pen, self.config.mu);
        for (k, &p) in parent_of.iter().enumerate() {
            let success = chosen[mu + k];
            let mut parent = q[p].clone();
            self.update_step_size(&mut parent, success);
            q[p] = parent;
            if success {
                let mut child = q[mu + k].clone();
                self.update_step_size(&mut child, true);
                self.update_covariance(&mut child, &steps[k]);
                q[mu + k] = child;
            }
        }
        self.population = q
            .into_iter()
            .zip(chosen)
            .filter_map(|(ind, keep)| keep.then_some(ind))
            .collect();
        Ok(())
    }

    fn archive(&self) -> &Archive {
        &self.archive
    }

    fn evaluations(&self) -> u64 {
        self.evaluations
    }

    fn generation(&self) -> u64 {
        self.generation
    }

    fn batch_size(&self) -> usize {
        match &self.pending {
            Some(p) => p.len(),
            None if self.population.is_empty() => self.config.mu,
            None => self.config.resolved_lambda(),
        }
    }
}

#[cfg(test)]
mod tests;
