//! The ladder of a refinement cycle, between its scans and its local CMA-ES: each scan group's
//! last coordinate moved a few levels either way from the incumbent's, each rung followed by a
//! short local CMA-ES that re-tunes the free coordinates for it ([`super::Ladder`]).

use super::grid::discrete_of;
use super::settings::ExploreRefine;
use super::state_machine::ExploreRefineRun;
use crate::cmaes::instances::Next;
use crate::cmaes::problem::CmaesError;
use crate::cmaes::solver::{Best, SolverConfig};
use crate::cmaes::strategy::restart_strategy::Context;

impl ExploreRefineRun {
    /// After a cycle's scans: the run's draws ([`ExploreRefine::draws`]) if they are still to
    /// come, then the cycle's ladder (neither in the halving schedule's first round), then its
    /// local CMA-ES.
    pub(super) fn begin_ladder(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        let Some(r) = &self.refinement else {
            return Err(CmaesError::Config("a ladder outside a refinement".into()));
        };
        if r.one_cycle {
            return self.begin_local(cx);
        }
        let rungs = rungs(cx.solver, &self.params, &r.incumbent);
        let incumbent = r.incumbent.x.clone();
        let draws = self.draw(cx, &incumbent);
        if rungs.is_empty() && draws.is_empty() {
            return self.begin_local(cx);
        }
        let r = self.refinement_mut()?;
        r.rungs = rungs;
        r.draws = draws;
        r.rung = Some(0);
        self.begin_rung(cx)
    }

    /// The current rung: a short local CMA-ES from a draw with the incumbent's `refine_fixed`
    /// coordinates, or (after the draws) from the incumbent with a rung's coordinate at its
    /// level.
    fn begin_rung(&self, cx: &Context<'_>) -> Result<Next, CmaesError> {
        let er = &self.params;
        let Some(r) = &self.refinement else {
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
        self.begin_local_from(cx, start, evals)
    }

    /// A rung (or a draw) ended: the next one, or the cycle's own local CMA-ES after the last.
    pub(super) fn after_rung(&mut self, cx: &mut Context<'_>) -> Result<Next, CmaesError> {
        let r = self.refinement_mut()?;
        if let Some(k) = r.rung {
            if k + 1 < r.rungs.len() + r.draws.len() {
                r.rung = Some(k + 1);
                return self.begin_rung(cx);
            }
        }
        r.rung = None;
        r.rungs.clear();
        r.draws.clear();
        self.begin_local(cx)
    }
}

/// The rungs of a cycle's ladder around `incumbent`: for each scan group with a discrete last
/// coordinate at one of its levels, that coordinate and each level `step`, 2·`step`, … up to
/// `radius` away (below before above).
fn rungs(solver: &SolverConfig, er: &ExploreRefine, incumbent: &Best) -> Vec<(usize, f64)> {
    let mut rungs = Vec::new();
    let Some(l) = er.ladder else {
        return rungs;
    };
    for g in &er.scan_groups {
        let Some(d) = g.last().and_then(|&i| discrete_of(solver, i)) else {
            continue;
        };
        let Some(j) = d.levels.iter().position(|&v| v == incumbent.x[d.index]) else {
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
    rungs
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{halving_config, points_of, Categorical};
    use crate::cmaes::test_runs::{interrupted_at, resumed};
    use crate::cmaes::Ladder;
    use crate::cmaes::{Executor, ExecutorState, Role, RunSummary, Termination};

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
}
