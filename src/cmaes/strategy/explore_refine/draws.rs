//! The draws of an explore-refine run: once in a run, before the first ladder, short local
//! CMA-ES instances from random points of the refinement's free coordinates
//! ([`super::Draws`]).

use rand::Rng;

use super::state_machine::ExploreRefineRun;
use crate::cmaes::strategy::restart_strategy::Context;

impl ExploreRefineRun {
    /// The run's draws around `incumbent`, if they are configured and still to come (then
    /// never again); none without bounds to draw in.
    pub(super) fn draw(&mut self, cx: &mut Context<'_>, incumbent: &[f64]) -> Vec<Vec<f64>> {
        let mut draws = Vec::new();
        let (Some(dr), Some((lo, hi)), false) = (self.params.draws, &cx.solver.bounds, self.drawn)
        else {
            return draws;
        };
        self.drawn = true;
        for _ in 0..dr.count {
            let mut x = incumbent.to_vec();
            for (i, v) in x.iter_mut().enumerate() {
                if self.params.refine_fixed.binary_search(&i).is_err() {
                    *v = cx.rng.gen_range(lo[i]..=hi[i]);
                }
            }
            draws.push(x);
        }
        draws
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{halving_config, Categorical};
    use crate::cmaes::test_runs::{interrupted_at, resumed};
    use crate::cmaes::Draws;
    use crate::cmaes::{
        Executor, ExecutorConfig, ExecutorState, Problem, Role, RunSummary, Termination,
    };

    /// [`Categorical`], except that at its optimal levels (1, 3) the continuous coordinates
    /// also have a narrow valley beside the sphere: x0 above 0.85, floor −0.5 at
    /// x1 = x2 = 0.4. The optimum is −1.5; the sphere's is −1, at x0 = 0.4, 11 refinement σ0
    /// (0.05) from the valley's edge.
    struct Valley;
    impl Problem for Valley {
        type Info = ();
        fn evaluate(&self, x: &[f64], generation: u64) -> (f64, ()) {
            let (f, ()) = Categorical.evaluate(x, generation);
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
}
