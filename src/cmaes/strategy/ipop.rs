//! IPOP (Auger & Hansen, CEC 2005): after an instance ends, restart from x0 with σ0 and the
//! population size doubled, at most `max_restarts` times.

use super::ledger::Ledger;
use super::restart_strategy::{Context, Ended, RestartStrategy};
use crate::cmaes::instances::{Instance, Next, Role};
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::CmaEs;

/// IPOP restarts ([`crate::cmaes::Restarts::Ipop`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ipop {
    /// Maximal number of restarts.
    pub(crate) max_restarts: u32,
    /// Population sizes and evaluations so far.
    pub(crate) ledger: Ledger,
}

impl RestartStrategy for Ipop {
    fn record(&mut self, ended: &Instance) {
        self.ledger.record(&ended.solver);
    }

    fn next(&mut self, cx: &mut Context<'_>, _: Ended<'_>) -> Result<Option<Next>, CmaesError> {
        if cx.index > self.max_restarts {
            return Ok(None);
        }
        let cfg = cx.solver;
        let popsize = self.ledger.increase(cfg);
        let solver = CmaEs::with_overrides(cfg, popsize, cfg.sigma0, cx.index as u64)?;
        self.ledger.small_regime = false;
        Ok(Some(Next::Solver {
            solver: Box::new(solver),
            role: Role::Restart,
            fixed: Vec::new(),
            budget: None,
        }))
    }
}

#[cfg(test)]
mod tests {
    use crate::cmaes::test_runs::{config, interrupted_at, resumed, trace, Fun};
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{Executor, Restarts, Termination};

    #[test]
    fn ipop_doubles_the_population() {
        let p = Fun(BenchFunction::Rastrigin);
        let mut cfg = config(vec![3.0; 4], 2.0, 2);
        cfg.stop.target = Some(-1.0); // unreachable: use all restarts
        cfg.restarts = Restarts::Ipop { max_restarts: 3 };
        cfg.stop.max_evaluations = Some(1_000_000);
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        let sizes: Vec<usize> = r.runs.iter().map(|s| s.popsize).collect();
        // n = 4: λ0 = 4 + 3 ln 4 = 8.16.
        assert_eq!(sizes, vec![8, 16, 32, 65]);
        assert!(!r.runs.last().unwrap().termination.is_global());
        assert_eq!(
            r.evaluations,
            r.runs.iter().map(|s| s.evaluations).sum::<u64>()
        );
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
}
