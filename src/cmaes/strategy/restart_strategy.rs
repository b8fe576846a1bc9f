//! What a restart strategy is ([`RestartStrategy`]) and what it sees when an instance ends
//! ([`Context`], [`Ended`]). The executor owns the loop and the instance under way; a strategy
//! only decides what runs next, from its own state and these.

use rand_chacha::ChaCha8Rng;

use crate::cmaes::instances::{Instance, Next, Role, RunSummary, Step};
use crate::cmaes::problem::{CmaesError, Labels};
use crate::cmaes::solver::{Best, SolverConfig};

/// A restart strategy: the state machine that decides, each time a CMA-ES instance (or a scan)
/// ends by a criterion of its own, which instance runs next. The executor calls
/// [`RestartStrategy::record`] whenever an instance ends and [`RestartStrategy::next`] when the
/// run goes on (no global limit reached). Everything a strategy must remember between
/// instances is its own state, which the executor checkpoints with the run.
pub(crate) trait RestartStrategy {
    /// What the first instance (from x0, with the configured λ and σ0) is for.
    fn first_role(&self) -> Role {
        Role::Restart
    }

    /// The spread of the continuous coordinates ([`crate::cmaes::CmaEs::continuous_spread`])
    /// below which an instance of `role` has converged ([`crate::cmaes::Termination::Converged`]);
    /// `None`: no such criterion.
    fn spread_tol(&self, role: Role) -> Option<f64> {
        let _ = role;
        None
    }

    /// Whether the run never passes its evaluation budget: the last generation is cut to what
    /// is left (the run ends with it, so its solver is not told).
    fn keeps_to_budget(&self) -> bool {
        false
    }

    /// Whether the current instance is a small-population run (recorded in its summary).
    fn small_regime(&self) -> bool {
        false
    }

    /// Which local CMA-ES the current instance, of `role`, is (recorded in its summary).
    fn step(&self, role: Role) -> Step {
        let _ = role;
        Step::Local
    }

    /// Bookkeeping when `ended` has ended, whatever follows (also when the run ends with it).
    fn record(&mut self, ended: &Instance) {
        let _ = ended;
    }

    /// The instance to run after `ended`, which ended by a criterion of its own; `None` ends
    /// the run (with that criterion as its reason).
    fn next(&mut self, cx: &mut Context<'_>, ended: Ended<'_>) -> Result<Option<Next>, CmaesError>;

    /// Check the strategy's part of a deserialised state: `n` is the dimension of the space,
    /// `role` the current instance's.
    fn check(&self, n: usize, role: Role) -> Result<(), String> {
        let _ = (n, role);
        Ok(())
    }
}

/// What a strategy sees when an instance ends, besides the instance itself.
pub(crate) struct Context<'a> {
    /// The first instance's configuration (x0, σ0, λ, seed, bounds, discrete coordinates).
    pub(crate) solver: &'a SolverConfig,
    /// The run's evaluation budget, if it has one.
    pub(crate) max_evaluations: Option<u64>,
    /// The strategies' own random stream (separate from the solvers' streams, and part of the
    /// checkpoint).
    pub(crate) rng: &'a mut ChaCha8Rng,
    /// Evaluations so far, over all instances.
    pub(crate) evaluations: u64,
    /// Summaries of the finished instances, the one that just ended last.
    pub(crate) runs: &'a [RunSummary],
    /// The index the next instance will have (its solver's random stream).
    pub(crate) index: u32,
    /// The problem's labels of regions, if it gives them.
    pub(crate) labels: Option<&'a dyn Labels>,
}

impl Context<'_> {
    /// What is left of the evaluation budget (all of `u64` without one).
    pub(crate) fn budget_left(&self) -> u64 {
        self.max_evaluations
            .map_or(u64::MAX, |m| m.saturating_sub(self.evaluations))
    }

    /// The label of the region `x` lies in, if the problem gives labels.
    pub(crate) fn label(&self, x: &[f64]) -> Option<Vec<i64>> {
        self.labels.map(|l| l.label(x))
    }
}

/// The instance that ended.
pub(crate) struct Ended<'a> {
    /// The instance, as it ended.
    pub(crate) instance: &'a Instance,
    /// Its best point, in the whole space (`None` if no cost was finite).
    pub(crate) best: Option<Best>,
    /// The costs of a scan's points, in order (empty for any other instance).
    pub(crate) scan_costs: &'a [f64],
}
