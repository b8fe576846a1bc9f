//! The executor's configuration ([`ExecutorConfig`]) and its complete state between
//! generations ([`ExecutorState`]): the instance under way, the totals, the best point, the
//! strategies' random stream and the restart strategy's own state. Its serialised form is in
//! `serialized.rs`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::cmaes::instances::{Instance, Next, Role, RunResult, RunSummary};
use crate::cmaes::problem::{CmaesError, Labels};
use crate::cmaes::solver::{Best, CmaEs, SolverConfig, StopCriteria, Termination};
use crate::cmaes::strategy::restart_strategy::{Context, Ended};
use crate::cmaes::strategy::{ExploreRefine, Restarts, StrategyState};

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

/// The complete state of an optimisation: configuration, current solver (RNG included),
/// restart bookkeeping, totals and the best point. Serialise it to checkpoint, and pass it to
/// [`crate::cmaes::Executor::resume`] to continue exactly as an uninterrupted run.
#[derive(Debug, Clone)]
pub struct ExecutorState {
    pub(super) config: ExecutorConfig,
    /// The instance under way.
    pub(super) instance: Instance,
    /// Number of restarts done (index of the current instance).
    pub(super) run_index: u32,
    /// The strategies' random stream (BIPOP's draws, explore-refine's random starts and
    /// draws), separate from the solvers' streams.
    pub(super) rng: ChaCha8Rng,
    pub(super) evaluations: u64,
    pub(super) generations: u64,
    pub(super) best: Option<Best>,
    pub(super) runs: Vec<RunSummary>,
    pub(super) finished: Option<Termination>,
    /// The restart strategy's state.
    pub(super) strategy: StrategyState,
}

/// What one generation changed, for its report.
pub(super) struct Told {
    /// Index of the instance the generation belonged to.
    pub(super) run: u32,
    /// Generations of that instance, this one included.
    pub(super) run_generation: u64,
    /// σ of the instance after the generation (0 for a scan).
    pub(super) sigma: f64,
    /// The instance's best point so far, in the whole space.
    pub(super) instance_best: Option<Best>,
}

