//! The CMA-ES solver, a plain ask/tell state machine: [`CmaEs`] owns its distribution, paths,
//! histories and seeded random stream; `ask` samples a population (here), `tell` updates the
//! distribution from its costs (`update.rs`), and [`CmaEs::termination`] checks the per-run
//! criteria (`termination.rs`, with their thresholds and reasons in `stop.rs`). Restarts, and
//! every other use of several instances, belong to the executor and its strategies, which
//! drive instances of this type.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::bounds::BoundTransform;
use super::margin::{Discrete, DiscreteMode};
use super::params::{StepSizeDamping, StrategyParams};
use super::problem::CmaesError;

mod stop;
mod termination;
mod update;

pub use stop::{StopCriteria, Termination};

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

/// The best point found so far and its (finite) cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// The point, as evaluated (inside the bounds, discrete coordinates on their grid).
    pub x: Vec<f64>,
    /// Its cost.
    pub f: f64,
}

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
        let bounds = checked_bounds(config)?;
        let discrete_of = discrete_index(config, bounds.as_ref())?;
        let margin = margin_alpha(config, popsize)?;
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
}

/// The boundary transformation of `config`'s box, if it has one, checked against x0.
fn checked_bounds(config: &SolverConfig) -> Result<Option<BoundTransform>, CmaesError> {
    let n = config.x0.len();
    let Some((lo, hi)) = &config.bounds else {
        return Ok(None);
    };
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
    Ok(Some(t))
}

/// For each coordinate of `config`, the index of its discrete grid in `config.discrete`, if it
/// has one; every grid checked (valid, given once, its levels inside the bounds).
fn discrete_index(
    config: &SolverConfig,
    bounds: Option<&BoundTransform>,
) -> Result<Vec<Option<usize>>, CmaesError> {
    let n = config.x0.len();
    let mut discrete_of = vec![None; n];
    for (k, d) in config.discrete.iter().enumerate() {
        d.validate(n).map_err(CmaesError::Config)?;
        if discrete_of[d.index].is_some() {
            return Err(CmaesError::Config(format!(
                "discrete coordinate {} is given twice",
                d.index
            )));
        }
        if let Some(t) = bounds {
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
    Ok(discrete_of)
}

/// The margin α of CMA-ES with margin (default 1/(n λ)), if `config` uses it.
fn margin_alpha(config: &SolverConfig, popsize: usize) -> Result<Option<f64>, CmaesError> {
    let n = config.x0.len();
    match config.discrete_mode {
        DiscreteMode::Round => Ok(None),
        DiscreteMode::Margin { alpha } if !config.discrete.is_empty() => {
            let a = alpha.unwrap_or(1.0 / (n as f64 * popsize as f64));
            if !(a > 0.0 && a < 0.5) {
                return Err(CmaesError::Config(format!(
                    "margin alpha must be in (0, 0.5), got {a}"
                )));
            }
            Ok(Some(a))
        }
        DiscreteMode::Margin { .. } => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::termination::median;
    use super::*;

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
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
}
