//! Explore-refine's state machine: its state between instances ([`ExploreRefineRun`], with the
//! refinement in progress), the step after each instance (by the role of the one that ended),
//! and the exploration. The steps of a refinement are in the files beside this one.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::settings::ExploreRefine;
use crate::cmaes::instances::{Next, Role, Step};
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::{Best, CmaEs, SolverConfig, StopCriteria};
use crate::cmaes::strategy::restart_strategy::{Context, Ended, RestartStrategy};

/// The state of an explore-refine run between instances (the parameters are the
/// configuration's, copied).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ExploreRefineRun {
    /// The parameters.
    pub(crate) params: ExploreRefine,
    /// The best point of every finished explore instance, in order.
    pub(crate) archive: Vec<Best>,
    /// Archived points waiting for their refinement, best first.
    pub(crate) refine_queue: Vec<Best>,
    /// The refinement in progress.
    pub(crate) refinement: Option<Refinement>,
    /// Points known from elsewhere ([`crate::cmaes::ExecutorState::add_starts`]), refined with
    /// the best explore results when the exploration ends.
    pub(crate) starts: Vec<Best>,
    /// [`crate::cmaes::Schedule::Halving`]: the first round (one cycle per start) is under way.
    pub(crate) first_round: bool,
    /// [`crate::cmaes::Schedule::Halving`]: the results of the first round's refinements, in order.
    pub(crate) round_results: Vec<Best>,
    /// The labels of the refinements begun after the halving schedule's first round: a
    /// rung's result of one of them is not proposed again.
    pub(crate) refined_labels: Vec<Vec<i64>>,
    /// [`ExploreRefine::draws`] were drawn (they are drawn once in a run).
    pub(crate) drawn: bool,
}

impl ExploreRefineRun {
    /// A new run with `params`, checked against the first instance's configuration and the
    /// termination criteria.
    pub(crate) fn new(
        params: &ExploreRefine,
        solver: &SolverConfig,
        stop: &StopCriteria,
    ) -> Result<Self, CmaesError> {
        params
            .check(solver, stop)
            .map_err(|m| CmaesError::Config(format!("explore-refine: {m}")))?;
        Ok(Self::with_params(params.clone()))
    }

    /// A run with `params` at its start (nothing explored, nothing queued).
    pub(crate) fn with_params(params: ExploreRefine) -> Self {
        ExploreRefineRun {
            params,
            archive: Vec::new(),
            refine_queue: Vec::new(),
            refinement: None,
            starts: Vec::new(),
            first_round: false,
            round_results: Vec::new(),
            refined_labels: Vec::new(),
            drawn: false,
        }
    }

    /// The step after an explore instance whose best point is `ended`: another explore
    /// instance while the budget's explore share lasts, then the refinements; after the
    /// refinements have begun, a late explore instance's best is refined if it ranks among the
    /// best of the archive.
    fn after_explore(
        &mut self,
        cx: &mut Context<'_>,
        ended: Option<Best>,
    ) -> Result<Next, CmaesError> {
        let Some(b) = ended else {
            return self.begin_explore(cx);
        };
        self.archive.push(b.clone());
        // Points of the archive strictly better than this one (earlier ones win ties).
        let rank = self.archive.iter().filter(|a| a.f < b.f).count();
        let refined_before = cx.runs.iter().any(|r| r.role == Role::Refine);
        if refined_before {
            if rank < self.params.refine_starts {
                return self.begin_refinement(cx, b);
            }
            return self.begin_explore(cx);
        }
        let budget = cx.max_evaluations.unwrap_or(0) as f64;
        if (cx.evaluations as f64) < self.params.explore_share * budget {
            return self.begin_explore(cx);
        }
        self.end_exploration(cx)
    }