impl ExecutorState {
    /// The state at the start of an optimisation of `config`.
    pub(super) fn new(config: ExecutorConfig) -> Result<Self, CmaesError> {
        let solver = CmaEs::new(&config.solver)?;
        let strategy = StrategyState::new(
            config.restarts,
            config.explore_refine.as_ref(),
            &config.solver,
            &config.stop,
            solver.popsize(),
        )?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.solver.seed);
        rng.set_stream(u64::MAX);
        let role = strategy.get().first_role();
        Ok(ExecutorState {
            config,
            instance: Instance::first(solver, role),
            run_index: 0,
            rng,
            evaluations: 0,
            generations: 0,
            best: None,
            runs: Vec::new(),
            finished: None,
            strategy,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ExecutorConfig {
        &self.config
    }
    /// The current CMA-ES instance.
    pub fn solver(&self) -> &CmaEs {
        &self.instance.solver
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
        self.instance.role
    }

    /// Check that a deserialised state is one a run can continue from (see
    /// [`CmaEs::check_state`]); a checkpoint edited by hand may not be.
    pub fn check(&self) -> Result<(), String> {
        let n = self.config.solver.x0.len();
        let inst = &self.instance;
        if inst.scanning() {
            if inst.scan.is_empty() || inst.scan.iter().any(|x| x.len() != n) {
                return Err(format!("a scan without points of dimension {n}"));
            }
        } else if inst.solver.dim() + inst.fixed.len() != n {
            return Err(format!(
                "the solver has dimension {} and {} fixed coordinates, the configuration {n}",
                inst.solver.dim(),
                inst.fixed.len(),
            ));
        }
        if inst.fixed.iter().any(|&(i, v)| i >= n || !v.is_finite())
            || inst.fixed.windows(2).any(|w| w[0].0 >= w[1].0)
        {
            return Err(
                "the fixed coordinates are not ascending indices with finite values".into(),
            );
        }
        if inst.solver.evaluations() > self.evaluations {
            return Err("the solver counts more evaluations than the run".into());
        }
        self.strategy.get().check(n, inst.role)?;
        inst.solver.check_state()
    }

    /// Add points known from elsewhere (another search's best, with their costs on this
    /// problem) as starts of [`Restarts::ExploreRefine`]'s refinement: when the exploration
    /// ends they are ranked with its best results and refined with them. Only before the
    /// exploration has ended.
    pub fn add_starts(&mut self, starts: Vec<Best>) -> Result<(), CmaesError> {
        let n = self.config.solver.x0.len();
        let Some(er) = self.strategy.explore_refine_mut() else {
            return Err(CmaesError::Config(
                "starts from elsewhere need explore-refine".into(),
            ));
        };
        er.add_starts(n, self.instance.role, &self.runs, starts)
    }

    /// The result so far, ending with `termination`.
    pub(super) fn result(&self, termination: Termination) -> RunResult {
        RunResult {
            termination,
            best: self.best.clone(),
            evaluations: self.evaluations,
            generations: self.generations,
            runs: self.runs.clone(),
        }
    }

    /// Cut `xs` to what is left of the evaluation budget, if the strategy keeps to it: whether
    /// it was cut.
    pub(super) fn cut_to_budget<T>(&self, xs: &mut Vec<T>) -> bool {
        if !self.strategy.get().keeps_to_budget() {
            return false;
        }
        self.config.stop.max_evaluations.is_some_and(|m| {
            let left = m.saturating_sub(self.evaluations) as usize;
            let cut = left < xs.len();
            xs.truncate(left);
            cut
        })
    }

    /// Count a generation of points `xs` with `costs` (told to the solver unless the instance
    /// is a scan or the generation was `cut`), and keep the best point.
    pub(super) fn tell(
        &mut self,
        xs: &[nalgebra::DVector<f64>],
        costs: &[f64],
        cut: bool,
    ) -> Result<Told, CmaesError> {
        let scanning = self.instance.scanning();
        if !scanning && !cut {
            self.instance.solver.tell(costs)?;
        }
        self.evaluations += costs.len() as u64;
        self.generations += 1;
        let instance_best = self.instance.best(xs, costs);
        if let Some(b) = &instance_best {
            if self.best.as_ref().is_none_or(|g| b.f < g.f) {
                self.best = Some(b.clone());
            }
        }
        let s = &self.instance.solver;
        let (run_generation, sigma) = if scanning {
            (1, 0.0)
        } else {
            (s.generation(), s.sigma())
        };
        Ok(Told {
            run: self.run_index,
            run_generation,
            sigma,
            instance_best,
        })
    }

    /// The criterion that ends the current instance after a generation with `costs`, if one
    /// holds: first the global ones (target, evaluations, generations), then the instance's
    /// own (a scan's one generation, its allowance, its generation limit, its spread, the
    /// solver's criteria).
    pub(super) fn termination(&self, costs: &[f64]) -> Option<Termination> {
        let stop = &self.config.stop;
        let gen_best = costs
            .iter()
            .copied()
            .filter(|f| !f.is_nan())
            .fold(f64::INFINITY, f64::min);
        if stop.target.is_some_and(|t| gen_best <= t) {
            return Some(Termination::TargetReached);
        } else if stop.max_evaluations.is_some_and(|m| self.evaluations >= m) {
            return Some(Termination::MaxEvaluations);
        } else if stop.max_generations.is_some_and(|m| self.generations >= m) {
            return Some(Termination::MaxIterations);
        }
        let inst = &self.instance;
        let s = &inst.solver;
        if inst.scanning() {
            Some(Termination::Scanned)
        } else if inst.budget.is_some_and(|b| s.evaluations() >= b) {
            Some(Termination::RunBudget)
        } else if stop
            .max_run_generations
            .is_some_and(|m| s.generation() >= m)
        {
            Some(Termination::RunIterations)
        } else if self
            .strategy
            .get()
            .spread_tol(inst.role)
            .is_some_and(|tol| s.continuous_spread().is_some_and(|v| v < tol))
        {
            Some(Termination::Converged)
        } else {
            s.termination(stop)
        }
    }

    /// Record the end of the current instance with `t` and either finish or start the next
    /// one. `best` is the instance's best point, in the whole space; `costs` the costs of its
    /// last generation; `labels` the problem's labels of regions, if it gives them.
    pub(super) fn end_instance(
        &mut self,
        t: Termination,
        best: Option<Best>,
        costs: &[f64],
        labels: Option<&dyn Labels>,
    ) -> Result<(), CmaesError> {
        let strategy = self.strategy.get_mut();
        let summary = self.instance.summary(
            t,
            best.as_ref().map(|b| b.f),
            strategy.small_regime(),
            strategy.step(self.instance.role),
        );
        self.runs.push(summary);
        strategy.record(&self.instance);
        if t.is_global() {
            self.finished = Some(t);
            return Ok(());
        }
        let mut cx = Context {
            solver: &self.config.solver,
            max_evaluations: self.config.stop.max_evaluations,
            rng: &mut self.rng,
            evaluations: self.evaluations,
            runs: &self.runs,
            index: self.run_index + 1,
            labels,
        };
        let ended = Ended {
            instance: &self.instance,
            best,
            scan_costs: if self.instance.scanning() { costs } else { &[] },
        };
        match strategy.next(&mut cx, ended)? {
            Some(next) => self.begin(next),
            None => self.finished = Some(t),
        }
        Ok(())
    }

    /// Start `next` as the next instance.
    fn begin(&mut self, next: Next) {
        self.run_index += 1;
        self.instance.begin(next);
    }
}
