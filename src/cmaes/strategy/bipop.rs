//! BIPOP (Hansen, GECCO 2009 workshop): restarts that alternate between the IPOP regime
//! (doubling λ) and a small-population regime with λ_s = ⌊λ0 (λ_l/(2 λ0))^{U²}⌋,
//! σ = σ0·10^{−2U}, U ~ U(0, 1), where λ_l is the current large population. The regime that
//! has used fewer evaluations runs next, and a small run may use at most half the evaluations
//! of the last large run. At most `max_restarts` restarts in total.

use rand::Rng;

use super::ledger::Ledger;
use super::restart_strategy::{Context, Ended, RestartStrategy};
use crate::cmaes::instances::{Instance, Next, Role};
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::CmaEs;

/// BIPOP restarts ([`crate::cmaes::Restarts::Bipop`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Bipop {
    /// Maximal number of restarts (both regimes).
    pub(crate) max_restarts: u32,
    /// Population sizes and evaluations of both regimes so far.
    pub(crate) ledger: Ledger,
}

impl RestartStrategy for Bipop {
    fn small_regime(&self) -> bool {
        self.ledger.small_regime
    }

    fn record(&mut self, ended: &Instance) {
        self.ledger.record(&ended.solver);
    }

    fn next(&mut self, cx: &mut Context<'_>, _: Ended<'_>) -> Result<Option<Next>, CmaesError> {
        if cx.index > self.max_restarts {
            return Ok(None);
        }
        let cfg = cx.solver;
        let lambda0 = cfg.resolved_popsize();
        let small = self.ledger.evals_small < self.ledger.evals_large;
        let (popsize, sigma0, budget) = if small {
            // The draw comes from the strategies' stream, which the checkpoint keeps.
            let u: f64 = cx.rng.gen();
            let ratio = self.ledger.large_popsize as f64 / (2.0 * lambda0 as f64);
            let lambda_s = ((lambda0 as f64 * ratio.powf(u * u)).floor() as usize).max(2);
            let sigma_s = cfg.sigma0 * 10f64.powf(-2.0 * u);
            (
                lambda_s,
                sigma_s,
                Some((self.ledger.last_large_evals / 2).max(lambda_s as u64)),
            )
        } else {
            (self.ledger.increase(cfg), cfg.sigma0, None)
        };
        let solver = CmaEs::with_overrides(cfg, popsize, sigma0, cx.index as u64)?;
        self.ledger.small_regime = small;
        Ok(Some(Next::Solver {
            solver: Box::new(solver),
            role: Role::Restart,
            fixed: Vec::new(),
            budget,
        }))
    }
}

#[cfg(test)]
mod tests {
    use crate::cmaes::test_runs::{config, interrupted_at, resumed, trace, Fun};
    use crate::cmaes::testfns::BenchFunction;
    use crate::cmaes::{Executor, Restarts, RunSummary, Termination};

    #[test]
    fn bipop_mixes_regimes() {
        let p = Fun(BenchFunction::Rastrigin);
        let mut cfg = config(vec![3.0; 4], 2.0, 2);
        cfg.stop.target = Some(-1.0); // unreachable: use all restarts
        cfg.stop.max_evaluations = Some(1_000_000);
        cfg.restarts = Restarts::Bipop { max_restarts: 8 };
        let r = Executor::new(&p, cfg).unwrap().run().unwrap();
        assert_eq!(r.runs.len(), 9);
        let small: Vec<&RunSummary> = r.runs.iter().filter(|s| s.small_regime).collect();
        let large: Vec<&RunSummary> = r.runs.iter().filter(|s| !s.small_regime).collect();
        assert!(!small.is_empty() && large.len() >= 2, "{:?}", r.runs);
        // Hansen (2009): a small run has σ = σ0·10^{−2U} ∈ [σ0/100, σ0] and
        // λ_s = ⌊λ0 (λ_l/(2 λ0))^{U²}⌋ between ⌊λ0·min(1, ρ)⌋ and ⌊λ0·max(1, ρ)⌋, ρ = λ_l/(2 λ0),
        // with λ0 = 8 here and λ_l the last large λ (8, then 16, 32, 65 as IPOP's); it may use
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
        let (mut before, interrupted, state) = interrupted_at(&p, cfg, cut);
        assert_eq!(interrupted.termination, Termination::Interrupted);
        assert_eq!(state.generations(), cut);
        let (after, resumed) = resumed(&p, state);
        before.extend(after);
        assert_eq!(before, full);
        assert_eq!(resumed, full_result);
    }
}