    /// An explore instance: the first instance's configuration on a fresh random stream, from
    /// x0 or (with [`ExploreRefine::explore_random`]) from a point drawn uniformly in the box,
    /// from the strategies' own stream.
    pub(super) fn begin_explore(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        let cfg = match (&cx.solver.bounds, self.params.explore_random) {
            (Some((lo, hi)), true) => SolverConfig {
                x0: lo
                    .iter()
                    .zip(hi)
                    .map(|(&l, &h)| cx.rng.gen_range(l..=h))
                    .collect(),
                ..cx.solver.clone()
            },
            _ => cx.solver.clone(),
        };
        let solver =
            CmaEs::with_overrides(&cfg, cfg.resolved_popsize(), cfg.sigma0, cx.index as u64)?;
        Ok(Next::Solver {
            solver: Box::new(solver),
            role: Role::Explore,
            fixed: Vec::new(),
            budget: None,
        })
    }
}

impl RestartStrategy for ExploreRefineRun {
    fn first_role(&self) -> Role {
        Role::Explore
    }

    fn spread_tol(&self, role: Role) -> Option<f64> {
        match role {
            Role::Explore => Some(self.params.explore_tol),
            Role::Refine => Some(self.params.refine_tol),
            Role::Restart | Role::Scan | Role::Front => None,
        }
    }

    fn keeps_to_budget(&self) -> bool {
        true
    }

    fn step(&self, role: Role) -> Step {
        match self
            .refinement
            .as_ref()
            .and_then(|r| r.rung.map(|k| (r, k)))
        {
            Some((r, k)) if role == Role::Refine && k < r.draws.len() => Step::Draw,
            Some(_) if role == Role::Refine => Step::Rung,
            _ => Step::Local,
        }
    }

    fn next(&mut self, cx: &mut Context<'_>, ended: Ended<'_>) -> Result<Option<Next>, CmaesError> {
        let next = match ended.instance.role {
            Role::Explore => self.after_explore(cx, ended.best),
            Role::Scan => self.after_scan(cx, ended),
            Role::Refine => self.after_local(cx, ended.best),
            Role::Restart | Role::Front => Err(CmaesError::Config(
                "explore-refine cannot continue a plain restart".into(),
            )),
        };
        next.map(Some)
    }

    fn check(&self, n: usize, role: Role) -> Result<(), String> {
        if role == Role::Scan && self.refinement.is_none() {
            return Err("a scan outside a refinement".into());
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
        Ok(())
    }
}

/// The refinement in progress.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Refinement {
    /// The best point of this refinement so far.
    pub(crate) incumbent: Best,
    /// The incumbent's cost when the current cycle began.
    pub(crate) cycle_start: f64,
    /// The scan group being evaluated (when the role is [`Role::Scan`]).
    pub(crate) group: usize,
    /// The scan being evaluated is the fine stage of a coarse-to-fine scan.
    #[serde(default)]
    pub(crate) fine: bool,
    /// This refinement ends after its first cycle (the halving schedule's first round).
    #[serde(default)]
    pub(crate) one_cycle: bool,
    /// The current cycle's ladder ([`super::ExploreRefine::ladder`]): each rung's coordinate
    /// and level.
    #[serde(default)]
    pub(crate) rungs: Vec<(usize, f64)>,
    /// The current cycle's draws ([`super::ExploreRefine::draws`]), run before its rungs: full
    /// points, whose `refine_fixed` coordinates are replaced by the incumbent's when a draw
    /// begins.
    #[serde(default)]
    pub(crate) draws: Vec<Vec<f64>>,
    /// The rung being run (an index into `draws`, then into `rungs`), if one is.
    #[serde(default)]
    pub(crate) rung: Option<usize>,
}

impl ExploreRefineRun {
    /// The refinement in progress, or the error of a state without one.
    pub(super) fn refinement_mut(&mut self) -> Result<&mut Refinement, CmaesError> {
        self.refinement
            .as_mut()
            .ok_or_else(|| CmaesError::Config("a refinement step without its state".into()))
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{explore_refine_config, Categorical};
    use crate::cmaes::test_runs::{interrupted_at, resumed, trace};
    use crate::cmaes::{CmaesError, Draws, Executor, ExecutorConfig, Role, Termination};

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
